#include "tests/drawn/drawn_patches.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "estimator/vision/image/photometric.h"

namespace omnilivo::drawn {
namespace {

/// Mean squared difference of horizontal and vertical neighbours of a row-major patch.
double textureOf(const std::vector<float>& patch, int size) {
  double sum = 0.0;
  int n = 0;
  for (int v = 0; v < size; ++v) {
    for (int u = 0; u < size; ++u) {
      const double a = patch[static_cast<size_t>(v * size + u)];
      if (u + 1 < size) {
        const double d = patch[static_cast<size_t>(v * size + u + 1)] - a;
        sum += d * d;
        ++n;
      }
      if (v + 1 < size) {
        const double d = patch[static_cast<size_t>((v + 1) * size + u)] - a;
        sum += d * d;
        ++n;
      }
    }
  }
  return n > 0 ? sum / n : 0.0;
}

}  // namespace

Result<RenderedPatches> RenderedPatches::create(const DrawnFrames& frames,
                                                const VisionConfig& vision, bool vignetting) {
  RenderedPatches out;
  out.frames_ = &frames;
  out.vision_ = vision;
  for (const CameraCalib& calib : frames.rig.cameras) {
    std::string error;
    std::unique_ptr<CameraModel> model = makeCameraModel(calib, &error);
    if (model == nullptr) return Error{"camera " + calib.name + ": " + error};
    Result<VignettingModel> v = VignettingModel::create(calib);
    if (!v.ok()) return Error{v.error()};
    out.models_.push_back(std::move(model));
    out.vignetting_.push_back(vignetting ? v->map()
                                         : cv::Mat(calib.height, calib.width, CV_32FC1, 1.0f));
  }
  return out;
}

RenderedTrigger RenderedPatches::trigger(int64_t t_ns) const {
  RenderedTrigger out;
  out.t_ns = t_ns;
  const Eigen::Isometry3d T_w_b = frames_->truthAt(t_ns);
  out.truth.t_ns = t_ns;
  out.truth.R_w_b = T_w_b.linear();
  out.truth.p_w = T_w_b.translation();
  out.truth.v_w = frames_->velocityAt(t_ns);
  out.truth.tau.assign(static_cast<size_t>(numCameras()), 1.0);
  out.pyramids.resize(static_cast<size_t>(numCameras()));
  for (int c = 0; c < numCameras(); ++c) {
    const int i = frames_->imageAt(c, t_ns);
    if (i < 0) continue;
    Result<ImagePyramid> pyramid =
        buildNormalisedPyramid(frames_->images[static_cast<size_t>(i)].gray,
                               vignetting_[static_cast<size_t>(c)], vision_.point.pyramid_levels);
    if (!pyramid.ok()) continue;
    out.pyramids[static_cast<size_t>(c)] =
        std::make_shared<const ImagePyramid>(std::move(pyramid).value());
    out.truth.tau[static_cast<size_t>(c)] =
        1.0 / frames_->camera_truth[static_cast<size_t>(i)].exposure_ratio;
  }
  return out;
}

bool RenderedPatches::planarFootprint(int cam, int64_t t_ns, const Eigen::Vector2d& uv,
                                      const SurfaceHit& hit,
                                      const RenderedPatchOptions& options) const {
  // The level's samples and their bilinear neighbours, in level-0 pixels.
  const double half =
      (0.5 * vision_.point.patch_size + 1.0) * std::ldexp(1.0, options.planar_level);
  for (int a = -1; a <= 1; ++a) {
    for (int b = -1; b <= 1; ++b) {
      const std::optional<SurfaceHit> h =
          frames_->surfaceAt(cam, t_ns, uv + half * Eigen::Vector2d(a, b));
      if (!h || std::abs(hit.n_w.dot(h->p_w - hit.p_w)) > options.planar_tol_m) return false;
    }
  }
  return true;
}

std::vector<RenderedPoint> RenderedPatches::referencePoints(
    const RenderedTrigger& ref, const RenderedPatchOptions& options) const {
  std::vector<RenderedPoint> out;
  const VisualPointConfig& pc = vision_.point;
  for (int c = 0; c < numCameras(); ++c) {
    const std::shared_ptr<const ImagePyramid>& pyramid = ref.pyramids[static_cast<size_t>(c)];
    if (pyramid == nullptr) continue;
    const CameraCalib& calib = frames_->rig.cameras[static_cast<size_t>(c)];
    const Eigen::Isometry3d T_c_w = (frames_->truthAt(ref.t_ns) * calib.T_b_c).inverse();
    for (int v = options.grid_px; v < calib.height - options.grid_px; v += options.grid_px) {
      for (int u = options.grid_px; u < calib.width - options.grid_px; u += options.grid_px) {
        const std::optional<SurfaceHit> hit =
            frames_->surfaceAt(c, ref.t_ns, Eigen::Vector2d(u, v));
        if (!hit) continue;
        std::optional<VisualObservation> obs = makeObservation(
            hit->p_w, camera(c), c, ref.t_ns, T_c_w, ref.truth.tau[static_cast<size_t>(c)], pyramid,
            pc, vision_.update.border_px);
        if (!obs) continue;
        RenderedPoint p;
        p.texture_dn2 = textureOf(obs->patch.levels[0], pc.patch_size);
        if (p.texture_dn2 < options.min_texture_dn2) continue;
        p.planar = planarFootprint(c, ref.t_ns, obs->uv, *hit, options);
        p.point = std::make_unique<VisualPoint>(hit->p_w, hit->n_w);
        p.point->addObservation(std::move(*obs), pc);
        out.push_back(std::move(p));
      }
    }
  }
  return out;
}

ResidualOptions RenderedPatches::residualOptions(ResidualKind kind, int level) const {
  const VioUpdateConfig& u = vision_.update;
  ResidualOptions o;
  o.level = level;
  o.patch_size = u.patch_size;
  o.reference_jacobian = u.reference_jacobian;
  o.border = u.border_px;
  o.max_warp_scale = u.max_warp_scale;
  if (kind == ResidualKind::kIntraCamera) {
    o.reference_tau = u.intra_reference_tau == VioUpdateConfig::IntraReferenceTau::kState
                          ? ResidualOptions::ReferenceTau::kState
                          : ResidualOptions::ReferenceTau::kStored;
  } else {
    o.reference_tau = u.cross_reference_tau == VioUpdateConfig::CrossReferenceTau::kState
                          ? ResidualOptions::ReferenceTau::kState
                          : ResidualOptions::ReferenceTau::kStored;
  }
  return o;
}

ResidualStatus RenderedPatches::residual(const RenderedTrack& track, const RenderedTrigger& cur,
                                         const NavState& x, const ResidualOptions& options,
                                         PhotometricRows* rows) const {
  const VisualPoint& p = *track.point->point;
  const VisualObservation& obs = p.observations()[static_cast<size_t>(p.referenceIndex())];
  const ReferenceView ref = makeReferenceView(obs, camera(obs.cam_id));
  CurrentView view;
  view.cam_id = track.cam_cur;
  view.camera = &camera(track.cam_cur);
  view.image = cur.pyramids[static_cast<size_t>(track.cam_cur)].get();
  view.T_b_c = frames_->rig.cameras[static_cast<size_t>(track.cam_cur)].T_b_c;
  if (view.image == nullptr) return ResidualStatus::kInvalidInput;
  return photometricResidual(track.kind, p.position_w(), p.normal_w(), ref, view, x, options, rows);
}

std::vector<RenderedTrack> RenderedPatches::tracks(const std::vector<RenderedPoint>& points,
                                                   const RenderedTrigger& cur, int level,
                                                   const RenderedPatchOptions& options) const {
  std::vector<RenderedTrack> out;
  PhotometricRows rows;
  const Eigen::Isometry3d T_w_b = frames_->truthAt(cur.t_ns);
  for (const RenderedPoint& p : points) {
    const int ref_cam = p.point->referenceCamera();
    for (int j = 0; j < numCameras(); ++j) {
      const Eigen::Vector3d centre_w =
          T_w_b * frames_->rig.cameras[static_cast<size_t>(j)].T_b_c.translation();
      const Eigen::Vector3d d_w = p.point->position_w() - centre_w;
      WorldRay ray;
      ray.origin_w = centre_w.cast<float>();
      ray.dir_w = d_w.normalized().cast<float>();
      const RayHit hit = frames_->caster->intersect(ray);
      if (hit.hit && hit.distance < d_w.norm() - options.occlusion_tol_m) continue;
      RenderedTrack t{&p, j, j == ref_cam ? ResidualKind::kIntraCamera : ResidualKind::kCrossView};
      if (residual(t, cur, cur.truth, residualOptions(t.kind, level), &rows) ==
          ResidualStatus::kOk) {
        out.push_back(t);
      }
    }
  }
  return out;
}

}  // namespace omnilivo::drawn
