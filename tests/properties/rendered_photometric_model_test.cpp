// The photometric model on rendered frames (Eq. 5-6, 9, 10): visual points placed by the scene's
// ray caster on planar, textured surfaces of one rendered trigger (their reference patches taken
// from its images), residuals at a trigger 0.4-0.5 s later at the TRUE state (truth pose,
// tau_c = 1 / t_c of the camera truth) in every camera that sees them unoccluded, with the VIO
// update's options and its clipping gate (max_intensity). If the simulator and the estimator agree
// on projection, vignetting and exposure, tau_cur I'_cur - tau_ref W is the difference of two
// renderings of the same radiance: read noise and 8-bit rounding, each scaled by tau V (Eq. 5),
// plus what the renderer adds (antialiasing and texture filtering differ between views). Per
// patch, z = sqrt(mean_k r_k^2 / s_k^2) with s_k^2 = (tau_cur V_cur s)^2 + (tau_ref V_ref s)^2,
// s^2 = sigma_dn^2 + 1/12 + kRenderDn^2. The property bounds, over the accepted patches: the
// median z; the gain g minimising |g tau_cur I'_cur - tau_ref W| per patch (exposure and
// vignetting: log g is 0 when they agree); the Gauss-Newton step of the stacked rows from the
// truth (projection: the photometric optimum is at the true pose). Two controls show the checks
// can fail: a 10 % exposure error on the current camera raises the median z, and the same points
// on images left unnormalised (V = 1, no Eq. 5) spread log g more, where the rig vignettes.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <Eigen/Cholesky>

#include "estimator/core/math_constants.h"
#include "estimator/io/estimator_config_yaml.h"
#include "estimator/vision/image/photometric.h"
#include "tests/drawn/drawn_check.h"
#include "tests/drawn/drawn_frames.h"
#include "tests/drawn/drawn_gen.h"
#include "tests/drawn/drawn_patches.h"

namespace omnilivo::drawn {
namespace rendered_model {
namespace {

// What the renderer adds to a view of the same surface from another pose (antialiasing, texture
// filtering), in 8-bit numbers (measured: about 1.2 DN in the cases with 0.5 DN read noise).
constexpr double kRenderDn = 1.5;
// Bounds, a few times the largest measured over 12 drawn cases (in brackets).
constexpr double kMaxMedianZ = 3.0;             // (1.31)
constexpr double kMaxMedianLogGain = 0.005;     // |median log g| (0.0010)
constexpr double kMaxLogGain90 = 0.05;          // 90 % quantile of |log g| (0.019)
constexpr double kMaxStepDeg = 0.15;            // (0.048)
constexpr double kMaxStepMm = 7.0;              // (2.2)
constexpr double kMinWrongExposureRatio = 1.3;  // median z with 10 % exposure error / true (1.78)
// 90 % |log g| without Eq. 5 over with it: Eq. 5 never spreads the gains more (1.02-2.3; near 1
// where the views see the patch at about the same image radius).
constexpr double kMinNoVignettingRatio = 1.0;

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

/// z of every accepted patch at x (tau_cur scaled by exposure_error).
struct PatchZ {
  std::vector<double> z;
  std::vector<double> z_cross;
  std::vector<double> log_gain;  // log of g minimising |g tau_cur I'_cur - tau_ref W|
  int clipped = 0;
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();  // pose normal equations
  Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
};

PatchZ patchZ(const RenderedPatches& patches, const std::vector<RenderedTrack>& tracks,
              const RenderedTrigger& cur, const std::vector<VignettingModel>& vignetting,
              double sigma_dn, double exposure_error) {
  PatchZ out;
  const double s2 = sigma_dn * sigma_dn + 1.0 / 12.0 + kRenderDn * kRenderDn;
  const double max_i = patches.vision().update.max_intensity;
  PhotometricRows rows;
  for (const RenderedTrack& t : tracks) {
    NavState x = cur.truth;
    x.tau[static_cast<size_t>(t.cam_cur)] *= exposure_error;
    if (patches.residual(t, cur, x, patches.residualOptions(t.kind, 0), &rows) !=
        ResidualStatus::kOk) {
      continue;
    }
    if (rows.current.maxCoeff() >= max_i || rows.reference.maxCoeff() >= max_i) {
      ++out.clipped;
      continue;
    }
    const VisualObservation& obs = *t.point->point->reference();
    const double v_ref = vignetting[static_cast<size_t>(obs.cam_id)].value(obs.uv);
    double sum = 0.0;
    for (int k = 0; k < rows.rows(); ++k) {
      const double v_cur =
          vignetting[static_cast<size_t>(t.cam_cur)].value(rows.current_uv[static_cast<size_t>(k)]);
      const double var =
          (std::pow(rows.tau_cur * v_cur, 2) + std::pow(rows.tau_ref * v_ref, 2)) * s2;
      sum += rows.r(k) * rows.r(k) / var;
      Eigen::Matrix<double, 6, 1> h;
      h << rows.J_rot.row(k).transpose(), rows.J_pos.row(k).transpose();
      out.A += h * h.transpose() / var;
      out.b += h * rows.r(k) / var;
    }
    const Eigen::ArrayXd cur_radiance = rows.tau_cur * rows.current.array();
    const Eigen::ArrayXd ref_radiance = rows.tau_ref * rows.reference.array();
    out.log_gain.push_back(
        std::log((cur_radiance * ref_radiance).sum() / cur_radiance.square().sum()));
    const double z = std::sqrt(sum / rows.rows());
    out.z.push_back(z);
    if (t.kind == ResidualKind::kCrossView) out.z_cross.push_back(z);
  }
  return out;
}

DRAWN_PROP(RenderedPhotometricModel, TrueStateResidualsAreRenderedNoise, kDefaultDrawnCases) {
  DrawnParams params;
  params.bases = kTrackingBases;
  const DrawnCase c = *genDrawnCase(params);
  Result<EstimatorConfig> config = loadEstimatorConfig(presetPath(c.run));
  RC_ASSERT(config.ok());
  const double walk_s = c.scenario.trajectory.walk.static_start_s;
  const DrawnFrames frames = simulateFrames(c.scenario, c.run, walk_s + 0.5);
  RC_ASSERT(frames.ok());
  Result<RenderedPatches> patches = RenderedPatches::create(frames, config->vision);
  RC_ASSERT(patches.ok());
  std::vector<VignettingModel> vignetting;
  for (const CameraCalib& calib : frames.rig.cameras) {
    Result<VignettingModel> v = VignettingModel::create(calib);
    RC_ASSERT(v.ok());
    vignetting.push_back(*v);
  }
  const std::vector<int64_t> triggers = frames.triggers();
  auto ref_it = std::find_if(triggers.begin(), triggers.end(),
                             [&](int64_t t) { return frames.seconds(t) >= walk_s - 1e-9; });
  RC_ASSERT(ref_it != triggers.end());
  const RenderedTrigger ref = patches->trigger(*ref_it);
  const RenderedTrigger cur = patches->trigger(triggers.back());
  const RenderedPatchOptions options;
  std::vector<RenderedPoint> points = patches->referencePoints(ref, options);
  points.erase(std::remove_if(points.begin(), points.end(),
                              [](const RenderedPoint& p) { return !p.planar; }),
               points.end());
  const std::vector<RenderedTrack> tracks = patches->tracks(points, cur, 0, options);
  const double sigma_dn = c.run.image_noise_sigma_dn;
  const PatchZ truth = patchZ(*patches, tracks, cur, vignetting, sigma_dn, 1.0);
  const PatchZ wrong = patchZ(*patches, tracks, cur, vignetting, sigma_dn, 1.1);
  const Eigen::Matrix<double, 6, 1> step = -truth.A.ldlt().solve(truth.b);
  // The control without Eq. 5: the same points and tracks on unnormalised images.
  Result<RenderedPatches> flat = RenderedPatches::create(frames, config->vision, false);
  RC_ASSERT(flat.ok());
  const RenderedTrigger flat_cur = flat->trigger(cur.t_ns);
  const RenderedTrigger flat_ref = flat->trigger(ref.t_ns);
  std::vector<RenderedPoint> flat_points = flat->referencePoints(flat_ref, options);
  flat_points.erase(std::remove_if(flat_points.begin(), flat_points.end(),
                                   [](const RenderedPoint& p) { return !p.planar; }),
                    flat_points.end());
  const PatchZ unnormalised = patchZ(*flat, flat->tracks(flat_points, flat_cur, 0, options),
                                     flat_cur, vignetting, sigma_dn, 1.0);
  std::vector<double> abs_log_gain_flat;
  for (double g : unnormalised.log_gain) abs_log_gain_flat.push_back(std::abs(g));
  std::printf(
      "[ rendered ] %s\n  %zu planar points, %zu patches accepted (%zu Cross-View, %d clipped); "
      "z at the truth: median %.2f, 90 %% %.2f, max %.2f; Cross-View median %.2f; with a 10 %% "
      "exposure error: median %.2f; simulated in %.1f s\n",
      describe(c).c_str(), points.size(), truth.z.size(), truth.z_cross.size(), truth.clipped,
      quantile(truth.z, 0.5), quantile(truth.z, 0.9), quantile(truth.z, 1.0),
      quantile(truth.z_cross, 0.5), quantile(wrong.z, 0.5), frames.wall_s);
  std::vector<double> abs_log_gain;
  for (double g : truth.log_gain) abs_log_gain.push_back(std::abs(g));
  std::printf(
      "  log gain: median %.4f, |.| 90 %% %.4f (without Eq. 5: %.4f); z ratio wrong/true %.2f\n",
      quantile(truth.log_gain, 0.5), quantile(abs_log_gain, 0.9), quantile(abs_log_gain_flat, 0.9),
      quantile(wrong.z, 0.5) / quantile(truth.z, 0.5));
  std::printf("  Gauss-Newton step from the truth: %.4f deg, %.2f mm\n",
              step.head<3>().norm() * kRadToDeg, step.tail<3>().norm() * 1e3);
  std::fflush(stdout);
  RC_ASSERT(!truth.z.empty());
  RC_ASSERT(quantile(truth.z, 0.5) <= kMaxMedianZ);
  RC_ASSERT(std::abs(quantile(truth.log_gain, 0.5)) <= kMaxMedianLogGain);
  RC_ASSERT(quantile(abs_log_gain, 0.9) <= kMaxLogGain90);
  RC_ASSERT(step.head<3>().norm() * kRadToDeg <= kMaxStepDeg);
  RC_ASSERT(step.tail<3>().norm() * 1e3 <= kMaxStepMm);
  RC_ASSERT(quantile(wrong.z, 0.5) >= kMinWrongExposureRatio * quantile(truth.z, 0.5));
  RC_ASSERT(quantile(abs_log_gain_flat, 0.9) >=
            kMinNoVignettingRatio * quantile(abs_log_gain, 0.9));
}

}  // namespace
}  // namespace rendered_model
}  // namespace omnilivo::drawn
