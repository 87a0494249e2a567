// Map lock-out recovery: when too few points of a scan find a plane (here: the scene jumps by ~1 m
// at one instant, so the LiDAR suddenly sees surfaces that are not in the map while the IMU motion
// stays smooth), the LiDAR update must neither diverge nor freeze the map. The estimator detects it
// (matched points < lidar.min_residuals), skips the update (outcome kTooFewResiduals, counted), and
// still inserts the scan at the propagated pose, so that the next frames find planes again and
// update normally. That last step is in estimator.cpp (runPipeline: insertScan when updateWithScan
// fails with kTooFewResiduals).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "estimator/pipeline/estimator.h"
#include "estimator/pipeline/estimator_runner.h"
#include "tests/pipeline/synthetic_lio.h"
#include "tests/pipeline/synthetic_scene.h"

namespace omnilivo {
namespace {

using testing_lio::SyntheticScene;
using testing_lio::SyntheticSceneOptions;

/// A smooth walk around the box room after 1 s standing still (the motion of synthetic_lio.h).
Eigen::Isometry3d roomWalk(double t) {
  const double tau = t - 1.0;
  const double e = testing_lio::smoothstep(tau, 1.5);
  const double tt = std::max(tau, 0.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(1.5 * e * (1.0 - std::cos(0.8 * tt)), e * std::sin(1.1 * tt),
                                    1.2 + 0.2 * e * std::sin(1.7 * tt));
  T.linear() = (Eigen::AngleAxisd(0.6 * e * std::sin(0.9 * tt), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(0.15 * e * std::sin(1.3 * tt), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(0.1 * e * std::sin(1.6 * tt), Eigen::Vector3d::UnitX()))
                   .matrix();
  return T;
}

struct FrameRecord {
  double t_s = 0.0;
  FrameOutcome outcome = FrameOutcome::kWaitingImuInit;
  int points_used = 0;
  int residuals = 0;
  int64_t map_voxels = 0;
  double position_error_m = NAN;  // of the estimator's state after the frame
};

constexpr double kShiftAt = 3.0;

/// The box room jumps by (1.3, -1.1, 0.9) m at 3 s, after 0.15 s without LiDAR returns.
SyntheticScene jumpSequence() {
  SyntheticSceneOptions o;
  o.duration_s = 6.0;
  o.range_noise_m = 0.005;
  o.gyro_noise_std = 2e-3;
  o.accel_noise_std = 2e-2;
  o.shift_at_s = kShiftAt;
  o.shift_w = Eigen::Vector3d(1.3, -1.1, 0.9);  // every surface moves by 1 m or more
  o.blank_from_s = kShiftAt - 0.15;             // so no packet straddles the jump
  o.blank_to_s = kShiftAt;
  return SyntheticScene(testing_lio::boxRoomScene(), roomWalk, o);
}

EstimatorConfig lockoutConfig() {
  EstimatorConfig c;
  c.imu_init.window_s = 0.5;
  c.imu_init.min_samples = 50;
  return c;
}

std::vector<FrameRecord> runJump(const SyntheticScene& seq, const EstimatorConfig& config,
                                 RunSummary* summary) {
  std::vector<FrameRecord> frames;
  const FrameCallback cb = [&](const FrameResult& f) {
    FrameRecord r;
    r.t_s = seq.secondsOf(f.stats.t_ns);
    r.outcome = f.stats.outcome;
    r.points_used = f.stats.points_used;
    r.residuals = f.stats.residuals;
    r.map_voxels = f.stats.map_voxels;
    // The state after the frame: posterior when updated, propagated when skipped.
    if (f.hasPose()) {
      r.position_error_m = (f.state.p_w - seq.poseAt(f.stats.t_ns).translation()).norm();
    }
    frames.push_back(r);
    return true;
  };
  *summary = runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), config, cb);
  for (const FrameRecord& r : frames) {
    if (r.t_s < kShiftAt - 0.3 || r.t_s > kShiftAt + 0.6) continue;
    std::printf(
        "[ lock-out ] t %.2f s  %-18s used %5d residuals %5d  map voxels %5lld  "
        "error %.4f m\n",
        r.t_s, toString(r.outcome), r.points_used, r.residuals,
        static_cast<long long>(r.map_voxels), r.position_error_m);
  }
  return frames;
}

/// Recovery: from 0.5 s after the jump every frame updates with most points matched, and the
/// error never leaves a few centimetres.
void expectRecovered(const std::vector<FrameRecord>& frames) {
  double max_error = 0.0;
  int late_frames = 0;
  for (const FrameRecord& r : frames) {
    if (std::isfinite(r.position_error_m)) max_error = std::max(max_error, r.position_error_m);
    if (r.t_s < kShiftAt + 0.5) continue;
    ++late_frames;
    EXPECT_EQ(r.outcome, FrameOutcome::kUpdated) << "t " << r.t_s;
    EXPECT_GT(r.residuals, r.points_used / 2) << "t " << r.t_s;
  }
  EXPECT_GT(late_frames, 20);
  std::printf("[ lock-out ] max position error over the run %.4f m\n", max_error);
  EXPECT_LT(max_error, 0.05);
}

TEST(LioLockout, RecoversAfterAJumpIntoUnmappedSpace) {
  const SyntheticScene seq = jumpSequence();
  RunSummary s;
  const std::vector<FrameRecord> frames = runJump(seq, lockoutConfig(), &s);
  ASSERT_FALSE(frames.empty());
  // The jump happens: the first packet after it finds (almost) no plane.
  int min_matched = 1 << 30;
  for (const FrameRecord& r : frames) {
    if (r.t_s > kShiftAt && r.t_s < kShiftAt + 0.3 && r.points_used > 0) {
      min_matched = std::min(min_matched, r.residuals);
    }
  }
  EXPECT_LT(min_matched, 100);
  expectRecovered(frames);
}

TEST(LioLockout, LockedOutScansAreCountedAndStillBuildTheMap) {
  // With min_residuals well above the chance matches of the jump (~20 of ~2000 points), the
  // first packets after it are locked out: the update is skipped and counted, the scan is still
  // inserted at the propagated pose, and the next packets match it and update again.
  const SyntheticScene seq = jumpSequence();
  EstimatorConfig config = lockoutConfig();
  config.lidar.min_residuals = 300;
  RunSummary s;
  const std::vector<FrameRecord> frames = runJump(seq, config, &s);
  ASSERT_FALSE(frames.empty());
  EXPECT_GE(s.estimator.count(FrameOutcome::kTooFewResiduals), 1);
  int64_t voxels_before = -1;
  bool grew = false, seen = false;
  for (const FrameRecord& r : frames) {
    if (r.outcome == FrameOutcome::kTooFewResiduals && !seen) {
      seen = true;
      grew = r.map_voxels > voxels_before;
    }
    voxels_before = r.map_voxels;
  }
  ASSERT_TRUE(seen);
  // A locked-out scan is inserted at the propagated pose, so the map grows into the new area
  // (without that the map freezes and every later frame is locked out too).
  EXPECT_TRUE(grew) << "the first locked-out frame did not grow the map";
  expectRecovered(frames);
}

}  // namespace
}  // namespace omnilivo
