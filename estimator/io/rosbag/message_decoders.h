#pragma once
// Serialized ROS1 message bytes (as stored in a bag) -> the plain measurement structs, without
// ROS types, through the bounded WireReader: truncated or corrupt messages are errors naming
// what is wrong. A message is decoded only when both its datatype and its md5sum are the ones
// below (another md5 means another message layout).
//
//   sensor_msgs/Imu              6a62c6daae103f4ff57a132d6f95cec2
//   sensor_msgs/Image            060021388200f6f0f447d0fcd9c64743
//   sensor_msgs/CompressedImage  8f7a12909da2c9d3332d540a0977563f
//   sensor_msgs/PointCloud2      1158d486dd51d683ce2f1be655c3c181
//   livox_ros_driver/CustomMsg   e4d6829bdfe657cb6c21a746c86b21a6 (also livox_ros_driver2/,
//                                whose md5 is the same: md5 texts carry no package names)

#include <cstdint>
#include <optional>
#include <string>

#include "estimator/core/status.h"
#include "estimator/io/rosbag/point_cloud2_codec.h"
#include "estimator/types/measurement.h"

namespace omnilivo {

enum class BagMessageKind { kImu, kImage, kCompressedImage, kPointCloud2, kLivoxCustom };

const char* toString(BagMessageKind kind);

/// The kind of a connection's messages, or nullopt with `why_not` set (unknown datatype, or a
/// known datatype whose md5sum differs).
std::optional<BagMessageKind> decodableKind(const std::string& datatype, const std::string& md5sum,
                                            std::string* why_not = nullptr);

/// t_ns = header.stamp; orientation is ignored. Non-finite rates are an error.
Result<ImuSample> decodeImuMessage(const uint8_t* data, size_t size);

/// t_ns = header.stamp; see image_codec.h for the encodings. exposure_us stays unset.
Result<CameraFrame> decodeImageMessage(const uint8_t* data, size_t size, int cam_id);
Result<CameraFrame> decodeCompressedImageMessage(const uint8_t* data, size_t size, int cam_id);

Result<DecodedPointCloud2> decodePointCloud2Message(const uint8_t* data, size_t size);

struct DecodedLivoxCustom {
  LidarScan scan;  // t_ns = timebase (header.stamp if timebase is 0), t_offset_ns = offset_time
  uint8_t lidar_id = 0;
  size_t dropped_nonfinite = 0;
};

/// intensity = reflectivity, ring = line. The points array is authoritative (point_num is not
/// checked against it: filters that drop points do not always update it).
Result<DecodedLivoxCustom> decodeLivoxCustomMessage(const uint8_t* data, size_t size);

}  // namespace omnilivo
