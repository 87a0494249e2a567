#pragma once
// Fuzz entry: a whole ROS1 bag file through BagReader (structure check, rosbag indexing, every
// decoder). Contract checked beyond "no crash": what the reader hands out is well formed (finite
// IMU rates, non-empty scans of finite points with t_offset_ns >= 0, 8-bit gray images).

#include <cmath>
#include <cstdint>
#include <string>
#include <variant>

#include "estimator/io/rosbag/bag_reader.h"
#include "fuzz/entries/fuzz_input.h"

namespace omnilivo::fuzz {

inline void checkMeasurement(const Measurement& m) {
  if (const auto* imu = std::get_if<ImuSample>(&m)) {
    if (!imu->gyro_b.allFinite() || !imu->accel_b.allFinite()) {
      contractViolation("bag reader returned a non-finite IMU sample");
    }
  } else if (const auto* scan = std::get_if<LidarScan>(&m)) {
    if (scan->points.empty()) contractViolation("bag reader returned an empty scan");
    for (const LidarPoint& p : scan->points) {
      if (!p.p_l.allFinite()) contractViolation("bag reader returned a non-finite point");
      if (p.t_offset_ns < 0) contractViolation("bag reader returned a negative point offset");
    }
  } else if (const auto* frame = std::get_if<CameraFrame>(&m)) {
    if (frame->gray.empty() || frame->gray.type() != CV_8UC1) {
      contractViolation("bag reader returned a camera frame without an 8-bit gray image");
    }
    if (!frame->rgb.empty() &&
        (frame->rgb.type() != CV_8UC3 || frame->rgb.size() != frame->gray.size())) {
      contractViolation("bag reader returned an rgb image not matching its gray image");
    }
  }
}

inline int fuzzBag(const uint8_t* data, size_t size) {
  TempFile file("bag", ".bag", data, size);
  auto reader = BagReader::open(file.path());
  if (!reader.ok()) return 0;
  BagReadOptions options;
  options.log = [](const std::string&) {};
  auto stream = reader->read(options);
  if (!stream.ok()) return 0;
  size_t n = 0;
  while (auto msg = stream->next()) {
    checkMeasurement(msg->measurement);
    if (++n > 100000) break;
  }
  return 0;
}

}  // namespace omnilivo::fuzz
