// The written bag, read back through BagReader with the options for the written calib.yaml,
// yields the in-process stream's measurements exactly (sensor_msgs/Image carries neither RGB
// nor the exposure time; those are compared through exposure.csv elsewhere), for both LiDAR
// formats. The calibration file reads back as the simulator's rig.

#include <algorithm>
#include <tuple>

#include <gtest/gtest.h>

#include "estimator/io/calibration_yaml.h"
#include "estimator/io/rosbag/bag_reader.h"
#include "sim/sequence/sequence_writer.h"
#include "tests/sim/sequence/sequence_test_support.h"

namespace omnilivo {
namespace {

using sequence_test::CompareOptions;
using sequence_test::loadScenario;
using sequence_test::rank;
using sequence_test::sameMeasurement;
using sequence_test::stampOf;
using sequence_test::tinyOptions;

/// rosbag orders records of equal time arbitrarily: compare in (stamp, sensor) order.
void canonicalOrder(std::vector<SensorMeasurement>* v) {
  std::stable_sort(v->begin(), v->end(), [](const auto& a, const auto& b) {
    return std::make_tuple(stampOf(a), rank(a)) < std::make_tuple(stampOf(b), rank(b));
  });
}

void checkRoundTrip(const std::string& scenario_name, const SequenceOptions& sim,
                    LidarBagFormat format, LidarType expected_type) {
  const Scenario scenario = loadScenario(scenario_name);
  const std::string dir = sequence_test::makeTempDir();
  SequenceWriterOptions out;
  out.lidar_format = format;
  auto summary = writeSequence(scenario, sim, out, dir);
  ASSERT_TRUE(summary.ok()) << summary.error();

  auto rig = loadRigCalib(dir + "/calib.yaml");
  ASSERT_TRUE(rig.ok()) << rig.error();
  EXPECT_EQ(rig->lidar.type, expected_type);
  auto expected = simulateSequence(scenario, sim);
  ASSERT_TRUE(expected.ok()) << expected.error();
  ASSERT_EQ(rig->cameras.size(), expected->rig.cameras.size());
  for (size_t i = 0; i < rig->cameras.size(); ++i) {
    EXPECT_EQ(rig->cameras[i].topic, expected->rig.cameras[i].topic);
    EXPECT_EQ(rig->cameras[i].fx, expected->rig.cameras[i].fx);
    EXPECT_TRUE(rig->cameras[i].T_b_c.isApprox(expected->rig.cameras[i].T_b_c, 1e-12));
    EXPECT_EQ(rig->cameras[i].vignetting_beta, expected->rig.cameras[i].vignetting_beta);
  }
  EXPECT_TRUE(rig->lidar.T_b_l.isApprox(expected->rig.lidar.T_b_l, 1e-12));

  auto reader = BagReader::open(dir + "/sequence.bag");
  ASSERT_TRUE(reader.ok()) << reader.error();
  BagReadStats stats;
  auto messages = reader->readAll(readOptionsForRig(*rig), &stats);
  ASSERT_TRUE(messages.ok()) << messages.error();
  EXPECT_EQ(stats.skipped_malformed(), 0u);
  std::vector<SensorMeasurement> got;
  for (BagMessage& m : *messages) got.push_back(std::move(m.measurement));
  std::vector<SensorMeasurement> want = expected->measurements;
  canonicalOrder(&got);
  canonicalOrder(&want);
  ASSERT_EQ(got.size(), want.size());
  CompareOptions cmp;
  cmp.rgb = false;
  cmp.exposure_us = false;
  for (size_t i = 0; i < want.size(); ++i) {
    std::string why;
    ASSERT_TRUE(sameMeasurement(want[i], got[i], &why, cmp)) << "measurement " << i << ": " << why;
  }
  int64_t total = 0;
  for (const auto& [topic, n] : summary->messages) total += n;
  EXPECT_EQ(total, static_cast<int64_t>(want.size()));
}

TEST(SequenceBag, LivoxCustomWithCamerasReadsBackExactly) {
  checkRoundTrip("turning", tinyOptions(0.5), LidarBagFormat::kLivoxCustom,
                 LidarType::kLivoxCustom);
}

TEST(SequenceBag, PointCloud2LioOnlyReadsBackExactly) {
  checkRoundTrip("corridor", tinyOptions(1.5, /*cameras=*/false), LidarBagFormat::kPointCloud2,
                 LidarType::kLivoxPointCloud2);
}

TEST(SequenceBag, SpinningLidarAsPointCloud2ReadsBackExactly) {
  Scenario s = loadScenario("corridor");
  SequenceOptions o = tinyOptions(1.0, /*cameras=*/false);
  // Spinning pattern through a scenario edit: written with the exact `offset_time` convention.
  const std::string dir = sequence_test::makeTempDir();
  s.lidar.pattern = LidarPattern::kSpinning;
  s.lidar.rings = 16;
  s.lidar.min_elevation_deg = -15;
  s.lidar.max_elevation_deg = 15;
  SequenceWriterOptions out;
  out.lidar_format = LidarBagFormat::kPointCloud2;
  auto summary = writeSequence(s, o, out, dir);
  ASSERT_TRUE(summary.ok()) << summary.error();
  EXPECT_EQ(summary->rig.lidar.type, LidarType::kGeneric);
  auto expected = simulateSequence(s, o);
  ASSERT_TRUE(expected.ok()) << expected.error();
  auto messages = sequence_test::readWrittenSequence(dir);
  ASSERT_TRUE(messages.ok()) << messages.error();
  std::vector<SensorMeasurement> got, want;
  for (BagMessage& m : *messages) {
    if (std::holds_alternative<LidarScan>(m.measurement)) got.push_back(m.measurement);
  }
  for (const SensorMeasurement& m : expected->measurements) {
    if (std::holds_alternative<LidarScan>(m)) want.push_back(m);
  }
  ASSERT_EQ(got.size(), want.size());
  ASSERT_FALSE(want.empty());
  for (size_t i = 0; i < want.size(); ++i) {
    std::string why;
    ASSERT_TRUE(sameMeasurement(want[i], got[i], &why)) << "scan " << i << ": " << why;
    EXPECT_GT(std::get<LidarScan>(want[i]).points.back().ring, 0);
  }
}

}  // namespace
}  // namespace omnilivo
