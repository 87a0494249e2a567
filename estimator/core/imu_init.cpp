#include "estimator/core/imu_init.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace omnilivo {

NavState ImuInitResult::toState(int num_cameras, double tau0) const {
  NavState x;
  x.t_ns = t_ns;
  x.R_w_b = R_w_b;
  x.g_w = g_w;
  x.bg = bg;
  x.ba = ba;
  x.tau.assign(std::max(0, num_cameras), tau0);
  return x;
}

Eigen::MatrixXd ImuInitResult::covariance(const StateLayout& layout,
                                          const ImuInitPrior& prior) const {
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(layout.dim(), layout.dim());
  const bool initial_frame = !used_fallback && prior.tilt_gauge == TiltGauge::kInitialFrame;
  const double rp = used_fallback   ? prior.fallback_roll_pitch_std_rad
                    : initial_frame ? prior.yaw_std_rad
                                    : prior.roll_pitch_std_rad;
  const Eigen::Vector3d var_w(rp * rp, rp * rp, prior.yaw_std_rad * prior.yaw_std_rad);
  P.block<3, 3>(layout.rot().offset, layout.rot().offset) =
      R_w_b.transpose() * var_w.asDiagonal() * R_w_b;
  auto diag = [&P](const StateBlock& b, double std) {
    for (int i = 0; i < b.size; ++i) P(b.offset + i, b.offset + i) = std * std;
  };
  diag(layout.pos(), prior.pos_std_m);
  diag(layout.vel(), prior.vel_std_m_s);
  diag(layout.bg(), prior.gyro_bias_std);
  diag(layout.ba(), prior.accel_bias_std);
  diag(layout.grav(), prior.gravity_std);
  if (initial_frame) {
    // TiltGauge::kInitialFrame. In the world, b_w = R_w_b b_a has a free horizontal part (the
    // tilt against true gravity, std accel_bias_std) and a vertical part fixed by |g| (std
    // gravity_std); g_w moves with it, dg = R_w_b db_a, plus gravity_std per axis.
    const Eigen::Vector3d u = Eigen::Vector3d::UnitZ();
    const double sb2 = prior.accel_bias_std * prior.accel_bias_std;
    const double sg2 = prior.gravity_std * prior.gravity_std;
    const Eigen::Matrix3d S_bw =
        sb2 * (Eigen::Matrix3d::Identity() - u * u.transpose()) + sg2 * u * u.transpose();
    const int g = layout.grav().offset, a = layout.ba().offset;
    P.block<3, 3>(a, a) = R_w_b.transpose() * S_bw * R_w_b;
    P.block<3, 3>(g, g) += S_bw;
    P.block<3, 3>(g, a) = S_bw * R_w_b;
    P.block<3, 3>(a, g) = P.block<3, 3>(g, a).transpose();
  }
  for (int c = 0; c < layout.numCameras(); ++c) diag(layout.tau(c), prior.tau_std);
  return P;
}

ImuStillness computeStillness(const std::vector<ImuData>& window) {
  ImuStillness s;
  s.samples = static_cast<int>(window.size());
  if (window.empty()) return s;
  s.duration_s = 1e-9 * static_cast<double>(window.back().t_ns - window.front().t_ns);
  double sum_a = 0.0, sum_a2 = 0.0, sum_g = 0.0, sum_g2 = 0.0;
  for (const ImuData& d : window) {
    s.accel_mean += d.accel_b;
    s.gyro_mean += d.gyro_b;
    const double a = d.accel_b.norm(), g = d.gyro_b.norm();
    sum_a += a;
    sum_a2 += a * a;
    sum_g += g;
    sum_g2 += g * g;
  }
  const double n = static_cast<double>(window.size());
  s.accel_mean /= n;
  s.gyro_mean /= n;
  s.accel_norm_mean = sum_a / n;
  s.gyro_norm_mean = sum_g / n;
  s.accel_norm_std = std::sqrt(std::max(0.0, sum_a2 / n - s.accel_norm_mean * s.accel_norm_mean));
  s.gyro_norm_std = std::sqrt(std::max(0.0, sum_g2 / n - s.gyro_norm_mean * s.gyro_norm_mean));
  for (const ImuData& d : window) {
    s.accel_max_deviation = std::max(s.accel_max_deviation, (d.accel_b - s.accel_mean).norm());
    s.gyro_max_deviation = std::max(s.gyro_max_deviation, (d.gyro_b - s.gyro_mean).norm());
  }
  return s;
}

std::string checkStillness(const ImuStillness& s, const ImuInitConfig& config) {
  std::ostringstream problems;
  problems << std::setprecision(3);
  int count = 0;
  auto add = [&](const std::string& what) { problems << (count++ ? "; " : "") << what; };
  if (s.samples < std::max(2, config.min_samples)) {
    std::ostringstream os;
    os << "only " << s.samples << " samples (min_samples " << config.min_samples << ")";
    add(os.str());
  }
  if (s.accel_norm_std > config.max_accel_norm_std) {
    std::ostringstream os;
    os << std::setprecision(3) << "std of |accel| = " << s.accel_norm_std
       << " m/s^2 > max_accel_norm_std " << config.max_accel_norm_std;
    add(os.str());
  }
  if (s.gyro_norm_std > config.max_gyro_norm_std) {
    std::ostringstream os;
    os << std::setprecision(3) << "std of |gyro| = " << s.gyro_norm_std
       << " rad/s > max_gyro_norm_std " << config.max_gyro_norm_std;
    add(os.str());
  }
  const double max_accel_dev = config.max_deviation_factor * config.max_accel_norm_std;
  if (s.accel_max_deviation > max_accel_dev) {
    std::ostringstream os;
    os << std::setprecision(3) << "a sample's accel is " << s.accel_max_deviation
       << " m/s^2 from the mean > max_deviation_factor * max_accel_norm_std = " << max_accel_dev;
    add(os.str());
  }
  const double max_gyro_dev = config.max_deviation_factor * config.max_gyro_norm_std;
  if (s.gyro_max_deviation > max_gyro_dev) {
    std::ostringstream os;
    os << std::setprecision(3) << "a sample's gyro is " << s.gyro_max_deviation
       << " rad/s from the mean > max_deviation_factor * max_gyro_norm_std = " << max_gyro_dev;
    add(os.str());
  }
  if (s.gyro_mean.norm() > config.max_gyro_mean) {
    std::ostringstream os;
    os << std::setprecision(3) << "|mean gyro| = " << s.gyro_mean.norm()
       << " rad/s > max_gyro_mean " << config.max_gyro_mean << " (rotating)";
    add(os.str());
  }
  const double g = s.accel_mean.norm();
  if (std::abs(g - config.nominal_gravity) > config.max_gravity_deviation) {
    std::ostringstream os;
    os << std::setprecision(3) << "|mean accel| = " << g << " m/s^2 is not within "
       << config.max_gravity_deviation << " of nominal_gravity " << config.nominal_gravity
       << (std::abs(g - 1.0) < 0.2 ? " (accelerations in g? set the IMU accel_scale to 9.81)" : "");
    add(os.str());
  }
  if (count == 0) return "";
  std::ostringstream os;
  os << std::fixed << std::setprecision(2) << "IMU initialisation: the start is not static enough ("
     << s.samples << " samples over " << s.duration_s << " s): " << problems.str()
     << ". Keep the sensor still for the first window_s seconds, raise the thresholds, or set "
        "the fallback to assume_level or wait_for_static.";
  return os.str();
}

Eigen::Matrix3d levelRotationFromSpecificForce(const Eigen::Vector3d& f_b) {
  const double n = f_b.norm();
  if (!(n > 0.0) || !std::isfinite(n)) return Eigen::Matrix3d::Identity();
  const Eigen::Vector3d f = f_b / n;
  // R = Ry(pitch) Rx(roll) has yaw 0 and R^T e_z = (-sin p, cos p sin r, cos p cos r) = f.
  const double roll = std::atan2(f.y(), f.z());
  const double pitch = std::atan2(-f.x(), std::hypot(f.y(), f.z()));
  const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch);
  Eigen::Matrix3d Rx, Ry;
  Rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
  Ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
  return Ry * Rx;
}

Result<ImuInitResult> initializeFromStaticWindow(const std::vector<ImuData>& window,
                                                 const ImuInitConfig& config) {
  const ImuStillness s = computeStillness(window);
  const std::string problem = checkStillness(s, config);
  if (!problem.empty()) return Error{problem};
  ImuInitResult r;
  r.t_ns = window.back().t_ns;
  r.R_w_b = levelRotationFromSpecificForce(s.accel_mean);
  r.g_w = Eigen::Vector3d(0.0, 0.0, -s.accel_mean.norm());
  r.bg = s.gyro_mean;
  r.ba.setZero();
  if (config.prior.tilt_gauge == TiltGauge::kInitialFrame) {
    // |g| is the nominal one; the rest of |a_mean| is accelerometer bias along the measured
    // force (OpenVINS's static initialiser): a_mean = -R^T g_w + b_a.
    r.g_w = Eigen::Vector3d(0.0, 0.0, -config.nominal_gravity);
    r.ba = s.accel_mean * (1.0 - config.nominal_gravity / s.accel_mean.norm());
  }
  r.stillness = s;
  std::ostringstream os;
  os << std::setprecision(4) << "IMU initialised from a static window of " << s.samples
     << " samples (" << s.duration_s << " s): |g| = " << s.accel_mean.norm()
     << " m/s^2, gyro bias = (" << r.bg.transpose() << ") rad/s";
  r.note = os.str();
  return r;
}

ImuInitResult assumeLevel(int64_t t_ns, const ImuInitConfig& config, const ImuStillness& seen,
                          const std::string& why) {
  ImuInitResult r;
  r.t_ns = t_ns;
  r.R_w_b.setIdentity();
  r.g_w = Eigen::Vector3d(0.0, 0.0, -config.nominal_gravity);
  r.stillness = seen;
  r.used_fallback = true;
  r.note = why + " Fallback: assumed a level start with nominal gravity and zero biases.";
  return r;
}

ImuInitializer::ImuInitializer(const ImuInitConfig& config) : config_(config) {}

ImuInitializer::State ImuInitializer::push(const ImuData& sample) {
  if (state_ != State::kCollecting) return state_;
  if (!sample.gyro_b.allFinite() || !sample.accel_b.allFinite() ||
      (!window_.empty() && sample.t_ns <= window_.back().t_ns)) {
    ++skipped_;
    return state_;
  }
  if (!first_t_ns_) first_t_ns_ = sample.t_ns;
  window_.push_back(sample);
  // Keep the newest minimal window: >= window_s long and >= min_samples.
  const auto window_ns = static_cast<int64_t>(config_.window_s * 1e9);
  const size_t min_samples = static_cast<size_t>(std::max(2, config_.min_samples));
  while (window_.size() > min_samples && window_.back().t_ns - window_[1].t_ns >= window_ns) {
    window_.pop_front();
  }
  if (window_.size() >= min_samples && window_.back().t_ns - window_.front().t_ns >= window_ns) {
    evaluateWindow();
  }
  return state_;
}

void ImuInitializer::evaluateWindow() {
  const std::vector<ImuData> window(window_.begin(), window_.end());
  Result<ImuInitResult> r = initializeFromStaticWindow(window, config_);
  if (r.ok()) {
    result_ = std::move(r.value());
    state_ = State::kInitialized;
    message_.clear();
    return;
  }
  ++rejected_windows_;
  message_ = r.error();
  const ImuStillness seen = computeStillness(window);
  switch (config_.fallback) {
    case ImuInitFallback::kFail:
      state_ = State::kFailed;
      return;
    case ImuInitFallback::kAssumeLevel:
      result_ = assumeLevel(window.back().t_ns, config_, seen, message_);
      state_ = State::kInitialized;
      return;
    case ImuInitFallback::kWaitForStatic:
      break;
  }
  const double waited_s = 1e-9 * static_cast<double>(window_.back().t_ns - *first_t_ns_);
  if (waited_s < config_.wait_timeout_s) return;  // slide on with the next sample
  std::ostringstream os;
  os << std::fixed << std::setprecision(2) << "IMU initialisation: no static window within "
     << waited_s << " s (wait_timeout_s " << config_.wait_timeout_s
     << "); last window: " << message_;
  message_ = os.str();
  if (config_.assume_level_after_timeout) {
    result_ = assumeLevel(window.back().t_ns, config_, seen, message_);
    state_ = State::kInitialized;
  } else {
    state_ = State::kFailed;
  }
}

}  // namespace omnilivo
