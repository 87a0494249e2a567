#pragma once
// A tiny written sequence for tests that include estimator headers (estimator/io/tum.h); it
// keeps the sim/ headers out of those tests (they compile faster).

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <variant>

#include "estimator/types/measurement.h"
#include "estimator/types/rig.h"

namespace omnilivo::sequence_test {

struct TinySequenceInfo {
  std::string error;  // empty on success
  int64_t imu_samples = 0;
  int64_t t0_ns = 0;
  double imu_rate_hz = 0.0;
};

/// Writes scenes/scenarios/<name>.yaml, `duration_s` long, LIO only, to `dir`.
TinySequenceInfo writeTinySequence(const std::string& name, double duration_s,
                                   const std::string& dir);

/// The in-process stream of scenes/scenarios/<name>.yaml, LIO only, as a MeasurementSource
/// (the type of estimator_runner.h, spelled out), with its rig and ground-truth start and end
/// positions.
struct TinySource {
  std::function<bool(std::variant<ImuSample, LidarScan, CameraFrame>&)> source;
  RigCalib rig;
  int64_t points = 0;  // LiDAR points the stream handed out so far
  Eigen::Vector3d p_w_begin = Eigen::Vector3d::Zero(), p_w_end = Eigen::Vector3d::Zero();
  std::string error;
  std::shared_ptr<void> simulator;  // keeps the stream alive
};
std::shared_ptr<TinySource> makeTinySource(const std::string& name, double duration_s);

}  // namespace omnilivo::sequence_test
