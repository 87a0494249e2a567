#pragma once
// What the analytic LiDAR-inertial sequences (synthetic_lio.h, synthetic_scene.h) share: scenes
// of axis-aligned boxes and their ray casting, the rig (LiDAR 10 cm above the IMU, slightly
// rotated; Kalibr densities matching the noise), and the measurement stream: an IMU sampled from
// the body kinematics (gyro = omega_b, accel = R_w_b^T (a_w - g_w), optional seeded white noise)
// and MID360-like scans in a non-repetitive golden-ratio pattern whose every point is ranged by
// the caller from the pose at the point's own time, in arrival order (an IMU sample at its
// stamp, a scan at its last point's stamp).

#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Geometry>

#include "estimator/pipeline/estimator_runner.h"
#include "estimator/types/rig.h"

namespace omnilivo::testing_lio {

struct SceneBox {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  bool inside = false;  // true: the rays start inside (walls of a room), false: a solid
};

/// First hit of a world ray with the boxes (a room only from inside); -1 when none.
double castRayInBoxes(const std::vector<SceneBox>& boxes, const Eigen::Vector3d& o_w,
                      const Eigen::Vector3d& d_w);

/// The box room of synthetic_lio.h: 10 x 8 x 3 m with two boxes.
std::vector<SceneBox> boxRoomScene();

/// The options both sequences have.
struct SyntheticStreamOptions {
  double duration_s = 6.0;  // total
  double imu_rate_hz = 200.0;
  double lidar_rate_hz = 10.0;
  int points_per_scan = 4000;
  double range_noise_m = 0.0;
  double gyro_noise_std = 0.0;   // per sample, rad/s
  double accel_noise_std = 0.0;  // per sample, m/s^2
  uint64_t seed = 7;
  int64_t t0_ns = 1'700'000'000'000'000'000;  // stamps look like a real recording's
};

/// The rig of both sequences (no cameras), its IMU noise densities matching the options.
RigCalib syntheticRig(const SyntheticStreamOptions& options);

/// What the IMU measures the body's motion by at one instant.
struct BodyKinematics {
  Eigen::Matrix3d R_w_b = Eigen::Matrix3d::Identity();
  Eigen::Vector3d a_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_b = Eigen::Vector3d::Zero();
};
using KinematicsAt = std::function<BodyKinematics(int64_t t_ns)>;
/// Noiseless range of the LiDAR ray along unit d_l (LiDAR frame) at absolute time t_ns; <= 0 for
/// no point.
using RangeAt = std::function<double(int64_t t_ns, const Eigen::Vector3d& d_l)>;

/// The IMU samples and scans over [0, duration_s] (whole scans only), elevations of the LiDAR
/// pattern in [min_elevation_deg, max_elevation_deg].
std::vector<SensorMeasurement> syntheticStream(const SyntheticStreamOptions& options,
                                               double min_elevation_deg, double max_elevation_deg,
                                               const KinematicsAt& kinematics_at,
                                               const RangeAt& range_at);

}  // namespace omnilivo::testing_lio
