// PointCloud2 <-> LidarScan: driver conventions, malformed layouts, and a round-trip property.
#include "estimator/io/rosbag/point_cloud2_codec.h"

#include <cmath>
#include <cstring>

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

namespace omnilivo {
namespace {

constexpr int64_t kStamp = 1700000000LL * 1000000000LL + 123456789;

PointFieldDesc fieldDesc(const char* name, uint32_t offset, PointFieldType type) {
  return {name, offset, static_cast<uint8_t>(type), 1};
}

/// A 16-byte x,y,z,intensity float32 cloud with `t` uint32 at 12 (intensity omitted) of n points.
struct HandCloud {
  PointCloud2Layout layout;
  std::vector<uint8_t> data;
};

HandCloud ousterLike(int n) {
  HandCloud c;
  c.layout.fields = {
      fieldDesc("x", 0, PointFieldType::kFloat32), fieldDesc("y", 4, PointFieldType::kFloat32),
      fieldDesc("z", 8, PointFieldType::kFloat32), fieldDesc("t", 12, PointFieldType::kUint32)};
  c.layout.width = n;
  c.layout.point_step = 16;
  c.layout.row_step = 16 * n;
  c.data.resize(16 * n);
  for (int i = 0; i < n; ++i) {
    const float xyz[3] = {1.f + i, 2.f, 3.f};
    const uint32_t t = 1000u * i;
    std::memcpy(c.data.data() + 16 * i, xyz, 12);
    std::memcpy(c.data.data() + 16 * i + 12, &t, 4);
  }
  return c;
}

Result<DecodedPointCloud2> decode(const HandCloud& c, int64_t stamp = kStamp) {
  return decodePointCloud2(c.layout, c.data.data(), c.data.size(), stamp);
}

TEST(PointCloud2Codec, DetectsEachDriversTimeField) {
  using T = PointFieldType;
  EXPECT_EQ(detectTimeConvention({fieldDesc("x", 0, T::kFloat32), fieldDesc("t", 20, T::kUint32)}),
            PointTimeConvention::kOusterT);
  EXPECT_EQ(detectTimeConvention({fieldDesc("time", 24, T::kFloat32)}),
            PointTimeConvention::kVelodyneTime);
  EXPECT_EQ(detectTimeConvention({fieldDesc("offset_time", 16, T::kUint32)}),
            PointTimeConvention::kOffsetTimeNs);
  EXPECT_EQ(detectTimeConvention(
                {fieldDesc("tag", 16, T::kUint8), fieldDesc("timestamp", 18, T::kFloat64)}),
            PointTimeConvention::kLivoxTimestampNs);
  EXPECT_EQ(detectTimeConvention(
                {fieldDesc("ring", 32, T::kUint16), fieldDesc("timestamp", 24, T::kFloat64)}),
            PointTimeConvention::kHesaiTimestampS);
  EXPECT_EQ(detectTimeConvention({fieldDesc("x", 0, T::kFloat32)}), PointTimeConvention::kNone);
  // A name with another datatype is not that convention.
  EXPECT_EQ(detectTimeConvention({fieldDesc("t", 12, T::kFloat32)}), PointTimeConvention::kNone);
}

TEST(PointCloud2Codec, LidarTypeMapsToAConvention) {
  EXPECT_EQ(pointCloud2ConventionFor(LidarType::kLivoxPointCloud2),
            PointTimeConvention::kLivoxTimestampNs);
  EXPECT_EQ(pointCloud2ConventionFor(LidarType::kOuster), PointTimeConvention::kOusterT);
  EXPECT_EQ(pointCloud2ConventionFor(LidarType::kVelodyne), PointTimeConvention::kVelodyneTime);
  EXPECT_EQ(pointCloud2ConventionFor(LidarType::kHesai), PointTimeConvention::kHesaiTimestampS);
  EXPECT_EQ(pointCloud2ConventionFor(LidarType::kGeneric), PointTimeConvention::kOffsetTimeNs);
}

TEST(PointCloud2Codec, DecodesAHandBuiltCloud) {
  const auto c = ousterLike(3);
  auto d = decode(c);
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_EQ(d->convention, PointTimeConvention::kOusterT);
  ASSERT_EQ(d->scan.points.size(), 3u);
  EXPECT_EQ(d->scan.t_ns, kStamp);
  EXPECT_EQ(d->scan.points[2].p_l, Eigen::Vector3f(3.f, 2.f, 3.f));
  EXPECT_EQ(d->scan.points[2].t_offset_ns, 2000);
  EXPECT_EQ(d->scan.points[2].intensity, 0.f);  // no intensity field
}

TEST(PointCloud2Codec, FieldPastPointStepIsAnError) {
  auto c = ousterLike(2);
  c.layout.fields[3].offset = 13;  // uint32 at 13..17 > point_step 16
  auto d = decode(c);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().find("'t'"), std::string::npos) << d.error();
  EXPECT_NE(d.error().find("point_step 16"), std::string::npos) << d.error();

  c = ousterLike(2);
  c.layout.fields[0].offset = 0xFFFFFFFFu;  // no overflow in offset + size
  EXPECT_FALSE(decode(c).ok());
}

TEST(PointCloud2Codec, InconsistentStepsAndSizesAreErrors) {
  auto c = ousterLike(4);
  c.layout.row_step = 48;  // < width * point_step
  auto d = decode(c);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().find("row_step 48"), std::string::npos) << d.error();

  c = ousterLike(4);
  c.data.pop_back();  // data shorter than row_step * height
  EXPECT_FALSE(decode(c).ok());

  c = ousterLike(4);
  c.layout.height = 2;  // claims 8 points in the bytes of 4
  EXPECT_FALSE(decode(c).ok());

  c = ousterLike(4);
  c.layout.point_step = 0, c.layout.row_step = 0;
  c.data.clear();
  EXPECT_FALSE(decode(c).ok());

  c = ousterLike(2);
  c.layout.width = 0x80000000u, c.layout.height = 4;  // width * height * step overflows 32 bits
  EXPECT_FALSE(decode(c).ok());
}

TEST(PointCloud2Codec, BadFieldsAreErrors) {
  auto c = ousterLike(1);
  c.layout.fields.erase(c.layout.fields.begin() + 1);  // no y
  EXPECT_FALSE(decode(c).ok());

  c = ousterLike(1);
  c.layout.fields[0].datatype = 9;
  EXPECT_FALSE(decode(c).ok());

  c = ousterLike(1);
  c.layout.fields[0].count = 0;
  EXPECT_FALSE(decode(c).ok());

  c = ousterLike(1);
  c.layout.fields[3].datatype = static_cast<uint8_t>(PointFieldType::kInt8);  // `t` as INT8
  auto d = decode(c);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().find("unsupported datatype"), std::string::npos) << d.error();
}

TEST(PointCloud2Codec, BigEndianOrganisedCloudWithRowPadding) {
  // 2 rows x 2 points, point_step 12 (x,y,z float32), row_step 28 (4 bytes of row padding).
  PointCloud2Layout layout;
  layout.fields = {fieldDesc("x", 0, PointFieldType::kFloat32),
                   fieldDesc("y", 4, PointFieldType::kFloat32),
                   fieldDesc("z", 8, PointFieldType::kFloat32)};
  layout.height = 2, layout.width = 2, layout.point_step = 12, layout.row_step = 28;
  layout.is_bigendian = true;
  std::vector<uint8_t> data(56, 0xEE);
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) {
      for (int k = 0; k < 3; ++k) {
        const float v = 10.f * r + c + 0.25f * k;
        uint8_t b[4];
        std::memcpy(b, &v, 4);
        std::reverse(b, b + 4);
        std::memcpy(data.data() + r * 28 + c * 12 + 4 * k, b, 4);
      }
    }
  }
  auto d = decodePointCloud2(layout, data.data(), data.size(), kStamp);
  ASSERT_TRUE(d.ok()) << d.error();
  ASSERT_EQ(d->scan.points.size(), 4u);
  EXPECT_EQ(d->scan.points[3].p_l, Eigen::Vector3f(11.f, 11.25f, 11.5f));
  EXPECT_EQ(d->convention, PointTimeConvention::kNone);
}

TEST(PointCloud2Codec, NonFinitePointsAreDroppedAndCounted) {
  auto c = ousterLike(3);
  const float nan = std::nanf("");
  std::memcpy(c.data.data() + 16 + 4, &nan, 4);
  auto d = decode(c);
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_EQ(d->scan.points.size(), 2u);
  EXPECT_EQ(d->dropped_nonfinite, 1u);
}

TEST(PointCloud2Codec, NegativeOffsetsAreReReferencedToTheEarliestPoint) {
  LidarScan scan;
  scan.t_ns = kStamp;
  for (int64_t off : {-3000000, -1000000, 0}) {
    LidarPoint p;
    p.p_l = Eigen::Vector3f(1, 2, 3);
    p.t_offset_ns = off;
    scan.points.push_back(p);
  }
  auto enc = encodePointCloud2(scan, PointTimeConvention::kVelodyneTime);
  ASSERT_TRUE(enc.ok()) << enc.error();
  auto d = decodePointCloud2(enc->layout, enc->data.data(), enc->data.size(), enc->stamp_ns);
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_NEAR(static_cast<double>(d->scan.t_ns), kStamp - 3000000, 5.0);
  EXPECT_EQ(d->scan.points[0].t_offset_ns, 0);
  EXPECT_NEAR(static_cast<double>(d->scan.points[2].t_offset_ns), 3000000, 5.0);
}

TEST(PointCloud2Codec, GarbagePointTimeIsAnError) {
  LidarScan scan = {kStamp, {LidarPoint{}}};
  auto enc = encodePointCloud2(scan, PointTimeConvention::kHesaiTimestampS);
  ASSERT_TRUE(enc.ok());
  const double far = 12.0;  // 1970: decades from the header stamp
  std::memcpy(enc->data.data() + 24, &far, 8);
  EXPECT_FALSE(decodePointCloud2(enc->layout, enc->data.data(), enc->data.size(), kStamp).ok());
}

TEST(PointCloud2Codec, EncoderRejectsTimesTheConventionCannotHold) {
  LidarScan scan = {kStamp, {LidarPoint{}}};
  scan.points[0].t_offset_ns = -1;
  EXPECT_FALSE(encodePointCloud2(scan, PointTimeConvention::kOusterT).ok());
  EXPECT_FALSE(encodePointCloud2(scan, PointTimeConvention::kOffsetTimeNs).ok());
  EXPECT_TRUE(encodePointCloud2(scan, PointTimeConvention::kVelodyneTime).ok());
  scan.points[0].t_offset_ns = 5000000000LL;  // > uint32 ns
  EXPECT_FALSE(encodePointCloud2(scan, PointTimeConvention::kOusterT).ok());
  scan.t_ns = -10, scan.points[0].t_offset_ns = 0;
  EXPECT_FALSE(encodePointCloud2(scan, PointTimeConvention::kLivoxTimestampNs).ok());
  scan.t_ns = kStamp, scan.points[0].p_l.x() = std::nanf("");
  EXPECT_FALSE(encodePointCloud2(scan, PointTimeConvention::kOusterT).ok());
}

TEST(PointCloud2Codec, LivoxLayoutIsTheDriversPacked26Bytes) {
  LidarScan scan = {kStamp, {LidarPoint{}}};
  auto enc = encodePointCloud2(scan, PointTimeConvention::kLivoxTimestampNs);
  ASSERT_TRUE(enc.ok());
  EXPECT_EQ(enc->layout.point_step, 26u);
  ASSERT_EQ(enc->layout.fields.size(), 7u);
  EXPECT_EQ(enc->layout.fields[6].name, "timestamp");
  EXPECT_EQ(enc->layout.fields[6].offset, 18u);
  double v = 0;
  std::memcpy(&v, enc->data.data() + 18, 8);
  EXPECT_EQ(v, static_cast<double>(kStamp));  // absolute ns
}

/// Largest decode error a convention allows for a point at absolute time abs_ns, offset off_ns.
double toleranceNs(PointTimeConvention c, int64_t abs_ns, int64_t off_ns) {
  switch (c) {
    case PointTimeConvention::kLivoxTimestampNs: {
      const double v = static_cast<double>(abs_ns);
      return std::nextafter(v, INFINITY) - v;
    }
    case PointTimeConvention::kHesaiTimestampS: {
      const double v = static_cast<double>(abs_ns) * 1e-9;
      return (std::nextafter(v, INFINITY) - v) * 1e9 + 1.0;
    }
    case PointTimeConvention::kVelodyneTime: {
      const float v = static_cast<float>(static_cast<double>(off_ns) * 1e-9);
      return (std::nextafter(v, INFINITY) - v) * 1e9 + 1.0;
    }
    default:
      return 0.0;
  }
}

RC_GTEST_PROP(PointCloud2Codec, EncodeDecodeRoundTripsInEveryConvention, ()) {
  const auto convention =
      *rc::gen::element(PointTimeConvention::kLivoxTimestampNs, PointTimeConvention::kOusterT,
                        PointTimeConvention::kVelodyneTime, PointTimeConvention::kHesaiTimestampS,
                        PointTimeConvention::kOffsetTimeNs);
  LidarScan scan;
  scan.t_ns = *rc::gen::inRange<int64_t>(1000000000LL, 4000000000LL * 1000000000LL);
  const int n = *rc::gen::inRange(0, 40);
  for (int i = 0; i < n; ++i) {
    LidarPoint p;
    for (int k = 0; k < 3; ++k) p.p_l[k] = *rc::gen::inRange(-200000, 200000) / 1000.f;
    p.intensity = *rc::gen::inRange(0, 1024) / 4.f;
    p.ring = static_cast<uint8_t>(*rc::gen::inRange(0, 256));
    p.t_offset_ns = *rc::gen::inRange<int64_t>(0, 200000000);
    scan.points.push_back(p);
  }
  auto enc = encodePointCloud2(scan, convention);
  RC_ASSERT(enc.ok());
  auto dec = decodePointCloud2(enc->layout, enc->data.data(), enc->data.size(), enc->stamp_ns);
  RC_ASSERT(dec.ok());
  RC_ASSERT(dec->convention == convention);
  RC_ASSERT(dec->scan.points.size() == scan.points.size());
  RC_ASSERT(dec->dropped_nonfinite == 0u);
  for (size_t i = 0; i < scan.points.size(); ++i) {
    const LidarPoint& a = scan.points[i];
    const LidarPoint& b = dec->scan.points[i];
    RC_ASSERT(a.p_l == b.p_l);
    RC_ASSERT(a.intensity == b.intensity);
    RC_ASSERT(a.ring == b.ring);
    RC_ASSERT(b.t_offset_ns >= 0);
    const int64_t abs_a = scan.t_ns + a.t_offset_ns;
    const int64_t abs_b = dec->scan.t_ns + b.t_offset_ns;
    RC_ASSERT(std::abs(static_cast<double>(abs_b - abs_a)) <=
              toleranceNs(convention, abs_a, a.t_offset_ns));
  }
}

}  // namespace
}  // namespace omnilivo
