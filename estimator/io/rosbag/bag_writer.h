#pragma once
// Writes the measurement structs to a ROS1 bag (rosbag_storage; readable by ROS, python3-rosbag
// and BagReader): sensor_msgs/Imu, Image (mono8, rgb8), CompressedImage (JPEG, PNG), PointCloud2
// in a driver's layout, and livox_ros_driver/CustomMsg. Every message's record time and
// header.stamp are its measurement's t_ns. Bad input (a time ROS cannot hold, an empty image,
// a topic written with two types) is an error naming the topic; nothing is thrown. No ROS types.

#include <cstdint>
#include <memory>
#include <string>

#include "estimator/core/status.h"
#include "estimator/io/rosbag/image_codec.h"
#include "estimator/io/rosbag/point_cloud2_codec.h"
#include "estimator/types/measurement.h"
#include "estimator/types/rig.h"

namespace omnilivo {

enum class BagCompression { kNone, kBz2, kLz4 };

struct BagWriterOptions {
  BagCompression compression = BagCompression::kLz4;
  uint32_t chunk_threshold_bytes = 768 * 1024;  // rosbag's default
};

class BagWriter {
 public:
  /// Creates (truncates) the file; the error names it.
  static Result<BagWriter> open(const std::string& path, const BagWriterOptions& options = {});

  BagWriter(BagWriter&&) noexcept;
  BagWriter& operator=(BagWriter&&) noexcept;
  ~BagWriter();  // closes

  /// orientation_covariance[0] = -1 (no orientation), other covariances 0.
  Status writeImu(const std::string& topic, const ImuSample& imu,
                  const std::string& frame_id = "imu");
  Status writeImage(const std::string& topic, const CameraFrame& frame,
                    RawImageEncoding encoding = RawImageEncoding::kMono8,
                    const std::string& frame_id = "camera");
  Status writeCompressedImage(const std::string& topic, const CameraFrame& frame,
                              CompressedImageFormat format = CompressedImageFormat::kJpeg,
                              int jpeg_quality = 95, const std::string& frame_id = "camera");
  Status writePointCloud2(const std::string& topic, const LidarScan& scan,
                          PointTimeConvention convention, const std::string& frame_id = "lidar");
  /// timebase = header.stamp = scan.t_ns; offset_time = t_offset_ns (must be in [0, 2^32) ns);
  /// reflectivity = intensity rounded and clamped to [0, 255]; line = ring; tag = 0.
  Status writeLivoxCustom(const std::string& topic, const LidarScan& scan, uint8_t lidar_id = 0,
                          const std::string& frame_id = "livox_frame");
  /// CustomMsg for kLivoxCustom, else PointCloud2 in pointCloud2ConventionFor(type).
  Status writeLidar(const std::string& topic, const LidarScan& scan, LidarType type,
                    const std::string& frame_id = "lidar");

  /// Writes the index and closes the file; later writes fail. Called by the destructor too.
  Status close();

 private:
  struct Impl;
  explicit BagWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace omnilivo
