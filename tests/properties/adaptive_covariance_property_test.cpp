// Adaptive photometric covariance (Eq. 19-20, estimator/vision/update/adaptive_covariance.h) in
// the full estimator over drawn scenarios:
//   * wiring: the sigma~ each camera used in a frame (VisionFrameStats::sigma_per_cam) is Eq. 20
//     applied to that camera's e(t-1), the posterior error it logged at its last update
//     (mean_sq_per_cam), recomputed here from the preset's config, to 1e-12 relative;
//   * degradation: one camera's images get strong extra noise in a window (a camera_noise fault):
//     its sigma~ rises towards sigma_max within a few frames of the window's start and falls
//     back after the window, while the other cameras' sigma~ stay in their own band.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck.h>

#include "tests/drawn/drawn_check.h"
#include "tests/drawn/drawn_gen.h"
#include "tests/drawn/drawn_metrics.h"

namespace omnilivo::drawn {
namespace {

/// Eq. (19) with its clamp, written out here (not the estimator's mappedSigma).
double eq19(double e, const AdaptiveCovarianceConfig& c) {
  const double sigma = c.sigma_min + (e - 1.0) / (c.e_max - 1.0) * (c.sigma_max - c.sigma_min);
  return std::min(c.sigma_max, std::max(c.sigma_min, sigma));
}

/// One camera's Eq. (20) state as recomputed from the logs.
struct Eq20State {
  bool has_error = false;
  double sigma = 0.0;
};

double eq20(Eq20State* s, std::optional<double> e, const AdaptiveCovarianceConfig& c) {
  if (!c.enabled) return c.fixed_sigma;
  if (e && std::isfinite(*e)) {
    const double mapped = eq19(*e, c);
    if (!s->has_error && c.initial == AdaptiveCovarianceConfig::Initial::kFirstMapped) {
      s->sigma = mapped;
    } else {
      s->sigma = c.lambda * mapped + (1.0 - c.lambda) * s->sigma;
    }
    s->has_error = true;
  }
  return s->sigma;
}

/// Per camera, the frames' sigma~ (0 where the camera was not used).
std::vector<std::vector<double>> sigmaSeries(const DrawnRun& run) {
  std::vector<std::vector<double>> out(static_cast<size_t>(run.numCameras()));
  for (const DrawnFrame& f : run.frames) {
    const std::vector<double>& s = f.stats.vision.sigma_per_cam;
    for (size_t c = 0; c < out.size(); ++c) out[c].push_back(c < s.size() ? s[c] : 0.0);
  }
  return out;
}

DRAWN_PROP(AdaptiveCovarianceProperty, SigmaIsEq20OfTheLoggedErrors, kDefaultDrawnCases) {
  const DrawnCase c = *genDrawnCase(DrawnParams{});
  const DrawnRun run = runDrawn(c.scenario, c.run);
  RC_ASSERT(run.ok());
  const AdaptiveCovarianceConfig& config = run.config.vision.covariance;
  const size_t n = static_cast<size_t>(run.numCameras());
  std::vector<Eq20State> state(n, Eq20State{false, config.sigma_min});
  std::vector<std::optional<double>> pending(n);  // e(t-1) not yet consumed, per camera
  int used = 0, with_error = 0;
  double worst_rel = 0.0;
  for (const DrawnFrame& f : run.frames) {
    const VisionFrameStats& v = f.stats.vision;
    if (v.ran) {
      RC_ASSERT(v.sigma_per_cam.size() == n);
      for (size_t k = 0; k < n; ++k) {
        if (v.sigma_per_cam[k] <= 0.0) continue;  // no usable image of camera k this frame
        with_error += pending[k] && std::isfinite(*pending[k]) ? 1 : 0;
        const double expected = eq20(&state[k], pending[k], config);
        pending[k].reset();
        const double rel = std::abs(v.sigma_per_cam[k] - expected) / expected;
        worst_rel = std::max(worst_rel, rel);
        ++used;
        if (rel > 1e-12) {
          RC_FAIL("frame " + std::to_string(f.stats.frame) + " camera " + std::to_string(k) +
                  ": sigma~ " + std::to_string(v.sigma_per_cam[k]) + ", Eq. 20 gives " +
                  std::to_string(expected));
        }
      }
    }
    if (!v.mean_sq_per_cam.empty()) {
      RC_ASSERT(v.mean_sq_per_cam.size() == n);
      for (size_t k = 0; k < n; ++k) pending[k] = v.mean_sq_per_cam[k];
    }
  }
  std::vector<double> points(n, 0.0);
  int vision_frames = 0;
  for (const DrawnFrame& f : run.frames) {
    if (!f.stats.vision.ran || f.stats.vision.points_per_cam.size() != n) continue;
    ++vision_frames;
    for (size_t k = 0; k < n; ++k) points[k] += f.stats.vision.points_per_cam[k];
  }
  std::string per_cam;
  for (size_t k = 0; k < n; ++k) {
    per_cam +=
        " " + std::to_string(vision_frames > 0 ? points[k] / vision_frames : 0.0).substr(0, 5);
  }
  std::printf(
      "[ adaptive ] %s\n  %d camera frames used, %d with an e(t-1); worst relative "
      "difference %.3g; inlier points per vision frame by camera:%s\n",
      describe(c).c_str(), used, with_error, worst_rel, per_cam.c_str());
  std::fflush(stdout);
  RC_ASSERT(with_error > 0);
}

/// Scenario seconds of a frame.
double frameSeconds(const DrawnRun& run, size_t i) {
  return 1e-9 * static_cast<double>(run.frames[i].stats.t_ns - run.t0_ns);
}

void printSeries(const char* label, const std::vector<double>& s, const DrawnRun& run,
                 const ScenarioFault& fault) {
  std::printf("    %s:", label);
  for (size_t i = 0; i < s.size(); ++i) {
    std::printf("%s%.0f", fault.inWindow(frameSeconds(run, i)) ? " *" : " ", s[i]);
  }
  std::printf("\n");
}

// The degraded camera's sigma~ reaches kRiseFraction of the way from its clean run's value to
// sigma_max within kRiseFrames frames of the window's start (measured: 4-6 frames with 12-16 DN),
// and over the last kTailFrames frames (1.5 s or more after the window) keeps at most
// kFallBackFraction of its peak excess over the clean run (measured: up to 0.2). Every other
// camera's sigma~ stays within kOtherRatio of its clean run's (measured: up to 2.0, a camera
// beside the degraded one sharing its points through Cross-View references).
constexpr double kRiseFraction = 0.5;
constexpr int kRiseFrames = 10;
constexpr int kTailFrames = 5;
constexpr double kFallBackFraction = 0.5;
constexpr double kOtherRatio = 3.0;

DRAWN_PROP(AdaptiveCovarianceProperty, DegradedCameraSigmaRisesAndFallsBack, kDefaultDrawnCases) {
  DrawnParams params;
  params.bases = kTrackingBases;
  params.min_cameras = 2;
  params.images = {ImageSize::k320x240};
  params.degrade_one_camera = true;
  params.exposures = {ExposureKind::kConstant};
  params.lighting = false;
  params.noise = false;
  const DrawnCase c = *genDrawnCase(params);
  RC_ASSERT(c.scenario.faults.size() == 1u);
  const ScenarioFault fault = c.scenario.faults[0];
  Scenario clean_scenario = c.scenario;
  clean_scenario.faults.clear();
  const DrawnRun run = runDrawn(c.scenario, c.run);
  const DrawnRun clean = runDrawn(clean_scenario, c.run);
  RC_ASSERT(run.ok());
  RC_ASSERT(clean.ok());
  RC_ASSERT(run.frames.size() == clean.frames.size());
  const std::vector<std::vector<double>> sigma = sigmaSeries(run);
  const std::vector<std::vector<double>> sigma_clean = sigmaSeries(clean);
  const size_t d = static_cast<size_t>(fault.camera);
  const double sigma_max = run.config.vision.covariance.sigma_max;

  // Rise: the first frame within kRiseFrames of the window's start past the rise level.
  size_t first = run.frames.size();
  for (size_t i = 0; i < run.frames.size() && first == run.frames.size(); ++i) {
    if (fault.inWindow(frameSeconds(run, i))) first = i;
  }
  RC_ASSERT(first + kRiseFrames < run.frames.size());
  int rise_frames = -1;
  double peak_excess = 0.0;
  for (size_t i = first; i < run.frames.size(); ++i) {
    const double level = sigma_clean[d][i] + kRiseFraction * (sigma_max - sigma_clean[d][i]);
    if (rise_frames < 0 && sigma[d][i] >= level) rise_frames = static_cast<int>(i - first);
    peak_excess = std::max(peak_excess, sigma[d][i] - sigma_clean[d][i]);
  }
  // Fall back: the mean excess over the last frames.
  const size_t n_frames = run.frames.size();
  double tail_excess = 0.0;
  for (size_t i = n_frames - kTailFrames; i < n_frames; ++i) {
    tail_excess += (sigma[d][i] - sigma_clean[d][i]) / kTailFrames;
  }
  RC_ASSERT(frameSeconds(run, n_frames - kTailFrames) >= fault.start_s + fault.duration_s + 1.0);
  // The other cameras: the largest ratio to their clean run.
  double other_ratio = 1.0;
  for (size_t k = 0; k < sigma.size(); ++k) {
    if (k == d) continue;
    for (size_t i = 0; i < n_frames; ++i) {
      if (sigma_clean[k][i] > 0.0)
        other_ratio = std::max(other_ratio, sigma[k][i] / sigma_clean[k][i]);
    }
  }
  std::printf(
      "[ adaptive ] %s\n  degraded camera %zu: %d frames to reach %.0f %% of the way to "
      "sigma_max (at most %d), peak excess %.0f, tail excess %.0f (%.2f of it, at most "
      "%.2f); other cameras within %.2fx of their clean run (at most %.1fx)\n",
      describe(c).c_str(), d, rise_frames, 100.0 * kRiseFraction, kRiseFrames, peak_excess,
      tail_excess, peak_excess > 0.0 ? tail_excess / peak_excess : 0.0, kFallBackFraction,
      other_ratio, kOtherRatio);
  printSeries("degraded, faulted", sigma[d], run, fault);
  printSeries("degraded, clean  ", sigma_clean[d], run, fault);
  std::fflush(stdout);
  RC_ASSERT(rise_frames >= 0);
  RC_ASSERT(rise_frames <= kRiseFrames);
  RC_ASSERT(tail_excess <= kFallBackFraction * peak_excess);
  RC_ASSERT(other_ratio <= kOtherRatio);
}

}  // namespace
}  // namespace omnilivo::drawn
