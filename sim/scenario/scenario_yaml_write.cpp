// scenarioToYaml: the inverse of parseScenarioYaml (cameras, mounts and waypoints explicit), so a
// scenario built in code (e.g. by a RapidCheck generator) can be printed and re-run.
#include <cmath>
#include <limits>

#include <yaml-cpp/yaml.h>

#include "estimator/core/math_constants.h"
#include "sim/scenario/scenario_yaml.h"

namespace omnilivo {
namespace {

void vec(YAML::Emitter& out, std::initializer_list<double> v) {
  out << YAML::Flow << YAML::BeginSeq;
  for (double x : v) out << x;
  out << YAML::EndSeq;
}

void vec3(YAML::Emitter& out, const Eigen::Vector3d& v) { vec(out, {v.x(), v.y(), v.z()}); }

void pose(YAML::Emitter& out, const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  out << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "xyz" << YAML::Value;
  vec3(out, T.translation());
  out << YAML::Key << "quat_xyzw" << YAML::Value;
  vec(out, {q.x(), q.y(), q.z(), q.w()});
  out << YAML::EndMap;
}

void scheduleBody(YAML::Emitter& out, const Schedule& s) {
  out << YAML::Key << "step" << YAML::Value << s.step;
  out << YAML::Key << "period_s" << YAML::Value << s.period_s;
  out << YAML::Key << "keys" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const auto& [t, v] : s.keys) vec(out, {t, v});
  out << YAML::EndSeq;
}

void walk(YAML::Emitter& out, const WalkParams& w) {
  out << YAML::BeginMap;
  out << YAML::Key << "path" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (const Eigen::Vector2d& p : w.path_xy) vec(out, {p.x(), p.y()});
  out << YAML::EndSeq;
  out << YAML::Key << "closed" << YAML::Value << w.closed;
  out << YAML::Key << "corner_radius_m" << YAML::Value << w.corner_radius_m;
  out << YAML::Key << "height_m" << YAML::Value << w.height_m;
  out << YAML::Key << "speed_mps" << YAML::Value << w.speed_mps;
  out << YAML::Key << "ramp_s" << YAML::Value << w.ramp_s;
  out << YAML::Key << "static_start_s" << YAML::Value << w.static_start_s;
  out << YAML::Key << "end_turn_rate_dps" << YAML::Value << w.end_turn_rate_dps;
  out << YAML::Key << "pitch_deg" << YAML::Value << w.pitch_deg;
  out << YAML::Key << "turns" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "angle_deg" << YAML::Value << w.turns.angle_deg;
  out << YAML::Key << "duration_s" << YAML::Value << w.turns.duration_s;
  out << YAML::Key << "interval_s" << YAML::Value << w.turns.interval_s;
  out << YAML::EndMap;
  out << YAML::Key << "shake" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "pos_m" << YAML::Value << w.shake.pos_m;
  out << YAML::Key << "rot_deg" << YAML::Value << w.shake.rot_deg;
  out << YAML::Key << "bob_m" << YAML::Value << w.shake.bob_m;
  out << YAML::Key << "step_hz" << YAML::Value << w.shake.step_hz;
  out << YAML::Key << "freq_min_hz" << YAML::Value << w.shake.freq_min_hz;
  out << YAML::Key << "freq_max_hz" << YAML::Value << w.shake.freq_max_hz;
  out << YAML::EndMap;
  out << YAML::EndMap;
}

void Camera(YAML::Emitter& out, const ScenarioCamera& c) {
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << c.name;
  out << YAML::Key << "width" << YAML::Value << c.width;
  out << YAML::Key << "height" << YAML::Value << c.height;
  out << YAML::Key << "fx" << YAML::Value << c.fx;
  out << YAML::Key << "fy" << YAML::Value << c.fy;
  out << YAML::Key << "cx" << YAML::Value << c.cx;
  out << YAML::Key << "cy" << YAML::Value << c.cy;
  out << YAML::Key << "T_b_c" << YAML::Value;
  pose(out, c.T_b_c);
  out << YAML::Key << "exposure_us" << YAML::Value << c.exposure_us;
  if (!c.exposure_us_schedule.keys.empty()) {
    out << YAML::Key << "exposure_us_schedule" << YAML::Value << YAML::Flow << YAML::BeginMap;
    scheduleBody(out, c.exposure_us_schedule);
    out << YAML::EndMap;
  }
  out << YAML::Key << "vignetting_beta" << YAML::Value;
  vec(out, {c.vignetting_beta[0], c.vignetting_beta[1], c.vignetting_beta[2]});
  out << YAML::Key << "auto_exposure" << YAML::Value << c.auto_exposure;
  out << YAML::Key << "auto_exposure_target" << YAML::Value << c.auto_exposure_target;
  out << YAML::EndMap;
}

void fault(YAML::Emitter& out, const ScenarioFault& f) {
  out << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "type" << YAML::Value << faultTypeName(f.type);
  switch (f.type) {
    case FaultType::kCameraBlack:
    case FaultType::kCameraSaturated:
      out << YAML::Key << "camera" << YAML::Value << f.camera;
      [[fallthrough]];
    case FaultType::kLidarDropout:
      out << YAML::Key << "start_s" << YAML::Value << f.start_s;
      out << YAML::Key << "duration_s" << YAML::Value << f.duration_s;
      break;
    case FaultType::kImuDrop:
      out << YAML::Key << "fraction" << YAML::Value << f.fraction;
      break;
    case FaultType::kImuJitter:
      out << YAML::Key << "std_ms" << YAML::Value << f.std_ms;
      break;
    case FaultType::kCameraTimeOffset:
      out << YAML::Key << "camera" << YAML::Value << f.camera;
      out << YAML::Key << "offset_ms" << YAML::Value << f.offset_ms;
      break;
    case FaultType::kCorruptMessage:
      out << YAML::Key << "topic" << YAML::Value << f.topic;
      out << YAML::Key << "at_s" << YAML::Value << f.at_s;
      break;
    case FaultType::kCameraNoise:
      out << YAML::Key << "camera" << YAML::Value << f.camera;
      out << YAML::Key << "start_s" << YAML::Value << f.start_s;
      out << YAML::Key << "duration_s" << YAML::Value << f.duration_s;
      out << YAML::Key << "sigma_dn" << YAML::Value << f.sigma_dn;
      break;
  }
  out << YAML::EndMap;
}

}  // namespace

std::string scenarioToYaml(const Scenario& s) {
  YAML::Emitter out;
  out.SetDoublePrecision(std::numeric_limits<double>::max_digits10);
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << s.name;
  out << YAML::Key << "scene" << YAML::Value << s.scene;
  out << YAML::Key << "seed" << YAML::Value << s.seed;
  out << YAML::Key << "size" << YAML::Value << (s.size == ScenarioSize::kCi ? "ci" : "full");
  out << YAML::Key << "duration_ci_s" << YAML::Value << s.duration_ci_s;
  out << YAML::Key << "duration_full_s" << YAML::Value << s.duration_full_s;

  out << YAML::Key << "trajectory" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "knot_dt_s" << YAML::Value << s.trajectory.knot_dt_s;
  if (s.trajectory.kind == ScenarioTrajectory::Kind::kWalk) {
    out << YAML::Key << "walk" << YAML::Value;
    walk(out, s.trajectory.walk);
  } else {
    out << YAML::Key << "waypoints" << YAML::Value << YAML::BeginSeq;
    for (const Waypoint& w : s.trajectory.waypoints) {
      const Eigen::Vector3d ypr = yprFromRotation(w.R_w_b) * kRadToDeg;
      vec(out, {w.t_s, w.p_w.x(), w.p_w.y(), w.p_w.z(), ypr.x(), ypr.y(), ypr.z()});
    }
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;

  out << YAML::Key << "rig" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "layout" << YAML::Value << s.rig.layout;
  if (s.rig.layout == "ring") {
    out << YAML::Key << "count" << YAML::Value << static_cast<int>(s.rig.cameras.size());
  }
  out << YAML::Key << "rate_hz" << YAML::Value << s.rig.camera_rate_hz;
  out << YAML::Key << "cameras" << YAML::Value << YAML::BeginSeq;
  for (const ScenarioCamera& c : s.rig.cameras) Camera(out, c);
  out << YAML::EndSeq;
  out << YAML::EndMap;

  const ScenarioLidar& l = s.lidar;
  out << YAML::Key << "lidar" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "pattern" << YAML::Value
      << (l.pattern == LidarPattern::kMid360 ? "mid360" : "spinning");
  out << YAML::Key << "rings" << YAML::Value << l.rings;
  out << YAML::Key << "rate_hz" << YAML::Value << l.rate_hz;
  out << YAML::Key << "points_per_scan" << YAML::Value << l.points_per_scan;
  out << YAML::Key << "min_range_m" << YAML::Value << l.min_range_m;
  out << YAML::Key << "max_range_m" << YAML::Value << l.max_range_m;
  out << YAML::Key << "elevation_deg" << YAML::Value;
  vec(out, {l.min_elevation_deg, l.max_elevation_deg});
  out << YAML::Key << "range_noise_m" << YAML::Value << l.range_noise_m;
  out << YAML::Key << "T_b_l" << YAML::Value;
  pose(out, l.T_b_l);
  out << YAML::EndMap;

  const ImuSimConfig& i = s.imu;
  out << YAML::Key << "imu" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "rate_hz" << YAML::Value << i.rate_hz;
  out << YAML::Key << "gyroscope_noise_density" << YAML::Value << i.gyroscope_noise_density;
  out << YAML::Key << "gyroscope_random_walk" << YAML::Value << i.gyroscope_random_walk;
  out << YAML::Key << "accelerometer_noise_density" << YAML::Value << i.accelerometer_noise_density;
  out << YAML::Key << "accelerometer_random_walk" << YAML::Value << i.accelerometer_random_walk;
  out << YAML::Key << "initial_gyro_bias" << YAML::Value;
  vec3(out, i.initial_gyro_bias);
  out << YAML::Key << "initial_accel_bias" << YAML::Value;
  vec3(out, i.initial_accel_bias);
  out << YAML::Key << "gravity" << YAML::Value;
  vec3(out, i.gravity_w);
  out << YAML::Key << "noise_enabled" << YAML::Value << i.noise_enabled;
  out << YAML::EndMap;

  if (!s.lighting.empty()) {
    out << YAML::Key << "lighting" << YAML::Value << YAML::BeginSeq;
    for (const LightSchedule& ls : s.lighting) {
      out << YAML::Flow << YAML::BeginMap;
      out << YAML::Key << "light" << YAML::Value << ls.light;
      scheduleBody(out, ls.factor);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  if (!s.faults.empty()) {
    out << YAML::Key << "faults" << YAML::Value << YAML::BeginSeq;
    for (const ScenarioFault& f : s.faults) fault(out, f);
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace omnilivo
