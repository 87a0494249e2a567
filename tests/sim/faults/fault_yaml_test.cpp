// The `faults:` list and the `base:` key of scenario YAML: every file of
// scenes/scenarios/faults loads, faults read back after writing, and bad fault YAML is an error
// naming file, key and value.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "sim/scenario/scenario_yaml.h"
#include "tests/sim/faults/fault_test_support.h"

namespace omnilivo::fault_test {
namespace {

std::string write(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// A file in `dir` whose base is the repository's turning.yaml, with `faults` as given.
std::string faultFile(const std::string& dir, const std::string& faults_yaml) {
  return write(dir, "f.yaml",
               "base: " + scenarioDir() + "/turning.yaml\nname: f\nfaults:\n" + faults_yaml);
}

TEST(FaultYaml, EveryFaultScenarioLoadsOverItsBase) {
  const Scenario turning = loadTurning();
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(scenarioDir() + "/faults")) {
    if (e.path().extension() != ".yaml") continue;
    ++files;
    Result<Scenario> s = loadScenarioYaml(e.path().string());
    ASSERT_TRUE(s.ok()) << s.error();
    EXPECT_FALSE(s->faults.empty()) << e.path();
    EXPECT_EQ(s->name.rfind("fault_", 0), 0u) << s->name;
    // The base's scene, resolved against the base's directory, and its rig and trajectory.
    EXPECT_EQ(std::filesystem::path(s->scene), std::filesystem::path(turning.scene));
    EXPECT_TRUE(std::filesystem::exists(s->scene)) << s->scene;
    EXPECT_EQ(s->rig.cameras.size(), turning.rig.cameras.size());
    EXPECT_EQ(s->seed, turning.seed);
    EXPECT_LT(s->duration_ci_s, turning.duration_ci_s);  // overridden (short CI runs)
    // The same through a path relative to the working directory (as `omnilivo simulate` gets).
    const std::string relative = std::filesystem::relative(e.path()).string();
    Result<Scenario> r = loadScenarioYaml(relative);
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_EQ(std::filesystem::path(r->scene), std::filesystem::path(turning.scene)) << relative;
  }
  EXPECT_EQ(files, 8);
}

TEST(FaultYaml, FaultsReadBackAfterWriting) {
  const std::string dir = makeTempDir();
  Result<Scenario> s = loadScenarioYaml(
      faultFile(dir,
                "  - {type: camera_black, camera: 1, start_s: 4, duration_s: 2}\n"
                "  - {type: camera_saturated, camera: 2, start_s: 1.5, duration_s: 0.5}\n"
                "  - {type: lidar_dropout, start_s: 3, duration_s: 1}\n"
                "  - {type: imu_drop, fraction: 0.05}\n"
                "  - {type: imu_jitter, std_ms: 1.0}\n"
                "  - {type: camera_time_offset, camera: 0, offset_ms: -5}\n"
                "  - {type: corrupt_message, topic: /livox/lidar, at_s: 6}\n"));
  ASSERT_TRUE(s.ok()) << s.error();
  ASSERT_EQ(s->faults.size(), 7u);
  Result<Scenario> back = parseScenarioYaml(scenarioToYaml(*s), "written");
  ASSERT_TRUE(back.ok()) << back.error() << "\n" << scenarioToYaml(*s);
  ASSERT_EQ(back->faults.size(), s->faults.size());
  for (size_t i = 0; i < s->faults.size(); ++i) {
    const ScenarioFault& a = s->faults[i];
    const ScenarioFault& b = back->faults[i];
    EXPECT_EQ(a.type, b.type) << i;
    EXPECT_EQ(a.camera, b.camera) << i;
    EXPECT_EQ(a.start_s, b.start_s) << i;
    EXPECT_EQ(a.duration_s, b.duration_s) << i;
    EXPECT_EQ(a.fraction, b.fraction) << i;
    EXPECT_EQ(a.std_ms, b.std_ms) << i;
    EXPECT_EQ(a.offset_ms, b.offset_ms) << i;
    EXPECT_EQ(a.topic, b.topic) << i;
    EXPECT_EQ(a.at_s, b.at_s) << i;
  }
  EXPECT_EQ(s->faults[5].offset_ms, -5.0);
  EXPECT_EQ(s->faults[6].topic, "/livox/lidar");
}

TEST(FaultYaml, BadFaultsAreErrorsNamingFileKeyAndValue) {
  const std::string dir = makeTempDir();
  struct Case {
    std::string faults, key, value;
  };
  const std::vector<Case> cases = {
      {"  - {type: camera_blurry, camera: 1}\n", "faults[0].type", "camera_blurry"},
      {"  - {type: camera_black, camera: 3, start_s: 1, duration_s: 1}\n", "faults[0].camera", "3"},
      {"  - {type: camera_black, start_s: 1, duration_s: 1}\n", "faults[0].camera", ""},
      {"  - {type: camera_black, camera: 0, duration_s: 1}\n", "faults[0].start_s", ""},
      {"  - {type: lidar_dropout, start_s: 1, duration_s: -1}\n", "faults[0].duration_s", "-1"},
      {"  - {type: lidar_dropout, start_s: 1, duration_s: 1, camera: 0}\n", "faults[0].camera", ""},
      {"  - {type: imu_drop, fraction: 1.5}\n", "faults[0].fraction", "1.5"},
      {"  - {type: imu_jitter, std_ms: abc}\n", "faults[0].std_ms", "abc"},
      {"  - {type: imu_drop, fraction: 0.1}\n  - {type: camera_time_offset, camera: 0, "
       "offset_ms: 0}\n",
       "faults[1].offset_ms", "0"},
      {"  - {type: corrupt_message, topic: livox, at_s: 1}\n", "faults[0].topic", "livox"},
      {"  - {type: corrupt_message, topic: /livox/lidar, at_s: .nan}\n", "faults[0].at_s", ".nan"},
      {"  - camera_black\n", "faults[0]", ""},
  };
  for (const Case& c : cases) {
    const std::string path = faultFile(dir, c.faults);
    Result<Scenario> s = loadScenarioYaml(path);
    ASSERT_FALSE(s.ok()) << c.faults;
    EXPECT_NE(s.error().find(path), std::string::npos) << s.error();
    EXPECT_NE(s.error().find("'" + c.key + "'"), std::string::npos) << s.error();
    if (!c.value.empty()) {
      EXPECT_NE(s.error().find("'" + c.value + "'"), std::string::npos) << s.error();
    }
  }
  // Not a list.
  const std::string path =
      write(dir, "g.yaml", "base: " + scenarioDir() + "/turning.yaml\nname: g\nfaults: 3\n");
  Result<Scenario> s = loadScenarioYaml(path);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().find("'faults'"), std::string::npos) << s.error();
}

TEST(FaultYaml, BadBasesAreErrors) {
  const std::string dir = makeTempDir();
  // Missing base file.
  std::string path = write(dir, "a.yaml", "base: nowhere.yaml\nname: a\n");
  Result<Scenario> s = loadScenarioYaml(path);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().find("'base'"), std::string::npos) << s.error();
  EXPECT_NE(s.error().find("nowhere.yaml"), std::string::npos) << s.error();
  // A base with a base (also the cycle a -> a) is refused, not followed.
  path = write(dir, "self.yaml", "base: self.yaml\nname: self\n");
  s = loadScenarioYaml(path);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().find("one level"), std::string::npos) << s.error();
  // An error inside the base names the base file.
  const std::string bad_base = write(dir, "bad_base.yaml", "name: b\nscene: x.xml\nseed: -3\n");
  path = write(dir, "c.yaml", "base: bad_base.yaml\nname: c\n");
  s = loadScenarioYaml(path);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().find(bad_base), std::string::npos) << s.error();
  // Unknown keys next to base are still unknown.
  path = write(dir, "d.yaml", "base: " + scenarioDir() + "/turning.yaml\nname: d\nfautls: []\n");
  s = loadScenarioYaml(path);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().find("'fautls'"), std::string::npos) << s.error();
}

}  // namespace
}  // namespace omnilivo::fault_test
