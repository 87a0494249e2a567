// Same scenario + seed twice: bit-identical measurements and truth; another seed differs. Also
// the stream's order (stamps non-decreasing, IMU < LiDAR < cameras at equal stamps) and counts.

#include <gtest/gtest.h>

#include "sim/sequence/sequence_simulator.h"
#include "tests/sim/sequence/sequence_test_support.h"

namespace omnilivo {
namespace {

using sequence_test::loadScenario;
using sequence_test::rank;
using sequence_test::sameMeasurement;
using sequence_test::stampOf;
using sequence_test::tinyOptions;

TEST(SequenceDeterminism, SameSeedIsBitIdenticalOtherSeedDiffers) {
  const Scenario scenario = loadScenario("illumination");  // lights, schedule and AE all active
  const SequenceOptions options = tinyOptions(0.5);
  auto a = simulateSequence(scenario, options);
  auto b = simulateSequence(scenario, options);
  ASSERT_TRUE(a.ok()) << a.error();
  ASSERT_TRUE(b.ok()) << b.error();
  ASSERT_EQ(a->measurements.size(), b->measurements.size());
  for (size_t i = 0; i < a->measurements.size(); ++i) {
    std::string why;
    ASSERT_TRUE(sameMeasurement(a->measurements[i], b->measurements[i], &why))
        << "measurement " << i << ": " << why;
  }
  ASSERT_EQ(a->imu_truth.size(), b->imu_truth.size());
  for (size_t i = 0; i < a->imu_truth.size(); ++i) {
    const ImuTruth &x = a->imu_truth[i], &y = b->imu_truth[i];
    ASSERT_TRUE(x.t_ns == y.t_ns && x.T_w_b.matrix() == y.T_w_b.matrix() && x.v_w == y.v_w &&
                x.omega_b == y.omega_b && x.gyro_bias == y.gyro_bias &&
                x.accel_bias == y.accel_bias)
        << "imu truth " << i;
  }
  ASSERT_EQ(a->camera_truth.size(), b->camera_truth.size());
  for (size_t i = 0; i < a->camera_truth.size(); ++i) {
    const CameraTruth &x = a->camera_truth[i], &y = b->camera_truth[i];
    ASSERT_TRUE(x.exposure_us == y.exposure_us && x.mean_intensity == y.mean_intensity &&
                x.light_factors == y.light_factors)
        << "camera truth " << i;
  }

  SequenceOptions other = options;
  other.seed = scenario.seed + 1;
  auto c = simulateSequence(scenario, other);
  ASSERT_TRUE(c.ok()) << c.error();
  size_t imu_diff = 0, scan_diff = 0, image_diff = 0;
  const size_t n = std::min(a->measurements.size(), c->measurements.size());
  for (size_t i = 0; i < n; ++i) {
    std::string why;
    if (sameMeasurement(a->measurements[i], c->measurements[i], &why)) continue;
    const int r = rank(a->measurements[i]);
    (r == 0 ? imu_diff : r == 1 ? scan_diff : image_diff)++;
  }
  EXPECT_GT(imu_diff, 0u);
  EXPECT_GT(scan_diff, 0u);
  EXPECT_GT(image_diff, 0u);
}

TEST(SequenceDeterminism, StreamIsInStampOrderWithExpectedCounts) {
  const Scenario scenario = loadScenario("turning");
  auto seq = simulateSequence(scenario, tinyOptions(1.0));
  ASSERT_TRUE(seq.ok()) << seq.error();
  const SequenceOptions o = tinyOptions(1.0);
  // 1 s: IMU at 200 Hz (0..1 s inclusive), 10 whole scans, 11 triggers x 3 cameras.
  int imu = 0, scans = 0, images = 0;
  for (size_t i = 0; i < seq->measurements.size(); ++i) {
    const SensorMeasurement& m = seq->measurements[i];
    imu += std::holds_alternative<ImuSample>(m);
    scans += std::holds_alternative<LidarScan>(m);
    images += std::holds_alternative<CameraFrame>(m);
    if (i == 0) continue;
    const SensorMeasurement& prev = seq->measurements[i - 1];
    ASSERT_LE(stampOf(prev), stampOf(m)) << i;
    if (stampOf(prev) == stampOf(m)) {
      ASSERT_LT(rank(prev), rank(m)) << i;
    }
  }
  EXPECT_EQ(imu, 201);
  EXPECT_EQ(scans, 10);
  EXPECT_EQ(images, 33);
  EXPECT_EQ(stampOf(seq->measurements.front()), o.t0_ns);
  EXPECT_EQ(seq->imu_truth.size(), 201u);
  EXPECT_EQ(seq->camera_truth.size(), 33u);
  EXPECT_EQ(seq->rig.cameras.size(), 3u);
  EXPECT_EQ(seq->rig.cameras[0].width, 160);
  EXPECT_EQ(seq->rig.cameras[0].height, 120);
  const auto& frame = std::get<CameraFrame>(seq->measurements.back());
  EXPECT_EQ(frame.gray.cols, 160);
  EXPECT_EQ(frame.rgb.type(), CV_8UC3);
  ASSERT_TRUE(frame.exposure_us.has_value());
}

TEST(SequenceDeterminism, NoCamerasSkipsRenderingAndRigHasNoCameras) {
  const Scenario scenario = loadScenario("turning");
  auto seq = simulateSequence(scenario, tinyOptions(1.0, /*cameras=*/false));
  ASSERT_TRUE(seq.ok()) << seq.error();
  EXPECT_TRUE(seq->rig.cameras.empty());
  EXPECT_EQ(seq->stats.images, 0);
  EXPECT_EQ(seq->stats.render_seconds, 0.0);
  for (const SensorMeasurement& m : seq->measurements) {
    ASSERT_FALSE(std::holds_alternative<CameraFrame>(m));
  }
  EXPECT_EQ(seq->stats.scans, 10);
}

}  // namespace
}  // namespace omnilivo
