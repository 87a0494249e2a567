#pragma once
// runDrawn: a scenario simulated in process (SequenceSimulator, streamed: no image is kept) and
// the full estimator run on the stream (runEstimator with the preset, vision as asked), keeping
// what the properties check against the simulator's truth: per packet the FrameStats, the
// posterior pose and covariance, and the true body state at that stamp; every camera frame's true
// exposure; the noise settings. Deterministic: the same scenario and options give the same run.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/core/state.h"
#include "estimator/pipeline/estimator_config.h"
#include "estimator/pipeline/estimator_stats.h"
#include "estimator/types/rig.h"
#include "estimator/types/trajectory.h"
#include "sim/faults/sequence_faults.h"
#include "sim/motion/trajectory.h"
#include "sim/scenario/scenario.h"
#include "sim/sensors/sensor_truth.h"
#include "sim/sequence/sequence_simulator.h"
#include "tests/drawn/drawn_run_options.h"

namespace omnilivo::drawn {

/// One packet's result with the truth at its stamp.
struct DrawnFrame {
  FrameStats stats;
  bool has_pose = false;
  NavState state;                                                // posterior at t_sync (has_pose)
  Eigen::MatrixXd covariance;                                    // its covariance (has_pose)
  Eigen::Isometry3d T_w_b_true = Eigen::Isometry3d::Identity();  // at stats.t_ns
  Eigen::Vector3d v_w_true = Eigen::Vector3d::Zero();
};

/// The noise the sequence was simulated with.
struct DrawnNoise {
  ImuSimConfig imu;
  double lidar_range_noise_m = 0.0;
  double image_noise_sigma_dn = 0.0;
};

struct DrawnRun {
  std::string error;  // empty: simulated and estimated
  Scenario scenario;  // resolved (what DIR/scenario.yaml of `omnilivo simulate` records)
  RigCalib rig;
  EstimatorConfig config;
  DrawnNoise noise;
  std::vector<DrawnFrame> frames;         // every packet, in order
  std::vector<CameraTruth> camera_truth;  // every camera frame, in stream order
  EstimatorReport report;
  std::string config_warning;
  FaultStats faults;
  SequenceStats sequence;
  int64_t t0_ns = 0;  // stamp of scenario time 0
  double wall_s = 0.0;
  std::shared_ptr<const SplineTrajectory> trajectory;

  bool ok() const { return error.empty(); }
  int numCameras() const { return static_cast<int>(rig.cameras.size()); }
  /// The true body pose at a stamp (the trajectory clamps beyond its ends).
  Eigen::Isometry3d truthAt(int64_t t_ns) const;
  /// The estimate (frames with a pose) and the truth at the same stamps.
  Trajectory estimate() const;
  Trajectory truthAtEstimates() const;
};

/// Simulates and estimates; a failure to set up or simulate is DrawnRun::error, not a throw.
DrawnRun runDrawn(const Scenario& scenario, const DrawnRunOptions& options);

/// The same, simulated and estimated again even when runDrawn keeps this run (determinism tests).
DrawnRun runDrawnUncached(const Scenario& scenario, const DrawnRunOptions& options);

/// Runs made and wall seconds spent by runDrawn in this process (the per-case time), and runs
/// handed out again: runDrawn keeps the last few runs and returns a copy for the same scenario
/// and options (shrinking retries cases whose changed draw the scenario does not use).
struct DrawnRunTally {
  int64_t runs = 0;
  double wall_s = 0.0;
  int64_t reused = 0;
};
DrawnRunTally drawnRunTally();
/// Counts a simulation made elsewhere (drawn_frames.h) as a run, for the shrinking budget.
void countDrawnRun(double wall_s);

}  // namespace omnilivo::drawn
