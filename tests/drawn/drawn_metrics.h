#pragma once
// What the properties measure on a drawn run, from validation/metrics against the simulator's
// truth: the pose NEES over the frames with a pose (the truth aligned at the first estimated pose
// in the preset's tilt gauge, nees_series.h), the ATE with the estimate aligned 6-DoF at its first
// pose (defined for any motion, also standing still or on a straight line, where an SE3 fit is
// not; it includes the drift) and after an SE3 fit (evaluate.h, as the suites report it), the
// motion that bounds it (path length and rotation of the truth over the estimated span), and the
// exposure-ratio errors (exposure_ratio.h).

#include <vector>

#include "tests/drawn/drawn_run.h"
#include "validation/metrics/evaluate.h"
#include "validation/metrics/exposure_ratio.h"
#include "validation/metrics/nees_series.h"

namespace omnilivo::drawn {

/// The pose covariance log of the frames with a pose (blocks through the run's StateLayout).
PoseCovarianceLog covarianceLog(const DrawnRun& run);

/// computeNeesSeries on the run, aligned as the preset's tilt gauge asks.
Result<NeesSeries> runNees(const DrawnRun& run);

struct NeesMeans {
  int samples = 0;  // finite ones
  double position = 0.0, orientation = 0.0;
};
NeesMeans meanNees(const NeesSeries& series);

/// ATE of the estimate moved onto the truth by the 6-DoF transform that makes their first poses
/// coincide (validation/metrics/nees_series.h alignPoseAtPose).
AteResult firstPoseAte(const DrawnRun& run);

/// evaluate(truth at the estimates, estimate), SE3 fit; an error for a degenerate motion.
Result<EvaluationResult> se3Ate(const DrawnRun& run);

struct DrawnMotion {
  double path_m = 0.0;        // true path length between the first and last estimated pose
  double rotation_deg = 0.0;  // summed true rotation angle between consecutive estimated poses
  double duration_s = 0.0;
};
DrawnMotion motionOf(const DrawnRun& run);

/// The estimator's taus per frame (frames with any) and the simulator's exposure ratios.
std::vector<ExposureFrame> exposureFrames(const DrawnRun& run);
std::vector<ExposureTruthSample> exposureTruth(const DrawnRun& run);

}  // namespace omnilivo::drawn
