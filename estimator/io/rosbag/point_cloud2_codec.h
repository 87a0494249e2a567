#pragma once
// sensor_msgs/PointCloud2 <-> LidarScan without ROS types: the cloud's layout (fields, steps,
// endianness) and its data bytes are decoded generically by offset and datatype, with every size
// checked first, so a malformed cloud is an error naming the inconsistent value, never an
// out-of-bounds read. The per-point time field is recognised by name and datatype (one
// convention per driver, below). Encoding writes each driver's layout so its users' readers
// (FAST-LIO/FAST-LIVO2 style PCL structs, which match fields by name) accept the clouds.
//
// Driver conventions, as their sources write them:
//  - livox_ros_driver2 (xfer_format 0): packed 26-byte point x,y,z,intensity float32 at 0,4,8,12,
//    tag,line uint8 at 16,17, `timestamp` FLOAT64 at 18 = ABSOLUTE time in NANOSECONDS (the
//    driver stores the point's uint64 ns stamp as a double); header.stamp = time of first point.
//  - ouster_ros: `t` UINT32 = ns after header.stamp (scan start); `ring` UINT16.
//  - velodyne_pointcloud: `time` FLOAT32 = seconds relative to header.stamp; `ring` UINT16.
//  - Hesai ROS drivers: `timestamp` FLOAT64 = ABSOLUTE time in SECONDS; `ring` UINT16.
//  - converted Livox clouds: `offset_time` UINT32 = ns after header.stamp.
// `timestamp` FLOAT64 is ambiguous between Livox (ns) and Hesai (s): with Livox's `tag`/`line`
// fields it is ns; without them the decoder takes the unit under which the first finite value
// lies closer to header.stamp (reliable once header.stamp is past the scan duration, ~0.1 s).
//
// Precision: a double holds an absolute stamp to ~256 ns at present-day epochs (both the ns and
// the s form), and a float32 relative time to ~10 ns for offsets below 0.1 s; `t`/`offset_time`
// are exact.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "estimator/core/status.h"
#include "estimator/types/measurement.h"
#include "estimator/types/rig.h"

namespace omnilivo {

namespace pointcloud2 {
constexpr int64_t kNsPerS = 1000000000;
}  // namespace pointcloud2

/// sensor_msgs/PointField datatype codes.
enum class PointFieldType : uint8_t {
  kInt8 = 1,
  kUint8 = 2,
  kInt16 = 3,
  kUint16 = 4,
  kInt32 = 5,
  kUint32 = 6,
  kFloat32 = 7,
  kFloat64 = 8,
};

/// Size in bytes of a PointField datatype code; 0 for an invalid code.
uint32_t pointFieldTypeSize(uint8_t datatype);

struct PointFieldDesc {
  std::string name;
  uint32_t offset = 0;
  uint8_t datatype = 0;  // PointFieldType code
  uint32_t count = 1;
};

/// Everything of a PointCloud2 except its header and data bytes.
struct PointCloud2Layout {
  uint32_t height = 1;
  uint32_t width = 0;
  std::vector<PointFieldDesc> fields;
  bool is_bigendian = false;
  uint32_t point_step = 0;
  uint32_t row_step = 0;
  bool is_dense = true;
};

/// How a cloud carries per-point time (see the file comment for the drivers).
enum class PointTimeConvention {
  kNone,              // no time field: every point at header.stamp
  kLivoxTimestampNs,  // `timestamp` FLOAT64, absolute ns (livox_ros_driver2)
  kOffsetTimeNs,      // `offset_time` UINT32, ns after header.stamp
  kOusterT,           // `t` UINT32, ns after header.stamp
  kVelodyneTime,      // `time` FLOAT32, s relative to header.stamp
  kHesaiTimestampS,   // `timestamp` FLOAT64, absolute s
};

const char* toString(PointTimeConvention convention);

/// The field a convention keeps its per-point time in (nullopt for kNone).
struct PointTimeField {
  const char* name;
  PointFieldType type;
};
std::optional<PointTimeField> timeFieldOf(PointTimeConvention convention);

/// The convention this project writes for a LiDAR type: kLivoxCustom and kLivoxPointCloud2 ->
/// kLivoxTimestampNs (kLivoxCustom is normally written as CustomMsg, this is its PointCloud2
/// form), kOuster -> kOusterT, kVelodyne -> kVelodyneTime, kHesai -> kHesaiTimestampS,
/// kGeneric -> kOffsetTimeNs (exact).
PointTimeConvention pointCloud2ConventionFor(LidarType type);

/// Time convention named by the fields (FLOAT64 `timestamp`: kLivoxTimestampNs with Livox's
/// `tag`/`line` fields, else kHesaiTimestampS, which decoding may revise from the values).
PointTimeConvention detectTimeConvention(const std::vector<PointFieldDesc>& fields);

struct DecodedPointCloud2 {
  LidarScan scan;
  PointTimeConvention convention = PointTimeConvention::kNone;
  size_t dropped_nonfinite = 0;  // points with a NaN/inf coordinate or time (organised clouds)
};

/// Decodes x, y, z (required; any numeric datatype), intensity (or `reflectivity`; optional),
/// ring (or Livox `line`; optional, clamped to 255) and the per-point time. scan.t_ns is
/// header.stamp, t_offset_ns the point time minus it; if a driver stamps the scan after some of
/// its points (negative offsets) the scan is re-referenced to its earliest point so that
/// t_offset_ns >= 0. Errors name the field or step that is inconsistent.
Result<DecodedPointCloud2> decodePointCloud2(const PointCloud2Layout& layout, const uint8_t* data,
                                             size_t size, int64_t stamp_ns);

struct EncodedPointCloud2 {
  int64_t stamp_ns = 0;  // header.stamp
  PointCloud2Layout layout;
  std::vector<uint8_t> data;
};

/// Encodes a scan in a driver's layout (one row, little-endian). header.stamp = scan.t_ns. Fails
/// (naming the point) on a time the convention cannot hold: a negative offset or one past
/// 2^32 ns for the UINT32 conventions, a negative absolute time, or a non-finite coordinate.
/// kNone drops the per-point times.
Result<EncodedPointCloud2> encodePointCloud2(const LidarScan& scan, PointTimeConvention convention);

}  // namespace omnilivo
