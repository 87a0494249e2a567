#include "sim/scenario/scenario.h"
#include "estimator/core/math_constants.h"

#include <algorithm>
#include <cmath>

namespace omnilivo {
namespace {

uint64_t splitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

}  // namespace

double Schedule::at(double t_s, double default_value) const {
  if (keys.empty()) return default_value;
  double t = t_s;
  if (period_s > 0.0) t -= period_s * std::floor(t / period_s);
  if (t <= keys.front().first) return keys.front().second;
  if (t >= keys.back().first) return keys.back().second;
  const auto it = std::upper_bound(keys.begin(), keys.end(), t,
                                   [](double x, const auto& key) { return x < key.first; });
  const auto& hi = *it;
  const auto& lo = *(it - 1);
  if (step) return lo.second;
  const double x = (t - lo.first) / (hi.first - lo.first);
  return lo.second + x * (hi.second - lo.second);
}

uint64_t sensorSeed(uint64_t scenario_seed, std::string_view sensor) {
  uint64_t h = 0xCBF29CE484222325ULL;  // FNV-1a
  for (const char c : sensor) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001B3ULL;
  }
  return splitMix64(splitMix64(scenario_seed) ^ h);
}

Eigen::Isometry3d cameraMount(double yaw_deg, double pitch_deg, double radius_m, double height_m) {
  const double y = yaw_deg * kDegToRad, p = pitch_deg * kDegToRad;
  const Eigen::Vector3d z_c(std::cos(p) * std::cos(y), std::cos(p) * std::sin(y), std::sin(p));
  const Eigen::Vector3d x_c(std::sin(y), -std::cos(y), 0.0);  // right
  const Eigen::Vector3d y_c = z_c.cross(x_c);                 // down
  Eigen::Isometry3d T_b_c = Eigen::Isometry3d::Identity();
  T_b_c.linear() << x_c, y_c, z_c;
  T_b_c.translation() = radius_m * Eigen::Vector3d(std::cos(y), std::sin(y), 0.0) +
                        Eigen::Vector3d(0.0, 0.0, height_m);
  return T_b_c;
}

Result<std::vector<ScenarioCamera>> makeCameraLayout(const std::string& layout, int count,
                                                     const ScenarioCamera& prototype,
                                                     double mount_radius_m, double mount_height_m) {
  std::vector<std::pair<std::string, double>> named;
  if (layout == "three_lrf") {
    named = {{"cam_left", 90.0}, {"cam_front", 0.0}, {"cam_right", -90.0}};
  } else if (layout == "four_cross") {
    named = {{"cam_front", 0.0}, {"cam_left", 90.0}, {"cam_back", 180.0}, {"cam_right", -90.0}};
  } else if (layout == "ring") {
    if (count < 1 || count > 6) {
      return Error{"camera layout 'ring': count must be in 1..6, got " + std::to_string(count)};
    }
    for (int i = 0; i < count; ++i) {
      named.emplace_back("cam_" + std::to_string(i), 360.0 * i / count);
    }
  } else {
    return Error{"unknown camera layout '" + layout +
                 "' (expected three_lrf, four_cross, ring or custom)"};
  }
  std::vector<ScenarioCamera> cams;
  for (const auto& [name, yaw] : named) {
    ScenarioCamera c = prototype;
    c.name = name;
    c.T_b_c = cameraMount(yaw, 0.0, mount_radius_m, mount_height_m);
    cams.push_back(c);
  }
  return cams;
}

Result<SplineTrajectory> buildTrajectory(const Scenario& s) {
  const ScenarioTrajectory& tr = s.trajectory;
  std::vector<Waypoint> waypoints;
  if (tr.kind == ScenarioTrajectory::Kind::kWalk) {
    WalkParams walk = tr.walk;
    walk.sample_dt_s = tr.knot_dt_s;
    Result<std::vector<Waypoint>> w =
        generateWalk(walk, s.duration_s(), sensorSeed(s.seed, "trajectory"));
    if (!w.ok()) return Error{"scenario '" + s.name + "': " + w.error()};
    waypoints = std::move(w).value();
  } else {
    waypoints = tr.waypoints;
  }
  Result<SplineTrajectory> traj = SplineTrajectory::fromWaypoints(waypoints, tr.knot_dt_s);
  if (!traj.ok()) return Error{"scenario '" + s.name + "': " + traj.error()};
  if (traj->t_begin() > 1e-9 || traj->t_end() < s.duration_s() - 1e-9) {
    return Error{"scenario '" + s.name + "': trajectory covers [" +
                 std::to_string(traj->t_begin()) + ", " + std::to_string(traj->t_end()) +
                 "] s, not the scenario's [0, " + std::to_string(s.duration_s()) + "] s"};
  }
  return traj;
}

RigCalib makeRigCalib(const Scenario& s) {
  RigCalib rig;
  for (const ScenarioCamera& c : s.rig.cameras) {
    CameraCalib cal;
    cal.name = c.name;
    cal.topic = "/" + c.name + "/image";
    cal.model = CameraModelType::kPinholeRadtan;
    cal.width = c.width;
    cal.height = c.height;
    cal.fx = c.fx;
    cal.fy = c.fy;
    cal.cx = c.cx;
    cal.cy = c.cy;
    cal.T_b_c = c.T_b_c;
    cal.vignetting_beta = c.vignetting_beta;
    cal.vignetting_norm = "half_diagonal";
    rig.cameras.push_back(cal);
  }
  rig.lidar.topic = "/livox/lidar";
  rig.lidar.type =
      s.lidar.pattern == LidarPattern::kMid360 ? LidarType::kLivoxCustom : LidarType::kGeneric;
  rig.lidar.T_b_l = s.lidar.T_b_l;
  rig.lidar.min_range_m = s.lidar.min_range_m;
  rig.lidar.max_range_m = s.lidar.max_range_m;
  rig.imu.rate_hz = s.imu.rate_hz;
  rig.imu.gyroscope_noise_density = s.imu.gyroscope_noise_density;
  rig.imu.gyroscope_random_walk = s.imu.gyroscope_random_walk;
  rig.imu.accelerometer_noise_density = s.imu.accelerometer_noise_density;
  rig.imu.accelerometer_random_walk = s.imu.accelerometer_random_walk;
  rig.imu.accel_scale = 1.0;
  return rig;
}

}  // namespace omnilivo
