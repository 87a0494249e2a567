#pragma once
// How a Scenario is turned into one simulated sequence: overrides (size, seed, duration, image
// size, LiDAR density), which sensors run, and the stamp origin. resolveScenario applies the
// overrides and returns the scenario exactly as simulated (what DIR/scenario.yaml records);
// sequenceRig is the calibration the estimator must be given for that sequence.

#include <cstdint>
#include <optional>

#include "estimator/core/status.h"
#include "estimator/types/rig.h"
#include "sim/scenario/scenario.h"

namespace omnilivo {

struct SequenceOptions {
  std::optional<ScenarioSize> size;  // overrides scenario.size
  std::optional<uint64_t> seed;      // overrides scenario.seed
  std::optional<double> duration_s;  // overrides the chosen size's duration (short test runs)
  // false: no camera is rendered (no OSMesa context is made) and the rig has no cameras (LIO).
  bool cameras = true;
  bool lidar = true;  // false: no scans (and no ray-caster BVH is built)
  // Resolution scale in (0, 1] for every camera: width, height, fx = fy and the principal point
  // scale alike (square pixels kept). max_image_width > 0 scales further so width <= it.
  double image_scale = 1.0;
  int max_image_width = 0;
  int lidar_points_per_scan = 0;  // > 0 overrides scenario.lidar.points_per_scan
  bool rgb = true;                // CameraFrame::rgb besides gray
  double image_noise_sigma_dn = 1.0;
  // Exposure time of exposure ratio t_c = 1 (image_formation.h). <= 0: the first camera's
  // scenario exposure_us, so that ratios are relative to the rig's base exposure.
  double nominal_exposure_us = 0.0;
  // Stamp of scenario time 0: every t_ns = t0_ns + round(t_s * 1e9). Not 0, because a ROS1 bag
  // cannot hold a record at time 0.
  int64_t t0_ns = 1'000'000'000;
  int render_threads = 2;  // llvmpipe threads (LP_NUM_THREADS, unless the environment sets it)
  int msaa_samples = -1;   // -1: the scene's <visual><quality offsamples> (MuJoCo's default 4)
};

/// The scenario with the options' overrides applied (size, seed, duration, scaled cameras,
/// LiDAR density, absolute scene path). Errors name the bad option value.
Result<Scenario> resolveScenario(const Scenario& scenario, const SequenceOptions& options);

/// makeRigCalib of the resolved scenario, without cameras when options.cameras is false.
RigCalib sequenceRig(const Scenario& resolved, const SequenceOptions& options);

/// Camera intrinsics scaled by s (cx' = (cx + 0.5) s - 0.5: pixel centres at integers).
ScenarioCamera scaleCamera(const ScenarioCamera& camera, double s);

}  // namespace omnilivo
