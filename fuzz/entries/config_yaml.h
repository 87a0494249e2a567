#pragma once
// Fuzz entry: estimator preset YAML through parseEstimatorConfig; a preset it accepts must also
// construct the Estimator and run it over a few packets of a tiny still sequence without
// crashing (validated ranges are safe ranges).

#include <cstdint>
#include <string>

#include "estimator/io/estimator_config_yaml.h"
#include "estimator/pipeline/estimator_runner.h"
#include "fuzz/entries/fuzz_input.h"

namespace omnilivo::fuzz {

inline int fuzzConfigYaml(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto config = parseEstimatorConfig(text, "fuzz_config.yaml");
  if (!config.ok()) {
    if (config.error().empty()) contractViolation("config error without a message");
    return 0;
  }
  // 0.6 s still at 100 Hz with a 20 Hz LiDAR seeing a plane at z = -1 and a wall at x = 4.
  std::vector<SensorMeasurement> stream;
  const int64_t t0 = 1'000'000'000;
  for (int i = 0; i <= 60; ++i) {
    ImuSample imu;
    imu.t_ns = t0 + i * 10'000'000;
    imu.accel_b = Eigen::Vector3d(0, 0, 9.81);
    stream.push_back(imu);
    if (i % 5 == 4) {
      LidarScan scan;
      scan.t_ns = imu.t_ns - 40'000'000;
      for (int k = 0; k < 40; ++k) {
        LidarPoint p;
        p.p_l = k % 2 == 0 ? Eigen::Vector3f(0.2f * (k % 10), 0.3f * (k / 10), -1.f)
                           : Eigen::Vector3f(4.f, 0.2f * (k % 10) - 1, 0.3f * (k / 10) - 0.5f);
        p.t_offset_ns = k * 1'000'000;
        scan.points.push_back(p);
      }
      stream.push_back(scan);
    }
  }
  size_t next = 0;
  const MeasurementSource source = [&](SensorMeasurement& m) {
    if (next >= stream.size()) return false;
    m = stream[next++];
    return true;
  };
  (void)runEstimator(source, RigCalib{}, *config);
  return 0;
}

}  // namespace omnilivo::fuzz
