#pragma once
// A LiDAR gap through the estimator: the packets of a simulated sequence (camera triggers, as
// with vision on) run once with the vision step and once without (LIO only, the same packets, so
// both have a state at every gap frame), keeping after every packet the estimator's state (the
// posterior, or the IMU-propagated prior when the frame has no update) and the simulator's truth.
// The gap's error is taken after an SE(3) alignment on the frames before the gap (tunnel_test.cpp
// uses the same runs for its per-axis error).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimator/pipeline/estimator_config.h"
#include "estimator/pipeline/estimator_stats.h"
#include "tests/integration/sim_livo_sequence.h"

namespace omnilivo::integration {

/// One packet: what the estimator did, its position at t_sync and the true one.
struct GapFrame {
  int64_t t_ns = 0;
  FrameOutcome outcome = FrameOutcome::kWaitingImuInit;
  int points_in = 0;
  int vision_points = 0;   // VIO inliers at the posterior
  bool has_state = false;  // the IMU is initialised and the map started
  Eigen::Vector3d p_est = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_true = Eigen::Vector3d::Zero();
};

/// estimator/config/livo_sim.yaml with vision on or off.
EstimatorConfig livoSimConfig(bool vision);

/// Runs every packet of `seq` (camera-triggered) through an estimator with `config`; vision as the
/// config says.
std::vector<GapFrame> runThroughGap(const SimLivoSequence& seq, const EstimatorConfig& config);

/// Position error over the gap: the frames with a state and no LiDAR points after the first
/// frame with points; aligned (SE(3), Umeyama) on the updated frames before the gap.
struct GapError {
  int frames = 0;       // gap frames
  int vision_only = 0;  // ... with outcome vision_only
  double max_m = 0.0, rms_m = 0.0;
  double pre_gap_rms_m = 0.0;  // the aligned error of the frames the alignment used
  bool ok = false;             // a gap and an alignment were found
};
GapError gapError(const std::vector<GapFrame>& frames);

}  // namespace omnilivo::integration
