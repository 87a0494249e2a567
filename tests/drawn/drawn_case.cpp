// makeDrawnCase: a spec over a bundled scenario file. The base keeps its scene, path, height,
// corner radius, LiDAR model and mounting, IMU biases and static start; the draw replaces the rig,
// the walking speed, turns and shake, the lighting, the noise levels, the duration and the seed.
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include "estimator/core/math_constants.h"
#include "sim/scenario/scenario_yaml.h"
#include "sim/world/mujoco_world.h"
#include "tests/drawn/drawn_case.h"

namespace omnilivo::drawn {
namespace {

constexpr double kMountRadiusM = 0.06, kMountHeightM = 0.05;
constexpr double kScheduleSpanS = 1.5;  // a step lasts, a ramp takes this long

const Scenario& baseScenario(const std::string& name) {
  static std::map<std::string, Scenario> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    const std::string path =
        std::string(OMNILIVO_SOURCE_DIR) + "/scenes/scenarios/" + name + ".yaml";
    Result<Scenario> s = loadScenarioYaml(path, ScenarioSize::kCi);
    if (!s.ok()) throw std::runtime_error("drawn scenario base: " + s.error());
    it = cache.emplace(name, std::move(s).value()).first;
  }
  return it->second;
}

const std::vector<std::string>& sceneLights(const std::string& scene) {
  static std::map<std::string, std::vector<std::string>> cache;
  auto it = cache.find(scene);
  if (it == cache.end()) {
    Result<std::unique_ptr<MujocoWorld>> world = MujocoWorld::load(scene);
    if (!world.ok()) throw std::runtime_error("drawn scenario scene: " + world.error());
    it = cache.emplace(scene, (*world)->lightNames()).first;
  }
  return it->second;
}

std::vector<double> cameraYaws(const DrawnSpec& spec) {
  const int n = spec.cameras;
  std::vector<double> yaws;
  if (spec.spacing == Spacing::kLeftFrontRight && n == 3) return {90.0, 0.0, -90.0};
  for (int i = 0; i < n; ++i) {
    yaws.push_back(spec.spacing == Spacing::kRandomYaws
                       ? static_cast<double>(spec.camera[static_cast<size_t>(i)].yaw_deg)
                       : 360.0 * i / n);
  }
  return yaws;
}

Schedule exposureSchedule(const CameraDraw& d, double base_us, double walk_start_s) {
  Schedule s;
  const double t1 = walk_start_s + 0.3 + 0.1 * d.change_at_ds;
  const double f = kExposureFactors[static_cast<size_t>(d.factor_index)];
  if (d.exposure == ExposureKind::kSteps) {
    s.step = true;
    s.keys = {{0.0, base_us}, {t1, f * base_us}, {t1 + kScheduleSpanS, base_us}};
  } else if (d.exposure == ExposureKind::kRamp) {
    s.keys = {{0.0, base_us}, {t1, base_us}, {t1 + kScheduleSpanS, f * base_us}};
  }
  return s;
}

ScenarioCamera makeCamera(const DrawnSpec& spec, int i, double yaw_deg, double base_us,
                          double walk_start_s) {
  const CameraDraw& d = spec.camera[static_cast<size_t>(i)];
  ScenarioCamera c;
  c.name = "cam_" + std::to_string(i);
  c.width = spec.image == ImageSize::k160x120 ? 160 : 320;
  c.height = spec.image == ImageSize::k160x120 ? 120 : 240;
  c.fx = c.fy = 0.5 * c.width / std::tan(0.5 * spec.fov_deg * kDegToRad);
  c.cx = 0.5 * c.width;
  c.cy = 0.5 * c.height;
  const double pitch = spec.pitch ? (d.pitch_up ? 1.0 : -1.0) * d.pitch_deg : 0.0;
  c.T_b_c = cameraMount(yaw_deg, pitch, kMountRadiusM, kMountHeightM);
  c.exposure_us = base_us;
  c.exposure_us_schedule = exposureSchedule(d, base_us, walk_start_s);
  c.auto_exposure = d.exposure == ExposureKind::kAuto;
  return c;
}

void setMotion(const DrawnSpec& spec, WalkParams* w) {
  w->speed_mps = 0.01 * spec.speed_cmps;
  w->pitch_deg = 0.0;
  const double d = 0.1 * spec.turn_duration_ds;
  // Peak rate of a cosine turn: angle * pi / (2 duration) (trajectory_walk.h).
  w->turns.angle_deg = 2.0 * spec.turn_rate_dps * d / kPi;
  w->turns.duration_s = d;
  w->turns.interval_s = d + 1.0;
  static const WalkShake kShakes[] = {
      {0.0, 0.0, 0.0}, {0.005, 0.3, 0.01}, {0.012, 2.0, 0.015}, {0.02, 3.0, 0.02}};
  const WalkShake& shake = kShakes[spec.shake_level];
  w->shake.pos_m = shake.pos_m;
  w->shake.rot_deg = shake.rot_deg;
  w->shake.bob_m = shake.bob_m;
}

std::vector<LightSchedule> dimmedLights(const DrawnSpec& spec, const std::string& scene,
                                        double walk_start_s) {
  std::vector<LightSchedule> out;
  if (!spec.dim_lights) return out;
  const double t1 = walk_start_s + 0.3 + 0.1 * spec.dim_at_ds;
  const double f = 0.01 * spec.dim_pct;
  for (const std::string& light : sceneLights(scene)) {
    LightSchedule l;
    l.light = light;
    l.factor.keys = {{0.0, 1.0}, {t1, 1.0}, {t1 + 1.0, f}, {t1 + 2.0, f}, {t1 + 3.0, 1.0}};
    out.push_back(l);
  }
  return out;
}

void scaleImuNoise(double scale, ImuSimConfig* imu) {
  imu->gyroscope_noise_density *= scale;
  imu->gyroscope_random_walk *= scale;
  imu->accelerometer_noise_density *= scale;
  imu->accelerometer_random_walk *= scale;
}

}  // namespace

DrawnCase makeDrawnCase(const DrawnSpec& spec, const DrawnParams& params) {
  const std::string& base_name = kBaseScenarios[static_cast<size_t>(spec.base)];
  Scenario s = baseScenario(base_name);
  s.name = "drawn_" + base_name;
  s.seed = spec.seed;
  s.size = ScenarioSize::kCi;
  s.trajectory.kind = ScenarioTrajectory::Kind::kWalk;
  WalkParams& walk = s.trajectory.walk;
  const double walk_start_s = walk.static_start_s;
  s.duration_ci_s = s.duration_full_s = walk_start_s + 0.1 * spec.duration_ds;
  setMotion(spec, &walk);

  const double base_us = s.rig.cameras.empty() ? 4000.0 : s.rig.cameras[0].exposure_us;
  s.rig.layout = "custom";
  s.rig.cameras.clear();
  const std::vector<double> yaws = cameraYaws(spec);
  for (int i = 0; i < spec.cameras; ++i) {
    s.rig.cameras.push_back(
        makeCamera(spec, i, yaws[static_cast<size_t>(i)], base_us, walk_start_s));
  }
  s.lighting = dimmedLights(spec, s.scene, walk_start_s);

  scaleImuNoise(kImuNoiseScales[static_cast<size_t>(spec.imu_noise)], &s.imu);
  s.lidar.range_noise_m = kLidarRangeNoiseM[static_cast<size_t>(spec.lidar_noise)];
  s.lidar.points_per_scan = kLidarPoints[static_cast<size_t>(spec.lidar_points)];

  s.faults.clear();
  if (spec.degradation.enabled) {
    ScenarioFault f;
    f.type = FaultType::kCameraNoise;
    f.camera = spec.degradation.camera % spec.cameras;
    f.start_s = walk_start_s + kDegradationEarliestS + 0.1 * spec.degradation.start_ds;
    f.duration_s = kDegradationDurationS;
    f.sigma_dn = kDegradationSigmaDn[static_cast<size_t>(spec.degradation.sigma_index)];
    s.faults.push_back(f);
  }

  // What `omnilivo simulate` will read from the printed YAML: the case runs exactly that.
  DrawnCase c;
  c.spec = spec;
  c.yaml = scenarioToYaml(s);
  Result<Scenario> read = parseScenarioYaml(c.yaml, "drawn scenario " + s.name);
  if (!read.ok()) throw std::runtime_error(read.error());
  c.scenario = std::move(read).value();
  c.run.preset = params.preset;
  c.run.vision = params.vision;
  c.run.image_noise_sigma_dn = kImageNoiseDn[static_cast<size_t>(spec.image_noise)];
  return c;
}

}  // namespace omnilivo::drawn
