#include "validation/metrics/ate.h"

#include <algorithm>
#include <cmath>

namespace omnilivo {

double rotationAngleDeg(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  const double angle_rad = 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
  return angle_rad * 180.0 / M_PI;
}

AteResult computeAte(const Trajectory& gt, const Trajectory& est) {
  AteResult r;
  const size_t n = std::min(gt.size(), est.size());
  r.translation_errors_m.reserve(n);
  r.rotation_errors_deg.reserve(n);
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Isometry3d& T_gt = gt[k].T_w_b;
    const Eigen::Isometry3d& T_est = est[k].T_w_b;
    r.translation_errors_m.push_back((T_est.translation() - T_gt.translation()).norm());
    r.rotation_errors_deg.push_back(rotationAngleDeg(T_gt.linear().transpose() * T_est.linear()));
  }
  r.translation_m = computeErrorStats(r.translation_errors_m);
  r.rotation_deg = computeErrorStats(r.rotation_errors_deg);
  return r;
}

}  // namespace omnilivo
