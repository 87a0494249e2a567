#pragma once
// A simulation scenario as plain data: scene, duration (CI and full size), trajectory (waypoints
// or walk-generator parameters), camera rig, LiDAR, IMU noise, lighting and exposure schedules,
// seed. YAML fills it (sim/scenario/scenario_yaml.h), but code and RapidCheck generators can build
// it too; the helpers at the bottom turn it into a SplineTrajectory, camera layouts, and a
// RigCalib.
//
// Frames: body B = IMU, x forward, y left, z up. Cameras follow OpenCV (x right, y down,
// z forward along the optical axis); T_b_c maps camera points into the body frame.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/core/status.h"
#include "estimator/types/rig.h"
#include "sim/motion/imu_sim.h"
#include "sim/motion/trajectory.h"
#include "sim/motion/trajectory_walk.h"

namespace omnilivo {

enum class ScenarioSize { kCi, kFull };

/// A value over time from (t_s, value) keys with increasing times. Linear interpolation between
/// keys (step = false) or piecewise constant (step = true: the last key at or before t); constant
/// beyond the ends. period_s > 0 repeats the keys: t is taken modulo period_s. No keys: the
/// caller's default.
struct Schedule {
  std::vector<std::pair<double, double>> keys;
  double period_s = 0.0;
  bool step = false;

  double at(double t_s, double default_value) const;
};

struct ScenarioCamera {
  std::string name;
  int width = 640, height = 480;
  double fx = 320.0, fy = 320.0, cx = 320.0, cy = 240.0;  // pinhole, no distortion
  Eigen::Isometry3d T_b_c = Eigen::Isometry3d::Identity();
  double exposure_us = 4000.0;
  Schedule exposure_us_schedule;  // exposure time over time (step); empty: exposure_us
  std::array<double, 3> vignetting_beta{-0.3, 0.05, 0.0};  // Eq. (6), r normalised by half diag
  bool auto_exposure = false;          // the renderer adapts the exposure to the image brightness
  double auto_exposure_target = 0.45;  // mean intensity (fraction of full scale) AE aims at
};

struct ScenarioRig {
  // Camera layout presets (yaw of the optical axis about body z, degrees):
  //   three_lrf:  cam_left +90, cam_front 0, cam_right -90 (90-deg horizontal FoV each)
  //   four_cross: cam_front 0, cam_left +90, cam_back 180, cam_right -90
  //   ring:       `count` cameras at yaw 360 * i / count
  //   custom:     yaws given per camera
  std::string layout = "three_lrf";
  double camera_rate_hz = 10.0;
  std::vector<ScenarioCamera> cameras;  // 1..6
};

enum class LidarPattern { kMid360, kSpinning };

struct ScenarioLidar {
  LidarPattern pattern = LidarPattern::kMid360;
  int rings = 4;  // laser lines (Mid-360: 4; spinning: 16, 32, 64 ...)
  double rate_hz = 10.0;
  int points_per_scan = 20000;
  double min_range_m = 0.1, max_range_m = 40.0;
  double min_elevation_deg = -7.0, max_elevation_deg = 52.0;  // Mid-360 field of view
  double range_noise_m = 0.01;                                // 1-sigma
  Eigen::Isometry3d T_b_l = Eigen::Isometry3d::Identity();
};

/// Scales the intensity (diffuse, specular and ambient) of one named scene light over time.
struct LightSchedule {
  std::string light;  // MuJoCo light name, e.g. "light_main"
  Schedule factor;    // 1 = as in the scene
};

struct ScenarioTrajectory {
  enum class Kind { kWalk, kWaypoints };
  Kind kind = Kind::kWalk;
  double knot_dt_s = 0.05;
  WalkParams walk;                  // kWalk (walk.sample_dt_s is replaced by knot_dt_s)
  std::vector<Waypoint> waypoints;  // kWaypoints
};

/// A defect injected into the simulated stream (applied by sim/faults/sequence_faults.h; the ground
/// truth stays the true trajectory). Windows are [start_s, start_s + duration_s) of scenario
/// time; random choices are drawn from sensorSeed(seed, "fault_...") streams.
enum class FaultType {
  kCameraBlack,       // camera's images all 0 in the window
  kCameraSaturated,   // camera's images all 255 in the window
  kLidarDropout,      // no scan that overlaps the window
  kImuDrop,           // each IMU sample dropped with probability `fraction`
  kImuJitter,         // IMU stamps += N(0, std_ms), clamped to +-min(3 std, 0.45 period)
  kCameraTimeOffset,  // camera's stamps = true exposure time + offset_ms
  kCorruptMessage,    // one extra, truncated message on `topic` at at_s (written bags only)
  kCameraNoise,       // camera's images get extra N(0, sigma_dn^2) noise in the window
};
const char* faultTypeName(FaultType type);

struct ScenarioFault {
  FaultType type = FaultType::kCameraBlack;
  int camera = 0;  // camera_black, camera_saturated, camera_time_offset, camera_noise
  double start_s = 0.0, duration_s = 0.0;  // camera_black, _saturated, _noise, lidar_dropout
  double fraction = 0.0;                   // imu_drop, in [0, 1)
  double std_ms = 0.0;                     // imu_jitter
  double offset_ms = 0.0;                  // camera_time_offset (may be negative)
  std::string topic;                       // corrupt_message: a topic of the written bag
  double at_s = 0.0;                       // corrupt_message
  double sigma_dn = 0.0;                   // camera_noise: 8-bit digital numbers

  bool inWindow(double t_s) const { return t_s >= start_s && t_s < start_s + duration_s; }
};

struct Scenario {
  std::string name;
  std::string scene;  // MuJoCo XML; the YAML loader resolves it against the YAML's directory
  double duration_ci_s = 15.0;
  double duration_full_s = 60.0;
  ScenarioSize size = ScenarioSize::kCi;
  uint64_t seed = 1;
  ScenarioTrajectory trajectory;
  ScenarioRig rig;
  ScenarioLidar lidar;
  ImuSimConfig imu;
  std::vector<LightSchedule> lighting;
  std::vector<ScenarioFault> faults;  // none: a clean sequence

  double duration_s() const { return size == ScenarioSize::kCi ? duration_ci_s : duration_full_s; }
};

/// A per-sensor seed derived from the scenario seed (splitmix64 of seed and the name's hash), so
/// each sensor's std::mt19937_64 is independent and adding a sensor changes no other stream.
uint64_t sensorSeed(uint64_t scenario_seed, std::string_view sensor);

/// Camera pose in the body frame for an optical axis at yaw/pitch (deg; pitch > 0 looks up),
/// mounted `radius_m` out along that axis and `height_m` above the body origin.
Eigen::Isometry3d cameraMount(double yaw_deg, double pitch_deg, double radius_m, double height_m);

/// Cameras for a layout preset (see ScenarioRig), each a copy of `prototype` with its name and
/// mount. count is used by "ring" (1..6) and ignored otherwise; "custom" is not a preset.
Result<std::vector<ScenarioCamera>> makeCameraLayout(const std::string& layout, int count,
                                                     const ScenarioCamera& prototype,
                                                     double mount_radius_m, double mount_height_m);

/// The body trajectory over [0, duration_s()]: the walk generator (seeded by
/// sensorSeed(seed, "trajectory")) or the waypoints, fitted with knot spacing knot_dt_s.
Result<SplineTrajectory> buildTrajectory(const Scenario& scenario);

/// The rig calibration the estimator should be given for this scenario (exact, noise-free).
RigCalib makeRigCalib(const Scenario& scenario);

}  // namespace omnilivo
