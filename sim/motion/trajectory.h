#pragma once
// Ground-truth body trajectory of a scenario: timed waypoints -> C2 SE(3) cubic B-spline.
//
// How the spline is fitted (the contract): the waypoints are first joined by a C2 reference curve
// (a natural cubic spline per coordinate in position and in unwrapped Z-Y-X yaw/pitch/roll),
// which passes through every waypoint exactly. The reference is sampled at the knot times
// t_k = t_first + k * knot_dt, and the B-spline's control points are solved so the B-spline passes
// through those samples (BSplineSE3::interpolateKnots). Hence:
//   * waypoints whose times lie on the knot grid are met to solver precision (< 1e-9 m, rad);
//   * between knots the B-spline departs from the reference by O(knot_dt^4 * 4th derivative):
//     for walking-like waypoints 0.5-2 s apart (steps <= 1 m, <= 45 deg) and knot_dt = 0.05 s
//     the error at off-grid waypoints stays well below the 1 mm and 0.05 deg that the tests
//     (tests/sim/motion/trajectory_test.cpp) assert.
// The valid time range is [t_begin, t_end] with t_begin = first waypoint time and t_end the
// first knot at or after the last waypoint. |pitch| must stay below 85 deg (Euler reference).

#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "estimator/core/status.h"
#include "sim/motion/bspline_se3.h"

namespace omnilivo {

/// One timed pose of the body B in the world W (t in seconds from the scenario start).
struct Waypoint {
  double t_s = 0.0;
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_w_b = Eigen::Matrix3d::Identity();
};

/// R = Rz(yaw) * Ry(pitch) * Rx(roll) (radians; body x forward, y left, z up).
Eigen::Matrix3d rotationFromYpr(double yaw, double pitch, double roll);
/// Inverse of rotationFromYpr: (yaw, pitch, roll) with pitch in [-pi/2, pi/2].
Eigen::Vector3d yprFromRotation(const Eigen::Matrix3d& R);
/// Convenience: a waypoint from position and yaw/pitch/roll (radians).
Waypoint waypointFromYpr(double t_s, const Eigen::Vector3d& p_w, double yaw, double pitch,
                         double roll);

class SplineTrajectory {
 public:
  /// Needs >= 2 waypoints, strictly increasing finite times, rotations orthonormal with
  /// |pitch| < 85 deg, and knot_dt_s > 0. Errors name the offending waypoint index and value.
  static Result<SplineTrajectory> fromWaypoints(const std::vector<Waypoint>& waypoints,
                                                double knot_dt_s);

  /// Pose and derivatives at t (seconds), clamped into [t_begin, t_end].
  PoseDerivatives State(double t_s) const { return spline_.evaluate(t_s); }
  PoseDerivatives stateAtNs(int64_t t_ns) const { return State(static_cast<double>(t_ns) * 1e-9); }

  double t_begin() const { return spline_.t_min(); }
  double t_end() const { return spline_.t_max(); }
  const BSplineSE3& spline() const { return spline_; }

 private:
  explicit SplineTrajectory(BSplineSE3 spline) : spline_(std::move(spline)) {}
  BSplineSE3 spline_;
};

}  // namespace omnilivo
