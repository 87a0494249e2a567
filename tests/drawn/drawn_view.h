#pragma once
// What a camera of a drawn run truly sees, from the simulator's truth alone: the scene's
// triangles as the LiDAR ray caster sees them (the same SceneMesh over the same MuJoCo world), the
// true body pose (DrawnRun::truthAt) and the rig's mounts and pinhole intrinsics (the simulated
// rigs have no distortion). Written here, not with the estimator's camera models, so that the
// properties compare the estimator against an independent projection.
//
//   * surfaceAt: the first surface along the ray through a pixel: what a patch taken there shows;
//   * view: where a world point projects (in front, inside the image inset by a border, the
//     signed distance to that inset region's edge) and whether the scene hides it: the first
//     surface along the ray from the camera centre to the point is nearer than the point by more
//     than the tolerance.

#include <memory>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/core/status.h"
#include "estimator/types/rig.h"
#include "sim/sensors/lidar_raycaster.h"
#include "tests/drawn/drawn_run.h"

namespace omnilivo::drawn {

/// One camera's view of one point.
struct TrueView {
  bool in_front = false;  // depth > kMinDepthM
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  // Signed distance to the edge of the image inset by the border b, >= 0 inside
  // [b, w-1-b] x [b, h-1-b].
  double margin_px = -1.0;
  bool in_region = false;   // in front and margin_px >= 0 (Eq. 4's Omega_c)
  bool occluded = false;    // a surface nearer than the point by > tolerance
  double occluder_m = 0.0;  // how much nearer (0: none)
  bool seen() const { return in_region && !occluded; }
};

class DrawnTruthScene {
 public:
  static constexpr double kMinDepthM = 1e-6;

  /// Loads the run's scene; an error when it cannot be loaded or the rig has a non-pinhole or
  /// distorted camera.
  static Result<std::unique_ptr<DrawnTruthScene>> create(const DrawnRun& run);

  /// The first surface along camera cam's ray through level-0 pixel uv at t_ns (true pose).
  std::optional<Eigen::Vector3d> surfaceAt(int cam, int64_t t_ns, const Eigen::Vector2d& uv) const;

  /// Camera cam's view of p_w at body pose T_w_b; border in pixels; a surface within
  /// occlusion_tol_m of the point does not hide it.
  TrueView view(int cam, const Eigen::Isometry3d& T_w_b, const Eigen::Vector3d& p_w,
                double border_px, double occlusion_tol_m) const;

  int numCameras() const { return static_cast<int>(rig_.cameras.size()); }

 private:
  DrawnTruthScene() = default;

  const DrawnRun* run_ = nullptr;
  RigCalib rig_;
  std::unique_ptr<RayCaster> caster_;
};

}  // namespace omnilivo::drawn
