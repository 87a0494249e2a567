#pragma once
// The body poses that IMU propagation passed through over one interval (FAST-LIO's IMUpose),
// kept so that a scan can be undistorted point by point (imu_undistort.h). Between two poses
// the motion is the one the propagation integrated (imu_propagation.h), for any dt = t - t_j:
//   R(t) = R_j Exp(omega_b dt),  a_w = R_j Exp(omega_b dt / 2) acc_b + g_w,
//   p(t) = p_j + v_j dt + a_w dt^2 / 2,
// so the poses are reproduced exactly at the step boundaries.

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace omnilivo {

struct ImuPose {
  int64_t t_ns = 0;
  Eigen::Matrix3d R_w_b = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_b = Eigen::Vector3d::Zero();  // bias-corrected rate held from t_ns on
  Eigen::Vector3d acc_b = Eigen::Vector3d::Zero();    // bias-corrected specific force, held
  Eigen::Vector3d g_w = Eigen::Vector3d::Zero();      // gravity of the state

  /// T_w_b at t_ns + dt_ns under the held input (dt_ns may be negative).
  Eigen::Isometry3d after(int64_t dt_ns) const;
  /// after(dt_ns) * p_b, without forming the pose (R_w_b Exp(w dt / 2) Exp(w dt / 2) applied
  /// to the vector: equal up to rounding).
  Eigen::Vector3d pointAfter(int64_t dt_ns, const Eigen::Vector3d& p_b) const;
};

/// Where a query time fell relative to the poses.
enum class TrajectoryQuery { kInside, kBeforeStart, kAfterEnd, kClampedBefore, kClampedAfter };

/// Poses with non-decreasing t_ns; the last pose's inputs extend past its time.
struct ImuTrajectory {
  std::vector<ImuPose> poses;

  bool empty() const { return poses.empty(); }
  int64_t startNs() const { return poses.front().t_ns; }
  int64_t endNs() const { return poses.back().t_ns; }

  /// T_w_b at t_ns (poses must not be empty). Inside the poses: the held-input motion of the
  /// interval holding t. Outside: extrapolated with the first / last pose's inputs up to
  /// max_extrapolation_ns, and held at that limit beyond it (kClamped*).
  Eigen::Isometry3d poseAt(int64_t t_ns, int64_t max_extrapolation_ns,
                           TrajectoryQuery* where = nullptr) const;

  /// The pose whose held input covers t_ns and the offset from it: poseAt(t_ns, ...) =
  /// poses[i].after(*dt_ns) with i the returned index. *hint (when given) is the index of the
  /// previous query: a time in the same or the next interval is found without a search (the
  /// points of a scan come in time order).
  size_t intervalOf(int64_t t_ns, int64_t max_extrapolation_ns, int64_t* dt_ns,
                    TrajectoryQuery* where = nullptr, size_t* hint = nullptr) const;
};

}  // namespace omnilivo
