#pragma once
// A configurable analytic LiDAR-inertial sequence (no simulator) for the long-run, lock-out and
// benchmark tests: a scene of axis-aligned boxes (rooms/corridors seen from inside, solids seen
// from outside), any smooth body motion given as a pose function (velocity, acceleration and
// body rate by central differences, h = 0.1 ms), an IMU sampled from it with optional white
// noise, and a MID360-like LiDAR (elevation -7..52 deg) whose every point is cast from the pose
// at its own time (the stream of synthetic_stream.h). The scene can be displaced at one instant
// (`shift_at_s`): from then on the LiDAR sees the same scene moved by `shift_w` while the IMU
// motion stays smooth, i.e. the estimator meets surfaces that are not in its map (a "jump into
// unmapped space"); with a blank LiDAR interval just before the jump, no packet straddles it
// (packets take the points nearest their trigger, Eq. 2, so a packet would otherwise hold old
// surfaces too).
// The motion must start level with yaw 0 and stand still for the IMU initialisation; the
// estimator's world is then the scene's world translated to the start position.

#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Geometry>

#include "estimator/pipeline/estimator_runner.h"
#include "estimator/types/rig.h"
#include "estimator/types/trajectory.h"
#include "tests/pipeline/synthetic_stream.h"

namespace omnilivo::testing_lio {

/// T_w_b at scenario time t (seconds from the start of the sequence).
using PoseFunction = std::function<Eigen::Isometry3d(double t_s)>;

struct SyntheticSceneOptions : SyntheticStreamOptions {
  double max_range_m = 60.0;  // rays with a longer hit give no point
  double shift_at_s = -1.0;   // < 0: the scene never moves
  Eigen::Vector3d shift_w = Eigen::Vector3d::Zero();
  // Rays at times in [blank_from_s, blank_to_s) give no point (a blinded or covered sensor).
  double blank_from_s = -1.0, blank_to_s = -1.0;
};

class SyntheticScene {
 public:
  SyntheticScene(std::vector<SceneBox> boxes, PoseFunction T_w_b_at,
                 const SyntheticSceneOptions& options = {});

  const SyntheticSceneOptions& options() const { return options_; }
  const RigCalib& rig() const { return rig_; }
  const std::vector<SensorMeasurement>& stream() const { return stream_; }
  /// T_w_b at t_ns in the estimator's world (origin at the start position).
  Eigen::Isometry3d poseAt(int64_t t_ns) const;
  /// The true poses at the stamps of `est`, in the estimator's world.
  Trajectory truthAt(const Trajectory& est) const;
  /// First hit of a ray with the (unshifted) scene; -1 when none.
  double castRay(const Eigen::Vector3d& o_w, const Eigen::Vector3d& d_w) const;
  double secondsOf(int64_t t_ns) const { return static_cast<double>(t_ns - options_.t0_ns) * 1e-9; }

 private:
  std::vector<SceneBox> boxes_;
  PoseFunction T_w_b_at_;
  SyntheticSceneOptions options_;
  Eigen::Vector3d start_w_ = Eigen::Vector3d::Zero();
  RigCalib rig_;
  std::vector<SensorMeasurement> stream_;
};

/// Quintic smoothstep 0 -> 1 over [0, T] and its integral (the distance of a speed ramp).
double smoothstep(double tau, double T);
double smoothstepIntegral(double tau, double T);

/// A straight corridor along +x from x = -5 to x = length_m (walls at y = +-width/2, floor 0,
/// ceiling height), with pillars every `pillar_spacing_m` alternating between the walls (so the
/// motion along the corridor is observable).
std::vector<SceneBox> corridorScene(double length_m, double width_m = 4.0, double height_m = 3.0,
                                    double pillar_spacing_m = 3.0);

}  // namespace omnilivo::testing_lio
