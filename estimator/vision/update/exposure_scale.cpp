#include "estimator/vision/update/exposure_scale.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace omnilivo {

Status validate(const ExposureScaleConfig& c) {
  auto bad = [](const std::string& field, double v) {
    return Status(Error{"vio.exposure_scale." + field + " out of range: " + std::to_string(v)});
  };
  if (!(c.prior_log_std > 0.0) || !std::isfinite(c.prior_log_std)) {
    return bad("prior_log_std", c.prior_log_std);
  }
  if (!(c.gain_log_std > 0.0) || !std::isfinite(c.gain_log_std)) {
    return bad("gain_log_std", c.gain_log_std);
  }
  if (!(c.max_abs_log_gain > 0.0)) return bad("max_abs_log_gain", c.max_abs_log_gain);
  if (!(c.gate_sigma > 0.0)) return bad("gate_sigma", c.gate_sigma);
  if (!(c.random_walk >= 0.0) || !std::isfinite(c.random_walk)) {
    return bad("random_walk", c.random_walk);
  }
  return Status::success();
}

ExposureScale::ExposureScale(int num_cameras, int gauge, const ExposureScaleConfig& config)
    : config_(config), gauge_(gauge) {
  const int n = std::max(0, num_cameras);
  scale_.assign(static_cast<size_t>(n), 1.0);
  cov_ = Eigen::MatrixXd::Zero(n, n);
  const double var = config.prior_log_std * config.prior_log_std;
  for (int c = 0; c < n; ++c) cov_(c, c) = c == gauge ? 0.0 : var;
}

double ExposureScale::scale(int cam) const {
  return cam >= 0 && cam < numCameras() ? scale_[static_cast<size_t>(cam)] : 1.0;
}

double ExposureScale::logVariance(int cam) const {
  return cam >= 0 && cam < numCameras() ? cov_(cam, cam) : 0.0;
}

void ExposureScale::propagate(double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s) || !(config_.random_walk > 0.0)) return;
  const double q = config_.random_walk * config_.random_walk * dt_s;
  for (int c = 0; c < numCameras(); ++c) {
    if (c != gauge_) cov_(c, c) += q;
  }
}

double ExposureScale::logDifferenceVariance(int i, int j) const {
  const int n = numCameras();
  if (!config_.enabled || i < 0 || j < 0 || i >= n || j >= n || i == j) return 0.0;
  return cov_(i, i) + cov_(j, j) - 2.0 * cov_(i, j);
}

std::vector<double> ExposureScale::update(const std::vector<ScaleMeasurement>& measurements) {
  const int n = numCameras();
  std::vector<double> factor(static_cast<size_t>(n), 1.0);
  used_ = 0;
  if (!config_.enabled || n == 0) return factor;
  Eigen::VectorXd mu = Eigen::VectorXd::Zero(n);
  const double r = config_.gain_log_std * config_.gain_log_std;
  for (const ScaleMeasurement& m : measurements) {
    const int i = m.cam_ref, j = m.cam_cur;
    if (i < 0 || j < 0 || i >= n || j >= n || i == j || !std::isfinite(m.log_gain) ||
        std::abs(m.log_gain) > config_.max_abs_log_gain) {
      continue;
    }
    // z = delta_j - delta_i: h = e_j - e_i.
    const Eigen::VectorXd Ph = cov_.col(j) - cov_.col(i);
    const double s = Ph(j) - Ph(i) + r;
    const double innovation = m.log_gain - (mu(j) - mu(i));
    if (!(s > 0.0) || innovation * innovation > config_.gate_sigma * config_.gate_sigma * s) {
      continue;
    }
    const Eigen::VectorXd k = Ph / s;
    mu += k * innovation;
    cov_ -= k * Ph.transpose();
    cov_ = 0.5 * (cov_ + cov_.transpose());
    ++used_;
  }
  for (int c = 0; c < n; ++c) {
    if (c == gauge_) continue;  // its variance is 0, so is its mean (kept exact)
    factor[static_cast<size_t>(c)] = std::exp(mu(c));
    scale_[static_cast<size_t>(c)] *= factor[static_cast<size_t>(c)];
  }
  return factor;
}

std::vector<double> tauRatioLogStd(const std::vector<double>& tau, const Eigen::MatrixXd& P,
                                   const StateLayout& layout, const ExposureScale& scale,
                                   int gauge) {
  const int n = std::min(layout.numCameras(), static_cast<int>(tau.size()));
  std::vector<double> out(static_cast<size_t>(n), std::numeric_limits<double>::quiet_NaN());
  if (gauge < 0 || gauge >= n || P.rows() != layout.dim() || P.cols() != layout.dim()) return out;
  for (int c = 0; c < n; ++c) {
    if (!(tau[static_cast<size_t>(c)] > 0.0)) return out;
  }
  const int g = layout.tau(gauge).offset;
  const double tau_g = tau[static_cast<size_t>(gauge)];
  for (int c = 0; c < n; ++c) {
    if (c == gauge) {
      out[static_cast<size_t>(c)] = 0.0;
      continue;
    }
    const int k = layout.tau(c).offset;
    const double tau_c = tau[static_cast<size_t>(c)];
    // log(tau_c / tau_g): gradient (1 / tau_c, -1 / tau_g) on (tau_c, tau_g).
    const double var_state =
        P(k, k) / (tau_c * tau_c) + P(g, g) / (tau_g * tau_g) - 2.0 * P(k, g) / (tau_c * tau_g);
    const double var_scale = scale.logDifferenceVariance(c, gauge);
    out[static_cast<size_t>(c)] = std::sqrt(std::max(0.0, var_state + std::max(0.0, var_scale)));
  }
  return out;
}

}  // namespace omnilivo
