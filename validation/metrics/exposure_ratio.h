#pragma once
// Estimated inverse exposure ratios against the simulator's truth (the criterion: "estimated tau
// ratios between cameras match the ground-truth exposure ratios within 5%"). tau_c / tau_0 should
// be t_0 / t_c (t: exposure_ratio of exposure.csv): a global illumination change scales every tau
// alike and cancels in the ratio, as does the exposure gauge (the estimator's first-frame taus).
// A frame is checked for camera c when
//   * the true ratio has been steady (within steady_tol) over the previous settle_frames frames
//     of camera c (the filter has had time to follow a step), and
//   * the estimator's std of log(tau_c / tau_0) (frames.csv tau_ratio_log_std_per_cam) is at
//     most max_log_std: before Cross-View rows tie camera c to camera 0 the ratio is not
//     observable (the std is the map scale's prior, 0.7). Without that column every steady
//     frame is checked.
// The evaluation is pure; the readers of frames.csv and exposure.csv are beside it.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "estimator/core/status.h"

namespace omnilivo {

/// One estimator frame: tau per camera and the std of log(tau_c / tau_0) (may be empty).
struct ExposureFrame {
  int64_t t_ns = 0;
  std::vector<double> tau;
  std::vector<double> ratio_log_std;
};

/// One simulated camera frame's exposure ratio t_c.
struct ExposureTruthSample {
  int cam_id = 0;
  int64_t t_ns = 0;
  double exposure_ratio = 1.0;
};

struct ExposureRatioCriteria {
  int settle_frames = 5;
  double steady_tol = 0.01;
  double max_log_std = 0.1;
  double tolerance = 0.05;  // "within 5%"
};

/// One (frame, camera) comparison.
struct RatioCheck {
  int64_t t_ns = 0;
  int cam_id = 0;
  double expected = 0.0;   // t_0 / t_c
  double estimated = 0.0;  // tau_c / tau_0
  double relative_error = 0.0;
  double log_std = std::numeric_limits<double>::quiet_NaN();
  bool checked = false;
};

struct CameraRatioError {
  int cam_id = 0;
  int compared = 0;  // frames with a truth and a finite, positive tau pair
  int checked = 0;
  int within = 0;  // checked frames with |relative error| <= tolerance
  double mean_abs = std::numeric_limits<double>::quiet_NaN();  // over the checked frames
  double worst = std::numeric_limits<double>::quiet_NaN();
  double fractionWithin() const {
    return checked > 0 ? static_cast<double>(within) / checked
                       : std::numeric_limits<double>::quiet_NaN();
  }
};

struct ExposureRatioResult {
  std::vector<CameraRatioError> cameras;  // cam_id 1 .. n-1 (camera 0 is the reference)
  std::vector<RatioCheck> checks;         // every comparison, in frame order
};

/// Frames without a camera-0 truth at their time, or with fewer than two taus, are skipped.
ExposureRatioResult evaluateExposureRatios(const std::vector<ExposureFrame>& frames,
                                           const std::vector<ExposureTruthSample>& truth,
                                           const ExposureRatioCriteria& criteria = {});

/// frames.csv of `omnilivo run`: t_ns, tau_per_cam and (when present)
/// tau_ratio_log_std_per_cam; rows with an empty tau list (vision off, not yet running) are
/// left out. Errors name the file, line and value.
Result<std::vector<ExposureFrame>> readExposureFrames(const std::string& path);

/// exposure.csv of `omnilivo simulate`: cam_id, t_ns, exposure_ratio.
Result<std::vector<ExposureTruthSample>> readExposureTruth(const std::string& path);

}  // namespace omnilivo
