// `omnilivo simulate` end to end (the built binary, run with std::system): a tiny scenario
// writes every file with the counts the summary reports, `omnilivo run` reads the result with
// the written calibration, and a broken scene, a missing scene file or a bad YAML key give
// their message and a non-zero exit.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "estimator/io/rosbag/bag_reader.h"
#include "sim/scenario/scenario_yaml.h"
#include "tests/sim/sequence/sequence_test_support.h"
#include "tests/support/omnilivo_cli.h"

namespace omnilivo {
namespace {

using test_cli::quote;
using test_cli::readAll;
using test_cli::runOmnilivo;

const char* kTiny = " --duration 1 --max-width 160 --lidar-points 2000 ";

TEST(SimulateCli, TinyScenarioWritesEverything) {
  const std::string dir = sequence_test::makeTempDir() + "/out", log = dir + ".log";
  const std::string args =
      "simulate " + quote(sequence_test::scenarioPath("turning")) + " -o " + quote(dir) + kTiny;
  ASSERT_EQ(runOmnilivo(args, log), 0) << readAll(log);
  const std::string out = readAll(log);
  EXPECT_NE(out.find("x real time"), std::string::npos) << out;
  EXPECT_NE(out.find("100%"), std::string::npos) << out;  // the progress bar's last line
  EXPECT_NE(out.find("wrote " + dir), std::string::npos) << out;
  EXPECT_NE(out.find("201 IMU samples, 10 scans"), std::string::npos) << out;
  EXPECT_NE(out.find("33 images"), std::string::npos) << out;
  for (const char* f : {"sequence.bag", "calib.yaml", "groundtruth.tum", "groundtruth_state.csv",
                        "exposure.csv", "scenario.yaml"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(dir + "/" + f)) << f;
  }
  auto reader = BagReader::open(dir + "/sequence.bag");
  ASSERT_TRUE(reader.ok()) << reader.error();
  std::map<std::string, uint64_t> counts;
  for (const BagTopicInfo& t : reader->topics()) counts[t.topic] = t.message_count;
  EXPECT_EQ(counts["/livox/imu"], 201u);
  EXPECT_EQ(counts["/livox/lidar"], 10u);
  EXPECT_EQ(counts["/cam_front/image"], 11u);
  // The resolved scenario reads back and names the seed actually used.
  auto resolved = loadScenarioYaml(dir + "/scenario.yaml");
  ASSERT_TRUE(resolved.ok()) << resolved.error();
  EXPECT_EQ(resolved->seed, 101u);
  EXPECT_EQ(resolved->duration_s(), 1.0);
  EXPECT_EQ(resolved->rig.cameras[0].width, 160);
}

TEST(SimulateCli, NoCamerasSequenceRunsThroughOmnilivoRun) {
  const std::string dir = sequence_test::makeTempDir(), log = dir + "/sim.log";
  const std::string args = "simulate " + quote(sequence_test::scenarioPath("turning")) + " -o " +
                           quote(dir) + " --duration 2 --lidar-points 4000 --no-cameras --seed 7" +
                           " --lidar-format pointcloud2 --compression none";
  ASSERT_EQ(runOmnilivo(args, log), 0) << readAll(log);
  EXPECT_NE(readAll(dir + "/calib.yaml").find("livox_pointcloud2"), std::string::npos);
  EXPECT_NE(readAll(dir + "/scenario.yaml").find("seed: 7"), std::string::npos);
  const std::string run_log = dir + "/run.log";
  const std::string run = "run " + quote(dir + "/sequence.bag") + " --calib " +
                          quote(dir + "/calib.yaml") + " --vision off -o " + quote(dir + "/run");
  const int code = runOmnilivo(run, run_log);
  // A build without PCL (OMNILIVO's optional map export) fails only on writing the map.
  std::istringstream lines(readAll(run_log));
  bool other_error = false;
  for (std::string line; std::getline(lines, line);) {
    other_error |=
        line.find("error:") != std::string::npos && line.find("without PCL") == std::string::npos;
  }
  EXPECT_TRUE(code == 0 || (code == 1 && !other_error)) << readAll(run_log);
  EXPECT_FALSE(other_error) << readAll(run_log);
  EXPECT_NE(readAll(run_log).find("messages decoded"), std::string::npos) << readAll(run_log);
  std::istringstream tum(readAll(dir + "/run/trajectory.tum"));
  int poses = 0;
  for (std::string line; std::getline(tum, line);) poses += !line.empty() && line[0] != '#';
  EXPECT_GT(poses, 0);
}

/// turning.yaml with its scene replaced.
std::string scenarioWithScene(const std::string& dir, const std::string& scene) {
  Scenario s = sequence_test::loadScenario("turning");
  s.scene = scene;
  const std::string path = dir + "/bad_scene.yaml";
  std::ofstream(path) << scenarioToYaml(s);
  return path;
}

TEST(SimulateCli, MissingOrBrokenSceneFailsWithMujocosMessage) {
  const std::string dir = sequence_test::makeTempDir(), log = dir + "/log.txt";
  const std::string missing = dir + "/no_such_scene.xml";
  std::string args =
      "simulate " + quote(scenarioWithScene(dir, missing)) + " -o " + quote(dir + "/out") + kTiny;
  EXPECT_EQ(runOmnilivo(args, log), 1);
  std::string out = readAll(log);
  EXPECT_NE(out.find("omnilivo simulate: error:"), std::string::npos) << out;
  EXPECT_NE(out.find("no_such_scene.xml"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/out"));  // nothing written for a bad scene

  const std::string broken = dir + "/broken.xml";
  std::ofstream(broken) << "<mujoco><worldbody><geom type=\"box\" size=\"1 1 1\"/>"
                           "<bogus_element/></worldbody></mujoco>\n";
  args = "simulate " + quote(scenarioWithScene(dir, broken)) + " -o " + quote(dir + "/out") + kTiny;
  EXPECT_EQ(runOmnilivo(args, log), 1);
  out = readAll(log);
  EXPECT_NE(out.find("broken.xml"), std::string::npos) << out;
  EXPECT_NE(out.find("bogus_element"), std::string::npos) << out;  // MuJoCo's schema message
}

TEST(SimulateCli, BadYamlNamesFileKeyAndValue) {
  const std::string dir = sequence_test::makeTempDir(), log = dir + "/log.txt";
  std::string yaml = readAll(sequence_test::scenarioPath("turning"));
  const std::string from = "rate_hz: 200";
  ASSERT_NE(yaml.find(from), std::string::npos);
  yaml.replace(yaml.find(from), from.size(), "rate_hz: fast");
  std::string text = yaml;
  const std::string path = dir + "/bad.yaml";
  std::ofstream(path) << text;
  const std::string args = "simulate " + quote(path) + " -o " + quote(dir + "/out");
  EXPECT_EQ(runOmnilivo(args, log), 1);
  const std::string out = readAll(log);
  EXPECT_NE(out.find("bad.yaml"), std::string::npos) << out;
  EXPECT_NE(out.find("imu.rate_hz"), std::string::npos) << out;
  EXPECT_NE(out.find("fast"), std::string::npos) << out;
}

}  // namespace
}  // namespace omnilivo
