#pragma once
// A walking-person trajectory generator: the rig is carried along a polyline (corners rounded by
// circular fillets) at a walking speed with smooth (cosine) speed ramps, facing the walking
// direction, optionally with repeated fast look-around yaw turns and hand-held shake.
// Output: waypoints every sample_dt_s for SplineTrajectory::fromWaypoints (use sample_dt_s equal to
// the knot spacing so the spline passes through every generated sample).
//
// Timeline: standing still for static_start_s (no shake, no turns: lets estimators initialise),
// then walking. Closed paths are walked round and round; open paths to their end, where the
// walker stops, turns 180 deg in place (end_turn_rate_dps), and walks back, and so on.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "estimator/core/status.h"
#include "sim/motion/trajectory.h"

namespace omnilivo {

/// Look-around turns added to the walking heading: turn k starts at t_walk + k * interval_s and
/// rotates by sign_k * angle_deg over duration_s with a cosine profile (peak rate
/// angle * pi / (2 duration)); signs repeat +,-,-,+ so the offset stays within +-angle.
struct WalkTurns {
  double angle_deg = 0.0;  // 0: no turns
  double duration_s = 1.0;
  double interval_s = 4.0;  // >= duration_s
};

/// Hand-held shake: per axis a sum of three sinusoids with seeded random frequencies in
/// [freq_min_hz, freq_max_hz] and phases, peak amplitude pos_m (world x/y/z) and rot_deg
/// (roll/pitch/yaw), plus a vertical gait bob of bob_m at step_hz while walking.
struct WalkShake {
  double pos_m = 0.0;
  double rot_deg = 0.0;
  double bob_m = 0.0;
  double step_hz = 1.8;
  double freq_min_hz = 0.7;
  double freq_max_hz = 3.5;
};

struct WalkParams {
  std::vector<Eigen::Vector2d> path_xy;  // world x/y polyline, >= 2 points
  bool closed = false;
  double corner_radius_m = 1.0;  // reduced where a segment is too short for it
  double height_m = 1.4;         // body height above z = 0
  double speed_mps = 1.0;
  double ramp_s = 1.5;  // cosine speed ramp at every start and stop
  double static_start_s = 1.0;
  double end_turn_rate_dps = 90.0;  // mean rate of the 180-deg turn at the ends of open paths
  double pitch_deg = 0.0;           // constant body pitch (positive: nose down, Z-Y-X Euler)
  WalkTurns turns;
  WalkShake shake;
  double sample_dt_s = 0.05;
};

/// Waypoints on [0, duration_s] every sample_dt_s. Errors name the parameter and its value.
Result<std::vector<Waypoint>> generateWalk(const WalkParams& params, double duration_s,
                                           uint64_t seed);

}  // namespace omnilivo
