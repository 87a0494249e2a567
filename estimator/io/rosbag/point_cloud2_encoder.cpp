// encodePointCloud2: LidarScan -> one driver's PointCloud2 layout (see point_cloud2_codec.h).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <sstream>

#include "estimator/io/rosbag/byte_order.h"
#include "estimator/io/rosbag/point_cloud2_codec.h"

namespace omnilivo {
namespace {

using byte_order::hostIsBigEndian;
using pointcloud2::kNsPerS;

}  // namespace

namespace {

/// Fixed per-driver layouts (offsets as the drivers' point structs put them).
struct EncodeLayout {
  uint32_t point_step;
  uint32_t x, y, z, intensity;
  std::optional<uint32_t> time;  // of the convention's time field type
  std::optional<uint32_t> ring;  // UINT16 `ring`
  std::optional<uint32_t> line;  // UINT8 `line` (Livox)
  std::optional<uint32_t> tag;   // UINT8 `tag` (Livox)
  std::optional<uint32_t> reflectivity_u16, ambient_u16, range_u32;  // Ouster extras
};

EncodeLayout layoutFor(PointTimeConvention c) {
  EncodeLayout l{};
  l.x = 0, l.y = 4, l.z = 8;
  switch (c) {
    case PointTimeConvention::kLivoxTimestampNs:  // livox_ros_driver2 LivoxPointXyzrtlt, packed
      l.point_step = 26, l.intensity = 12, l.tag = 16, l.line = 17, l.time = 18;
      break;
    case PointTimeConvention::kOusterT:  // ouster_ros PointOS (PCL_ADD_POINT4D padding)
      l.point_step = 48, l.intensity = 16, l.time = 20, l.reflectivity_u16 = 24, l.ring = 26,
      l.ambient_u16 = 28, l.range_u32 = 32;
      break;
    case PointTimeConvention::kVelodyneTime:  // velodyne_pointcloud PointXYZIRT
      l.point_step = 32, l.intensity = 16, l.ring = 20, l.time = 24;
      break;
    case PointTimeConvention::kHesaiTimestampS:  // Hesai PointXYZIT
      l.point_step = 48, l.intensity = 16, l.time = 24, l.ring = 32;
      break;
    case PointTimeConvention::kOffsetTimeNs:
      l.point_step = 24, l.intensity = 12, l.time = 16, l.ring = 20;
      break;
    case PointTimeConvention::kNone:
      l.point_step = 20, l.intensity = 12, l.ring = 16;
      break;
  }
  return l;
}

template <typename T>
void put(uint8_t* p, uint32_t offset, T v) {
  std::memcpy(p + offset, &v, sizeof(T));
}

}  // namespace

Result<EncodedPointCloud2> encodePointCloud2(const LidarScan& scan,
                                             PointTimeConvention convention) {
  if (hostIsBigEndian()) return Error{"big-endian hosts are not supported by the encoder"};
  const EncodeLayout l = layoutFor(convention);
  EncodedPointCloud2 out;
  out.stamp_ns = scan.t_ns;
  PointCloud2Layout& layout = out.layout;
  auto add = [&](const char* name, uint32_t offset, PointFieldType type) {
    layout.fields.push_back({name, offset, static_cast<uint8_t>(type), 1});
  };
  add("x", l.x, PointFieldType::kFloat32);
  add("y", l.y, PointFieldType::kFloat32);
  add("z", l.z, PointFieldType::kFloat32);
  add("intensity", l.intensity, PointFieldType::kFloat32);
  if (l.tag) add("tag", *l.tag, PointFieldType::kUint8);
  if (l.line) add("line", *l.line, PointFieldType::kUint8);
  const auto time_spec = timeFieldOf(convention);
  if (time_spec) add(time_spec->name, *l.time, time_spec->type);
  if (l.reflectivity_u16) add("reflectivity", *l.reflectivity_u16, PointFieldType::kUint16);
  if (l.ring) add("ring", *l.ring, PointFieldType::kUint16);
  if (l.ambient_u16) add("ambient", *l.ambient_u16, PointFieldType::kUint16);
  if (l.range_u32) add("range", *l.range_u32, PointFieldType::kUint32);
  std::sort(layout.fields.begin(), layout.fields.end(),
            [](const PointFieldDesc& a, const PointFieldDesc& b) { return a.offset < b.offset; });

  layout.height = 1;
  layout.width = static_cast<uint32_t>(scan.points.size());
  layout.point_step = l.point_step;
  layout.row_step = layout.width * l.point_step;
  layout.is_bigendian = false;
  layout.is_dense = true;
  out.data.assign(static_cast<size_t>(layout.row_step), 0);

  std::ostringstream os;
  for (size_t i = 0; i < scan.points.size(); ++i) {
    const LidarPoint& pt = scan.points[i];
    uint8_t* p = out.data.data() + i * l.point_step;
    if (!pt.p_l.allFinite() || !std::isfinite(pt.intensity)) {
      os << "point " << i << " is not finite";
      return Error{os.str()};
    }
    put<float>(p, l.x, pt.p_l.x());
    put<float>(p, l.y, pt.p_l.y());
    put<float>(p, l.z, pt.p_l.z());
    put<float>(p, l.intensity, pt.intensity);
    if (l.line) put<uint8_t>(p, *l.line, pt.ring);
    if (l.ring) put<uint16_t>(p, *l.ring, pt.ring);
    if (l.reflectivity_u16) {
      put<uint16_t>(p, *l.reflectivity_u16,
                    static_cast<uint16_t>(std::clamp(pt.intensity, 0.f, 65535.f)));
    }
    if (l.range_u32) {
      put<uint32_t>(p, *l.range_u32,
                    static_cast<uint32_t>(std::min(pt.p_l.norm() * 1000.f, 4.0e9f)));
    }
    const int64_t abs_ns = scan.t_ns + pt.t_offset_ns;
    switch (convention) {
      case PointTimeConvention::kNone:
        break;
      case PointTimeConvention::kLivoxTimestampNs:
      case PointTimeConvention::kHesaiTimestampS:
        if (abs_ns < 0) {
          os << "point " << i << " has negative absolute time " << abs_ns << " ns";
          return Error{os.str()};
        }
        if (convention == PointTimeConvention::kLivoxTimestampNs) {
          put<double>(p, *l.time, static_cast<double>(abs_ns));
        } else {
          put<double>(
              p, *l.time,
              static_cast<double>(abs_ns / kNsPerS) + static_cast<double>(abs_ns % kNsPerS) * 1e-9);
        }
        break;
      case PointTimeConvention::kOffsetTimeNs:
      case PointTimeConvention::kOusterT:
        if (pt.t_offset_ns < 0 || pt.t_offset_ns > std::numeric_limits<uint32_t>::max()) {
          os << "point " << i << " t_offset_ns " << pt.t_offset_ns << " does not fit "
             << toString(convention);
          return Error{os.str()};
        }
        put<uint32_t>(p, *l.time, static_cast<uint32_t>(pt.t_offset_ns));
        break;
      case PointTimeConvention::kVelodyneTime:
        put<float>(p, *l.time, static_cast<float>(static_cast<double>(pt.t_offset_ns) * 1e-9));
        break;
    }
  }
  return out;
}

}  // namespace omnilivo
