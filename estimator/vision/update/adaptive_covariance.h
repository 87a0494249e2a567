#pragma once
// Adaptive photometric covariance (Eq. 19-20), one state per camera. sigma is the variance of
// one photometric residual row (units of (tau * I')^2): the VIO update uses R_img = sigma~ I for
// that camera's rows (Alg. 1's P^-1 / sigma~ is the same weighting).
//   Eq. (19): sigma(e) = sigma_min + (e - 1) / (e_max - 1) (sigma_max - sigma_min), clamped to
//             [sigma_min, sigma_max] for e outside [1, e_max];
//   Eq. (20): sigma~(t) = lambda sigma(e(t-1)) + (1 - lambda) sigma~(t-1),
// e(t-1) being the camera's mean squared photometric error in the previous frame.
// First frame: before any error was observed sigma~ is the Initial rule's value; a frame
// without an error for a camera (no rows, std::nullopt or non-finite) leaves its sigma~ as is.

#include <optional>
#include <vector>

#include "estimator/core/status.h"

namespace omnilivo {

struct AdaptiveCovarianceConfig {
  bool enabled = true;  // false: the paper's "w/o ac" ablation, sigma~ = fixed_sigma always
  double sigma_min = 100.0;
  double sigma_max = 1000.0;
  double e_max = 100.0;
  double lambda = 0.3;  // weight of the new value in Eq. (20), in (0, 1]
  double fixed_sigma = 100.0;
  enum class Initial {
    kSigmaMin,     // sigma~(-1) = sigma_min: the first error is smoothed from sigma_min
    kFirstMapped,  // sigma~ = sigma(e) at the first error (no smoothing of the first value)
  };
  Initial initial = Initial::kSigmaMin;
};

/// Names the first field out of range: 0 < sigma_min <= sigma_max (finite), e_max > 1,
/// 0 < lambda <= 1, fixed_sigma > 0.
Status validate(const AdaptiveCovarianceConfig& config);

/// Eq. (19) with the clamp. A non-finite e gives sigma_max.
double mappedSigma(double mean_sq_error, const AdaptiveCovarianceConfig& config);

class AdaptiveCovariance {
 public:
  /// Fails (naming the field) for a config that does not validate or num_cameras < 0.
  static Result<AdaptiveCovariance> create(int num_cameras, const AdaptiveCovarianceConfig& config);
  /// Default configuration for num_cameras cameras.
  explicit AdaptiveCovariance(int num_cameras = 0);

  /// Once per frame and camera, before the VIO update: feeds the previous frame's mean squared
  /// error of camera cam (nullopt: it had no rows) and returns the sigma~ to use now.
  /// An out-of-range cam returns sigma_max (the most conservative weight) and changes nothing.
  double update(int cam, std::optional<double> previous_mean_sq_error);
  /// The current sigma~ of camera cam (sigma_max for an out-of-range cam).
  double sigma(int cam) const;

  void reset();         // every camera back to its first-frame state
  void reset(int cam);  // one camera

  int numCameras() const { return static_cast<int>(states_.size()); }
  const AdaptiveCovarianceConfig& config() const { return config_; }

 private:
  struct CameraState {
    bool has_error = false;  // an error has been fed since the last reset
    double sigma = 0.0;      // sigma~
  };
  AdaptiveCovariance(int num_cameras, const AdaptiveCovarianceConfig& config);
  CameraState initialState() const;

  AdaptiveCovarianceConfig config_;
  std::vector<CameraState> states_;
};

}  // namespace omnilivo
