// `omnilivo run` end to end: the synthetic room sequence is written to a ROS1 bag (Livox
// CustomMsg + sensor_msgs/Imu) with its calibration, the binary runs on it, and its outputs are
// checked (trajectory against the ground truth and against the in-process run, per-frame CSV,
// map files); bad arguments give a non-zero exit with a message naming the problem.

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "estimator/io/calibration_yaml.h"
#include "estimator/io/csv.h"
#include "estimator/io/tum.h"
#include "estimator/pipeline/estimator_config.h"
#include "tests/pipeline/sequence_bag.h"
#include "tests/pipeline/synthetic_lio.h"
#include "tests/support/omnilivo_cli.h"

namespace omnilivo {
namespace {

using testing_lio::SyntheticLio;

const std::string kRunBinary = test_cli::omnilivoBinary();
using test_cli::quote;
using test_cli::readAll;
using test_cli::runOmnilivo;

class RunCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string pattern = ::testing::TempDir() + "omnilivo_run_XXXXXX";
    dir_ = new std::string(mkdtemp(pattern.data()));
    testing_lio::SyntheticLioOptions o;
    o.range_noise_m = 0.005;
    o.gyro_noise_std = 2e-3;
    o.accel_noise_std = 2e-2;
    o.duration_s = 4.0;
    seq_ = new SyntheticLio(o);
    const Status bag =
        testing_lio::writeSequenceBag(seq_->stream(), seq_->rig(), *dir_ + "/seq.bag");
    ASSERT_TRUE(bag.ok()) << bag.error();
    const Status calib = writeRigCalib(seq_->rig(), *dir_ + "/calib.yaml");
    ASSERT_TRUE(calib.ok()) << calib.error();
    std::ofstream(*dir_ + "/preset.yaml") << "imu_init: {window_s: 0.5, min_samples: 50}\n";
  }
  static void TearDownTestSuite() {
    delete seq_;
    delete dir_;
  }
  void SetUp() override {
    if (!test_cli::omnilivoBuilt())
      GTEST_SKIP() << kRunBinary << " not built (cmake --build ... --target omnilivo)";
  }
  static std::string* dir_;
  static SyntheticLio* seq_;
};
std::string* RunCommand::dir_ = nullptr;
SyntheticLio* RunCommand::seq_ = nullptr;

// Every run writes the configuration it resolved (preset, then --vision) with every key; given
// back with --config (and no --vision) it repeats the run bit for bit.
TEST_F(RunCommand, ItsConfigYamlRepeatsTheRunBitForBit) {
  const std::string first = *dir_ + "/repeat1", second = *dir_ + "/repeat2";
  ASSERT_EQ(runOmnilivo("run " + quote(*dir_ + "/seq.bag") + " --calib " +
                            quote(*dir_ + "/calib.yaml") + " --config " +
                            quote(*dir_ + "/preset.yaml") + " --vision off -q -o " + quote(first),
                        *dir_ + "/repeat1.log"),
            0)
      << readAll(*dir_ + "/repeat1.log");
  const std::string config = readAll(first + "/config.yaml");
  ASSERT_NE(config.find("window_s: 0.5"), std::string::npos) << config;  // the preset's key
  ASSERT_NE(config.find("min_samples: 50"), std::string::npos) << config;
  ASSERT_EQ(
      runOmnilivo("run " + quote(*dir_ + "/seq.bag") + " --calib " + quote(*dir_ + "/calib.yaml") +
                      " --config " + quote(first + "/config.yaml") + " -q -o " + quote(second),
                  *dir_ + "/repeat2.log"),
      0)
      << readAll(*dir_ + "/repeat2.log");
  for (const char* file : {"config.yaml", "trajectory.tum", "covariance.csv", "map.pcd"}) {
    const std::string a = readAll(first + "/" + file);
    EXPECT_FALSE(a.empty()) << file;
    EXPECT_TRUE(a == readAll(second + "/" + file)) << file << " differs between the two runs";
  }
}

// The built-in preset runs vision; a calibration without cameras resolves it to LIO only, and
// config.yaml records that.
TEST_F(RunCommand, WithoutCamerasTheDefaultRunsLio) {
  const std::string out = *dir_ + "/no_cameras", log = *dir_ + "/no_cameras.log";
  ASSERT_TRUE(EstimatorConfig{}.vision.enabled);
  ASSERT_EQ(runOmnilivo("run " + quote(*dir_ + "/seq.bag") + " --calib " +
                            quote(*dir_ + "/calib.yaml") + " -q -o " + quote(out),
                        log),
            0)
      << readAll(log);
  EXPECT_NE(readAll(log).find("vision off"), std::string::npos) << readAll(log);
  const std::string config = readAll(out + "/config.yaml");
  const size_t vision = config.find("\nvision:\n");
  ASSERT_NE(vision, std::string::npos) << config;
  EXPECT_EQ(config.find("  enabled: false", vision), vision + 9) << config.substr(vision, 40);
}

TEST_F(RunCommand, WritesTrajectoryFrameLogAndMap) {
  const std::string out = *dir_ + "/out";
  const std::string log = *dir_ + "/run.log";
  const int code = runOmnilivo("run " + quote(*dir_ + "/seq.bag") + " --calib " +
                                   quote(*dir_ + "/calib.yaml") + " --config " +
                                   quote(*dir_ + "/preset.yaml") + " --vision off -o " + quote(out),
                               log);
  const std::string text = readAll(log);
  ASSERT_EQ(code, 0) << text;
  EXPECT_NE(text.find("summary"), std::string::npos) << text;
  EXPECT_NE(text.find("p95"), std::string::npos) << text;

  auto est = readTum(out + "/trajectory.tum");
  ASSERT_TRUE(est.ok()) << est.error();
  ASSERT_GE(est->size(), 30u);
  const StampedPose& last = est->back();
  EXPECT_LT((last.T_w_b.translation() - seq_->poseAt(last.t_ns).translation()).norm(), 0.05);

  // The same stream in-process gives the same trajectory (to the TUM text's precision).
  EstimatorConfig config;
  config.imu_init.window_s = 0.5;
  config.imu_init.min_samples = 50;
  const RunSummary in_process =
      runEstimator(testing_lio::sourceOf(seq_->stream()), seq_->rig(), config);
  ASSERT_EQ(in_process.trajectory.size(), est->size());
  for (size_t i = 0; i < est->size(); ++i) {
    EXPECT_EQ(in_process.trajectory[i].t_ns, (*est)[i].t_ns);
    EXPECT_LT((in_process.trajectory[i].T_w_b.translation() - (*est)[i].T_w_b.translation()).norm(),
              1e-9);
  }

  auto csv = readCsv(out + "/frames.csv");
  ASSERT_TRUE(csv.ok()) << csv.error();
  EXPECT_TRUE(csv->has("update_ms"));
  EXPECT_TRUE(csv->has("residual_mean_m"));
  auto outcomes = csv->strings("outcome");
  ASSERT_TRUE(outcomes.ok());
  size_t updated = 0;
  for (const std::string& o : *outcomes) updated += o == "updated";
  EXPECT_EQ(updated + 1, est->size());  // + the frame that initialised the map

  const std::string pcd = readAll(out + "/map.pcd");
  EXPECT_NE(pcd.find("FIELDS x y z intensity"), std::string::npos);
  EXPECT_NE(pcd.find("DATA binary"), std::string::npos);
  const std::string ply = readAll(out + "/map.ply");
  EXPECT_EQ(ply.rfind("ply", 0), 0u);
  EXPECT_NE(ply.find("binary_little_endian"), std::string::npos);
}

TEST_F(RunCommand, BadArgumentsFailWithAMessage) {
  const std::string log = *dir_ + "/bad.log";
  const std::string calib = " --calib " + quote(*dir_ + "/calib.yaml");
  const std::string out = " -o " + quote(*dir_ + "/bad_out");
  EXPECT_NE(runOmnilivo("run " + quote(*dir_ + "/missing.bag") + calib + out, log), 0);
  EXPECT_NE(readAll(log).find("missing.bag"), std::string::npos) << readAll(log);

  EXPECT_NE(runOmnilivo("run " + quote(*dir_ + "/seq.bag") + calib + out + " --vision on", log), 0);
  EXPECT_NE(readAll(log).find("vision"), std::string::npos) << readAll(log);

  std::ofstream(*dir_ + "/bad_preset.yaml") << "lidar: {max_iterations: 0}\n";
  EXPECT_NE(runOmnilivo("run " + quote(*dir_ + "/seq.bag") + calib + out + " --config " +
                            quote(*dir_ + "/bad_preset.yaml"),
                        log),
            0);
  EXPECT_NE(readAll(log).find("lidar.max_iterations"), std::string::npos) << readAll(log);
}

}  // namespace
}  // namespace omnilivo
