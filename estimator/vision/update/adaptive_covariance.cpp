#include "estimator/vision/update/adaptive_covariance.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace omnilivo {
Status validate(const AdaptiveCovarianceConfig& c) {
  if (!(c.sigma_min > 0.0) || !std::isfinite(c.sigma_min)) {
    return configFieldError("adaptive covariance config", "sigma_min", "finite and > 0",
                            c.sigma_min);
  }
  if (!(c.sigma_max >= c.sigma_min) || !std::isfinite(c.sigma_max)) {
    return configFieldError("adaptive covariance config", "sigma_max", "finite and >= sigma_min",
                            c.sigma_max);
  }
  if (!(c.e_max > 1.0) || !std::isfinite(c.e_max)) {
    return configFieldError("adaptive covariance config", "e_max", "finite and > 1", c.e_max);
  }
  if (!(c.lambda > 0.0 && c.lambda <= 1.0))
    return configFieldError("adaptive covariance config", "lambda", "in (0, 1]", c.lambda);
  if (!(c.fixed_sigma > 0.0) || !std::isfinite(c.fixed_sigma)) {
    return configFieldError("adaptive covariance config", "fixed_sigma", "finite and > 0",
                            c.fixed_sigma);
  }
  return Status::success();
}

double mappedSigma(double e, const AdaptiveCovarianceConfig& c) {
  if (!std::isfinite(e)) return c.sigma_max;
  // Eq. (19); the clamp covers e < 1 and e > e_max.
  const double sigma = c.sigma_min + (e - 1.0) / (c.e_max - 1.0) * (c.sigma_max - c.sigma_min);
  return std::clamp(sigma, c.sigma_min, c.sigma_max);
}

Result<AdaptiveCovariance> AdaptiveCovariance::create(int num_cameras,
                                                      const AdaptiveCovarianceConfig& config) {
  if (num_cameras < 0) {
    return Error{"adaptive covariance: num_cameras must be >= 0, got " +
                 std::to_string(num_cameras)};
  }
  const Status status = validate(config);
  if (!status.ok()) return Error{status.error()};
  return AdaptiveCovariance(num_cameras, config);
}

AdaptiveCovariance::AdaptiveCovariance(int num_cameras)
    : AdaptiveCovariance(num_cameras, AdaptiveCovarianceConfig{}) {}

AdaptiveCovariance::AdaptiveCovariance(int num_cameras, const AdaptiveCovarianceConfig& config)
    : config_(config) {
  states_.assign(std::max(0, num_cameras), initialState());
}

AdaptiveCovariance::CameraState AdaptiveCovariance::initialState() const {
  return CameraState{false, config_.sigma_min};
}

double AdaptiveCovariance::update(int cam, std::optional<double> previous_mean_sq_error) {
  if (cam < 0 || cam >= numCameras()) return config_.sigma_max;
  if (!config_.enabled) return config_.fixed_sigma;
  CameraState& s = states_[cam];
  if (previous_mean_sq_error && std::isfinite(*previous_mean_sq_error)) {
    const double sigma_t = mappedSigma(*previous_mean_sq_error, config_);  // Eq. (19)
    if (!s.has_error && config_.initial == AdaptiveCovarianceConfig::Initial::kFirstMapped) {
      s.sigma = sigma_t;
    } else {
      // Eq. (20); the clamp only removes rounding (a convex combination stays in the bounds).
      s.sigma = std::clamp(config_.lambda * sigma_t + (1.0 - config_.lambda) * s.sigma,
                           config_.sigma_min, config_.sigma_max);
    }
    s.has_error = true;
  }
  return s.sigma;
}

double AdaptiveCovariance::sigma(int cam) const {
  if (cam < 0 || cam >= numCameras()) return config_.sigma_max;
  return config_.enabled ? states_[cam].sigma : config_.fixed_sigma;
}

void AdaptiveCovariance::reset() {
  for (auto& s : states_) s = initialState();
}

void AdaptiveCovariance::reset(int cam) {
  if (cam >= 0 && cam < numCameras()) states_[cam] = initialState();
}

}  // namespace omnilivo
