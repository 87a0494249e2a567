#include "estimator/core/imu_trajectory.h"

#include <algorithm>

#include "estimator/core/so3.h"

namespace omnilivo {

namespace {

/// The held input's motion over dt: the half-step rotation Exp(w dt / 2) (one exponential:
/// Exp(w dt) = Exp(w dt / 2)^2) and the position at t + dt.
struct HeldMotion {
  Eigen::Matrix3d R_half;
  Eigen::Vector3d p_w;
};

HeldMotion heldMotion(const ImuPose& pose, int64_t dt_ns) {
  const double dt = 1e-9 * static_cast<double>(dt_ns);
  HeldMotion m;
  m.R_half = so3::exp(0.5 * dt * pose.omega_b);
  const Eigen::Vector3d acc_w = pose.R_w_b * (m.R_half * pose.acc_b) + pose.g_w;
  m.p_w = pose.p_w + pose.v_w * dt + 0.5 * dt * dt * acc_w;
  return m;
}

}  // namespace

Eigen::Isometry3d ImuPose::after(int64_t dt_ns) const {
  const HeldMotion m = heldMotion(*this, dt_ns);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (R_w_b * m.R_half) * m.R_half;
  T.translation() = m.p_w;
  return T;
}

Eigen::Vector3d ImuPose::pointAfter(int64_t dt_ns, const Eigen::Vector3d& p_b) const {
  // Called for every LiDAR point (undistortion): the rotations applied to the vector.
  const HeldMotion m = heldMotion(*this, dt_ns);
  return R_w_b * (m.R_half * (m.R_half * p_b)) + m.p_w;
}

size_t ImuTrajectory::intervalOf(int64_t t_ns, int64_t max_extrapolation_ns, int64_t* dt_ns,
                                 TrajectoryQuery* where, size_t* hint) const {
  const int64_t reach = std::max<int64_t>(0, max_extrapolation_ns);
  TrajectoryQuery q = TrajectoryQuery::kInside;
  size_t i = 0;
  if (t_ns < startNs()) {
    // 128-bit differences: no overflow for any pair of stamps.
    const __int128 gap = static_cast<__int128>(startNs()) - t_ns;
    q = gap > reach ? TrajectoryQuery::kClampedBefore : TrajectoryQuery::kBeforeStart;
    *dt_ns = -(gap > reach ? reach : static_cast<int64_t>(gap));
  } else if (t_ns > endNs()) {
    const __int128 gap = static_cast<__int128>(t_ns) - endNs();
    q = gap > reach ? TrajectoryQuery::kClampedAfter : TrajectoryQuery::kAfterEnd;
    i = poses.size() - 1;
    *dt_ns = gap > reach ? reach : static_cast<int64_t>(gap);
  } else {
    // The last pose with t <= t_ns: the hint's interval or the next, else a binary search.
    const auto holds = [&](size_t k) {
      return k < poses.size() && poses[k].t_ns <= t_ns &&
             (k + 1 == poses.size() || poses[k + 1].t_ns > t_ns);
    };
    if (hint != nullptr && holds(*hint)) {
      i = *hint;
    } else if (hint != nullptr && holds(*hint + 1)) {
      i = *hint + 1;
    } else {
      auto it = std::upper_bound(poses.begin(), poses.end(), t_ns,
                                 [](int64_t t, const ImuPose& p) { return t < p.t_ns; });
      i = static_cast<size_t>(std::prev(it) - poses.begin());
    }
    *dt_ns = t_ns - poses[i].t_ns;
    if (hint != nullptr) *hint = i;
  }
  if (where != nullptr) *where = q;
  return i;
}

Eigen::Isometry3d ImuTrajectory::poseAt(int64_t t_ns, int64_t max_extrapolation_ns,
                                        TrajectoryQuery* where) const {
  int64_t dt_ns = 0;
  const size_t i = intervalOf(t_ns, max_extrapolation_ns, &dt_ns, where);
  return poses[i].after(dt_ns);
}

}  // namespace omnilivo
