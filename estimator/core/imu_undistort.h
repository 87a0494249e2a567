#pragma once
// Backward propagation / motion compensation (FAST-LIO Sec. III-D): every LiDAR point, measured
// in frame L at its own time t_i, is moved into the body frame at the reference time t_k (the
// packet's trigger time) with the poses IMU propagation passed through:
//   p_bk = T_bk_w * T_w_bi * T_b_l * p_li,
// T_b_l (LiDAR -> body extrinsic) is applied here; the output is in the body frame B at t_k.
// Times outside the trajectory are extrapolated with the boundary pose's held input up to
// max_extrapolation_ns and held at that limit beyond it; both are counted.

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/core/imu_trajectory.h"

namespace omnilivo {

struct UndistortConfig {
  int64_t max_extrapolation_ns = 100'000'000;  // beyond this the boundary motion is not trusted
};

struct UndistortReport {
  int points = 0;
  int inside = 0;               // t_i within the trajectory
  int extrapolated_before = 0;  // t_i before its start (within the limit)
  int extrapolated_after = 0;   // t_i after its end (within the limit), e.g. points after t_k
  int clamped = 0;              // farther out than max_extrapolation_ns
  bool no_trajectory = false;   // the trajectory was empty: points only mapped by T_b_l
};

/// p_bk for each (p_l[i], t_ns[i]); p_l and t_ns have the same length (else nothing is done
/// and an empty vector is returned).
std::vector<Eigen::Vector3d> undistortToBody(const ImuTrajectory& trajectory, int64_t t_ref_ns,
                                             const std::vector<Eigen::Vector3d>& p_l,
                                             const std::vector<int64_t>& t_ns,
                                             const Eigen::Isometry3d& T_b_l,
                                             const UndistortConfig& config = {},
                                             UndistortReport* report = nullptr);

/// The same for MeasurementPacket::points (TimedPoint: members point.p_l and t_ns), in order.
template <typename TimedPointRange>
std::vector<Eigen::Vector3d> undistortTimedPoints(const ImuTrajectory& trajectory, int64_t t_ref_ns,
                                                  const TimedPointRange& points,
                                                  const Eigen::Isometry3d& T_b_l,
                                                  const UndistortConfig& config = {},
                                                  UndistortReport* report = nullptr) {
  std::vector<Eigen::Vector3d> p_l;
  std::vector<int64_t> t_ns;
  p_l.reserve(points.size());
  t_ns.reserve(points.size());
  for (const auto& tp : points) {
    p_l.push_back(tp.point.p_l.template cast<double>());
    t_ns.push_back(tp.t_ns);
  }
  return undistortToBody(trajectory, t_ref_ns, p_l, t_ns, T_b_l, config, report);
}

}  // namespace omnilivo
