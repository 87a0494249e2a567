// `omnilivo run --vision on` end to end: the synthetic 3-camera room (synthetic_livo.h) written
// to a ROS1 bag (Livox CustomMsg, sensor_msgs/Imu, one sensor_msgs/Image topic per camera) with
// its calibration; the binary runs with vision on and writes the colored map.

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "estimator/io/calibration_yaml.h"
#include "estimator/io/csv.h"
#include "estimator/io/rosbag/bag_writer.h"
#include "synthetic_livo.h"

namespace omnilivo {
namespace {

const std::string kVioBinary = std::string(OMNILIVO_BINARY_DIR) + "/bin/omnilivo";

std::string Q(const std::string& s) { return "'" + s + "'"; }

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(VioRunCommand, VisionOnWritesTheColoredMap) {
  if (!std::ifstream(kVioBinary).good()) GTEST_SKIP() << kVioBinary << " not built";
  std::string pattern = ::testing::TempDir() + "omnilivo_vio_run_XXXXXX";
  const std::string dir = mkdtemp(pattern.data());
  testing_lio::SyntheticLivoOptions o;
  o.lio.duration_s = 3.0;
  o.lio.range_noise_m = 0.005;
  o.num_cameras = 3;
  const testing_lio::SyntheticLivo seq(o);
  {
    auto bag = BagWriter::Open(dir + "/seq.bag");
    ASSERT_TRUE(bag.ok()) << bag.error();
    for (const SensorMeasurement& m : seq.stream()) {
      Status s;
      if (const auto* imu = std::get_if<ImuSample>(&m)) s = bag->WriteImu("/livox/imu", *imu);
      if (const auto* scan = std::get_if<LidarScan>(&m)) {
        s = bag->WriteLivoxCustom("/livox/lidar", *scan);
      }
      if (const auto* img = std::get_if<CameraFrame>(&m)) {
        s = bag->WriteImage(seq.rig().cameras[static_cast<size_t>(img->cam_id)].topic, *img,
                            RawImageEncoding::kRgb8);
      }
      ASSERT_TRUE(s.ok()) << s.error();
    }
    ASSERT_TRUE(bag->Close().ok());
  }
  ASSERT_TRUE(WriteRigCalib(seq.rig(), dir + "/calib.yaml").ok());
  std::ofstream(dir + "/preset.yaml")
      << "imu_init: {window_s: 0.5, min_samples: 50}\nvision: {grid_cell_px: 20}\n";
  const std::string out = dir + "/out", log = dir + "/run.log";
  const std::string cmd = Q(kVioBinary) + " run " + Q(dir + "/seq.bag") + " --calib " +
                          Q(dir + "/calib.yaml") + " --config " + Q(dir + "/preset.yaml") +
                          " --vision on -q -o " + Q(out) + " > " + Q(log) + " 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0) << Slurp(log);
  EXPECT_NE(Slurp(log).find("vision on"), std::string::npos) << Slurp(log);
  const std::string pcd = Slurp(out + "/colored_map.pcd");
  EXPECT_NE(pcd.find("rgb"), std::string::npos);
  EXPECT_EQ(pcd.find("POINTS 0\n"), std::string::npos) << "empty colored map";
  EXPECT_EQ(Slurp(out + "/colored_map.ply").rfind("ply", 0), 0u);
  auto csv = ReadCsv(out + "/frames.csv");
  ASSERT_TRUE(csv.ok()) << csv.error();
  auto tau = csv->Strings("tau_per_cam");
  ASSERT_TRUE(tau.ok()) << tau.error();
  EXPECT_EQ(tau->back().substr(0, 2), "1;");  // three cameras, the gauge first
  auto points = csv->Doubles("vis_points");
  ASSERT_TRUE(points.ok());
  double total = 0;
  for (double p : *points) total += p;
  EXPECT_GT(total, 100.0);
}

}  // namespace
}  // namespace omnilivo
