// The camera_noise fault the degradation property uses (sim/faults/sequence_faults.h): extra
// Gaussian noise of the given sigma on one camera's images inside the window and nothing else
// changed (compared with the clean sequence of the same seed), deterministic, and read and
// written by the scenario YAML.

#include <cmath>
#include <cstdio>
#include <map>
#include <utility>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "sim/scenario/scenario_yaml.h"
#include "tests/sim/faults/fault_test_support.h"

namespace omnilivo::fault_test {
namespace {

constexpr double kNoiseDuration = 2.0;

ScenarioFault cameraNoise(int camera, double start_s, double duration_s, double sigma_dn) {
  ScenarioFault f;
  f.type = FaultType::kCameraNoise;
  f.camera = camera;
  f.start_s = start_s;
  f.duration_s = duration_s;
  f.sigma_dn = sigma_dn;
  return f;
}

bool identical(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

TEST(CameraNoiseFault, NoisesOneCameraInItsWindowOnly) {
  Scenario s = loadTurning();
  const Result<SimulatedSequence> clean = simulateSequence(s, small(kNoiseDuration));
  ASSERT_TRUE(clean.ok()) << clean.error();
  constexpr double kSigma = 8.0;
  s.faults.push_back(cameraNoise(1, 0.45, 0.4, kSigma));  // triggers 5..8
  const Result<SimulatedSequence> faulted = simulateSequence(s, small(kNoiseDuration));
  ASSERT_TRUE(faulted.ok()) << faulted.error();
  const Result<SimulatedSequence> again = simulateSequence(s, small(kNoiseDuration));
  ASSERT_TRUE(again.ok()) << again.error();
  ASSERT_EQ(clean->measurements.size(), faulted->measurements.size());
  ASSERT_EQ(faulted->measurements.size(), again->measurements.size());
  EXPECT_EQ(faulted->fault_stats.images_noisy, 4);

  int noisy = 0, untouched = 0;
  for (size_t i = 0; i < clean->measurements.size(); ++i) {
    const SensorMeasurement& a = clean->measurements[i];
    const SensorMeasurement& b = faulted->measurements[i];
    ASSERT_EQ(a.index(), b.index());
    ASSERT_EQ(stampOf(a), stampOf(b));
    const auto* fa = std::get_if<CameraFrame>(&a);
    if (fa == nullptr) continue;
    const auto& fb = std::get<CameraFrame>(b);
    EXPECT_TRUE(identical(fb.gray, std::get<CameraFrame>(again->measurements[i]).gray));
    const double t_s = 1e-9 * static_cast<double>(fa->t_ns - SequenceOptions{}.t0_ns);
    if (fa->cam_id != 1 || !s.faults[0].inWindow(t_s)) {
      EXPECT_TRUE(identical(fa->gray, fb.gray)) << "camera " << fa->cam_id << " at " << t_s;
      ++untouched;
      continue;
    }
    cv::Mat diff;
    cv::subtract(fb.gray, fa->gray, diff, cv::noArray(), CV_64F);
    cv::Scalar mean, stddev;
    cv::meanStdDev(diff, mean, stddev);
    std::printf("[ camera_noise ] frame at %.2f s: difference mean %.3f, std %.3f (sigma %.1f)\n",
                t_s, mean[0], stddev[0], kSigma);
    // Rounding adds 1/12 DN^2 and clipping at 0 and 255 takes a little off.
    EXPECT_NEAR(stddev[0], kSigma, 0.1 * kSigma);
    EXPECT_NEAR(mean[0], 0.0, 0.3);
    ++noisy;
  }
  EXPECT_EQ(noisy, 4);
  EXPECT_GT(untouched, 40);
}

TEST(CameraNoiseFault, YamlReadsAndWritesIt) {
  const std::string yaml = "base: " + scenarioDir() +
                           "/turning.yaml\n"
                           "faults:\n"
                           "  - {type: camera_noise, camera: 2, start_s: 1.5, duration_s: 0.5, "
                           "sigma_dn: 12}\n";
  const Result<Scenario> s = parseScenarioYaml(yaml, "noise.yaml", scenarioDir());
  ASSERT_TRUE(s.ok()) << s.error();
  ASSERT_EQ(s->faults.size(), 1u);
  const ScenarioFault& f = s->faults[0];
  EXPECT_EQ(f.type, FaultType::kCameraNoise);
  EXPECT_EQ(f.camera, 2);
  EXPECT_EQ(f.start_s, 1.5);
  EXPECT_EQ(f.duration_s, 0.5);
  EXPECT_EQ(f.sigma_dn, 12.0);
  const Result<Scenario> back = parseScenarioYaml(scenarioToYaml(*s), "written");
  ASSERT_TRUE(back.ok()) << back.error();
  ASSERT_EQ(back->faults.size(), 1u);
  EXPECT_EQ(back->faults[0].sigma_dn, 12.0);
  EXPECT_EQ(back->faults[0].camera, 2);

  const Result<Scenario> missing = parseScenarioYaml(
      "base: " + scenarioDir() +
          "/turning.yaml\nfaults:\n  - {type: camera_noise, camera: 0, start_s: 1, "
          "duration_s: 1}\n",
      "missing.yaml", scenarioDir());
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().find("faults[0].sigma_dn"), std::string::npos) << missing.error();
}

}  // namespace
}  // namespace omnilivo::fault_test
