#pragma once
// SequenceSimulator: a Scenario as the estimator's measurement stream, in stamp order, with its
// ground truth. Nothing touches the disk (sequence_writer.h writes it out).
//
// Timing (scenario time t_s in [0, D], stamps t_ns = t0_ns + round(t_s * 1e9)):
//  * IMU: t_s = k / rate (imu_sim.h); truth T_w_b, v_w, omega_b and the biases at every sample.
//  * LiDAR: scan k covers [k T, (k + 1) T) (T = 1 / rate); only whole scans ending by D. Every
//    point is cast from the sensor pose T_w_b(t) * T_b_l at its own time (lidar_sim.h), so the
//    motion distortion is real. Intensity is rounded to an integer in [0, 255], as Livox reports
//    reflectivity, so that bag formats carry it exactly.
//  * Cameras: trigger k at t_s = k / rate for all cameras at once (Eq. 3), see camera_rig_sim.h
//    for lights, exposure schedules and auto-exposure.
// Order: increasing t_ns; at equal stamps IMU, then LiDAR, then cameras by cam_id. The same
// scenario, seed and options give bit-identical measurements.
// Faults (scenario.faults, sim/faults/sequence_faults.h) change the emitted measurements only:
// dropped IMU samples and scans are not emitted (a dropped IMU sample's truth neither), jittered
// IMU and offset camera stamps keep the stream order above, and the truths keep the true times.

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Geometry>

#include "estimator/core/status.h"
#include "estimator/pipeline/estimator_runner.h"  // SensorMeasurement, MeasurementSource
#include "estimator/types/measurement.h"
#include "estimator/types/rig.h"
#include "sim/faults/sequence_faults.h"
#include "sim/motion/imu_sim.h"
#include "sim/motion/trajectory.h"
#include "sim/scenario/scenario.h"
#include "sim/sensors/camera_rig_sim.h"
#include "sim/sensors/lidar_sim.h"
#include "sim/sensors/sensor_truth.h"
#include "sim/sequence/sequence_options.h"
#include "sim/world/mujoco_world.h"

namespace omnilivo {

/// One emitted measurement with its truth (imu for an ImuSample, camera for a CameraFrame).
struct SimStep {
  SensorMeasurement measurement;
  std::optional<ImuTruth> imu;
  std::optional<CameraTruth> camera;
};

/// Time spent per sensor (wall seconds, cumulative) and counts so far.
struct SequenceStats {
  int64_t imu_samples = 0, scans = 0, points = 0, images = 0;
  double imu_seconds = 0.0, lidar_seconds = 0.0, render_seconds = 0.0, formation_seconds = 0.0;
};

class SequenceSimulator {
 public:
  /// Resolves the scenario, builds its trajectory, loads the scene (a broken scene is an error
  /// carrying MuJoCo's message), the ray caster and the renderer as the options ask.
  static Result<std::unique_ptr<SequenceSimulator>> create(const Scenario& scenario,
                                                           const SequenceOptions& options = {});
  SequenceSimulator(const SequenceSimulator&) = delete;
  SequenceSimulator& operator=(const SequenceSimulator&) = delete;

  /// The next measurement and its truth; false at the end or on a failure (see error()).
  bool next(SimStep& step);
  /// The same without the truth: the shape of MeasurementSource (estimator_runner.h).
  bool next(SensorMeasurement& m);
  /// A MeasurementSource pulling from this simulator (which must outlive it).
  MeasurementSource asSource();

  const std::string& error() const { return error_; }
  const Scenario& scenario() const { return scenario_; }  // resolved
  const SequenceOptions& options() const { return options_; }
  const RigCalib& rig() const { return rig_; }
  const SplineTrajectory& trajectory() const { return *trajectory_; }
  /// Scheduled light names, the order of CameraTruth::light_factors.
  const std::vector<std::string>& light_names() const { return light_names_; }
  int64_t t_begin_ns() const { return options_.t0_ns; }
  int64_t t_end_ns() const;
  double duration_s() const { return scenario_.duration_s(); }
  /// Scenario time of the last emitted measurement (progress).
  double done_s() const;
  const SequenceStats& stats() const { return stats_; }
  /// What the scenario's faults did so far.
  const FaultStats& fault_stats() const { return faults_->stats(); }
  /// Scenario time of a stamp.
  double toScenarioSeconds(int64_t t_ns) const;

 private:
  SequenceSimulator() = default;
  int64_t stamp(double t_s) const;
  bool fetchImu();
  bool emitScan(SimStep& step);
  bool runTrigger();
  bool fail(const std::string& message);

  Scenario scenario_;
  SequenceOptions options_;
  RigCalib rig_;
  std::unique_ptr<SplineTrajectory> trajectory_;
  std::unique_ptr<MujocoWorld> world_;
  std::unique_ptr<ImuSimulator> imu_;
  std::unique_ptr<LidarSimulator> lidar_;
  std::unique_ptr<CameraRigSimulator> cameras_;
  std::vector<std::string> light_names_;
  std::unique_ptr<FaultInjector> faults_;

  std::optional<SimStep> imu_step_;  // the next IMU sample with its truth
  int64_t imu_k_ = 0;                // index of the sample after imu_step_
  int64_t scan_k_ = 0, scan_count_ = 0, trigger_k_ = 0, trigger_count_ = 0;
  std::deque<SimStep> pending_;  // camera frames not yet emitted, by stamp
  int64_t last_t_ns_ = 0;
  SequenceStats stats_;
  std::string error_;
};

/// A whole sequence in memory (tests): the resolved scenario, rig, the measurements in stream
/// order, and the truths in their own streams' order.
struct SimulatedSequence {
  Scenario scenario;
  RigCalib rig;
  std::vector<std::string> light_names;
  std::vector<SensorMeasurement> measurements;
  std::vector<ImuTruth> imu_truth;
  std::vector<CameraTruth> camera_truth;
  SequenceStats stats;
  FaultStats fault_stats;
};

Result<SimulatedSequence> simulateSequence(const Scenario& scenario,
                                           const SequenceOptions& options = {});

}  // namespace omnilivo
