// Exposure estimation over drawn scenarios with two or more cameras and drawn exposure schedules
// (steps, ramps, auto-exposure, constant) and lighting: the estimated tau_c / tau_0 follows the
// simulator's exposure ratio t_0 / t_c (validation/metrics/exposure_ratio.h) on every frame where
// the ratio is observable (the estimator's std of log(tau_c / tau_0) <= 0.1) and the true ratio has
// been steady for 5 frames.
//
// The paper's "within 5 %" holds on the 15-s, 640x480 illumination sequence (test_integration),
// not on every short drawn run: over 30 drawn cases (RC_PARAMS seed 555; 45 cameras with observable
// frames) the per-camera mean |error| reached 0.12 (median 0.02), a single frame 0.21, and the
// error reached 4.5 times the estimator's own std of the log ratio (the filter is overconfident
// here as in its pose). The bounds are a few times those levels; each case prints its figures.

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <rapidcheck.h>

#include "tests/drawn/drawn_check.h"
#include "tests/drawn/drawn_gen.h"
#include "tests/drawn/drawn_metrics.h"

namespace omnilivo::drawn {
namespace {

constexpr double kMaxMeanRelativeError = 0.3;   // per camera, over its checked frames
constexpr double kMaxWorstRelativeError = 0.5;  // any checked frame
constexpr double kMaxLogErrorInStd = 12.0;      // |log(estimated / expected)| / std

DRAWN_PROP(ExposureProperty, TauRatiosFollowTheExposureSchedule, kDefaultDrawnCases) {
  // The ratio becomes observable through points that migrate between cameras (Eq. 4, 10):
  // turning, and scenes where a 320x240 camera tracks tens of points.
  DrawnParams params;
  params.bases = kTrackingBases;
  params.min_cameras = 2;
  params.images = {ImageSize::k320x240};
  params.min_turn_rate_dps = 45;
  params.exposures = {ExposureKind::kSteps, ExposureKind::kRamp, ExposureKind::kAuto,
                      ExposureKind::kConstant};
  const DrawnCase c = *genDrawnCase(params);
  const DrawnRun run = runDrawn(c.scenario, c.run);
  RC_ASSERT(run.ok());
  const ExposureRatioResult r = evaluateExposureRatios(exposureFrames(run), exposureTruth(run));
  std::printf("[ exposure ] %s\n", describe(c).c_str());
  int checked = 0;
  double worst_z = 0.0;  // |log error| in units of the estimator's std of the log ratio
  for (const CameraRatioError& e : r.cameras) {
    double camera_z = 0.0;
    for (const RatioCheck& k : r.checks) {
      if (k.checked && k.cam_id == e.cam_id) {
        camera_z = std::max(camera_z, std::abs(std::log(k.estimated / k.expected)) / k.log_std);
      }
    }
    std::printf(
        "  camera %d: %d frames compared, %d observable and steady; mean |error| %.4f, "
        "worst %.4f, %.0f %% within 5 %%; worst |log error| / std %.2f\n",
        e.cam_id, e.compared, e.checked, e.mean_abs, e.worst, 100.0 * e.fractionWithin(), camera_z);
    checked += e.checked;
    worst_z = std::max(worst_z, camera_z);
  }
  std::fflush(stdout);
  RC_CLASSIFY(checked > 0, "ratio observable");
  for (const CameraRatioError& e : r.cameras) {
    if (e.checked == 0) continue;
    RC_ASSERT(e.mean_abs <= kMaxMeanRelativeError);
    RC_ASSERT(e.worst <= kMaxWorstRelativeError);
  }
  RC_ASSERT(worst_z <= kMaxLogErrorInStd);
}

}  // namespace
}  // namespace omnilivo::drawn
