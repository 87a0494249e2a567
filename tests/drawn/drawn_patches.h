#pragma once
// The photometric update's inputs built from rendered frames at the TRUE state, without the
// estimator's tracking: per trigger the vignetting-normalised pyramids (Eq. 5) of the rendered
// images and the true state (truth pose, tau_c = 1 / t_c from the camera truth, so that
// tau_c I'_c is the rendered radiance); visual points whose position and normal come from the
// scene's ray caster at textured pixels of one trigger, each with the reference observation
// (Eq. 18) taken from that trigger's rendered image; and the tracks of a later trigger: every
// camera the point's patch fits, intra-camera (Eq. 9) in the reference camera, Cross-View
// (Eq. 10) in the others, with the options the VIO update uses (vio_update.cpp).

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "estimator/core/state.h"
#include "estimator/core/status.h"
#include "estimator/pipeline/estimator_config.h"
#include "estimator/vision/camera/camera_model.h"
#include "estimator/vision/image/reference_patch.h"
#include "estimator/vision/map/visual_point.h"
#include "estimator/vision/update/photometric_residual.h"
#include "tests/drawn/drawn_frames.h"

namespace omnilivo::drawn {

/// One trigger's rendered images, normalised, and the true state at it.
struct RenderedTrigger {
  int64_t t_ns = 0;
  std::vector<std::shared_ptr<const ImagePyramid>> pyramids;  // per camera (null: no image)
  NavState truth;  // pose, velocity, tau[c] = 1 / t_c (1 for a camera without an image)
};

/// A point of the reference trigger with its one observation.
struct RenderedPoint {
  std::unique_ptr<VisualPoint> point;
  double texture_dn2 = 0.0;  // mean squared neighbour difference of its level-0 patch (I'^2)
  bool planar = false;       // the rays of the patch footprint (RenderedPatchOptions) hit its plane
};

/// One residual of a point in a current camera.
struct RenderedTrack {
  const RenderedPoint* point = nullptr;
  int cam_cur = 0;
  ResidualKind kind = ResidualKind::kIntraCamera;
};

struct RenderedPatchOptions {
  int grid_px = 6;                // candidate pixels every grid_px (level 0)
  double min_texture_dn2 = 4.0;   // candidates with a flatter patch are left out
  double planar_tol_m = 0.01;     // the footprint's hits within this of the point's plane
  int planar_level = 0;           // the footprint checked: this pyramid level's patch
  double occlusion_tol_m = 0.05;  // a current camera sees the point unless a surface is nearer
};

class RenderedPatches {
 public:
  /// The camera models and vignetting maps of the rig (vignetting = false: V = 1, the images
  /// left unnormalised, a control); the vision config's patch and update settings. An error for
  /// an unusable camera.
  static Result<RenderedPatches> create(const DrawnFrames& frames, const VisionConfig& vision,
                                        bool vignetting = true);

  /// The trigger's pyramids (config.point.pyramid_levels) and true state.
  RenderedTrigger trigger(int64_t t_ns) const;

  /// Visual points at textured pixels of every camera of the reference trigger.
  std::vector<RenderedPoint> referencePoints(const RenderedTrigger& ref,
                                             const RenderedPatchOptions& options) const;

  /// The tracks at trigger `cur`: every camera (intra in the point's reference camera, Cross-View
  /// in another) that sees the point unoccluded and where photometricResidual at `level` and x
  /// is kOk with the update's options.
  std::vector<RenderedTrack> tracks(const std::vector<RenderedPoint>& points,
                                    const RenderedTrigger& cur, int level,
                                    const RenderedPatchOptions& options) const;

  /// photometricResidual of a track at x on trigger cur's pyramids (the reference side from the
  /// point's reference observation), with the given options (residualOptions: the update's).
  ResidualStatus residual(const RenderedTrack& track, const RenderedTrigger& cur, const NavState& x,
                          const ResidualOptions& options, PhotometricRows* rows) const;
  /// The options the VIO update uses for a track of that kind at that level.
  ResidualOptions residualOptions(ResidualKind kind, int level) const;

  const CameraModel& camera(int cam) const { return *models_[static_cast<size_t>(cam)]; }
  const VisionConfig& vision() const { return vision_; }
  int numCameras() const { return static_cast<int>(models_.size()); }

  /// True when the rays of camera cam at t_ns through the corners, edge midpoints and centre of
  /// the patch footprint around uv (options.planar_level's patch and its bilinear neighbours)
  /// all hit the plane of `hit` within options.planar_tol_m.
  bool planarFootprint(int cam, int64_t t_ns, const Eigen::Vector2d& uv, const SurfaceHit& hit,
                       const RenderedPatchOptions& options) const;

 private:
  RenderedPatches() = default;

  const DrawnFrames* frames_ = nullptr;
  VisionConfig vision_;
  std::vector<std::shared_ptr<const CameraModel>> models_;
  std::vector<cv::Mat> vignetting_;
};

}  // namespace omnilivo::drawn
