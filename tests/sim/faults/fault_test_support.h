#pragma once
// Shared by the fault tests: the turning scenario cut down to a couple of seconds with small
// images and scans, a temporary directory, and the measurements of a stream by kind.

#include <stdlib.h>

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim/scenario/scenario_yaml.h"
#include "sim/sequence/sequence_simulator.h"

namespace omnilivo::fault_test {

inline std::string scenarioDir() { return std::string(OMNILIVO_SOURCE_DIR) + "/scenes/scenarios"; }

inline Scenario loadTurning() {
  Result<Scenario> s = loadScenarioYaml(scenarioDir() + "/turning.yaml");
  EXPECT_TRUE(s.ok()) << s.error();
  return s.ok() ? *s : Scenario{};
}

/// `duration_s` long, 160-px images, 2000 points a scan.
inline SequenceOptions small(double duration_s, bool cameras = true, bool lidar = true) {
  SequenceOptions o;
  o.duration_s = duration_s;
  o.max_image_width = 160;
  o.lidar_points_per_scan = 2000;
  o.cameras = cameras;
  o.lidar = lidar;
  o.rgb = false;
  return o;
}

inline std::string makeTempDir() {
  std::string templ = testing::TempDir() + "omnilivo_faults_XXXXXX";
  char* dir = mkdtemp(templ.data());
  EXPECT_NE(dir, nullptr);
  return dir != nullptr ? std::string(dir) : testing::TempDir();
}

template <typename T>
std::vector<const T*> ofKind(const std::vector<SensorMeasurement>& ms) {
  std::vector<const T*> out;
  for (const SensorMeasurement& m : ms) {
    if (const T* p = std::get_if<T>(&m)) out.push_back(p);
  }
  return out;
}

inline int64_t stampOf(const SensorMeasurement& m) {
  return std::visit([](const auto& x) { return x.t_ns; }, m);
}

}  // namespace omnilivo::fault_test
