// Rows of the bad-input table (ci/bad_input_table.md) that no other test pins down: a Livox
// CustomMsg whose point_num disagrees with its points array decodes the array (filters that drop
// points do not always update point_num), while an array count the bytes cannot hold is an
// error, never a huge allocation.

#include <cstdint>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "estimator/io/rosbag/message_decoders.h"

namespace omnilivo {
namespace {

class Bytes {
 public:
  template <typename T>
  Bytes& put(T v) {
    const size_t at = data.size();
    data.resize(at + sizeof(T));
    std::memcpy(data.data() + at, &v, sizeof(T));
    return *this;
  }
  std::vector<uint8_t> data;
};

/// A CustomMsg with `points` points in its array and `point_num` in its field.
std::vector<uint8_t> CustomMsg(uint32_t point_num, uint32_t points, uint32_t array_count) {
  Bytes b;
  b.put<uint32_t>(7).put<uint32_t>(1700000000).put<uint32_t>(5).put<uint32_t>(0);  // header
  b.put<uint64_t>(1700000000000000005ull).put<uint32_t>(point_num).put<uint8_t>(1);
  b.put<uint8_t>(0).put<uint8_t>(0).put<uint8_t>(0).put<uint32_t>(array_count);
  for (uint32_t i = 0; i < points; ++i) {
    b.put<uint32_t>(1000 * i).put<float>(1.f + i).put<float>(2.f).put<float>(3.f);
    b.put<uint8_t>(10).put<uint8_t>(0).put<uint8_t>(static_cast<uint8_t>(i));
  }
  return b.data;
}

TEST(BadInput, LivoxPointNumDisagreeingWithThePointsArrayDecodesTheArray) {
  for (const uint32_t point_num : {0u, 2u, 3u, 99u, 0xffffffffu}) {
    const auto bytes = CustomMsg(point_num, 3, 3);
    auto d = decodeLivoxCustomMessage(bytes.data(), bytes.size());
    ASSERT_TRUE(d.ok()) << d.error();
    ASSERT_EQ(d->scan.points.size(), 3u) << "point_num " << point_num;
    EXPECT_EQ(d->scan.points[2].t_offset_ns, 2000);
    EXPECT_EQ(d->scan.points[2].ring, 2);
  }
}

TEST(BadInput, LivoxArrayCountPastTheBytesIsAnError) {
  for (const uint32_t count : {4u, 1000u, 0xffffffffu}) {
    const auto bytes = CustomMsg(count, 3, count);
    auto d = decodeLivoxCustomMessage(bytes.data(), bytes.size());
    ASSERT_FALSE(d.ok());
    EXPECT_NE(d.error().find("livox_ros_driver/CustomMsg"), std::string::npos) << d.error();
    EXPECT_NE(d.error().find("truncated or corrupt"), std::string::npos) << d.error();
  }
}

}  // namespace
}  // namespace omnilivo
