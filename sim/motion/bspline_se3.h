#pragma once
// Uniform cumulative cubic B-spline on SO(3) x R^3 (split representation, as basalt's Se3Spline
// and Sommer et al., "Efficient Derivative Computation for Cumulative B-Splines on Lie Groups",
// CVPR 2020). C2 in position and orientation; analytic world velocity/acceleration and body
// angular velocity/acceleration.
//
// Control point i sits at time t0 + (i - 1) * dt. Segment s (t in [t0 + s dt, t0 + (s+1) dt))
// blends control points s..s+3:
//   p(t) = p_s + sum_{j=1..3} lambda_j(u) (p_{s+j} - p_{s+j-1})
//   R(t) = R_s * prod_{j=1..3} Exp(lambda_j(u) d_j),  d_j = Log(R_{s+j-1}^T R_{s+j})
// with u = (t - t0 - s dt) / dt and the cumulative cubic basis lambda_j. Valid on
// [t_min, t_max] = [t0, t0 + (N - 3) dt] for N >= 4 control points.

#include <vector>

#include <Eigen/Core>

#include "estimator/core/status.h"

namespace omnilivo {

/// Pose and its time derivatives at one instant (frames: world W, body B).
struct PoseDerivatives {
  double t_s = 0.0;
  Eigen::Matrix3d R_w_b = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_w = Eigen::Vector3d::Zero();      // d p_w / dt
  Eigen::Vector3d a_w = Eigen::Vector3d::Zero();      // d^2 p_w / dt^2
  Eigen::Vector3d omega_b = Eigen::Vector3d::Zero();  // dR/dt = R hat(omega_b)
  Eigen::Vector3d alpha_b = Eigen::Vector3d::Zero();  // d omega_b / dt (= R^T d(R omega_b)/dt)
};

class BSplineSE3 {
 public:
  /// Control points as described above; needs R_ctrl.size() == p_ctrl.size() >= 4, dt > 0.
  static Result<BSplineSE3> create(double t0_s, double dt_s, std::vector<Eigen::Matrix3d> R_ctrl,
                                   std::vector<Eigen::Vector3d> p_ctrl);

  /// Control points chosen so the spline passes through the given poses at the knot times
  /// t0 + k dt, k = 0..K-1 (K >= 2), with zero second difference at both ends (a "natural"
  /// end condition). Positions: exact banded solve. Rotations: relaxed fixed-point iteration on
  /// the knot residuals Log(R(t_k)^T R_k), to `rot_tol_rad` (default 1e-12).
  static Result<BSplineSE3> interpolateKnots(double t0_s, double dt_s,
                                             const std::vector<Eigen::Matrix3d>& R_knot,
                                             const std::vector<Eigen::Vector3d>& p_knot,
                                             double rot_tol_rad = 1e-12);

  /// Pose and derivatives at t (clamped into [t_min, t_max]).
  PoseDerivatives evaluate(double t_s) const;
  /// The same on segment `segment` (0..num_segments()-1) at u in [0, 1]: lets tests compare
  /// the two polynomial pieces meeting at a knot (C2 continuity).
  PoseDerivatives evaluateSegment(int segment, double u) const;

  int num_segments() const { return static_cast<int>(p_ctrl_.size()) - 3; }
  double t_min() const { return t0_s_; }
  double t_max() const { return t0_s_ + dt_s_ * static_cast<double>(p_ctrl_.size() - 3); }
  double dt() const { return dt_s_; }
  const std::vector<Eigen::Matrix3d>& rotation_controls() const { return R_ctrl_; }
  const std::vector<Eigen::Vector3d>& position_controls() const { return p_ctrl_; }

 private:
  BSplineSE3() = default;
  double t0_s_ = 0.0;
  double dt_s_ = 1.0;
  std::vector<Eigen::Matrix3d> R_ctrl_;
  std::vector<Eigen::Vector3d> p_ctrl_;
};

}  // namespace omnilivo
