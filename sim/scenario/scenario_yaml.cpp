// Scenario YAML loader: top level, trajectory, IMU, lighting (the rig is in
// scenario_yaml_rig.cpp). Internally a parse error is thrown as LoadError and turned into a
// Result at the API boundary; yaml-cpp's own exceptions are caught there too.
#include "sim/scenario/scenario_yaml.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sim/scenario/scenario_yaml_reader.h"

namespace omnilivo {
namespace scenario_yaml {

Eigen::Isometry3d readPose(const Reader& r, const YAML::Node& n, const std::string& path) {
  r.checkKeys(n, path, {"xyz", "ypr_deg", "quat_xyzw"});
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = r.vec3(n, path, "xyz", Eigen::Vector3d::Zero());
  if (n["ypr_deg"] && n["quat_xyzw"]) r.fail(path, "give ypr_deg or quat_xyzw, not both", n);
  if (n["ypr_deg"]) {
    const Eigen::Vector3d ypr = r.vec3(n, path, "ypr_deg", Eigen::Vector3d::Zero()) * kPi / 180.0;
    T.linear() = rotationFromYpr(ypr.x(), ypr.y(), ypr.z());
  } else if (n["quat_xyzw"]) {
    const std::vector<double> q = r.numbers(n["quat_xyzw"], join(path, "quat_xyzw"), 4);
    Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
    if (std::abs(quat.norm() - 1.0) > 1e-6) {
      r.fail(join(path, "quat_xyzw"), "must be a unit quaternion", n["quat_xyzw"]);
    }
    T.linear() = quat.normalized().toRotationMatrix();
  }
  return T;
}

Schedule readSchedule(const Reader& r, const YAML::Node& n, const std::string& path,
                      bool default_step, double min_value,
                      std::initializer_list<const char*> allowed) {
  r.checkKeys(n, path, allowed);
  Schedule s;
  s.step = r.readBool(n, path, "step", default_step);
  s.period_s = r.readDouble(n, path, "period_s", 0.0, 0.0);
  const YAML::Node keys = n["keys"];
  const std::string kpath = join(path, "keys");
  if (!keys.IsDefined() || !keys.IsSequence() || keys.size() == 0) {
    r.fail(kpath, "expected a non-empty list of [t_s, value] pairs", keys);
  }
  for (size_t i = 0; i < keys.size(); ++i) {
    const std::vector<double> kv = r.numbers(keys[i], index(kpath, i), 2);
    if (kv[1] < min_value) {
      r.fail(index(kpath, i) + "[1]", "must be >= " + std::to_string(min_value), keys[i][1]);
    }
    if (!s.keys.empty() && !(kv[0] > s.keys.back().first)) {
      r.fail(index(kpath, i) + "[0]", "times must increase", keys[i][0]);
    }
    if (s.period_s > 0.0 && (kv[0] < 0.0 || kv[0] > s.period_s)) {
      r.fail(index(kpath, i) + "[0]", "must lie in [0, period_s]", keys[i][0]);
    }
    s.keys.emplace_back(kv[0], kv[1]);
  }
  return s;
}

namespace {

WalkParams readWalk(const Reader& r, const YAML::Node& n, const std::string& path) {
  r.checkKeys(n, path,
              {"path", "closed", "corner_radius_m", "height_m", "speed_mps", "ramp_s",
               "static_start_s", "end_turn_rate_dps", "pitch_deg", "turns", "shake"});
  WalkParams w;
  const YAML::Node pts = n["path"];
  const std::string ppath = join(path, "path");
  if (!pts.IsDefined() || !pts.IsSequence() || pts.size() < 2) {
    r.fail(ppath, "expected a list of >= 2 [x, y] points", pts);
  }
  for (size_t i = 0; i < pts.size(); ++i) {
    const std::vector<double> xy = r.numbers(pts[i], index(ppath, i), 2);
    w.path_xy.emplace_back(xy[0], xy[1]);
    if (i > 0 && (w.path_xy[i] - w.path_xy[i - 1]).norm() < 1e-6) {
      r.fail(index(ppath, i), "repeats the previous point", pts[i]);
    }
  }
  w.closed = r.readBool(n, path, "closed", false);
  w.corner_radius_m = r.readDouble(n, path, "corner_radius_m", w.corner_radius_m, 1e-3, 100.0);
  w.height_m = r.readDouble(n, path, "height_m", w.height_m, -100.0, 100.0);
  w.speed_mps = r.readDouble(n, path, "speed_mps", w.speed_mps, 1e-3, 20.0);
  w.ramp_s = r.readDouble(n, path, "ramp_s", w.ramp_s, 0.0, 60.0);
  w.static_start_s = r.readDouble(n, path, "static_start_s", w.static_start_s, 0.0, 600.0);
  w.end_turn_rate_dps =
      r.readDouble(n, path, "end_turn_rate_dps", w.end_turn_rate_dps, 1.0, 1000.0);
  w.pitch_deg = r.readDouble(n, path, "pitch_deg", w.pitch_deg, -60.0, 60.0);
  if (const YAML::Node t = n["turns"]) {
    const std::string tp = join(path, "turns");
    r.checkKeys(t, tp, {"angle_deg", "duration_s", "interval_s"});
    w.turns.angle_deg = r.readDouble(t, tp, "angle_deg", 0.0, -360.0, 360.0);
    w.turns.duration_s = r.readDouble(t, tp, "duration_s", w.turns.duration_s, 0.05, 60.0);
    w.turns.interval_s = r.readDouble(t, tp, "interval_s", w.turns.interval_s, 0.05, 600.0);
    if (w.turns.interval_s < w.turns.duration_s) {
      r.fail(join(tp, "interval_s"), "must be >= turns.duration_s", t["interval_s"]);
    }
  }
  if (const YAML::Node s = n["shake"]) {
    const std::string sp = join(path, "shake");
    r.checkKeys(s, sp, {"pos_m", "rot_deg", "bob_m", "step_hz", "freq_min_hz", "freq_max_hz"});
    w.shake.pos_m = r.readDouble(s, sp, "pos_m", 0.0, 0.0, 1.0);
    w.shake.rot_deg = r.readDouble(s, sp, "rot_deg", 0.0, 0.0, 30.0);
    w.shake.bob_m = r.readDouble(s, sp, "bob_m", 0.0, 0.0, 0.5);
    w.shake.step_hz = r.readDouble(s, sp, "step_hz", w.shake.step_hz, 0.0, 10.0);
    w.shake.freq_min_hz = r.readDouble(s, sp, "freq_min_hz", w.shake.freq_min_hz, 0.01, 20.0);
    w.shake.freq_max_hz = r.readDouble(s, sp, "freq_max_hz", w.shake.freq_max_hz, 0.01, 20.0);
    if (w.shake.freq_max_hz < w.shake.freq_min_hz) {
      r.fail(join(sp, "freq_max_hz"), "must be >= freq_min_hz", s["freq_max_hz"]);
    }
  }
  return w;
}

ScenarioTrajectory readTrajectory(const Reader& r, const YAML::Node& n, const std::string& path) {
  r.checkKeys(n, path, {"knot_dt_s", "walk", "waypoints"});
  ScenarioTrajectory tr;
  tr.knot_dt_s = r.readDouble(n, path, "knot_dt_s", tr.knot_dt_s, 1e-3, 1.0);
  if (n["walk"].IsDefined() == n["waypoints"].IsDefined()) {
    r.fail(path, "give exactly one of 'walk' and 'waypoints'", n);
  }
  if (n["walk"]) {
    tr.kind = ScenarioTrajectory::Kind::kWalk;
    tr.walk = readWalk(r, n["walk"], join(path, "walk"));
    return tr;
  }
  tr.kind = ScenarioTrajectory::Kind::kWaypoints;
  const YAML::Node wps = n["waypoints"];
  const std::string wpath = join(path, "waypoints");
  if (!wps.IsSequence() || wps.size() < 2) {
    r.fail(wpath, "expected a list of >= 2 [t_s, x, y, z, yaw_deg, pitch_deg, roll_deg]", wps);
  }
  for (size_t i = 0; i < wps.size(); ++i) {
    const std::vector<double> v = r.numbers(wps[i], index(wpath, i), 7);
    if (!tr.waypoints.empty() && !(v[0] > tr.waypoints.back().t_s)) {
      r.fail(index(wpath, i) + "[0]", "waypoint times must increase", wps[i][0]);
    }
    if (std::abs(v[5]) >= 85.0) r.fail(index(wpath, i) + "[5]", "|pitch| must be < 85", wps[i][5]);
    const double d = kPi / 180.0;
    tr.waypoints.push_back(
        waypointFromYpr(v[0], Eigen::Vector3d(v[1], v[2], v[3]), v[4] * d, v[5] * d, v[6] * d));
  }
  return tr;
}

ImuSimConfig readImu(const Reader& r, const YAML::Node& n, const std::string& path) {
  r.checkKeys(n, path,
              {"rate_hz", "gyroscope_noise_density", "gyroscope_random_walk",
               "accelerometer_noise_density", "accelerometer_random_walk", "initial_gyro_bias",
               "initial_accel_bias", "gravity", "noise_enabled"});
  ImuSimConfig c;
  c.rate_hz = r.readDouble(n, path, "rate_hz", c.rate_hz, 1.0, 10000.0);
  c.gyroscope_noise_density =
      r.readDouble(n, path, "gyroscope_noise_density", c.gyroscope_noise_density, 0.0, 1.0);
  c.gyroscope_random_walk =
      r.readDouble(n, path, "gyroscope_random_walk", c.gyroscope_random_walk, 0.0, 1.0);
  c.accelerometer_noise_density = r.readDouble(n, path, "accelerometer_noise_density",
                                               c.accelerometer_noise_density, 0.0, 10.0);
  c.accelerometer_random_walk =
      r.readDouble(n, path, "accelerometer_random_walk", c.accelerometer_random_walk, 0.0, 10.0);
  c.initial_gyro_bias = r.vec3(n, path, "initial_gyro_bias", c.initial_gyro_bias);
  c.initial_accel_bias = r.vec3(n, path, "initial_accel_bias", c.initial_accel_bias);
  c.gravity_w = r.vec3(n, path, "gravity", c.gravity_w);
  c.noise_enabled = r.readBool(n, path, "noise_enabled", c.noise_enabled);
  return c;
}

Scenario readScenario(const Reader& r, const YAML::Node& root, const std::string& base_dir) {
  r.checkKeys(root, "",
              {"name", "scene", "seed", "size", "duration_ci_s", "duration_full_s", "trajectory",
               "rig", "lidar", "imu", "lighting", "faults"});
  Scenario s;
  s.name = r.readString(root, "", "name");
  s.scene = r.readString(root, "", "scene");
  const std::filesystem::path scene(s.scene);
  if (scene.is_relative() && !base_dir.empty()) {
    s.scene = (std::filesystem::path(base_dir) / scene).lexically_normal().string();
  }
  if (const YAML::Node seed = root["seed"]) {
    try {
      s.seed = seed.as<uint64_t>();
    } catch (const YAML::Exception&) {
      r.fail("seed", "expected a non-negative integer", seed);
    }
  }
  const std::string size = r.readString(root, "", "size", std::string("ci"));
  if (size != "ci" && size != "full") r.fail("size", "expected ci or full", root["size"]);
  s.size = size == "ci" ? ScenarioSize::kCi : ScenarioSize::kFull;
  s.duration_ci_s = r.readDouble(root, "", "duration_ci_s", s.duration_ci_s, 0.1, 1e5);
  s.duration_full_s = r.readDouble(root, "", "duration_full_s", s.duration_full_s, 0.1, 1e5);
  if (s.duration_full_s < s.duration_ci_s) {
    r.fail("duration_full_s", "must be >= duration_ci_s", root["duration_full_s"]);
  }
  if (!root["trajectory"]) r.fail("trajectory", "is required", root);
  s.trajectory = readTrajectory(r, root["trajectory"], "trajectory");
  if (s.trajectory.kind == ScenarioTrajectory::Kind::kWaypoints &&
      s.trajectory.waypoints.back().t_s < s.duration_full_s) {
    r.fail("trajectory.waypoints", "the last waypoint must be at or after duration_full_s");
  }
  s.rig = root["rig"] ? readRig(r, root["rig"], "rig") : readRig(r, YAML::Load("{}"), "rig");
  if (root["lidar"]) s.lidar = readLidar(r, root["lidar"], "lidar");
  if (root["imu"]) s.imu = readImu(r, root["imu"], "imu");
  if (const YAML::Node lights = root["lighting"]) {
    if (!lights.IsSequence()) r.fail("lighting", "expected a list of light schedules", lights);
    for (size_t i = 0; i < lights.size(); ++i) {
      const std::string lp = index("lighting", i);
      LightSchedule ls;
      ls.factor = readSchedule(r, lights[i], lp, false, 0.0, {"light", "keys", "period_s", "step"});
      ls.light = r.readString(lights[i], lp, "light");
      s.lighting.push_back(ls);
    }
  }
  if (const YAML::Node faults = root["faults"]) {
    s.faults = readFaults(r, faults, "faults", static_cast<int>(s.rig.cameras.size()));
  }
  return s;
}

}  // namespace
}  // namespace scenario_yaml

Result<Scenario> parseScenarioYaml(const std::string& yaml_text, const std::string& source,
                                   const std::string& base_dir) {
  const scenario_yaml::Reader reader(source);
  try {
    const YAML::Node root = YAML::Load(yaml_text);
    if (!root.IsMap()) return Error{source + ": expected a YAML mapping at the top level"};
    if (root["base"]) {
      YAML::Node merged = scenario_yaml::mergeBase(reader, root, base_dir);  // no nested base
      // The base must be a valid scenario on its own (its errors name its file).
      std::filesystem::path base = root["base"].Scalar();
      if (base.is_relative() && !base_dir.empty()) base = std::filesystem::path(base_dir) / base;
      const Result<Scenario> alone = loadScenarioYaml(base.lexically_normal().string());
      if (!alone.ok()) return Error{source + ": key 'base': " + alone.error()};
      return scenario_yaml::readScenario(reader, merged, base_dir);
    }
    return scenario_yaml::readScenario(reader, root, base_dir);
  } catch (const scenario_yaml::LoadError& e) {
    return Error{e.message};
  } catch (const YAML::Exception& e) {
    return Error{source + ": YAML error: " + e.what()};
  }
}

Result<Scenario> loadScenarioYaml(const std::string& path, std::optional<ScenarioSize> size) {
  std::ifstream in(path);
  if (!in) return Error{path + ": cannot open scenario file"};
  std::stringstream text;
  text << in.rdbuf();
  const std::string dir = std::filesystem::path(path).parent_path().string();
  Result<Scenario> s = parseScenarioYaml(text.str(), path, dir.empty() ? "." : dir);
  if (s.ok() && size) s->size = *size;
  return s;
}

}  // namespace omnilivo