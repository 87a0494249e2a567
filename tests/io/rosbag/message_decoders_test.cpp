// Serialized message bytes -> structs (bounded wire reader), and the image codecs.
#include "estimator/io/rosbag/message_decoders.h"

#include <cstring>

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>
#include <ros/serialization.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud2.h>

#include "estimator/io/rosbag/image_codec.h"
#include "estimator/io/rosbag/livox_custom_msg.h"
#include "tests/io/rosbag/rosbag_test_util.h"

namespace omnilivo {
namespace {

using rosbag_test::makeFrame;
using rosbag_test::matEqual;

template <class Msg>
std::vector<uint8_t> serialize(const Msg& msg) {
  std::vector<uint8_t> buf(ros::serialization::serializationLength(msg));
  ros::serialization::OStream out(buf.data(), static_cast<uint32_t>(buf.size()));
  ros::serialization::serialize(out, msg);
  return buf;
}

sensor_msgs::Imu sampleImu() {
  sensor_msgs::Imu m;
  m.header.stamp = ros::Time(1700000000, 5);
  m.header.frame_id = "imu_link";
  m.angular_velocity.x = 0.1, m.angular_velocity.y = -0.2, m.angular_velocity.z = 0.3;
  m.linear_acceleration.x = 1, m.linear_acceleration.y = 2, m.linear_acceleration.z = 9.8;
  m.angular_velocity_covariance[4] = 7;  // must be skipped, not read as data
  return m;
}

sensor_msgs::PointCloud2 sampleCloud() {
  auto enc = encodePointCloud2(rosbag_test::makeScan(1700000000000000000LL, 5, 3),
                               PointTimeConvention::kOusterT);
  sensor_msgs::PointCloud2 m;
  m.header.stamp = ros::Time(1700000000, 0);
  m.height = enc->layout.height, m.width = enc->layout.width;
  for (const auto& f : enc->layout.fields) {
    sensor_msgs::PointField pf;
    pf.name = f.name, pf.offset = f.offset, pf.datatype = f.datatype, pf.count = f.count;
    m.fields.push_back(pf);
  }
  m.point_step = enc->layout.point_step, m.row_step = enc->layout.row_step;
  m.data = enc->data;
  m.is_dense = true;
  return m;
}

TEST(MessageDecoders, KnowsTypesByNameAndMd5) {
  EXPECT_EQ(decodableKind("sensor_msgs/Imu", ros::message_traits::md5sum<sensor_msgs::Imu>()),
            BagMessageKind::kImu);
  EXPECT_EQ(decodableKind("sensor_msgs/PointCloud2",
                          ros::message_traits::md5sum<sensor_msgs::PointCloud2>()),
            BagMessageKind::kPointCloud2);
  EXPECT_EQ(decodableKind("livox_ros_driver2/CustomMsg", "e4d6829bdfe657cb6c21a746c86b21a6"),
            BagMessageKind::kLivoxCustom);
  std::string why;
  EXPECT_FALSE(decodableKind("sensor_msgs/Imu", "0123", &why));
  EXPECT_NE(why.find("md5sum 0123"), std::string::npos) << why;
  EXPECT_FALSE(decodableKind("tf2_msgs/TFMessage", "94810edda583a504dfda3829e70d7eec", &why));
  EXPECT_NE(why.find("tf2_msgs/TFMessage"), std::string::npos) << why;
}

TEST(MessageDecoders, ImuDecodesAndEveryTruncationIsAnError) {
  const auto bytes = serialize(sampleImu());
  auto imu = decodeImuMessage(bytes.data(), bytes.size());
  ASSERT_TRUE(imu.ok()) << imu.error();
  EXPECT_EQ(imu->t_ns, 1700000000LL * 1000000000LL + 5);
  EXPECT_EQ(imu->gyro_b, Eigen::Vector3d(0.1, -0.2, 0.3));
  EXPECT_EQ(imu->accel_b, Eigen::Vector3d(1, 2, 9.8));
  for (size_t n = 0; n < bytes.size(); ++n) {
    EXPECT_FALSE(decodeImuMessage(bytes.data(), n).ok()) << "prefix of " << n << " bytes";
  }
  auto nan_imu = sampleImu();
  nan_imu.angular_velocity.y = std::nan("");
  const auto nan_bytes = serialize(nan_imu);
  EXPECT_FALSE(decodeImuMessage(nan_bytes.data(), nan_bytes.size()).ok());
}

TEST(MessageDecoders, PointCloud2TruncationsAndHugeCountsAreErrors) {
  const auto bytes = serialize(sampleCloud());
  auto cloud = decodePointCloud2Message(bytes.data(), bytes.size());
  ASSERT_TRUE(cloud.ok()) << cloud.error();
  EXPECT_EQ(cloud->scan.points.size(), 5u);
  for (size_t n = 0; n < bytes.size(); ++n) {
    ASSERT_FALSE(decodePointCloud2Message(bytes.data(), n).ok()) << "prefix of " << n;
  }
  // The fields count sits after header (4 + 8 + 4 + frame_id) + height + width.
  auto corrupt = bytes;
  const size_t count_at = 4 + 8 + 4 + 0 + 4 + 4;
  const uint32_t huge = 0xFFFFFFF0u;
  std::memcpy(corrupt.data() + count_at, &huge, 4);
  auto bad = decodePointCloud2Message(corrupt.data(), corrupt.size());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("array"), std::string::npos) << bad.error();
}

RC_GTEST_PROP(MessageDecoders, CorruptedCloudBytesNeverCrash, ()) {
  static const auto bytes = serialize(sampleCloud());
  auto corrupt = bytes;
  const int flips = *rc::gen::inRange(1, 8);
  for (int i = 0; i < flips; ++i) {
    const size_t at = *rc::gen::inRange<size_t>(0, corrupt.size());
    corrupt[at] = *rc::gen::arbitrary<uint8_t>();
  }
  const size_t len = *rc::gen::inRange<size_t>(0, corrupt.size() + 1);
  auto d = decodePointCloud2Message(corrupt.data(), len);  // must return, ok or not
  if (d.ok()) RC_ASSERT(d->scan.points.size() <= corrupt.size());
}

TEST(MessageDecoders, LivoxCustomMsgSerializerAndDecoderAgree) {
  livox_ros_driver::CustomMsg m;
  m.header.stamp = ros::Time(1700000000, 42);
  m.timebase = 1700000000000000042ULL;
  m.lidar_id = 3;
  for (int i = 0; i < 4; ++i) {
    livox_ros_driver::CustomPoint p;
    p.offset_time = 1000u * i, p.x = 1.f * i, p.y = -2.f, p.z = 0.5f, p.reflectivity = 10 + i;
    p.tag = 16, p.line = i % 4;
    m.points.push_back(p);
  }
  m.point_num = 4;
  const auto bytes = serialize(m);
  EXPECT_EQ(bytes.size(), ros::serialization::serializationLength(m));
  EXPECT_EQ(bytes.size(), 4u + 8 + 4 + 8 + 4 + 1 + 3 + 4 + 4 * 19);
  auto d = decodeLivoxCustomMessage(bytes.data(), bytes.size());
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_EQ(d->scan.t_ns, 1700000000000000042LL);
  EXPECT_EQ(d->lidar_id, 3);
  ASSERT_EQ(d->scan.points.size(), 4u);
  EXPECT_EQ(d->scan.points[3].t_offset_ns, 3000);
  EXPECT_EQ(d->scan.points[3].p_l, Eigen::Vector3f(3.f, -2.f, 0.5f));
  EXPECT_EQ(d->scan.points[3].intensity, 13.f);
  EXPECT_EQ(d->scan.points[3].ring, 3);

  // ROS-side deserializer (for other users of livox_custom_msg.h) reads it back too.
  livox_ros_driver::CustomMsg back;
  auto copy = bytes;
  ros::serialization::IStream in(copy.data(), static_cast<uint32_t>(copy.size()));
  ros::serialization::deserialize(in, back);
  EXPECT_EQ(back.points.size(), 4u);
  EXPECT_EQ(back.points[2].offset_time, 2000u);

  for (size_t n = 0; n < bytes.size(); ++n) {
    ASSERT_FALSE(decodeLivoxCustomMessage(bytes.data(), n).ok()) << "prefix of " << n;
  }
  // A corrupt point count: an error from both readers, no allocation of 2^32 points.
  auto corrupt = bytes;
  const uint32_t huge = 0xFFFFFFFFu;
  std::memcpy(corrupt.data() + 4 + 8 + 4 + 8 + 4 + 1 + 3, &huge, 4);
  EXPECT_FALSE(decodeLivoxCustomMessage(corrupt.data(), corrupt.size()).ok());
  ros::serialization::IStream in2(corrupt.data(), static_cast<uint32_t>(corrupt.size()));
  EXPECT_THROW(ros::serialization::deserialize(in2, back),
               ros::serialization::StreamOverrunException);
}

TEST(MessageDecoders, ImageMessageChecksItsSizes) {
  sensor_msgs::Image m;
  m.header.stamp = ros::Time(10, 0);
  m.height = 2, m.width = 3, m.encoding = "mono8", m.step = 3;
  m.data = {1, 2, 3, 4, 5, 6};
  auto bytes = serialize(m);
  auto f = decodeImageMessage(bytes.data(), bytes.size(), 4);
  ASSERT_TRUE(f.ok()) << f.error();
  EXPECT_EQ(f->cam_id, 4);
  EXPECT_EQ(f->t_ns, 10000000000LL);
  EXPECT_EQ(f->gray.at<uint8_t>(1, 2), 6);
  EXPECT_TRUE(f->rgb.empty());

  m.step = 2;  // < width
  bytes = serialize(m);
  EXPECT_FALSE(decodeImageMessage(bytes.data(), bytes.size(), 0).ok());
  m.step = 3, m.data.pop_back();
  bytes = serialize(m);
  EXPECT_FALSE(decodeImageMessage(bytes.data(), bytes.size(), 0).ok());
  m.data.push_back(6), m.encoding = "yuv422";
  bytes = serialize(m);
  auto bad = decodeImageMessage(bytes.data(), bytes.size(), 0);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("yuv422"), std::string::npos) << bad.error();
}

TEST(ImageCodec, RawEncodingsDecodeToGrayAndRgb) {
  const auto frame = makeFrame(0, 1, 8, 5, true);
  auto rgb = encodeRawImage(frame, RawImageEncoding::kRgb8);
  ASSERT_TRUE(rgb.ok()) << rgb.error();
  auto d = decodeRawImage("rgb8", rgb->width, rgb->height, rgb->step, false, rgb->data.data(),
                          rgb->data.size());
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_TRUE(matEqual(d->rgb, frame.rgb));
  EXPECT_TRUE(matEqual(d->gray, frame.gray));

  // bgr8: the same bytes read as BGR give the channels swapped.
  auto bgr = decodeRawImage("bgr8", rgb->width, rgb->height, rgb->step, false, rgb->data.data(),
                            rgb->data.size());
  ASSERT_TRUE(bgr.ok());
  EXPECT_EQ(bgr->rgb.at<cv::Vec3b>(2, 3)[0], frame.rgb.at<cv::Vec3b>(2, 3)[2]);

  // mono16, both byte orders: 8-bit = value / 256.
  const uint16_t px[2] = {0x1234, 0xFF00};
  uint8_t le[4], be[4];
  std::memcpy(le, px, 4);
  for (int i = 0; i < 2; ++i) be[2 * i] = le[2 * i + 1], be[2 * i + 1] = le[2 * i];
  auto m16 = decodeRawImage("mono16", 2, 1, 4, false, le, 4);
  auto m16be = decodeRawImage("mono16", 2, 1, 4, true, be, 4);
  ASSERT_TRUE(m16.ok() && m16be.ok());
  EXPECT_EQ(m16->gray.at<uint8_t>(0, 0), 0x12);
  EXPECT_EQ(m16->gray.at<uint8_t>(0, 1), 0xFF);
  EXPECT_TRUE(matEqual(m16->gray, m16be->gray));

  EXPECT_FALSE(decodeRawImage("mono8", 0, 1, 0, false, nullptr, 0).ok());
  EXPECT_FALSE(encodeRawImage(makeFrame(0, 1, 4, 4, false), RawImageEncoding::kRgb8).ok());
}

TEST(ImageCodec, CompressedPngIsExactJpegIsClose) {
  for (bool color : {false, true}) {
    const auto frame = makeFrame(1, 1, 32, 24, color);
    auto png = encodeCompressedImage(frame, CompressedImageFormat::kPng);
    ASSERT_TRUE(png.ok()) << png.error();
    auto d = decodeCompressedImage(png->data.data(), png->data.size());
    ASSERT_TRUE(d.ok()) << d.error();
    EXPECT_TRUE(matEqual(d->gray, frame.gray));
    EXPECT_TRUE(matEqual(d->rgb, frame.rgb));

    auto jpg = encodeCompressedImage(frame, CompressedImageFormat::kJpeg, 95);
    ASSERT_TRUE(jpg.ok()) << jpg.error();
    EXPECT_EQ(jpg->data[0], 0xFF);
    EXPECT_EQ(jpg->data[1], 0xD8);
    auto j = decodeCompressedImage(jpg->data.data(), jpg->data.size());
    ASSERT_TRUE(j.ok()) << j.error();
    EXPECT_LT(cv::norm(j->gray, frame.gray, cv::NORM_L1) / frame.gray.total(), 3.0);
    EXPECT_EQ(j->rgb.empty(), !color);
  }
  const uint8_t garbage[16] = {1, 2, 3};
  EXPECT_FALSE(decodeCompressedImage(garbage, sizeof(garbage)).ok());
  EXPECT_FALSE(decodeCompressedImage(garbage, 0).ok());
}

}  // namespace
}  // namespace omnilivo
