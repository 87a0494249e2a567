// The map stays bounded on a long run: a 65 s straight run down a 160 m corridor leaves old voxels
// behind; with the prune radius the map's root-voxel count reaches a plateau under a bound set by
// the geometry, while the same scans in an unpruned map keep growing. Prints the voxel count, the
// resident memory over time and the peak RSS (getrusage) of the process.

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <unordered_set>
#include <vector>

#include "estimator/lidar/map/voxel_map.h"  // VoxelKey
#include "estimator/pipeline/estimator.h"
#include "estimator/pipeline/estimator_runner.h"
#include "tests/pipeline/synthetic_lio.h"
#include "tests/pipeline/synthetic_scene.h"
#include "validation/metrics/evaluate.h"

namespace omnilivo {
namespace {

using testing_lio::SyntheticScene;
using testing_lio::SyntheticSceneOptions;

/// Resident set size now (VmRSS of /proc/self/status) in MB; NaN when unavailable.
double currentRssMb() {
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key) {
    if (key == "VmRSS:") {
      double kb = 0.0;
      in >> kb;
      return kb / 1024.0;
    }
    std::getline(in, key);
  }
  return NAN;
}

/// Peak resident set size of the process so far (getrusage, Linux reports kB) in MB.
double peakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

/// Straight down the corridor at 2 m/s after 1 s standing still, swaying gently in y and yaw.
Eigen::Isometry3d corridorWalk(double t) {
  const double tau = t - 1.0;
  const double e = testing_lio::smoothstep(tau, 3.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const double tt = std::max(tau, 0.0);
  T.translation() =
      Eigen::Vector3d(2.0 * testing_lio::smoothstepIntegral(tau, 3.0), 0.3 * e * std::sin(0.4 * tt),
                      1.2 + 0.05 * e * std::sin(0.7 * tt));
  T.linear() = Eigen::AngleAxisd(0.1 * e * std::sin(0.3 * tt), Eigen::Vector3d::UnitZ()).matrix();
  return T;
}

/// 65 s at 2000 points per scan, range noise 1 cm, IMU noise as the rig says.
SyntheticSceneOptions longRunOptions() {
  SyntheticSceneOptions o;
  o.duration_s = 65.0;
  o.points_per_scan = 2000;
  o.max_range_m = 40.0;
  o.range_noise_m = 0.01;
  o.gyro_noise_std = 2e-3;
  o.accel_noise_std = 2e-2;
  return o;
}

TEST(LioLongRun, MapVoxelCountStaysBoundedOnALongStraightRun) {
  constexpr double kPruneRadius = 20.0;
  constexpr double kVoxel = 0.5;
  constexpr double kLength = 160.0, kWidth = 4.0, kHeight = 3.0;
  const SyntheticSceneOptions o = longRunOptions();
  const SyntheticScene seq(testing_lio::corridorScene(kLength, kWidth, kHeight), corridorWalk, o);

  EstimatorConfig config;
  config.imu_init.window_s = 0.5;
  config.imu_init.min_samples = 50;
  config.lidar.noise.sigma_range_m = 0.01;
  config.map.voxel_size_m = kVoxel;
  config.map.prune_radius_m = kPruneRadius;
  config.map_cloud.enabled = true;  // scan_w feeds the unpruned reference map below

  // The root voxels the same registered scans would occupy in a map that is never pruned (the
  // counterfactual), as a set of keys only so that it does not weigh on the RSS figures.
  std::unordered_set<VoxelKey, VoxelKeyHash> unpruned;
  double rss_at_20s = NAN;
  std::vector<int64_t> voxels, voxels_unpruned;
  std::vector<double> seconds;
  const double rss_before = currentRssMb();
  double next_print_s = 0.0;
  const FrameCallback cb = [&](const FrameResult& f) {
    if (!f.hasPose()) return true;
    for (const Eigen::Vector3f& p : f.scan_w) {
      const Eigen::Vector3d k = (p.cast<double>() / kVoxel).array().floor();
      unpruned.insert(VoxelKey{static_cast<int64_t>(k.x()), static_cast<int64_t>(k.y()),
                               static_cast<int64_t>(k.z())});
    }
    voxels.push_back(f.stats.map_voxels);
    voxels_unpruned.push_back(static_cast<int64_t>(unpruned.size()));
    seconds.push_back(seq.secondsOf(f.stats.t_ns));
    if (std::isnan(rss_at_20s) && seconds.back() >= 20.0) rss_at_20s = currentRssMb();
    if (seconds.back() >= next_print_s) {
      std::printf(
          "[ long run ] t %5.1f s  x %6.1f m  map voxels %6lld  (unpruned %6zu)  RSS %.1f MB\n",
          seconds.back(), f.state.p_w.x(), static_cast<long long>(f.stats.map_voxels),
          unpruned.size(), currentRssMb());
      next_print_s += 10.0;
    }
    return true;
  };
  RunOptions run_options;
  run_options.keep_map_cloud = false;
  const RunSummary s =
      runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), config, cb, run_options);
  ASSERT_GT(voxels.size(), 500u);

  // Geometric bound: the surfaces within the prune sphere are at most a 2R + 2 voxel stretch of
  // the corridor's walls, floor and ceiling plus the pillars' sides there; a surface cuts at
  // most ~2 voxel layers (noise at voxel faces), so twice the area over voxel^2 bounds them.
  const double stretch = 2.0 * kPruneRadius + 2.0 * kVoxel;
  const double area =
      stretch * 2.0 * (kWidth + kHeight) + stretch / 3.0 * (2.0 * 0.6 * kHeight + 0.8 * kHeight);
  const double bound = 2.0 * area / (kVoxel * kVoxel);
  const int64_t max_pruned = *std::max_element(voxels.begin(), voxels.end());
  // Plateau: over the last third the pruned count grows by a small fraction of what the
  // unpruned map grows by. (Not a bound relative to the middle third: the walls lie on voxel
  // faces here, so the count swings widely with millimetre changes of the estimate.)
  const size_t third = voxels.size() / 3;
  const int64_t max_middle = *std::max_element(voxels.begin() + third, voxels.begin() + 2 * third);
  const int64_t max_last = *std::max_element(voxels.begin() + 2 * third, voxels.end());
  const int64_t unpruned_growth = voxels_unpruned.back() - voxels_unpruned[2 * third];
  std::printf(
      "[ long run ] %zu frames over %.0f s, %.0f m: map voxels max %lld (bound %.0f), middle "
      "third max %lld, last third max %lld; unpruned %lld (+%lld over the last third)\n",
      voxels.size(), seconds.back(), s.trajectory.back().T_w_b.translation().x(),
      static_cast<long long>(max_pruned), bound, static_cast<long long>(max_middle),
      static_cast<long long>(max_last), static_cast<long long>(voxels_unpruned.back()),
      static_cast<long long>(unpruned_growth));
  std::printf(
      "[ long run ] RSS before the run %.1f MB (the sequence is in memory), at 20 s "
      "%.1f MB, at the end %.1f MB; process peak (getrusage) %.1f MB\n",
      rss_before, rss_at_20s, currentRssMb(), peakRssMb());
  EXPECT_LT(static_cast<double>(max_pruned), bound);
  EXPECT_LT(static_cast<double>(max_last - max_middle),
            0.15 * static_cast<double>(unpruned_growth));
  // Without pruning the same scans go beyond the bound (so the check above can fail).
  EXPECT_GT(static_cast<double>(voxels_unpruned.back()), bound);

  // And the run stays accurate while the old map is dropped.
  auto eval = evaluate(seq.truthAt(s.trajectory), s.trajectory);
  ASSERT_TRUE(eval.ok()) << eval.error();
  std::printf(
      "[ long run ] ATE (SE3-aligned) rmse %.3f m, final position error %.3f m\n",
      eval->ate.translation_m.rmse,
      (s.trajectory.back().T_w_b.translation() - seq.poseAt(s.trajectory.back().t_ns).translation())
          .norm());
  EXPECT_LT(eval->ate.translation_m.rmse, 0.5);
  EXPECT_EQ(s.estimator.count(FrameOutcome::kTooFewResiduals), 0);
}

// Why the corridor drifts with the default map-error model, and the whole-state form that holds it.
// With map.model_map_error the update sees the pose relative to the map
// (lidar/update/map_error_update.h). The default takes the map's error m as shared by the pose rows
// of the prior only (the hold-out, Cov(δx, m) = E Σ_m): the velocity keeps its full correlation
// with the pose while the pose's variance relative to the map is small, so each scan reads as a
// precise velocity measurement and the velocity is believed far beyond its actual error (it stays
// low by many sigma); the filter lags the motion and the map follows it; in the initial_frame tilt
// gauge the lag grows until the pillars' points leave the 3-sigma gate. With map_error_whole_state
// the other states share m through their correlation with the pose (Cov(δx, m) = P E P_pp^-1 Σ_m):
// the velocity stays within a few sigma of the truth in both gauges. The built-in default stays the
// hold-out, as the handheld Monte Carlo ANEES rises with the whole state in each gauge; the presets
// (estimator/config/*.yaml) track the map's error by epoch instead (below).
/// The 160 m corridor in both tilt gauges with `configure`'s map-error model: ATE < 0.05 m and
/// final position error < 0.3 m each.
void corridorInBothTiltGauges(const char* label,
                              const std::function<void(EstimatorConfig*)>& configure) {
  const SyntheticSceneOptions o = longRunOptions();
  const SyntheticScene seq(testing_lio::corridorScene(160.0, 4.0, 3.0), corridorWalk, o);
  for (const TiltGauge gauge : {TiltGauge::kGravity, TiltGauge::kInitialFrame}) {
    EstimatorConfig config;
    config.imu_init.window_s = 0.5;
    config.imu_init.min_samples = 50;
    config.imu_init.prior.tilt_gauge = gauge;
    config.lidar.noise.sigma_range_m = 0.01;
    config.map.prune_radius_m = 20.0;
    configure(&config);
    const RunSummary s = runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), config);
    auto eval = evaluate(seq.truthAt(s.trajectory), s.trajectory);
    ASSERT_TRUE(eval.ok()) << eval.error();
    const double final_error = (s.trajectory.back().T_w_b.translation() -
                                seq.poseAt(s.trajectory.back().t_ns).translation())
                                   .norm();
    std::printf("[ long run ] %s, tilt gauge %s: ATE rmse %.4f m, final position error %.3f m\n",
                label, gauge == TiltGauge::kGravity ? "gravity" : "initial_frame",
                eval->ate.translation_m.rmse, final_error);
    EXPECT_LT(eval->ate.translation_m.rmse, 0.05);
    EXPECT_LT(final_error, 0.3);
  }
}

TEST(LioLongRun, WholeStateMapErrorHoldsTheCorridorInBothTiltGauges) {
  corridorInBothTiltGauges("map_error_whole_state", [](EstimatorConfig* c) {
    c->map.map_error_epochs = false;
    c->map.map_error_whole_state = true;
  });
}

// The tracked map error (map.map_error_epochs, lidar/update/map_epochs.h, the presets' model):
// Cov(δx, a_e) of every map epoch's anchor propagated and updated with the state, so the
// velocity's share of the map's error is the one it has, not the whole-state guess. The whole
// state over-states the correlation of old voxels (right for this corridor, where the matched
// voxels are young; wrong in the box room, where it is far less consistent: nees_test.cpp).
TEST(LioLongRun, TrackedMapEpochsHoldTheCorridorInBothTiltGauges) {
  corridorInBothTiltGauges("map_error_epochs",
                           [](EstimatorConfig* c) { c->map.map_error_epochs = true; });
}

}  // namespace
}  // namespace omnilivo
