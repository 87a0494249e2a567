#pragma once
// Test support: writes a synthetic measurement stream into a ROS1 bag as a Livox driver would
// record it (/livox/imu sensor_msgs/Imu, /livox/lidar livox_ros_driver/CustomMsg, each camera's
// frames on its rig topic as rgb8 sensor_msgs/Image), for the tests that run `omnilivo run`.

#include <string>
#include <variant>
#include <vector>

#include "estimator/io/rosbag/bag_writer.h"
#include "estimator/types/measurement.h"
#include "estimator/types/rig.h"

namespace omnilivo {
namespace testing_lio {

/// Writes `stream` to `path`; the first failing write's error, or ok.
inline Status writeSequenceBag(
    const std::vector<std::variant<ImuSample, LidarScan, CameraFrame>>& stream, const RigCalib& rig,
    const std::string& path, const BagWriterOptions& options = BagWriterOptions{}) {
  auto bag = BagWriter::open(path, options);
  if (!bag.ok()) return Error{bag.error()};
  for (const auto& m : stream) {
    Status s;
    if (const auto* imu = std::get_if<ImuSample>(&m)) s = bag->writeImu("/livox/imu", *imu);
    if (const auto* scan = std::get_if<LidarScan>(&m))
      s = bag->writeLivoxCustom("/livox/lidar", *scan);
    if (const auto* img = std::get_if<CameraFrame>(&m)) {
      s = bag->writeImage(rig.cameras[static_cast<size_t>(img->cam_id)].topic, *img,
                          RawImageEncoding::kRgb8);
    }
    if (!s.ok()) return s;
  }
  return bag->close();
}

}  // namespace testing_lio
}  // namespace omnilivo
