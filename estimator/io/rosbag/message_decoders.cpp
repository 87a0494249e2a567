#include "estimator/io/rosbag/message_decoders.h"

#include <cmath>

#include "estimator/io/rosbag/image_codec.h"
#include "estimator/io/rosbag/wire_reader.h"

namespace omnilivo {
namespace {

using rosbag_wire::readHeader;
using rosbag_wire::WireHeader;
using rosbag_wire::WireReader;

struct KnownType {
  const char* datatype;
  const char* md5sum;
  BagMessageKind kind;
};

constexpr KnownType kKnownTypes[] = {
    {"sensor_msgs/Imu", "6a62c6daae103f4ff57a132d6f95cec2", BagMessageKind::kImu},
    {"sensor_msgs/Image", "060021388200f6f0f447d0fcd9c64743", BagMessageKind::kImage},
    {"sensor_msgs/CompressedImage", "8f7a12909da2c9d3332d540a0977563f",
     BagMessageKind::kCompressedImage},
    {"sensor_msgs/PointCloud2", "1158d486dd51d683ce2f1be655c3c181", BagMessageKind::kPointCloud2},
    {"livox_ros_driver/CustomMsg", "e4d6829bdfe657cb6c21a746c86b21a6",
     BagMessageKind::kLivoxCustom},
    {"livox_ros_driver2/CustomMsg", "e4d6829bdfe657cb6c21a746c86b21a6",
     BagMessageKind::kLivoxCustom},
};

Error wireError(const WireReader& r, const char* type) {
  return Error{std::string(type) + ": " + r.error()};
}

bool readVector3(WireReader& r, Eigen::Vector3d* v) {
  return r.read(&v->x()) && r.read(&v->y()) && r.read(&v->z());
}

bool skip(WireReader& r, int num_doubles) {
  double d;
  for (int i = 0; i < num_doubles; ++i) {
    if (!r.read(&d)) return false;
  }
  return true;
}

/// Serialized size of one livox_ros_driver/CustomPoint: uint32 + 3 float32 + 3 uint8.
constexpr size_t kCustomPointWireSize = 19;
/// Minimum serialized size of one sensor_msgs/PointField: empty string + uint32 + uint8 + uint32.
constexpr size_t kPointFieldMinWireSize = 13;

CameraFrame cameraFrameOf(int cam_id, int64_t t_ns, const DecodedImage& img) {
  CameraFrame f;
  f.cam_id = cam_id;
  f.t_ns = t_ns;
  f.gray = img.gray;
  f.rgb = img.rgb;
  return f;
}

}  // namespace

const char* toString(BagMessageKind kind) {
  switch (kind) {
    case BagMessageKind::kImu:
      return "imu";
    case BagMessageKind::kImage:
      return "image";
    case BagMessageKind::kCompressedImage:
      return "compressed image";
    case BagMessageKind::kPointCloud2:
      return "pointcloud2";
    case BagMessageKind::kLivoxCustom:
      return "livox custom";
  }
  return "?";
}

std::optional<BagMessageKind> decodableKind(const std::string& datatype, const std::string& md5sum,
                                            std::string* why_not) {
  for (const auto& t : kKnownTypes) {
    if (datatype != t.datatype) continue;
    if (md5sum == t.md5sum) return t.kind;
    if (why_not) *why_not = datatype + " with md5sum " + md5sum + " (expected " + t.md5sum + ")";
    return std::nullopt;
  }
  if (why_not) *why_not = "message type " + datatype + " is not decoded";
  return std::nullopt;
}

Result<ImuSample> decodeImuMessage(const uint8_t* data, size_t size) {
  WireReader r(data, size);
  WireHeader h;
  ImuSample s;
  // orientation (4) + covariance (9); angular_velocity, covariance; linear_acceleration, cov.
  if (!readHeader(r, &h) || !skip(r, 4 + 9) || !readVector3(r, &s.gyro_b) || !skip(r, 9) ||
      !readVector3(r, &s.accel_b) || !skip(r, 9)) {
    return wireError(r, "sensor_msgs/Imu");
  }
  if (!s.gyro_b.allFinite() || !s.accel_b.allFinite()) {
    return Error{"sensor_msgs/Imu: non-finite angular_velocity or linear_acceleration"};
  }
  s.t_ns = h.stamp_ns;
  return s;
}

Result<CameraFrame> decodeImageMessage(const uint8_t* data, size_t size, int cam_id) {
  WireReader r(data, size);
  WireHeader h;
  uint32_t height = 0, width = 0, step = 0, len = 0;
  std::string encoding;
  uint8_t is_bigendian = 0;
  const uint8_t* pixels = nullptr;
  if (!readHeader(r, &h) || !r.read(&height) || !r.read(&width) || !r.readString(&encoding) ||
      !r.read(&is_bigendian) || !r.read(&step) || !r.readByteArray(&pixels, &len)) {
    return wireError(r, "sensor_msgs/Image");
  }
  auto img = decodeRawImage(encoding, width, height, step, is_bigendian != 0, pixels, len);
  if (!img.ok()) return Error{"sensor_msgs/Image: " + img.error()};
  return cameraFrameOf(cam_id, h.stamp_ns, *img);
}

Result<CameraFrame> decodeCompressedImageMessage(const uint8_t* data, size_t size, int cam_id) {
  WireReader r(data, size);
  WireHeader h;
  std::string format;
  const uint8_t* bytes = nullptr;
  uint32_t len = 0;
  if (!readHeader(r, &h) || !r.readString(&format) || !r.readByteArray(&bytes, &len)) {
    return wireError(r, "sensor_msgs/CompressedImage");
  }
  auto img = decodeCompressedImage(bytes, len);
  if (!img.ok()) {
    return Error{"sensor_msgs/CompressedImage (format '" + format + "'): " + img.error()};
  }
  return cameraFrameOf(cam_id, h.stamp_ns, *img);
}

Result<DecodedPointCloud2> decodePointCloud2Message(const uint8_t* data, size_t size) {
  WireReader r(data, size);
  WireHeader h;
  PointCloud2Layout layout;
  uint32_t num_fields = 0;
  if (!readHeader(r, &h) || !r.read(&layout.height) || !r.read(&layout.width) ||
      !r.readArrayCount(&num_fields, kPointFieldMinWireSize)) {
    return wireError(r, "sensor_msgs/PointCloud2");
  }
  layout.fields.resize(num_fields);
  for (auto& f : layout.fields) {
    if (!r.readString(&f.name) || !r.read(&f.offset) || !r.read(&f.datatype) || !r.read(&f.count)) {
      return wireError(r, "sensor_msgs/PointCloud2");
    }
  }
  uint8_t is_bigendian = 0, is_dense = 0;
  const uint8_t* bytes = nullptr;
  uint32_t len = 0;
  if (!r.read(&is_bigendian) || !r.read(&layout.point_step) || !r.read(&layout.row_step) ||
      !r.readByteArray(&bytes, &len) || !r.read(&is_dense)) {
    return wireError(r, "sensor_msgs/PointCloud2");
  }
  layout.is_bigendian = is_bigendian != 0;
  layout.is_dense = is_dense != 0;
  auto cloud = decodePointCloud2(layout, bytes, len, h.stamp_ns);
  if (!cloud.ok()) return Error{"sensor_msgs/PointCloud2: " + cloud.error()};
  return cloud;
}

Result<DecodedLivoxCustom> decodeLivoxCustomMessage(const uint8_t* data, size_t size) {
  WireReader r(data, size);
  WireHeader h;
  uint64_t timebase = 0;
  uint32_t point_num = 0, count = 0;
  DecodedLivoxCustom out;
  uint8_t rsvd[3] = {0, 0, 0};
  if (!readHeader(r, &h) || !r.read(&timebase) || !r.read(&point_num) || !r.read(&out.lidar_id) ||
      !r.read(&rsvd[0]) || !r.read(&rsvd[1]) || !r.read(&rsvd[2]) ||
      !r.readArrayCount(&count, kCustomPointWireSize)) {
    return wireError(r, "livox_ros_driver/CustomMsg");
  }
  if (timebase > static_cast<uint64_t>(INT64_MAX / 2)) {
    return Error{"livox_ros_driver/CustomMsg: timebase " + std::to_string(timebase) +
                 " ns is out of range"};
  }
  out.scan.t_ns = timebase != 0 ? static_cast<int64_t>(timebase) : h.stamp_ns;
  out.scan.points.reserve(count);
  for (uint32_t i = 0; i < count; ++i) {
    uint32_t offset_time = 0;
    float x = 0, y = 0, z = 0;
    uint8_t reflectivity = 0, tag = 0, line = 0;
    if (!r.read(&offset_time) || !r.read(&x) || !r.read(&y) || !r.read(&z) ||
        !r.read(&reflectivity) || !r.read(&tag) || !r.read(&line)) {
      return wireError(r, "livox_ros_driver/CustomMsg");
    }
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      ++out.dropped_nonfinite;
      continue;
    }
    LidarPoint p;
    p.p_l = Eigen::Vector3f(x, y, z);
    p.intensity = reflectivity;
    p.t_offset_ns = offset_time;
    p.ring = line;
    out.scan.points.push_back(p);
  }
  return out;
}

}  // namespace omnilivo
