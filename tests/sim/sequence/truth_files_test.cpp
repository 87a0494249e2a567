// groundtruth.tum and groundtruth_state.csv: one row per IMU sample, at the IMU stamps, equal
// to the trajectory (pose, velocity, angular rate) and to the biases the IMU samples carry;
// exposure.csv: one row per image. (groundtruth.tum is parsed here by hand: estimator/io/tum.h
// cannot be included next to sim/motion/trajectory.h, see tum_readback_test.cpp for readTum.)

#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "estimator/io/csv.h"
#include "sim/sequence/sequence_writer.h"
#include "tests/sim/sequence/sequence_test_support.h"

namespace omnilivo {
namespace {

using sequence_test::loadScenario;
using sequence_test::tinyOptions;

struct TumRow {
  double t, x, y, z, qx, qy, qz, qw;
};

std::vector<TumRow> readTumRows(const std::string& path) {
  std::ifstream in(path);
  std::vector<TumRow> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    TumRow r;
    ls >> r.t >> r.x >> r.y >> r.z >> r.qx >> r.qy >> r.qz >> r.qw;
    EXPECT_TRUE(static_cast<bool>(ls)) << line;
    rows.push_back(r);
  }
  return rows;
}

TEST(SequenceTruthFiles, RowsAtImuRateMatchTrajectoryAndBiases) {
  const Scenario scenario = loadScenario("handheld");
  const SequenceOptions sim = tinyOptions(2.0, /*cameras=*/false);
  const std::string dir = sequence_test::makeTempDir();
  auto summary = writeSequence(scenario, sim, SequenceWriterOptions{}, dir);
  ASSERT_TRUE(summary.ok()) << summary.error();
  auto seq = simulateSequence(scenario, sim);
  ASSERT_TRUE(seq.ok()) << seq.error();
  auto resolved = resolveScenario(scenario, sim);
  ASSERT_TRUE(resolved.ok());
  auto trajectory = buildTrajectory(*resolved);
  ASSERT_TRUE(trajectory.ok()) << trajectory.error();

  std::vector<const ImuSample*> imu;
  for (const SensorMeasurement& m : seq->measurements) {
    if (const auto* s = std::get_if<ImuSample>(&m)) imu.push_back(s);
  }
  const size_t n = 401;  // 2 s at 200 Hz, both ends included
  ASSERT_EQ(imu.size(), n);

  const std::vector<TumRow> tum = readTumRows(dir + "/groundtruth.tum");
  ASSERT_EQ(tum.size(), n);
  auto csv = readCsv(dir + "/groundtruth_state.csv");
  ASSERT_TRUE(csv.ok()) << csv.error();
  ASSERT_EQ(csv->rows(), n);
  auto col = [&](const char* name) {
    auto v = csv->doubles(name);
    EXPECT_TRUE(v.ok()) << v.error();
    return v.ok() ? *v : std::vector<double>(n, 0.0);
  };
  auto t_ns = csv->int64s("t_ns");
  ASSERT_TRUE(t_ns.ok());
  const auto px = col("px"), py = col("py"), pz = col("pz"), qw = col("qw"), qz = col("qz");
  const auto vx = col("vx"), vy = col("vy"), vz = col("vz"), wz = col("wz");
  const auto bgx = col("bgx"), baz = col("baz");

  for (size_t k = 0; k < n; ++k) {
    const int64_t stamp = sim.t0_ns + static_cast<int64_t>(k) * 5'000'000;
    ASSERT_EQ((*t_ns)[k], stamp) << k;
    ASSERT_EQ(imu[k]->t_ns, stamp) << k;
    EXPECT_NEAR(tum[k].t, stamp * 1e-9, 1e-9);
    const PoseDerivatives truth = trajectory->State(static_cast<double>(k) * 0.005);
    const Eigen::Quaterniond q_truth(truth.R_w_b);
    const Eigen::Quaterniond q_tum(tum[k].qw, tum[k].qx, tum[k].qy, tum[k].qz);
    EXPECT_LT((Eigen::Vector3d(tum[k].x, tum[k].y, tum[k].z) - truth.p_w).norm(), 1e-12) << k;
    EXPECT_GT(std::abs(q_tum.dot(q_truth)), 1 - 1e-12) << k;
    EXPECT_LT((Eigen::Vector3d(px[k], py[k], pz[k]) - truth.p_w).norm(), 1e-12);
    EXPECT_NEAR(qw[k], tum[k].qw, 1e-15);
    EXPECT_NEAR(qz[k], tum[k].qz, 1e-15);
    EXPECT_LT((Eigen::Vector3d(vx[k], vy[k], vz[k]) - truth.v_w).norm(), 1e-12);
    EXPECT_NEAR(wz[k], truth.omega_b.z(), 1e-12);
    // The truth's biases are the ones in the sample: the noise-free part of gyro is omega + bg.
    EXPECT_EQ(bgx[k], seq->imu_truth[k].gyro_bias.x());
    EXPECT_EQ(baz[k], seq->imu_truth[k].accel_bias.z());
  }
  // Bias random walk is on: the biases move away from their initial values.
  EXPECT_NE(bgx.front(), bgx.back());
  EXPECT_EQ(bgx.front(), resolved->imu.initial_gyro_bias.x());

  auto exposure = readCsv(dir + "/exposure.csv");
  ASSERT_TRUE(exposure.ok()) << exposure.error();
  EXPECT_EQ(exposure->rows(), 0u);  // no cameras
  EXPECT_EQ(summary->imu_samples, static_cast<int64_t>(n));
  EXPECT_EQ(summary->files.size(), 6u);
}

}  // namespace
}  // namespace omnilivo
