// Scenario YAML: the shipped scenario files load and do what their headers say; bad files give
// errors naming file, key and value; scenarioToYaml round-trips; schedules and layouts behave.
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "sim/scenario/scenario_yaml.h"
#include "tests/sim/motion/motion_gen.h"

namespace omnilivo {
namespace {

namespace fs = std::filesystem;
using motion_test::real;

const fs::path kScenarios = fs::path(OMNILIVO_SOURCE_DIR) / "scenes" / "scenarios";

Scenario loadShipped(const std::string& name, ScenarioSize size = ScenarioSize::kCi) {
  const Result<Scenario> s = loadScenarioYaml((kScenarios / (name + ".yaml")).string(), size);
  EXPECT_TRUE(s.ok()) << s.error();
  return s.ok() ? s.value() : Scenario{};
}

double cameraYawDeg(const ScenarioCamera& c) {
  const Eigen::Vector3d z = c.T_b_c.linear().col(2);
  return std::atan2(z.y(), z.x()) * 180.0 / 3.14159265358979323846;
}

TEST(ScenarioYaml, ShippedScenariosLoadWithCiAndFullSizes) {
  for (const std::string name : {"turning", "illumination", "corridor", "handheld"}) {
    SCOPED_TRACE(name);
    const Scenario ci = loadShipped(name);
    EXPECT_EQ(ci.name, name);
    EXPECT_TRUE(fs::exists(ci.scene)) << ci.scene;
    EXPECT_GE(ci.duration_ci_s, 10.0);
    EXPECT_LE(ci.duration_ci_s, 20.0);
    EXPECT_GE(ci.duration_full_s, 60.0);
    EXPECT_EQ(ci.duration_s(), ci.duration_ci_s);
    EXPECT_GE(ci.rig.cameras.size(), 1u);
    EXPECT_LE(ci.rig.cameras.size(), 6u);
    const Scenario full = loadShipped(name, ScenarioSize::kFull);
    EXPECT_EQ(full.duration_s(), full.duration_full_s);
    for (const Scenario* s : {&ci, &full}) {
      const Result<SplineTrajectory> traj = buildTrajectory(*s);
      ASSERT_TRUE(traj.ok()) << traj.error();
      EXPECT_GE(traj->t_end(), s->duration_s() - 1e-9);
    }
    const RigCalib rig = makeRigCalib(ci);
    EXPECT_EQ(rig.cameras.size(), ci.rig.cameras.size());
  }
}

TEST(ScenarioYaml, IlluminationDimsTheLightsStepsOneExposureAndAutoExposesAnother) {
  const Scenario s = loadShipped("illumination");
  ASSERT_EQ(s.rig.cameras.size(), 3u);
  ASSERT_FALSE(s.lighting.empty());
  for (const LightSchedule& l : s.lighting) {
    EXPECT_DOUBLE_EQ(l.factor.at(0.0, 1.0), 1.0);
    EXPECT_DOUBLE_EQ(l.factor.at(7.0, 1.0), 0.25);
    EXPECT_DOUBLE_EQ(l.factor.at(4.0, 1.0), 0.625);  // linear between keys
    EXPECT_DOUBLE_EQ(l.factor.at(22.0, 1.0), 0.25);  // periodic (15 s)
  }
  const ScenarioCamera& front = s.rig.cameras[1];
  EXPECT_EQ(front.name, "cam_front");
  const double e0 = front.exposure_us_schedule.at(1.0, front.exposure_us);
  const double e1 = front.exposure_us_schedule.at(6.0, front.exposure_us);
  EXPECT_DOUBLE_EQ(e1, 2.0 * e0);
  EXPECT_DOUBLE_EQ(front.exposure_us_schedule.at(5.0, 0.0), 8000.0);  // step at the key
  int auto_exposed = 0;
  for (const ScenarioCamera& c : s.rig.cameras) auto_exposed += c.auto_exposure;
  EXPECT_EQ(auto_exposed, 1);
}

TEST(ScenarioYaml, LayoutPresetsPointTheCamerasAsNamed) {
  const Scenario turning = loadShipped("turning");
  ASSERT_EQ(turning.rig.cameras.size(), 3u);
  const double lrf[] = {90.0, 0.0, -90.0};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(cameraYawDeg(turning.rig.cameras[i]), lrf[i], 1e-9);
    EXPECT_NEAR(turning.rig.cameras[i].fx, 320.0, 1e-9);  // 90-deg FoV at 640 px
  }
  const Scenario handheld = loadShipped("handheld");
  ASSERT_EQ(handheld.rig.cameras.size(), 4u);
  const double cross[] = {0.0, 90.0, 180.0, -90.0};
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(std::remainder(cameraYawDeg(handheld.rig.cameras[i]) - cross[i], 360.0), 0.0, 1e-9);
  }
  // OpenCV camera axes: x right, y down in the body frame for the front camera.
  const Eigen::Matrix3d R = cameraMount(0, 0, 0, 0).linear();
  EXPECT_LT((R.col(0) - Eigen::Vector3d(0, -1, 0)).norm(), 1e-12);
  EXPECT_LT((R.col(1) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_FALSE(makeCameraLayout("ring", 7, ScenarioCamera{}, 0, 0).ok());
  EXPECT_EQ(makeCameraLayout("ring", 5, ScenarioCamera{}, 0, 0).value().size(), 5u);
}

// --- Error messages: file, key path and value ---

struct BadCase {
  const char* what;
  std::string yaml;
  std::vector<std::string> expect;  // substrings of the error
};

const char* kMinimal = R"(name: t
scene: s.xml
trajectory:
  walk: {path: [[0, 0], [5, 0]]}
)";

TEST(ScenarioYaml, ErrorsNameFileKeyAndValue) {
  const fs::path dir = fs::path(testing::TempDir()) / "scenario_yaml_test";
  fs::create_directories(dir);
  const std::vector<BadCase> cases = {
      {"unknown top key", std::string(kMinimal) + "sede: 3\n", {"'sede'", "unknown key"}},
      {"width not a number",
       std::string(kMinimal) + "rig: {camera: {width: abc}}\n",
       {"rig.camera.width", "'abc'"}},
      {"camera override out of range",
       std::string(kMinimal) + "rig: {cameras: [{}, {height: -4}]}\n",
       {"rig.cameras[1].height", "'-4'"}},
      {"too many overrides",
       std::string(kMinimal) + "rig: {layout: four_cross, cameras: [{}, {}, {}, {}, {}]}\n",
       {"rig.cameras", "4 cameras"}},
      {"bad layout", std::string(kMinimal) + "rig: {layout: star}\n", {"rig.layout", "'star'"}},
      {"ring count",
       std::string(kMinimal) + "rig: {layout: ring, count: 9}\n",
       {"rig.count", "'9'"}},
      {"bad pattern",
       std::string(kMinimal) + "lidar: {pattern: flash}\n",
       {"lidar.pattern", "'flash'"}},
      {"keys not increasing",
       std::string(kMinimal) + "lighting: [{light: l, keys: [[0, 1], [0, 0.5]]}]\n",
       {"lighting[0].keys[1][0]", "increase"}},
      {"duration order",
       std::string(kMinimal) + "duration_ci_s: 20\nduration_full_s: 10\n",
       {"duration_full_s", "'10'"}},
      {"nan", std::string(kMinimal) + "imu: {rate_hz: .nan}\n", {"imu.rate_hz", "finite"}},
      {"missing name",
       "scene: s.xml\ntrajectory: {walk: {path: [[0, 0], [1, 0]]}}\n",
       {"'name'", "required"}},
      {"short path",
       "name: t\nscene: s.xml\ntrajectory: {walk: {path: [[0, 0]]}}\n",
       {"trajectory.walk.path"}},
      {"both trajectories",
       "name: t\nscene: s.xml\ntrajectory: {walk: {path: [[0, 0], [1, 0]]}, waypoints: []}\n",
       {"exactly one"}},
      {"malformed yaml", "name: [unclosed\n", {"YAML error"}},
      {"waypoint row",
       "name: t\nscene: s.xml\ntrajectory: {waypoints: [[0, 1, 2], [1, 1, 2]]}\n",
       {"trajectory.waypoints[0]", "7 numbers"}},
      {"seed", std::string(kMinimal) + "seed: -3\n", {"seed", "'-3'"}},
  };
  int i = 0;
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.what);
    const fs::path file = dir / ("bad_" + std::to_string(i++) + ".yaml");
    std::ofstream(file) << c.yaml;
    const Result<Scenario> s = loadScenarioYaml(file.string());
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().find(file.string()), std::string::npos) << s.error();
    for (const std::string& e : c.expect) {
      EXPECT_NE(s.error().find(e), std::string::npos) << "missing '" << e << "' in: " << s.error();
    }
  }
  const Result<Scenario> missing = loadScenarioYaml((dir / "nope.yaml").string());
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().find("nope.yaml"), std::string::npos);
}

TEST(ScenarioYaml, ResolvesTheScenePathAgainstTheFilesDirectory) {
  const fs::path dir = fs::path(testing::TempDir()) / "scenario_yaml_test_dir";
  fs::create_directories(dir);
  std::ofstream(dir / "a.yaml") << kMinimal;
  const Result<Scenario> s = loadScenarioYaml((dir / "a.yaml").string());
  ASSERT_TRUE(s.ok()) << s.error();
  EXPECT_EQ(fs::path(s->scene), (dir / "s.xml").lexically_normal());
}

// --- Round trip: a random scenario printed as YAML reads back the same ---

Scenario randomScenario() {
  Scenario s;
  s.name = *rc::gen::elementOf(std::vector<std::string>{"a", "turn_fast", "x-1"});
  s.scene = "/tmp/scene.xml";
  s.seed = *rc::gen::arbitrary<uint64_t>();
  s.size = *rc::gen::element(ScenarioSize::kCi, ScenarioSize::kFull);
  s.duration_ci_s = real(1.0, 20.0);
  s.duration_full_s = s.duration_ci_s + real(0.0, 100.0);
  s.trajectory.knot_dt_s = real(0.01, 0.2);
  if (*rc::gen::arbitrary<bool>()) {
    s.trajectory.kind = ScenarioTrajectory::Kind::kWalk;
    WalkParams& w = s.trajectory.walk;
    w.path_xy = {{real(-5, 5), real(-5, 5)}, {real(6, 9), real(-5, 5)}};
    w.closed = *rc::gen::arbitrary<bool>();
    w.speed_mps = real(0.1, 3.0);
    w.turns = {real(-90, 90), real(0.5, 1.0), real(1.0, 5.0)};
    w.shake = {real(0, 0.05), real(0, 5), real(0, 0.05), real(0.5, 3), real(0.5, 1), real(1, 4)};
  } else {
    s.trajectory.kind = ScenarioTrajectory::Kind::kWaypoints;
    const int n = *rc::gen::inRange(2, 6);
    for (int i = 0; i < n; ++i) {
      s.trajectory.waypoints.push_back(waypointFromYpr(
          i + 1 == n ? s.duration_full_s : s.duration_full_s * i / (n - 1), motion_test::vec(-5, 5),
          real(-3.0, 3.0), real(-1.0, 1.0), real(-3.0, 3.0)));
    }
  }
  s.rig.layout =
      *rc::gen::elementOf(std::vector<std::string>{"three_lrf", "four_cross", "ring", "custom"});
  const int count = s.rig.layout == "three_lrf"    ? 3
                    : s.rig.layout == "four_cross" ? 4
                                                   : *rc::gen::inRange(1, 7);
  s.rig.camera_rate_hz = real(1, 30);
  for (int i = 0; i < count; ++i) {
    ScenarioCamera c;
    c.name = "cam_" + std::to_string(i);
    c.width = *rc::gen::inRange(16, 2000);
    c.height = *rc::gen::inRange(16, 2000);
    c.fx = real(10, 2000);
    c.fy = real(10, 2000);
    c.cx = real(0, 1000);
    c.cy = real(0, 1000);
    c.T_b_c = cameraMount(real(-180, 180), real(-45, 45), real(0, 0.2), real(-0.1, 0.1));
    c.exposure_us = real(10, 20000);
    if (*rc::gen::arbitrary<bool>())
      c.exposure_us_schedule = {{{0.0, 100.0}, {2.0, 200.0}}, 4.0, true};
    c.vignetting_beta = {real(-1, 1), real(-1, 1), real(-1, 1)};
    c.auto_exposure = *rc::gen::arbitrary<bool>();
    s.rig.cameras.push_back(c);
  }
  s.lidar.pattern = *rc::gen::element(LidarPattern::kMid360, LidarPattern::kSpinning);
  s.lidar.rings = *rc::gen::inRange(1, 128);
  s.lidar.T_b_l.translation() = motion_test::vec(-0.2, 0.2);
  s.imu.gyroscope_noise_density = real(0, 0.01);
  s.imu.initial_accel_bias = motion_test::vec(-0.1, 0.1);
  if (*rc::gen::arbitrary<bool>()) {
    s.lighting.push_back({"light_main", {{{0.0, 1.0}, {3.0, 0.25}}, 0.0, false}});
  }
  return s;
}

bool sameSchedule(const Schedule& a, const Schedule& b) {
  return a.keys == b.keys && a.period_s == b.period_s && a.step == b.step;
}

RC_GTEST_PROP(ScenarioYaml, ToYamlRoundTrips, ()) {
  const Scenario s = randomScenario();
  const std::string text = scenarioToYaml(s);
  const Result<Scenario> r = parseScenarioYaml(text, "<round trip>");
  if (!r.ok()) RC_FAIL(r.error() + "\n" + text);
  RC_ASSERT(r->name == s.name && r->scene == s.scene && r->seed == s.seed && r->size == s.size);
  RC_ASSERT(r->duration_ci_s == s.duration_ci_s && r->duration_full_s == s.duration_full_s);
  RC_ASSERT(r->trajectory.kind == s.trajectory.kind);
  RC_ASSERT(r->trajectory.knot_dt_s == s.trajectory.knot_dt_s);
  RC_ASSERT(r->trajectory.walk.path_xy == s.trajectory.walk.path_xy);
  RC_ASSERT(r->trajectory.walk.turns.angle_deg == s.trajectory.walk.turns.angle_deg);
  RC_ASSERT(r->trajectory.walk.shake.rot_deg == s.trajectory.walk.shake.rot_deg);
  RC_ASSERT(r->trajectory.waypoints.size() == s.trajectory.waypoints.size());
  for (size_t i = 0; i < s.trajectory.waypoints.size(); ++i) {
    RC_ASSERT(r->trajectory.waypoints[i].p_w == s.trajectory.waypoints[i].p_w);
    RC_ASSERT((r->trajectory.waypoints[i].R_w_b - s.trajectory.waypoints[i].R_w_b).norm() < 1e-12);
  }
  RC_ASSERT(r->rig.layout == s.rig.layout);
  RC_ASSERT(r->rig.cameras.size() == s.rig.cameras.size());
  for (size_t i = 0; i < s.rig.cameras.size(); ++i) {
    const ScenarioCamera &a = r->rig.cameras[i], &b = s.rig.cameras[i];
    RC_ASSERT(a.name == b.name && a.width == b.width && a.height == b.height);
    RC_ASSERT(a.fx == b.fx && a.fy == b.fy && a.cx == b.cx && a.cy == b.cy);
    RC_ASSERT((a.T_b_c.matrix() - b.T_b_c.matrix()).norm() < 1e-12);
    RC_ASSERT(a.exposure_us == b.exposure_us && a.auto_exposure == b.auto_exposure);
    RC_ASSERT(sameSchedule(a.exposure_us_schedule, b.exposure_us_schedule));
    RC_ASSERT(a.vignetting_beta == b.vignetting_beta);
  }
  RC_ASSERT(r->lidar.pattern == s.lidar.pattern && r->lidar.rings == s.lidar.rings);
  RC_ASSERT((r->lidar.T_b_l.matrix() - s.lidar.T_b_l.matrix()).norm() < 1e-12);
  RC_ASSERT(r->imu.gyroscope_noise_density == s.imu.gyroscope_noise_density);
  RC_ASSERT(r->imu.initial_accel_bias == s.imu.initial_accel_bias);
  RC_ASSERT(r->lighting.size() == s.lighting.size());
  for (size_t i = 0; i < s.lighting.size(); ++i) {
    RC_ASSERT(r->lighting[i].light == s.lighting[i].light);
    RC_ASSERT(sameSchedule(r->lighting[i].factor, s.lighting[i].factor));
  }
}

TEST(Schedule, StepLinearPeriodicAndEmpty) {
  const Schedule lin{{{1.0, 10.0}, {3.0, 30.0}}, 0.0, false};
  EXPECT_DOUBLE_EQ(lin.at(0.0, -1), 10.0);
  EXPECT_DOUBLE_EQ(lin.at(2.0, -1), 20.0);
  EXPECT_DOUBLE_EQ(lin.at(9.0, -1), 30.0);
  const Schedule step{{{1.0, 10.0}, {3.0, 30.0}}, 4.0, true};
  EXPECT_DOUBLE_EQ(step.at(2.9, -1), 10.0);
  EXPECT_DOUBLE_EQ(step.at(3.0, -1), 30.0);
  EXPECT_DOUBLE_EQ(step.at(5.5, -1), 10.0);  // 5.5 mod 4 = 1.5
  EXPECT_DOUBLE_EQ(Schedule{}.at(2.0, 7.0), 7.0);
}

TEST(SensorSeed, DependsOnSeedAndName) {
  EXPECT_EQ(sensorSeed(1, "imu"), sensorSeed(1, "imu"));
  EXPECT_NE(sensorSeed(1, "imu"), sensorSeed(2, "imu"));
  EXPECT_NE(sensorSeed(1, "imu"), sensorSeed(1, "lidar"));
}

}  // namespace
}  // namespace omnilivo
