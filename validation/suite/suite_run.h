#pragma once
// One run of a suite (scenario x variant x seed) and how its outputs are judged: the run's
// trajectory.tum against the sequence's groundtruth.tum (SE3-aligned ATE, evo's APE), the
// per-frame times and outcomes of frames.csv, the colored map's point count, the NEES over time
// when the run wrote covariance.csv (validation/metrics/nees_series.h), the exposure ratios against
// exposure.csv (validation/metrics/exposure_ratio.h), and the real-time factors. Writes
// the run's metrics.json, errors.csv (t, translation and rotation error after alignment),
// trajectory_aligned.tum and nees.csv next to its outputs for the report.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "estimator/core/status.h"
#include "validation/metrics/exposure_ratio.h"
#include "validation/metrics/nees_series.h"
#include "validation/suite/suite_spec.h"

namespace omnilivo {

/// The NEES alignment that matches the estimator config of a run (its config.yaml, as given to
/// `omnilivo run`): kPose when imu_init.prior.tilt_gauge is initial_frame, else kYawPosition;
/// an unreadable config gives the error.
Result<NeesAlignment> neesAlignmentFor(const std::string& config_yaml_path);

struct SuiteRunId {
  std::string scenario;
  std::string variant;
  uint64_t seed = 0;
  /// "turning/full/seed1"
  std::string label() const;
};

struct SuiteRunResult {
  SuiteRunId id;
  std::string run_dir;
  std::string sequence_dir;
  std::string error;  // why the run or its evaluation failed ("" when it produced a result)
  double wall_s = 0.0;
  double peak_rss_mb = 0.0;       // NaN when unknown (evaluate-only, not in metrics.json)
  std::string build = "unknown";  // buildId of the omnilivo that ran it (kept when not recorded)
  // Accuracy (NaN when not evaluated).
  double ate_rmse_m = 0.0;
  double ate_max_m = 0.0;
  double rot_rmse_deg = 0.0;
  size_t matched_poses = 0;
  // Frames.
  int64_t frames = 0;
  int64_t failed_frames = 0;  // too_few_residuals, update_failed, propagation_failed,
                              // imu_init_failed (skips of bad input are not failures)
  double frame_ms_mean = 0.0, frame_ms_p95 = 0.0;  // total_ms of frames with a pose
  int64_t colored_points = 0;                      // colored_map.pcd, 0 when absent
  // Consistency: NEES of every pose after the alignment pose (empty without covariance.csv).
  std::vector<NeesSample> nees;
  double nees_position_mean = std::numeric_limits<double>::quiet_NaN();  // over the run's steps
  double nees_orientation_mean = std::numeric_limits<double>::quiet_NaN();
  std::string nees_error;  // why there is no NEES ("" when computed)
  // The run's imu_init.prior.tilt_gauge decides it (neesAlignmentFor): 4-DoF for the default
  // gravity gauge, 6-DoF for initial_frame.
  NeesAlignment nees_alignment = NeesAlignment::kYawPosition;
  // Exposure: tau_c / tau_0 against t_0 / t_c (validation/metrics/exposure_ratio.h),
  // cameras 1..n-1; empty when the sequence has no exposure.csv or the run no taus (vision off).
  std::vector<CameraRatioError> exposure_ratio;
  std::string exposure_error;  // why there is none ("" when computed or not applicable)
  // Timing. Real-time factor = wall time / sequence duration (< 1: faster than real time);
  // the chain is simulate + run + evaluate (simulate_wall_s is the recorded time of the cached
  // simulation when the sequence was reused, NaN when unknown).
  double duration_s = std::numeric_limits<double>::quiet_NaN();  // the ground truth's time span
  double simulate_wall_s = std::numeric_limits<double>::quiet_NaN();
  bool simulate_cached = false;
  double evaluate_wall_s = 0.0;
  double rtf_run = std::numeric_limits<double>::quiet_NaN();
  double rtf_chain = std::numeric_limits<double>::quiet_NaN();
  // Verdict against the scenario's thresholds.
  bool passed = false;
  std::string verdict;  // "ok" or what was missed
};

/// Frames whose outcome counts as a failure of the estimator.
bool isFailedOutcome(const std::string& outcome);

/// Fills the accuracy, frame and map fields of `result` from result->run_dir and
/// result->sequence_dir, writes the evaluation files into the run directory, and sets the
/// verdict. Problems (missing or unreadable files, no matched poses) go to result->error.
void evaluateSuiteRun(const SuiteThresholds& thresholds, SuiteRunResult* result);

/// The run time, peak memory and build recorded in run_dir/metrics.json by an earlier
/// evaluateSuiteRun (for an evaluate-only pass); an error when there is none.
Status readRecordedRun(SuiteRunResult* result);

}  // namespace omnilivo
