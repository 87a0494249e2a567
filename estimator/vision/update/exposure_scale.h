#pragma once
// Per-camera radiance scale of the visual map (the exposure gauge between cameras).
//
// Eq. (18) stores tau^(k) with every observation and Eq. (9) compares tau_c I'_c with
// tau_ref I'_ref, so each camera's stored references fix its tau_c in the scale of the map it
// built. A camera c other than the gauge camera starts with the guess tau_c = 1, so its map is in
// a scale of its own, off the gauge camera's by an unknown factor, until Cross-View rows (Eq. 10)
// tie the two. Observations therefore store tau in relative form, tau_stored = tau_c / m_c (the
// camera's scale at the time), and residuals use m_c tau_stored: correcting m_c rescales the
// whole map of camera c at once, as it must (one unknown per camera, not one per observation).
//
// The correction is an error-state Kalman filter over delta_c = log(m_c^true / m_c), constant in
// time or a random walk (random_walk), with delta_gauge = 0 (its map defines the scale). Each
// Cross-View inlier i -> j gives the log of the best gain g between the two exposure-compensated
// patches, g tau_j I'_j ~= tau_i W, taken at the VIO update's posterior (vio_module.cpp):
// z = log g = delta_j - delta_i + noise. After an update the mean is applied (m_c *= exp(mu_c),
// and the caller scales tau_c by the same factor) and reset to 0.

#include <vector>

#include <Eigen/Core>

#include "estimator/core/state.h"
#include "estimator/core/status.h"

namespace omnilivo {

struct ExposureScaleConfig {
  bool enabled = true;            // false: m_c stays 1 (every camera's first guess is its scale)
  double prior_log_std = 0.7;     // std of log m_c for c != gauge at start (a factor ~2)
  double gain_log_std = 0.15;     // std of one Cross-View track's log g
  double max_abs_log_gain = 1.0;  // |log g| above (a factor e): the track is not used
  double gate_sigma = 4.0;        // innovation gate (in innovation sigmas)
  // Random walk of log m_c, 1/sqrt(s) (0: m_c constant). The stored references carry the
  // exposure estimate's errors of the time they were stored, so a camera's map scale drifts
  // (exposure odometry); a random walk lets the Cross-View gains keep correcting it.
  double random_walk = 0.0;
};

/// Names the first field out of range.
Status validate(const ExposureScaleConfig& config);

/// One Cross-View measurement: reference camera i, current camera j, log g (see above).
struct ScaleMeasurement {
  int cam_ref = -1, cam_cur = -1;
  double log_gain = 0.0;
};

class ExposureScale {
 public:
  ExposureScale() = default;
  /// num_cameras scales at 1; gauge (may be out of range: then no camera is fixed) has
  /// variance 0, the others prior_log_std^2.
  ExposureScale(int num_cameras, int gauge, const ExposureScaleConfig& config);

  int numCameras() const { return static_cast<int>(scale_.size()); }
  /// m_c (1 for an unknown camera).
  double scale(int cam) const;
  const std::vector<double>& scales() const { return scale_; }
  /// Var(log m_c).
  double logVariance(int cam) const;
  /// Var(log m_i - log m_j) (0 when disabled, for an unknown camera or i == j).
  double logDifferenceVariance(int i, int j) const;

  /// Adds random_walk^2 dt_s to Var(log m_c) of every camera but the gauge (dt_s <= 0: nothing).
  void propagate(double dt_s);

  /// Sequential scalar updates with the measurements (those out of range or gated are skipped),
  /// then applies the mean: returns per camera the factor exp(mu_c) by which m_c was multiplied
  /// (1 where nothing changed). Disabled: all 1.
  std::vector<double> update(const std::vector<ScaleMeasurement>& measurements);

  int usedMeasurements() const { return used_; }  // of the last update

 private:
  ExposureScaleConfig config_;
  int gauge_ = -1;
  std::vector<double> scale_;
  Eigen::MatrixXd cov_;  // of delta = log(m_true / m)
  int used_ = 0;
};

/// How well each camera's exposure is known relative to the gauge camera's: the std of
/// log(tau_c / tau_gauge), from the filter's tau block to first order (d log tau = d tau / tau,
/// with the tau_c-tau_gauge covariance) plus Var(log m_c - log m_gauge) of the map scale above.
/// 0 for the gauge camera; NaN for every camera when gauge is out of range or a tau is not
/// positive. Large until a chain of Cross-View rows ties camera c to the gauge (before it the
/// ratio is unobservable).
std::vector<double> tauRatioLogStd(const std::vector<double>& tau, const Eigen::MatrixXd& P,
                                   const StateLayout& layout, const ExposureScale& scale,
                                   int gauge);

}  // namespace omnilivo
