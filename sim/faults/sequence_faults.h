#pragma once
// FaultInjector: applies a scenario's `faults` (sim/scenario/scenario.h) to the measurements the
// SequenceSimulator emits. Deterministic: the IMU drop and jitter draws come from their own
// sensorSeed(seed, "fault_imu_drop" / "fault_imu_jitter") streams, one draw per IMU sample in
// stream order, and camera_noise draws from a stream seeded by the camera and the trigger time
// (a frame's noise does not depend on the frames before it), so the same scenario and seed give
// the same faults and the clean streams are untouched. The truths (ImuTruth, CameraTruth) are not
// changed: they keep the true times. corrupt_message is not applied here (an in-memory stream
// cannot carry a broken message): the sequence writer appends it to the written bag
// (sim/faults/bag_corruption.h).

#include <cstdint>
#include <random>
#include <vector>

#include "estimator/types/measurement.h"
#include "sim/scenario/scenario.h"

namespace omnilivo {

/// What the faults did so far (counts of the stream the simulator emitted).
struct FaultStats {
  int64_t imu_dropped = 0, imu_jittered = 0, scans_dropped = 0;
  int64_t images_black = 0, images_saturated = 0, images_offset = 0, images_noisy = 0;
};

class FaultInjector {
 public:
  /// `imu_period_s` bounds the jitter so that IMU stamps stay strictly increasing.
  FaultInjector(const std::vector<ScenarioFault>& faults, uint64_t seed, double imu_period_s);

  bool empty() const { return faults_.empty(); }
  /// Whether the scan covering [t_begin_s, t_end_s) falls into a LiDAR dropout (it is dropped).
  bool dropScan(double t_begin_s, double t_end_s);
  /// false: the sample is dropped. Otherwise its stamp may be jittered (values stay those of
  /// the true time).
  bool applyImu(ImuSample* sample);
  /// Black / saturated / noisy image and stamp offset of a frame triggered at scenario time t_s.
  void applyCamera(double t_s, CameraFrame* frame);
  /// The most negative camera stamp offset (<= 0): frames of a trigger may be stamped this much
  /// before it, so the simulator runs triggers that early.
  int64_t minCameraOffsetNs() const;

  const FaultStats& stats() const { return stats_; }

 private:
  std::vector<ScenarioFault> faults_;
  uint64_t seed_;
  double imu_period_s_;
  std::mt19937_64 drop_rng_, jitter_rng_;
  FaultStats stats_;
};

/// The stamp offset (ns) of a camera's frames: the sum of its camera_time_offset faults.
int64_t cameraOffsetNs(const std::vector<ScenarioFault>& faults, int camera);

}  // namespace omnilivo
