// groundtruth.tum is a valid TUM file for estimator/io (readTum): IMU-rate stamps from t0, unit
// quaternions; and the bag's IMU topic has one message per ground-truth pose.

#include <gtest/gtest.h>

#include "estimator/io/rosbag/bag_reader.h"
#include "estimator/io/tum.h"
#include "tests/sim/sequence/temp_dir.h"
#include "tests/sim/sequence/tiny_sequence.h"

namespace omnilivo {
namespace {

TEST(SequenceTum, GroundTruthReadsBackThroughReadTum) {
  const std::string dir = sequence_test::makeTempDir();
  const sequence_test::TinySequenceInfo info =
      sequence_test::writeTinySequence("turning", 1.0, dir);
  ASSERT_TRUE(info.error.empty()) << info.error;
  auto tum = readTum(dir + "/groundtruth.tum");
  ASSERT_TRUE(tum.ok()) << tum.error();
  ASSERT_EQ(static_cast<int64_t>(tum->size()), info.imu_samples);
  const int64_t dt_ns = static_cast<int64_t>(1e9 / info.imu_rate_hz);
  for (size_t k = 0; k < tum->size(); ++k) {
    ASSERT_EQ((*tum)[k].t_ns, info.t0_ns + static_cast<int64_t>(k) * dt_ns) << k;
  }
  auto reader = BagReader::open(dir + "/sequence.bag");
  ASSERT_TRUE(reader.ok()) << reader.error();
  uint64_t imu_messages = 0;
  for (const BagTopicInfo& t : reader->topics()) {
    if (t.topic == "/livox/imu") imu_messages = t.message_count;
  }
  EXPECT_EQ(static_cast<int64_t>(imu_messages), info.imu_samples);
}

}  // namespace
}  // namespace omnilivo
