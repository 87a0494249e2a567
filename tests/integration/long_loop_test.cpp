// A loop walked three times (scenes/scenarios/turning.yaml: round the cupola's fountain, 90-deg
// yaw turns every 2.5 s) with the default preset: once the first lap has mapped the ground, the
// later laps revisit it: the visual map must stay flat, the voxel map must not grow, and the
// colored map's growth must die away. Counts, not times: the visual points
// and their observations, the voxel map's bytes and the colored map's points at the end of each
// lap, and a run with a small visual-point budget never holds more points than the budget.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "estimator/io/estimator_config_yaml.h"
#include "estimator/pipeline/estimator_runner.h"
#include "tests/integration/sim_livo_sequence.h"
#include "validation/metrics/alignment.h"

namespace omnilivo {
namespace {

using integration::SimLivoOptions;
using integration::SimLivoSequence;

// The walk: 1 s standing, 1.5 s ramp, then ~25 s per lap of the 4-m circle at 1 m/s.
constexpr double kLoopLapEndS[] = {27.5, 52.5, 77.5};
constexpr double kLoopDurationS = 78.0;
// Growth over a lap, relative to the size at its start. Measured at 320 px (the test prints
// them): visual points +6.2 % over the second lap, -7.7 % over the third (points the update keeps
// rejecting are retired and others take their cells); colored points +16 %, +7.7 % (the
// downsampled scans keep filling the 10-cm cells of the same surfaces); voxel map bytes fall (fits
// freeze). Asserted: the third lap's growth below these bounds and, for the colored map, at most
// kDecay of the second lap's.
constexpr double kVisualGrowthBound = 0.05;
constexpr double kVoxelGrowthBound = 0.02;
constexpr double kColoredGrowthBound = 0.15;
constexpr double kDecay = 0.7;
// A budget of half the first lap's points keeps the ATE within this factor of the free run's.
constexpr double kBudgetAteFactor = 1.5;

struct LapSizes {
  int64_t visual_points = 0, visual_observations = 0, voxel_map_bytes = 0, colored_points = 0;
  int max_visual_points = 0;  // over every frame of the run
  int64_t retired = 0;        // points retired after repeated rejections, whole run
  double ate_m = 0.0;         // SE(3)-aligned RMS position error of the whole run
};

std::vector<LapSizes> runLaps(const SimLivoSequence& seq, const EstimatorConfig& config) {
  std::vector<LapSizes> laps(std::size(kLoopLapEndS));
  int max_points = 0;
  int64_t retired = 0;
  const int64_t t0 = seq.measurements().empty() ? 0 : [&] {
    int64_t t = 0;
    std::visit([&](const auto& m) { t = m.t_ns; }, seq.measurements().front());
    return t;
  }();
  size_t next = 0;
  std::vector<Eigen::Vector3d> p_est, p_true;
  auto on_frame = [&](const FrameResult& frame) {
    if (frame.hasPose()) {
      p_est.push_back(frame.state.p_w);
      p_true.push_back(seq.truthAt(frame.stats.t_ns).translation());
    }
    max_points = std::max(max_points, frame.stats.vision.visual_map_points);
    retired += frame.stats.vision.points_retired;
    const double t_s = 1e-9 * static_cast<double>(frame.stats.t_ns - t0);
    for (size_t lap = 0; lap < laps.size(); ++lap) {
      if (t_s > kLoopLapEndS[lap]) continue;
      laps[lap].visual_points = frame.stats.vision.visual_map_points;
      laps[lap].visual_observations = frame.stats.memory.visual_observations;
      laps[lap].voxel_map_bytes = frame.stats.memory.voxel_map_bytes;
      laps[lap].colored_points = frame.stats.vision.colored_points;
      break;
    }
    return true;
  };
  auto source = [&](SensorMeasurement& m) {
    if (next >= seq.measurements().size()) return false;
    m = seq.measurements()[next++];
    return true;
  };
  runEstimator(source, seq.rig(), config, on_frame);
  const Result<SimilarityTransform> S = alignUmeyama(p_est, p_true, /*with_scale=*/false);
  double sum_sq = 0.0;
  for (size_t i = 0; S.ok() && i < p_est.size(); ++i)
    sum_sq += (S->apply(p_est[i]) - p_true[i]).squaredNorm();
  const double ate = S.ok() && !p_est.empty() ? std::sqrt(sum_sq / p_est.size()) : NAN;
  for (LapSizes& lap : laps) {
    lap.max_visual_points = max_points;
    lap.retired = retired;
    lap.ate_m = ate;
  }
  return laps;
}

double loopGrowth(int64_t before, int64_t after) {
  return before > 0 ? static_cast<double>(after - before) / static_cast<double>(before) : 1.0;
}

class LongLoop : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    SimLivoOptions options;
    options.duration_s = kLoopDurationS;
    options.max_image_width = 320;
    options.points_per_scan = 8000;
    auto seq = SimLivoSequence::create("turning", options);
    ASSERT_TRUE(seq.ok()) << seq.error();
    seq_ = std::move(*seq).release();
  }
  static void TearDownTestSuite() {
    delete seq_;
    seq_ = nullptr;
  }
  static EstimatorConfig preset() {
    Result<EstimatorConfig> c =
        loadEstimatorConfig(std::string(OMNILIVO_SOURCE_DIR) + "/estimator/config/default.yaml");
    EXPECT_TRUE(c.ok()) << c.error();
    return c.ok() ? *c : EstimatorConfig{};
  }
  static SimLivoSequence* seq_;
};
SimLivoSequence* LongLoop::seq_ = nullptr;

TEST_F(LongLoop, RevisitedGroundKeepsTheMapsFromGrowing) {
  ASSERT_NE(seq_, nullptr);
  const std::vector<LapSizes> laps = runLaps(*seq_, preset());
  for (size_t i = 0; i < laps.size(); ++i) {
    std::printf(
        "  lap %zu: visual points %lld (observations %lld), voxel map %.2f MB, colored "
        "points %lld\n",
        i + 1, static_cast<long long>(laps[i].visual_points),
        static_cast<long long>(laps[i].visual_observations),
        static_cast<double>(laps[i].voxel_map_bytes) / (1024.0 * 1024.0),
        static_cast<long long>(laps[i].colored_points));
  }
  const LapSizes& a = laps[0];
  const LapSizes& b = laps[1];
  const LapSizes& c = laps[2];
  std::printf(
      "  growth over laps 2 and 3: visual points %.4f %.4f, voxel map %.4f %.4f, colored "
      "points %.4f %.4f\n",
      loopGrowth(a.visual_points, b.visual_points), loopGrowth(b.visual_points, c.visual_points),
      loopGrowth(a.voxel_map_bytes, b.voxel_map_bytes),
      loopGrowth(b.voxel_map_bytes, c.voxel_map_bytes),
      loopGrowth(a.colored_points, b.colored_points),
      loopGrowth(b.colored_points, c.colored_points));
  ASSERT_GT(a.visual_points, 100);
  EXPECT_LT(loopGrowth(b.visual_points, c.visual_points), kVisualGrowthBound);
  EXPECT_GT(c.retired, 0);
  EXPECT_LT(loopGrowth(b.voxel_map_bytes, c.voxel_map_bytes), kVoxelGrowthBound);
  EXPECT_LT(loopGrowth(b.colored_points, c.colored_points), kColoredGrowthBound);
  EXPECT_LT(loopGrowth(b.colored_points, c.colored_points),
            kDecay * loopGrowth(a.colored_points, b.colored_points));
  // Each point keeps at most max_observations observations.
  EXPECT_LE(c.visual_observations, preset().vision.point.max_observations * c.visual_points);
}

TEST_F(LongLoop, ABudgetedRunNeverExceedsItsVisualPointBudget) {
  ASSERT_NE(seq_, nullptr);
  EstimatorConfig config = preset();
  const std::vector<LapSizes> free_run = runLaps(*seq_, config);
  const int budget = static_cast<int>(free_run[0].visual_points / 2);
  ASSERT_GT(budget, 50);
  config.vision.max_visual_points = budget;
  const std::vector<LapSizes> budgeted = runLaps(*seq_, config);
  std::printf(
      "  budget %d visual points: at most %d held, ATE %.2f mm; the free run %lld points "
      "after the third lap, ATE %.2f mm\n",
      budget, budgeted.back().max_visual_points, 1e3 * budgeted.back().ate_m,
      static_cast<long long>(free_run.back().visual_points), 1e3 * free_run.back().ate_m);
  EXPECT_LE(budgeted.back().max_visual_points, budget);
  // Eviction makes room: the budgeted map is still (nearly) full at the end, not frozen empty.
  EXPECT_GE(budgeted.back().visual_points, budget * 9 / 10);
  // And the estimate stays about as good as the free run's.
  EXPECT_LT(budgeted.back().ate_m, kBudgetAteFactor * free_run.back().ate_m);
}

}  // namespace
}  // namespace omnilivo
