#pragma once
// CameraRenderer: renders a MujocoWorld through any number of pinhole cameras at arbitrary poses
// T_w_c (camera frame x right, y down, z forward, OpenCV) with MuJoCo's OpenGL renderer in an
// OSMesa offscreen context, and reads back RGB and planar depth.
//
// Pinhole model: u = fx x/z + cx, v = fy y/z + cy with OpenCV's pixel convention (pixel centres at
// integer coordinates, so a centred principal point is ((W-1)/2, (H-1)/2)). The GL frustum is set
// directly (mjvGLCamera): top = (cy + 0.5) n / fy, bottom = (cy + 0.5 - H) n / fy and a
// horizontal centre shift, so off-centre principal points are exact. MuJoCo derives the frustum
// width from the viewport aspect, so fx must equal fy (square pixels); fx != fy is rejected.
// (For MuJoCo's own cameras this is fy = (H/2) / tan(fovy/2).) Lens distortion is not rendered.
//
// Images must fit the offscreen buffer (<visual><global offwidth offheight>, or grown through
// CameraRendererConfig before the context is made). One thread only; not thread-safe.

#include <memory>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include "estimator/core/status.h"
#include "estimator/types/rig.h"
#include "sim/world/mujoco_world.h"

namespace omnilivo {

struct PinholeIntrinsics {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

/// Intrinsics of a calibrated camera (its distortion is ignored by the renderer).
PinholeIntrinsics pinholeFromCalib(const CameraCalib& calib);
/// fx = fy = (H/2) / tan(fovy/2), principal point centred ((W-1)/2, (H-1)/2).
PinholeIntrinsics pinholeFromFovy(int width, int height, double fovy_deg);

struct RenderedView {
  cv::Mat rgb;  // CV_8UC3, RGB channel order, row 0 at the top
  // CV_32FC1, planar depth z_c in metres; 0 where nothing is within range 0.69 zfar (MuJoCo draws
  // its skybox at 0.7 zfar, which also hides geometry beyond it).
  cv::Mat depth;
};

struct CameraRendererConfig {
  double znear_m = 0.05;
  double zfar_m = 200.0;
  // llvmpipe threads (LP_NUM_THREADS). Set only if the environment does not set it already,
  // and only takes effect before the process's first OSMesa context.
  int lp_num_threads = 2;
  int msaa_samples = -1;  // -1: keep the scene's <visual><quality offsamples>; >= 0: override
  // If > 0, <visual><global offwidth offheight> are raised to at least these before the context
  // is made (the scene file is not changed).
  int min_offscreen_width = 0;
  int min_offscreen_height = 0;
};

class CameraRenderer {
 public:
  /// `world` must outlive the renderer. Scene changes (poses after forward(), light colours) are
  /// picked up at every render(); textures and meshes are uploaded once here.
  static Result<std::unique_ptr<CameraRenderer>> create(MujocoWorld* world,
                                                        const CameraRendererConfig& config = {});
  ~CameraRenderer();
  CameraRenderer(const CameraRenderer&) = delete;
  CameraRenderer& operator=(const CameraRenderer&) = delete;

  Result<RenderedView> render(const PinholeIntrinsics& K, const Eigen::Isometry3d& T_w_c,
                              bool with_depth = true);

  /// Checks what render() would reject: sizes, fx == fy, finite values.
  Status checkIntrinsics(const PinholeIntrinsics& K) const;

  int offscreen_width() const;
  int offscreen_height() const;
  const CameraRendererConfig& config() const { return config_; }

 private:
  struct Impl;
  explicit CameraRenderer(MujocoWorld* world, const CameraRendererConfig& config);
  MujocoWorld* world_;
  CameraRendererConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace omnilivo
