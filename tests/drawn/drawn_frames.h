#pragma once
// simulateFrames: the first seconds of a drawn scenario simulated in process (SequenceSimulator,
// as runDrawn does, but without the estimator), keeping what unit-level checks on real sensor
// data need: every IMU sample with its truth, every LiDAR scan, every rendered camera frame with
// its truth (exposure), the true trajectory and the scene's ray caster (the same SceneMesh the
// LiDAR casts into), so a test can build the estimator's residuals at the TRUE state on rendered
// images and real scans. Deterministic: the same scenario and options give the same data.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/types/measurement.h"
#include "estimator/types/rig.h"
#include "sim/motion/trajectory.h"
#include "sim/scenario/scenario.h"
#include "sim/sensors/lidar_raycaster.h"
#include "sim/sensors/sensor_truth.h"
#include "tests/drawn/drawn_run_options.h"

namespace omnilivo::drawn {

/// A surface point the ray caster found: position and unit geometric normal (facing the ray).
struct SurfaceHit {
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d n_w = Eigen::Vector3d::UnitZ();
  double distance_m = 0.0;
};

struct DrawnFrames {
  std::string error;  // empty: simulated
  Scenario scenario;  // resolved
  RigCalib rig;
  int64_t t0_ns = 0;          // stamp of scenario time 0
  double walk_start_s = 0.0;  // end of the standing start (scenario seconds)
  std::shared_ptr<const SplineTrajectory> trajectory;
  std::shared_ptr<const RayCaster> caster;  // the scene's triangles
  std::vector<ImuSample> imu;
  std::vector<ImuTruth> imu_truth;  // one per imu sample
  std::vector<LidarScan> scans;
  std::vector<CameraFrame> images;        // stream order
  std::vector<CameraTruth> camera_truth;  // one per image
  double wall_s = 0.0;

  bool ok() const { return error.empty(); }
  int numCameras() const { return static_cast<int>(rig.cameras.size()); }
  double seconds(int64_t t_ns) const { return 1e-9 * static_cast<double>(t_ns - t0_ns); }
  /// The true body pose and velocity at a stamp (the trajectory clamps beyond its ends).
  Eigen::Isometry3d truthAt(int64_t t_ns) const;
  Eigen::Vector3d velocityAt(int64_t t_ns) const;
  /// Index into images of camera cam's frame at trigger t_ns (-1: none).
  int imageAt(int cam, int64_t t_ns) const;
  /// The distinct camera trigger stamps, in order.
  std::vector<int64_t> triggers() const;
  /// The first surface along the ray through level-0 pixel uv of camera cam at its true pose at
  /// t_ns (pinhole intrinsics of the rig: the simulated rigs are undistorted).
  std::optional<SurfaceHit> surfaceAt(int cam, int64_t t_ns, const Eigen::Vector2d& uv) const;
};

/// Simulates scenario seconds [0, until_s] (cameras rendered in gray, options' read noise, one
/// render thread; render = false: IMU and LiDAR only), counted as a drawn run (drawnRunTally,
/// the shrinking budget of drawn_check.h). A failure is DrawnFrames::error, not a throw.
DrawnFrames simulateFrames(const Scenario& scenario, const DrawnRunOptions& options, double until_s,
                           bool render = true);

}  // namespace omnilivo::drawn
