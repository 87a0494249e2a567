#include "estimator/core/imu_trajectory.h"

#include <algorithm>

#include "estimator/core/so3.h"

namespace omnilivo {

Eigen::Isometry3d ImuPose::after(int64_t dt_ns) const {
  const double dt = 1e-9 * static_cast<double>(dt_ns);
  // One exponential: Exp(w dt) = Exp(w dt / 2)^2 (called for every LiDAR point).
  const Eigen::Matrix3d R_half = so3::exp(0.5 * dt * omega_b);
  const Eigen::Vector3d acc_w = R_w_b * (R_half * acc_b) + g_w;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (R_w_b * R_half) * R_half;
  T.translation() = p_w + v_w * dt + 0.5 * dt * dt * acc_w;
  return T;
}

Eigen::Isometry3d ImuTrajectory::poseAt(int64_t t_ns, int64_t max_extrapolation_ns,
                                        TrajectoryQuery* where) const {
  const int64_t reach = std::max<int64_t>(0, max_extrapolation_ns);
  TrajectoryQuery q = TrajectoryQuery::kInside;
  Eigen::Isometry3d T;
  if (t_ns < startNs()) {
    // 128-bit differences: no overflow for any pair of stamps.
    const __int128 gap = static_cast<__int128>(startNs()) - t_ns;
    q = gap > reach ? TrajectoryQuery::kClampedBefore : TrajectoryQuery::kBeforeStart;
    T = poses.front().after(-(gap > reach ? reach : static_cast<int64_t>(gap)));
  } else if (t_ns > endNs()) {
    const __int128 gap = static_cast<__int128>(t_ns) - endNs();
    q = gap > reach ? TrajectoryQuery::kClampedAfter : TrajectoryQuery::kAfterEnd;
    T = poses.back().after(gap > reach ? reach : static_cast<int64_t>(gap));
  } else {
    // The last pose with t <= t_ns.
    auto it = std::upper_bound(poses.begin(), poses.end(), t_ns,
                               [](int64_t t, const ImuPose& p) { return t < p.t_ns; });
    const ImuPose& pose = *std::prev(it);
    T = pose.after(t_ns - pose.t_ns);
  }
  if (where != nullptr) *where = q;
  return T;
}

}  // namespace omnilivo
