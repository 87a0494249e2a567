// The reference patch warp (Eq. 7-8) on rendered frames: visual points placed by the scene's ray
// caster on planar, textured surfaces of one rendered trigger (their reference patches from its
// images, at the TRUE pose), looked at in every later trigger of a short window by every camera
// that sees them unoccluded with the whole patch footprint on the point's plane: the same camera
// (intra-camera, Eq. 9) and the others (Cross-View, Eq. 10; the drawn rigs are rings of 4-6 wide
// cameras whose neighbours overlap, and the walk's turns carry points from one camera into the
// next). The reference patch is warped into the current camera by the estimator's homography
// (relativeTransform Eq. 7, makePlaneHomography Eq. 8 with the ray-cast plane, affineWarp and
// warpPatchAffine), and compared with the patch sampled from the current camera's rendered image
// at the point's true projection by zero-mean NCC (blind to the exposure and vignetting gain).
// The same comparison runs through the VIO update's own warp (photometric_residual_warp.h, the
// rows' W_k next to I'_cur(c_k)). The properties: the warped patches match (median NCC, per kind
// and pyramid level, above a bound a few times below the measured one); the homography maps the
// reference pixel onto the point's true projection; and the warp matters: where it is far from
// the identity (the patch seen at a different scale, shear or rotation), the unwarped reference
// patch (the stored one, identity warp) matches clearly worse on most patches.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <Eigen/SVD>

#include "estimator/core/math_constants.h"
#include "estimator/io/estimator_config_yaml.h"
#include "estimator/vision/image/homography.h"
#include "estimator/vision/image/patch_warp.h"
#include "tests/drawn/drawn_check.h"
#include "tests/drawn/drawn_frames.h"
#include "tests/drawn/drawn_gen.h"
#include "tests/drawn/drawn_patches.h"

namespace omnilivo::drawn {
namespace rendered_warp {
namespace {

constexpr double kWindowS = 1.5;   // later triggers up to the standing start + this
constexpr int kTriggerStride = 3;  // every third later trigger
constexpr int kLevels = 2;         // pyramid levels compared (0 .. kLevels - 1)
// Warps stretching or shrinking a patch more than this are left out: the reference then holds the
// patch at a very different resolution, and blur or aliasing rather than the warp decide the
// match (the update drops them beyond max_warp_scale).
constexpr double kMaxScale = 2.0;
// A warp is large where ||A - I||_2 of d uv_j / d uv_i (level-0 pixels per pixel) exceeds this:
// a corner sample of an 8x8 patch then moves by more than about 1.5 px.
constexpr double kLargeWarp = 0.3;
constexpr int kMinPatches = 10;       // per kind and level
constexpr int kMinLargePatches = 10;  // the warp-matters check needs at least these
// Bounds a few times beyond the worst measured over drawn cases (the test prints the figures),
// on 1 - NCC where NCC is near 1: the renderer's read noise and texture filtering decorrelate.
constexpr double kMaxMedianDecorrelation = 0.35;  // 1 - median NCC of the warped patches
// On large warps: the share of patches the warp matches better than the identity, and the
// median NCC the warp gains.
constexpr double kMinLargeWarpedBetter = 0.6;
constexpr double kMinMedianGain = 0.02;
constexpr double kMaxProjectionErrorPx = 1e-10;  // round-off

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

/// Zero-mean normalised cross-correlation of two equally long patches (0 for a flat one).
double zeroMeanNcc(const float* a, const float* b, int n) {
  double mean_a = 0.0, mean_b = 0.0;
  for (int k = 0; k < n; ++k) {
    mean_a += a[k];
    mean_b += b[k];
  }
  mean_a /= n;
  mean_b /= n;
  double ab = 0.0, aa = 0.0, bb = 0.0;
  for (int k = 0; k < n; ++k) {
    const double da = a[k] - mean_a, db = b[k] - mean_b;
    ab += da * db;
    aa += da * da;
    bb += db * db;
  }
  return aa > 0.0 && bb > 0.0 ? ab / std::sqrt(aa * bb) : 0.0;
}

double zeroMeanNcc(const std::vector<float>& a, const std::vector<float>& b) {
  return zeroMeanNcc(a.data(), b.data(), static_cast<int>(std::min(a.size(), b.size())));
}

double zeroMeanNcc(const PhotometricRows::Column& a, const PhotometricRows::Column& b) {
  std::vector<float> fa(a.data(), a.data() + a.size()), fb(b.data(), b.data() + b.size());
  return zeroMeanNcc(fa, fb);
}

/// What one kind at one level gathered.
struct WarpStats {
  std::vector<double> warped;        // NCC of the homography-warped reference patch
  std::vector<double> residual;      // NCC of the VIO rows' W_k against their I'_cur
  std::vector<double> unwarped;      // NCC of the stored (unwarped) reference patch
  std::vector<double> large_warped;  // the same two on large warps only
  std::vector<double> large_unwarped;
  int large_better = 0;  // large warps where the warped patch matches better
  int too_stretched = 0;
  double max_projection_px = 0.0;
  double max_view_deg = 0.0;  // largest change of the viewing direction
  double max_deviation = 0.0;
};

/// Camera j sees the point at trigger cur: its front face, unoccluded, the level's patch inside
/// the image and its whole footprint on the point's plane. uv_j: the true projection.
bool seesPatch(const DrawnFrames& frames, const RenderedPatches& patches, const VisualPoint& p,
               const RenderedTrigger& cur, int j, int level, const RenderedPatchOptions& options,
               Eigen::Vector2d* uv_j) {
  const ImagePyramid* image_j = cur.pyramids[static_cast<size_t>(j)].get();
  if (image_j == nullptr) return false;
  const Eigen::Isometry3d T_w_cj =
      frames.truthAt(cur.t_ns) * frames.rig.cameras[static_cast<size_t>(j)].T_b_c;
  const Eigen::Vector3d to_cam_w = T_w_cj.translation() - p.position_w();
  if (p.normal_w().dot(to_cam_w) <= 0.0) return false;
  if (patches.camera(j).project(T_w_cj.inverse() * p.position_w(), uv_j) != ProjectionStatus::kOk) {
    return false;
  }
  if (!patchFits(*image_j, *uv_j, patches.vision().point.patch_size, level + 1,
                 patches.vision().update.border_px)) {
    return false;
  }
  SurfaceHit plane;
  plane.p_w = p.position_w();
  plane.n_w = p.normal_w();
  if (!patches.planarFootprint(j, cur.t_ns, *uv_j, plane, options)) return false;
  const std::optional<SurfaceHit> centre = frames.surfaceAt(j, cur.t_ns, *uv_j);
  return centre && std::abs(centre->distance_m - to_cam_w.norm()) <= options.occlusion_tol_m;
}

/// Eq. (7)-(8) from camera i at the reference trigger (obs) to camera j at T_cj_w, for the
/// ray-cast plane seen from camera i, and the affine warp it induces at the reference pixel
/// (level `level`); uv_j: the homography's image of the reference pixel.
bool homographyWarp(const RenderedPatches& patches, const VisualPoint& p,
                    const VisualObservation& obs, int j, const Eigen::Isometry3d& T_cj_w, int level,
                    Eigen::Matrix2d* A_j_i, Eigen::Vector2d* uv_j) {
  const Eigen::Isometry3d T_cj_ci = relativeTransform(obs.T_c_w, T_cj_w);
  const Eigen::Vector3d n_ci = obs.T_c_w.linear() * p.normal_w();
  const double d_ci = n_ci.dot(obs.T_c_w * p.position_w());
  const std::optional<PlaneHomography> H = makePlaneHomography(T_cj_ci, n_ci, d_ci);
  return H && affineWarp(patches.camera(obs.cam_id), patches.camera(j), *H, obs.uv, level, A_j_i,
                         uv_j) == ProjectionStatus::kOk;
}

/// Compares one point's reference patch with camera j's rendered patch at trigger cur, level L.
void comparePatch(const DrawnFrames& frames, const RenderedPatches& patches,
                  const RenderedTrigger& ref, const RenderedPoint& rp, const RenderedTrigger& cur,
                  int j, int level, const RenderedPatchOptions& options, WarpStats* stats,
                  PhotometricRows* rows) {
  const VisualPoint& p = *rp.point;
  const VisualObservation& obs = *p.reference();
  const int i = obs.cam_id;
  const ImagePyramid* image_i = ref.pyramids[static_cast<size_t>(i)].get();
  Eigen::Vector2d uv_j;
  if (image_i == nullptr || !seesPatch(frames, patches, p, cur, j, level, options, &uv_j)) return;
  const int patch_size = patches.vision().point.patch_size;
  const Eigen::Isometry3d T_w_cj =
      frames.truthAt(cur.t_ns) * frames.rig.cameras[static_cast<size_t>(j)].T_b_c;
  const Eigen::Isometry3d T_cj_w = T_w_cj.inverse();

  Eigen::Matrix2d A_j_i;
  Eigen::Vector2d uv_j_h;
  if (!homographyWarp(patches, p, obs, j, T_cj_w, level, &A_j_i, &uv_j_h)) return;
  const Eigen::Matrix2d A0 = A_j_i * std::ldexp(1.0, -level);  // level-0 pixels per pixel
  const Eigen::Vector2d sv = Eigen::JacobiSVD<Eigen::Matrix2d>(A0).singularValues();
  if (sv(0) > kMaxScale || sv(1) < 1.0 / kMaxScale) {
    ++stats->too_stretched;
    return;
  }
  std::vector<float> warped, current;
  const cv::Mat& level_i = image_i->levels[static_cast<size_t>(level)];
  if (!warpPatchAffine(A_j_i, level_i, obs.uv, level, level, &warped, patch_size)) return;
  if (!samplePatch(cur.pyramids[static_cast<size_t>(j)]->levels[static_cast<size_t>(level)], uv_j,
                   level, &current, patch_size)) {
    return;
  }
  // The VIO update's warp (photometric_residual_warp.h) on the same pair, without its scale gate.
  const RenderedTrack track{&rp, j, j == i ? ResidualKind::kIntraCamera : ResidualKind::kCrossView};
  ResidualOptions o = patches.residualOptions(track.kind, level);
  o.max_warp_scale = 0.0;
  o.jacobian = false;
  if (patches.residual(track, cur, cur.truth, o, rows) != ResidualStatus::kOk) return;

  const Eigen::Vector3d ray_i = (p.position_w() - obs.cameraCentre_w()).normalized();
  const Eigen::Vector3d ray_j = (p.position_w() - T_w_cj.translation()).normalized();
  const double view_deg = std::acos(std::clamp(ray_i.dot(ray_j), -1.0, 1.0)) * kRadToDeg;
  const double deviation =
      Eigen::JacobiSVD<Eigen::Matrix2d>(A0 - Eigen::Matrix2d::Identity()).singularValues()(0);
  const double ncc = zeroMeanNcc(warped, current);
  const double ncc_unwarped = zeroMeanNcc(obs.patch.levels[static_cast<size_t>(level)], current);
  stats->warped.push_back(ncc);
  stats->unwarped.push_back(ncc_unwarped);
  stats->residual.push_back(zeroMeanNcc(rows->reference, rows->current));
  stats->max_projection_px = std::max(stats->max_projection_px, (uv_j_h - uv_j).norm());
  stats->max_view_deg = std::max(stats->max_view_deg, view_deg);
  stats->max_deviation = std::max(stats->max_deviation, deviation);
  if (deviation > kLargeWarp) {
    stats->large_warped.push_back(ncc);
    stats->large_unwarped.push_back(ncc_unwarped);
    stats->large_better += ncc > ncc_unwarped ? 1 : 0;
  }
}

void printStats(const char* kind, int level, const WarpStats& s) {
  std::printf(
      "  %s level %d: %zu patches (%d stretched beyond %.1f left out); NCC warped median %.3f, "
      "10 %% %.3f; VIO rows median %.3f, 10 %% %.3f; unwarped median %.3f; large warps "
      "(||A - I|| > %.1f, max %.2f, view change up to %.1f deg): %zu, warped better on %d, "
      "median warped %.3f vs unwarped %.3f; homography vs true projection %.1e px\n",
      kind, level, s.warped.size(), s.too_stretched, kMaxScale, quantile(s.warped, 0.5),
      quantile(s.warped, 0.1), quantile(s.residual, 0.5), quantile(s.residual, 0.1),
      quantile(s.unwarped, 0.5), kLargeWarp, s.max_deviation, s.max_view_deg, s.large_warped.size(),
      s.large_better, quantile(s.large_warped, 0.5), quantile(s.large_unwarped, 0.5),
      s.max_projection_px);
}

void checkStats(const WarpStats& s) {
  RC_ASSERT(static_cast<int>(s.warped.size()) >= kMinPatches);
  RC_ASSERT(1.0 - quantile(s.warped, 0.5) <= kMaxMedianDecorrelation);
  RC_ASSERT(1.0 - quantile(s.residual, 0.5) <= kMaxMedianDecorrelation);
  RC_ASSERT(s.max_projection_px <= kMaxProjectionErrorPx);
  const double large = static_cast<double>(s.large_warped.size());
  if (large >= kMinLargePatches) {
    RC_ASSERT(s.large_better >= kMinLargeWarpedBetter * large);
    RC_ASSERT(quantile(s.large_warped, 0.5) - quantile(s.large_unwarped, 0.5) >= kMinMedianGain);
  }
}

DRAWN_PROP(RenderedWarp, WarpedReferenceMatchesRenderedPatch, kDefaultDrawnCases) {
  DrawnParams params;
  params.bases = kTrackingBases;
  params.min_cameras = 4;
  params.spacings = {Spacing::kRing};
  params.min_fov_deg = 100;
  const DrawnCase c = *genDrawnCase(params);
  Result<EstimatorConfig> config = loadEstimatorConfig(presetPath(c.run));
  RC_ASSERT(config.ok());
  const double walk_s = c.scenario.trajectory.walk.static_start_s;
  const DrawnFrames frames = simulateFrames(c.scenario, c.run, walk_s + kWindowS);
  RC_ASSERT(frames.ok());
  Result<RenderedPatches> patches = RenderedPatches::create(frames, config->vision);
  RC_ASSERT(patches.ok());
  const std::vector<int64_t> triggers = frames.triggers();
  auto ref_it = std::find_if(triggers.begin(), triggers.end(),
                             [&](int64_t t) { return frames.seconds(t) >= walk_s - 1e-9; });
  RC_ASSERT(ref_it != triggers.end());
  const RenderedTrigger ref = patches->trigger(*ref_it);
  std::vector<RenderedTrigger> later;
  for (auto it = ref_it; std::distance(it, triggers.end()) > kTriggerStride;) {
    it += kTriggerStride;
    later.push_back(patches->trigger(*it));
  }
  RC_ASSERT(!later.empty());
  std::printf("[ rendered ] %s\n  simulated in %.1f s; %zu later triggers over %.2f s\n",
              describe(c).c_str(), frames.wall_s, later.size(),
              frames.seconds(triggers.back()) - frames.seconds(*ref_it));
  PhotometricRows rows;
  for (int level = 0; level < kLevels; ++level) {
    RenderedPatchOptions options;
    options.planar_level = level;
    std::vector<RenderedPoint> points = patches->referencePoints(ref, options);
    points.erase(std::remove_if(points.begin(), points.end(),
                                [](const RenderedPoint& p) { return !p.planar; }),
                 points.end());
    WarpStats intra, cross;
    for (const RenderedTrigger& cur : later) {
      for (const RenderedPoint& p : points) {
        for (int j = 0; j < patches->numCameras(); ++j) {
          WarpStats* s = j == p.point->referenceCamera() ? &intra : &cross;
          comparePatch(frames, *patches, ref, p, cur, j, level, options, s, &rows);
        }
      }
    }
    std::printf("  level %d: %zu planar points\n", level, points.size());
    printStats("intra-camera", level, intra);
    printStats("Cross-View", level, cross);
    std::fflush(stdout);
    checkStats(intra);
    checkStats(cross);
  }
}

}  // namespace
}  // namespace rendered_warp
}  // namespace omnilivo::drawn
