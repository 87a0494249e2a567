// `omnilivo run --vision on` end to end: the synthetic 3-camera room (synthetic_livo.h) written
// to a ROS1 bag (Livox CustomMsg, sensor_msgs/Imu, one sensor_msgs/Image topic per camera) with
// its calibration; the binary runs with vision on and writes the colored map.

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "estimator/io/calibration_yaml.h"
#include "estimator/io/csv.h"
#include "tests/pipeline/sequence_bag.h"
#include "tests/pipeline/synthetic_livo.h"
#include "tests/support/omnilivo_cli.h"

namespace omnilivo {
namespace {

using test_cli::quote;
using test_cli::readAll;
using test_cli::runOmnilivo;

/// A fresh directory holding the synthetic room with `cameras` cameras as seq.bag, its calib.yaml
/// and preset.yaml (the short static start; `vision_yaml` appended), or empty on a failure.
std::string writeRoomRun(const char* name, double duration_s, int cameras,
                         const std::string& vision_yaml = "") {
  std::string pattern = ::testing::TempDir() + name + "_XXXXXX";
  const std::string dir = mkdtemp(pattern.data());
  testing_lio::SyntheticLivoOptions o;
  o.lio.duration_s = duration_s;
  o.lio.range_noise_m = 0.005;
  o.num_cameras = cameras;
  const testing_lio::SyntheticLivo seq(o);
  const Status bag = testing_lio::writeSequenceBag(seq.stream(), seq.rig(), dir + "/seq.bag");
  EXPECT_TRUE(bag.ok()) << bag.error();
  const Status calib = writeRigCalib(seq.rig(), dir + "/calib.yaml");
  EXPECT_TRUE(calib.ok()) << calib.error();
  if (!bag.ok() || !calib.ok()) return "";
  std::ofstream(dir + "/preset.yaml") << "imu_init: {window_s: 0.5, min_samples: 50}\n"
                                      << vision_yaml;
  return dir;
}

/// The visual points of a run's frames.csv, summed over its frames.
double visionPointsTotal(const std::string& out) {
  auto csv = readCsv(out + "/frames.csv");
  EXPECT_TRUE(csv.ok()) << csv.error();
  if (!csv.ok()) return -1.0;
  auto points = csv->doubles("vis_points");
  EXPECT_TRUE(points.ok());
  double total = 0;
  if (points.ok()) {
    for (double p : *points) total += p;
  }
  return total;
}

TEST(VioRunCommand, VisionOnWritesTheColoredMap) {
  if (!test_cli::omnilivoBuilt()) GTEST_SKIP() << test_cli::omnilivoBinary() << " not built";
  const std::string dir = writeRoomRun("omnilivo_vio_run", 3.0, 3, "vision: {grid_cell_px: 20}\n");
  ASSERT_FALSE(dir.empty());
  const std::string out = dir + "/out", log = dir + "/run.log";
  ASSERT_EQ(runOmnilivo("run " + quote(dir + "/seq.bag") + " --calib " +
                            quote(dir + "/calib.yaml") + " --config " +
                            quote(dir + "/preset.yaml") + " --vision on -q -o " + quote(out),
                        log),
            0)
      << readAll(log);
  EXPECT_NE(readAll(log).find("vision on"), std::string::npos) << readAll(log);
  const std::string pcd = readAll(out + "/colored_map.pcd");
  EXPECT_NE(pcd.find("rgb"), std::string::npos);
  EXPECT_EQ(pcd.find("POINTS 0\n"), std::string::npos) << "empty colored map";
  EXPECT_EQ(readAll(out + "/colored_map.ply").rfind("ply", 0), 0u);
  auto csv = readCsv(out + "/frames.csv");
  ASSERT_TRUE(csv.ok()) << csv.error();
  auto tau = csv->strings("tau_per_cam");
  ASSERT_TRUE(tau.ok()) << tau.error();
  // Three cameras; the first frame fixes the exposure scale and nothing changes the exposure.
  const std::string& last = tau->back();
  EXPECT_EQ(std::count(last.begin(), last.end(), ';'), 2) << last;
  EXPECT_NEAR(std::stod(last.substr(0, last.find(';'))), 1.0, 0.05) << last;
  EXPECT_GT(visionPointsTotal(out), 100.0);
}

// Without --vision the preset's default runs the calibration's cameras; --vision off is LIO only.
TEST(VioRunCommand, ACameraRigRunsVisionUnlessTurnedOff) {
  if (!test_cli::omnilivoBuilt()) GTEST_SKIP() << test_cli::omnilivoBinary() << " not built";
  const std::string dir = writeRoomRun("omnilivo_vio_default", 2.0, 2);
  ASSERT_FALSE(dir.empty());
  const std::string common = "run " + quote(dir + "/seq.bag") + " --calib " +
                             quote(dir + "/calib.yaml") + " --config " +
                             quote(dir + "/preset.yaml") + " -q ";
  ASSERT_EQ(runOmnilivo(common + "-o " + quote(dir + "/default"), dir + "/default.log"), 0)
      << readAll(dir + "/default.log");
  EXPECT_NE(readAll(dir + "/default.log").find("vision on"), std::string::npos)
      << readAll(dir + "/default.log");
  EXPECT_GT(visionPointsTotal(dir + "/default"), 50.0);
  EXPECT_TRUE(std::ifstream(dir + "/default/colored_map.pcd").good());
  ASSERT_EQ(runOmnilivo(common + "--vision off -o " + quote(dir + "/off"), dir + "/off.log"), 0)
      << readAll(dir + "/off.log");
  EXPECT_NE(readAll(dir + "/off.log").find("vision off"), std::string::npos);
  EXPECT_EQ(visionPointsTotal(dir + "/off"), 0.0);
  EXPECT_FALSE(std::ifstream(dir + "/off/colored_map.pcd").good());
}

// With vision on, too: the resolved config.yaml given back repeats the run bit for bit
// (trajectory, covariance, both maps), --vision included in it.
TEST(VioRunCommand, ItsConfigYamlRepeatsTheRunBitForBit) {
  if (!test_cli::omnilivoBuilt()) GTEST_SKIP() << test_cli::omnilivoBinary() << " not built";
  const std::string dir = writeRoomRun("omnilivo_vio_repeat", 2.5, 2);
  ASSERT_FALSE(dir.empty());
  const std::string common =
      "run " + quote(dir + "/seq.bag") + " --calib " + quote(dir + "/calib.yaml") + " -q ";
  ASSERT_EQ(runOmnilivo(common + "--config " + quote(dir + "/preset.yaml") + " --vision on -o " +
                            quote(dir + "/a"),
                        dir + "/a.log"),
            0)
      << readAll(dir + "/a.log");
  ASSERT_NE(readAll(dir + "/a/config.yaml").find("  enabled: true"), std::string::npos);
  ASSERT_EQ(
      runOmnilivo(common + "--config " + quote(dir + "/a/config.yaml") + " -o " + quote(dir + "/b"),
                  dir + "/b.log"),
      0)
      << readAll(dir + "/b.log");
  for (const char* file :
       {"config.yaml", "trajectory.tum", "covariance.csv", "map.pcd", "colored_map.pcd"}) {
    const std::string a = readAll(dir + "/a/" + file);
    EXPECT_FALSE(a.empty()) << file;
    EXPECT_TRUE(a == readAll(dir + "/b/" + file)) << file << " differs between the two runs";
  }
}

}  // namespace
}  // namespace omnilivo
