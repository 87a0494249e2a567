#include "estimator/vision/image/homography.h"

#include <cmath>

#include <Eigen/LU>

namespace omnilivo {

Eigen::Isometry3d relativeTransform(const Eigen::Isometry3d& T_ci_w,
                                    const Eigen::Isometry3d& T_cj_w) {
  return T_cj_w * T_ci_w.inverse();
}

void transformPlane(const Eigen::Isometry3d& T_b_a, const Eigen::Vector3d& n_a, double d_a,
                    Eigen::Vector3d* n_b, double* d_b) {
  *n_b = T_b_a.linear() * n_a;
  *d_b = d_a + n_b->dot(T_b_a.translation());
}

std::optional<PlaneHomography> makePlaneHomography(const Eigen::Isometry3d& T_cj_ci,
                                                   const Eigen::Vector3d& n_ci, double d_ci) {
  const double n_norm = n_ci.norm();
  if (!T_cj_ci.matrix().allFinite() || !std::isfinite(d_ci) || !(n_norm > 0.0) ||
      !std::isfinite(n_norm)) {
    return std::nullopt;
  }
  const Eigen::Vector3d n = n_ci / n_norm;
  const double d = d_ci / n_norm;
  if (!(std::abs(d) >= 1e-9)) return std::nullopt;
  PlaneHomography h;
  // Eq. (8): X_cj = R X_ci + t = R X_ci + t (n^T X_ci) / d for every point of the plane.
  h.H_j_i = T_cj_ci.linear() + T_cj_ci.translation() * n.transpose() / d;
  h.n_ci = n;
  h.d_ci = d;
  return h;
}

ProjectionStatus mapPixel(const CameraModel& cam_i, const CameraModel& cam_j,
                          const PlaneHomography& homography, const Eigen::Vector2d& uv_i,
                          Eigen::Vector2d* uv_j, Eigen::Matrix2d* J_uvj_uvi, double border) {
  Eigen::Vector3d f_i;
  if (!cam_i.unproject(uv_i, &f_i) || !(f_i.z() > 0.0)) return ProjectionStatus::kInvalid;
  const Eigen::Vector3d m_i = f_i / f_i.z();  // (x, y, 1)
  // Depth of the plane point on this ray: z_i = d / (n^T m_i) must be positive.
  const double n_dot_m = homography.n_ci.dot(m_i);
  if (!(homography.d_ci / n_dot_m > 0.0) || !std::isfinite(homography.d_ci / n_dot_m)) {
    return ProjectionStatus::kInvalid;
  }
  // q = X_cj / z_i; project a unit-scaled copy so the min-depth test is scale free.
  const Eigen::Vector3d q = homography.H_j_i * m_i;
  const double q_norm = q.norm();
  if (!(q_norm > 0.0)) return ProjectionStatus::kInvalid;
  Eigen::Matrix<double, 2, 3> J_uvj_q;
  const ProjectionStatus status =
      cam_j.project(q / q_norm, uv_j, J_uvj_uvi != nullptr ? &J_uvj_q : nullptr, border);
  if (J_uvj_uvi == nullptr ||
      (status != ProjectionStatus::kOk && status != ProjectionStatus::kOutsideImage)) {
    return status;
  }
  // d uv_i / d (x, y) on z = 1 is the left 2x2 block of camera i's projection Jacobian there.
  Eigen::Vector2d uv_i_check;
  Eigen::Matrix<double, 2, 3> J_uvi_m;
  const ProjectionStatus status_i = cam_i.project(m_i, &uv_i_check, &J_uvi_m);
  if (status_i != ProjectionStatus::kOk && status_i != ProjectionStatus::kOutsideImage) {
    return ProjectionStatus::kInvalid;
  }
  const Eigen::Matrix2d J_uvi_xy = J_uvi_m.leftCols<2>();
  if (!(std::abs(J_uvi_xy.determinant()) > 0.0)) return ProjectionStatus::kInvalid;
  // pi(s q) = pi(q) for s > 0, hence s J(s q) = J(q): J(q) = J(q/|q|) / |q|.
  const Eigen::Matrix<double, 3, 2> J_m_xy = Eigen::Matrix<double, 3, 2>::Identity();
  *J_uvj_uvi = (J_uvj_q / q_norm) * homography.H_j_i * J_m_xy * J_uvi_xy.inverse();
  return status;
}

ProjectionStatus affineWarp(const CameraModel& cam_i, const CameraModel& cam_j,
                            const PlaneHomography& homography, const Eigen::Vector2d& uv_i,
                            int level_i, Eigen::Matrix2d* A_j_i, Eigen::Vector2d* uv_j) {
  Eigen::Vector2d uv_j_local;
  Eigen::Matrix2d J;
  const ProjectionStatus status = mapPixel(cam_i, cam_j, homography, uv_i, &uv_j_local, &J);
  if (status == ProjectionStatus::kOk || status == ProjectionStatus::kOutsideImage) {
    *A_j_i = J * std::ldexp(1.0, level_i);
    if (uv_j != nullptr) *uv_j = uv_j_local;
  }
  return status;
}

}  // namespace omnilivo
