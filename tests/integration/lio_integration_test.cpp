// LIO-only integration on simulated sequences: the `turning` and `handheld` scenarios at their CI
// size, cameras off, are simulated in memory (Embree LiDAR with per-point poses, Kalibr-noise IMU)
// and run through the estimator with the default preset; the trajectory must have ATE RMSE under
// 5 cm after SE3 alignment. Prints ATE, RPE, outcomes, timings and the process's peak RSS.

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "estimator/io/estimator_config_yaml.h"
#include "estimator/pipeline/estimator_runner.h"
#include "tests/integration/sim_lio_sequence.h"
#include "validation/metrics/evaluate.h"

namespace omnilivo {
namespace {

using integration::SimLioSequence;

double peakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // Linux: kB
}

MeasurementSource sourceOf(SimLioSequence& sim) {
  return [&sim](SensorMeasurement& m) { return sim.next(m); };
}

EstimatorConfig defaultPreset() {
  Result<EstimatorConfig> config =
      loadEstimatorConfig(std::string(OMNILIVO_SOURCE_DIR) + "/estimator/config/default.yaml");
  EXPECT_TRUE(config.ok()) << config.error();
  EstimatorConfig c = config.ok() ? *config : EstimatorConfig{};
  c.vision.enabled = false;
  return c;
}

struct Figures {
  double ate_rmse_m = NAN;
};

/// Runs the estimator over the sequence and prints ATE, RPE, timings and the peak RSS.
Figures runAndEvaluate(SimLioSequence& sim, RunSummary* out) {
  Figures fig;
  RunSummary& s = *out;
  s = runEstimator(sourceOf(sim), sim.rig(), defaultPreset());
  EXPECT_TRUE(sim.error().empty()) << sim.error();
  std::printf("%s", formatReport(s.estimator).c_str());
  if (s.trajectory.size() < 20) {
    ADD_FAILURE() << "only " << s.trajectory.size() << " poses";
    return fig;
  }
  Trajectory gt;
  for (const StampedPose& p : s.trajectory) gt.push_back(StampedPose{p.t_ns, sim.truthAt(p.t_ns)});
  auto eval = evaluate(gt, s.trajectory);
  if (!eval.ok()) {
    ADD_FAILURE() << eval.error();
    return fig;
  }
  const double rpe = eval->rpe.empty() ? NAN : eval->rpe.front().translation_m.rmse;
  const std::string& name = sim.name();
  std::printf(
      "[ %s ] %.1f s, %zu poses over %.1f m: ATE (SE3) rmse %.4f m, max %.4f m, rot rmse %.3f "
      "deg; RPE(1 m) rmse %.4f m\n",
      name.c_str(), sim.duration_s(), s.trajectory.size(), eval->gt_path_length_m,
      eval->ate.translation_m.rmse, eval->ate.translation_m.max, eval->ate.rotation_deg.rmse, rpe);
  std::printf(
      "[ %s ] per frame: mean %.2f ms, p95 %.2f ms; LiDAR update mean %.2f ms, p95 %.2f "
      "ms (wall); peak RSS of the process %.1f MB\n",
      name.c_str(), RunSummary::mean(s.frame_ms), RunSummary::percentile(s.frame_ms, 0.95),
      RunSummary::mean(s.update_ms), RunSummary::percentile(s.update_ms, 0.95), peakRssMb());
  fig.ate_rmse_m = eval->ate.translation_m.rmse;
  return fig;
}

class LioIntegration : public ::testing::TestWithParam<std::string> {};

TEST_P(LioIntegration, CiSequenceLioOnlyAteUnder5cm) {
  auto seq = SimLioSequence::create(GetParam());
  ASSERT_TRUE(seq.ok()) << seq.error();
  SimLioSequence& sim = **seq;
  ASSERT_TRUE(sim.rig().cameras.empty());
  std::printf("[ %s ] simulated in %.1f s\n", sim.name().c_str(), sim.simulation_seconds());
  RunSummary s;
  const Figures fig = runAndEvaluate(sim, &s);
  EXPECT_LT(fig.ate_rmse_m, 0.05);
  // Every packet after the IMU initialisation gets a pose.
  EXPECT_EQ(s.estimator.count(FrameOutcome::kTooFewResiduals), 0);
  EXPECT_EQ(s.estimator.count(FrameOutcome::kUpdateFailed), 0);
}

// The full-size sequences (ATE, peak memory printed), streamed from the simulator so that
// the RSS is the estimator's and not the stored sequence's. Minutes, not seconds: only with
//   OMNILIVO_FULL_SIZE=<scenario>[,<scenario>...] ./tests/test_integration
TEST(LioIntegrationFullSize, StreamedFromTheSimulator) {
  const char* env = std::getenv("OMNILIVO_FULL_SIZE");
  if (env == nullptr || *env == '\0') GTEST_SKIP() << "set OMNILIVO_FULL_SIZE=turning,...";
  std::string list = env;
  size_t begin = 0;
  while (begin <= list.size()) {
    const size_t end = std::min(list.find(',', begin), list.size());
    const std::string name = list.substr(begin, end - begin);
    begin = end + 1;
    if (name.empty()) continue;
    integration::SimLioOptions options;
    options.full_size = true;
    options.keep_measurements = false;
    auto seq = SimLioSequence::create(name, options);
    ASSERT_TRUE(seq.ok()) << seq.error();
    RunSummary s;
    const Figures fig = runAndEvaluate(**seq, &s);
    EXPECT_LT(fig.ate_rmse_m, 0.10) << name;
  }
}

INSTANTIATE_TEST_SUITE_P(Sim, LioIntegration, ::testing::Values("turning", "handheld"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

}  // namespace
}  // namespace omnilivo
