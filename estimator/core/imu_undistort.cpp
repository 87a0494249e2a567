#include "estimator/core/imu_undistort.h"

namespace omnilivo {

std::vector<Eigen::Vector3d> undistortToBody(const ImuTrajectory& trajectory, int64_t t_ref_ns,
                                             const std::vector<Eigen::Vector3d>& p_l,
                                             const std::vector<int64_t>& t_ns,
                                             const Eigen::Isometry3d& T_b_l,
                                             const UndistortConfig& config,
                                             UndistortReport* report) {
  UndistortReport r;
  std::vector<Eigen::Vector3d> out;
  if (p_l.size() != t_ns.size()) {
    if (report != nullptr) *report = r;
    return out;
  }
  out.reserve(p_l.size());
  r.points = static_cast<int>(p_l.size());
  if (trajectory.empty()) {
    r.no_trajectory = true;
    for (const Eigen::Vector3d& p : p_l) out.push_back(T_b_l * p);
    if (report != nullptr) *report = r;
    return out;
  }
  const int64_t reach = config.max_extrapolation_ns;
  const Eigen::Isometry3d T_bk_w = trajectory.poseAt(t_ref_ns, reach).inverse();
  size_t hint = 0;  // the points come in time order: each interval is found from the last
  for (size_t i = 0; i < p_l.size(); ++i) {
    TrajectoryQuery where;
    int64_t dt_ns = 0;
    const size_t k = trajectory.intervalOf(t_ns[i], reach, &dt_ns, &where, &hint);
    // p_bk = T_bk_w T_w_bi T_b_l p_li, applied to the vector.
    out.push_back(T_bk_w * trajectory.poses[k].pointAfter(dt_ns, T_b_l * p_l[i]));
    switch (where) {
      case TrajectoryQuery::kInside:
        ++r.inside;
        break;
      case TrajectoryQuery::kBeforeStart:
        ++r.extrapolated_before;
        break;
      case TrajectoryQuery::kAfterEnd:
        ++r.extrapolated_after;
        break;
      case TrajectoryQuery::kClampedBefore:
      case TrajectoryQuery::kClampedAfter:
        ++r.clamped;
        break;
    }
  }
  if (report != nullptr) *report = r;
  return out;
}

}  // namespace omnilivo
