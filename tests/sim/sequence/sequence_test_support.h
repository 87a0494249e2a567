#pragma once
// Shared by the sequence tests: the repository's scenarios cut down to 1-2 s, 160x120 images
// and a few thousand LiDAR points, temporary directories, and exact comparison of measurements.

#include <cstring>
#include <string>
#include <variant>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "estimator/io/calibration_yaml.h"
#include "estimator/io/rosbag/bag_reader.h"
#include "sim/scenario/scenario.h"
#include "sim/scenario/scenario_yaml.h"
#include "sim/sequence/sequence_options.h"
#include "sim/sequence/sequence_simulator.h"
#include "tests/sim/sequence/temp_dir.h"

namespace omnilivo::sequence_test {

/// Every message of DIR/sequence.bag on the topics DIR/calib.yaml names, as `omnilivo run`
/// reads them.
inline Result<std::vector<BagMessage>> readWrittenSequence(const std::string& dir) {
  auto rig = loadRigCalib(dir + "/calib.yaml");
  if (!rig.ok()) return Error{rig.error()};
  auto reader = BagReader::open(dir + "/sequence.bag");
  if (!reader.ok()) return Error{reader.error()};
  return reader->readAll(readOptionsForRig(*rig));
}

inline std::string scenarioPath(const std::string& name) {
  return std::string(OMNILIVO_SOURCE_DIR) + "/scenes/scenarios/" + name + ".yaml";
}

/// scenes/scenarios/<name>.yaml (must load).
inline Scenario loadScenario(const std::string& name) {
  Result<Scenario> s = loadScenarioYaml(scenarioPath(name));
  EXPECT_TRUE(s.ok()) << s.error();
  return s.ok() ? *s : Scenario{};
}

/// Short, small and fast: `duration_s` seconds, 160-px-wide images, 3000 LiDAR points a scan.
inline SequenceOptions tinyOptions(double duration_s = 1.0, bool cameras = true) {
  SequenceOptions o;
  o.duration_s = duration_s;
  o.max_image_width = 160;
  o.lidar_points_per_scan = 3000;
  o.cameras = cameras;
  return o;
}

/// Sort key of a measurement's sensor within one stamp: IMU, LiDAR, then cameras by id.
inline int rank(const SensorMeasurement& m) {
  if (std::holds_alternative<ImuSample>(m)) return 0;
  if (std::holds_alternative<LidarScan>(m)) return 1;
  return 2 + std::get<CameraFrame>(m).cam_id;
}

/// Same type, size and every byte.
inline bool sameImage(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty() || b.empty()) return a.empty() && b.empty();
  if (a.type() != b.type() || a.size() != b.size()) return false;
  for (int r = 0; r < a.rows; ++r) {
    if (std::memcmp(a.ptr(r), b.ptr(r), a.cols * a.elemSize()) != 0) return false;
  }
  return true;
}

struct CompareOptions {
  bool rgb = true;          // the bag's mono8 topics carry no RGB
  bool exposure_us = true;  // nor the exposure time
};

/// Exact equality of two measurements (every field); `why` says the first difference.
inline bool sameMeasurement(const SensorMeasurement& a, const SensorMeasurement& b,
                            std::string* why, const CompareOptions& opt = {}) {
  if (a.index() != b.index()) return *why = "different kinds", false;
  if (const auto* ia = std::get_if<ImuSample>(&a)) {
    const auto& ib = std::get<ImuSample>(b);
    if (ia->t_ns != ib.t_ns) return *why = "imu t_ns", false;
    if (ia->gyro_b != ib.gyro_b || ia->accel_b != ib.accel_b) return *why = "imu values", false;
    return true;
  }
  if (const auto* sa = std::get_if<LidarScan>(&a)) {
    const auto& sb = std::get<LidarScan>(b);
    if (sa->t_ns != sb.t_ns) return *why = "scan t_ns", false;
    if (sa->points.size() != sb.points.size()) return *why = "scan point count", false;
    for (size_t i = 0; i < sa->points.size(); ++i) {
      const LidarPoint& p = sa->points[i];
      const LidarPoint& q = sb.points[i];
      if (p.p_l != q.p_l || p.intensity != q.intensity || p.t_offset_ns != q.t_offset_ns ||
          p.ring != q.ring) {
        return *why = "scan point " + std::to_string(i), false;
      }
    }
    return true;
  }
  const auto& fa = std::get<CameraFrame>(a);
  const auto& fb = std::get<CameraFrame>(b);
  if (fa.cam_id != fb.cam_id || fa.t_ns != fb.t_ns) return *why = "frame id/time", false;
  if (!sameImage(fa.gray, fb.gray)) return *why = "gray pixels", false;
  if (opt.rgb && !sameImage(fa.rgb, fb.rgb)) return *why = "rgb pixels", false;
  if (opt.exposure_us && fa.exposure_us != fb.exposure_us) return *why = "exposure_us", false;
  return true;
}

inline int64_t stampOf(const SensorMeasurement& m) {
  return std::visit([](const auto& x) { return x.t_ns; }, m);
}

}  // namespace omnilivo::sequence_test
