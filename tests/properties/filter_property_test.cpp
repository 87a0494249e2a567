// The filter over drawn scenarios (any rig, motion, exposure, lighting and noise the generator
// offers, LiDAR scans of 5000 points or more), checked against the simulator's truth: position
// and orientation NEES (posterior covariance of every frame; the truth aligned 6-DoF at the first
// estimated pose, as the suites do) and the ATE (the estimate aligned at its first pose too, so
// drift counts and any motion, also standing still, is defined) under a bound that grows with the
// drawn path length and rotation.
//
// The filter is overconfident today (docs/results.md, Monte Carlo: ANEES 16-28 with a 1e-6
// first-pose prior, 4.5 in the preset's gauge), so the NEES bands are a few times the measured
// level, not the chi-square band of a consistent filter (3 for 3 dof); each case prints its NEES
// so that a fix can tighten them. Over 30 drawn cases (RC_PARAMS seed 777) the per-run mean NEES
// reached 50 (position) and 8 (orientation), with medians near 5 and 1.
//
// Scans of 2000 points are left out: there the filter is not consistent even in that sense (the
// same 30-case draw gave position NEES up to 254 and a 14 cm ATE over 5 m of fast walking; standing
// still it drifted 1.3 cm with NEES 92). drawn_spec.h's kLidarPoints still offers them to
// properties that ask.

#include <cstdio>
#include <string>

#include <gtest/gtest.h>
#include <rapidcheck.h>

#include "estimator/core/math_constants.h"
#include "tests/drawn/drawn_check.h"
#include "tests/drawn/drawn_gen.h"
#include "tests/drawn/drawn_metrics.h"

namespace omnilivo::drawn {
namespace {

// Per-run mean NEES (3 dof each) over the frames after the alignment pose.
constexpr double kMaxMeanPositionNees = 150.0;
constexpr double kMaxMeanOrientationNees = 30.0;
// ATE RMSE <= a + b * path + c * rotation (measured up to 0.3 of it: about 8 mm after well under
// a metre, the initialisation's error, and 16 mm over 6 m with 220-270 deg of turns).
constexpr double kAteBaseM = 0.02;
constexpr double kAtePerMetre = 0.005;
constexpr double kAtePerRadian = 0.005;
constexpr int kMinLidarPoints = 5000;

DRAWN_PROP(FilterProperty, NeesAndAteStayInTheirBands, kDefaultDrawnCases) {
  DrawnParams params;
  params.min_lidar_points = kMinLidarPoints;
  const DrawnCase c = *genDrawnCase(params);
  const DrawnRun run = runDrawn(c.scenario, c.run);
  RC_ASSERT(run.ok());
  const Result<NeesSeries> nees = runNees(run);
  RC_ASSERT(nees.ok());
  const AteResult ate = firstPoseAte(run);
  const Result<EvaluationResult> se3 = se3Ate(run);
  const NeesMeans m = meanNees(*nees);
  const DrawnMotion motion = motionOf(run);
  const double rotation_rad = motion.rotation_deg * kDegToRad;
  const double ate_bound = kAteBaseM + kAtePerMetre * motion.path_m + kAtePerRadian * rotation_rad;
  const std::string se3_text =
      se3.ok() ? std::to_string(se3->ate.translation_m.rmse) + " m" : "undetermined";
  std::printf(
      "[ filter ] %s\n  %zu poses over %.2f m, %.1f deg; mean NEES position %.2f, orientation "
      "%.2f (%d samples); ATE (first pose) rmse %.4f m (bound %.4f), rot rmse %.3f deg; ATE "
      "(SE3) %s; %.1f s\n",
      describe(c).c_str(), ate.translation_errors_m.size(), motion.path_m, motion.rotation_deg,
      m.position, m.orientation, m.samples, ate.translation_m.rmse, ate_bound,
      ate.rotation_deg.rmse, se3_text.c_str(), run.wall_s);
  std::fflush(stdout);
  RC_ASSERT(m.samples >= 10);
  RC_ASSERT(m.position < kMaxMeanPositionNees);
  RC_ASSERT(m.orientation < kMaxMeanOrientationNees);
  RC_ASSERT(ate.translation_m.rmse < ate_bound);
}

}  // namespace
}  // namespace omnilivo::drawn
