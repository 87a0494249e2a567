#include "estimator/vision/photometric_residual_warp.h"

#include <cmath>

#include <Eigen/LU>

#include "estimator/core/so3.h"
#include "estimator/vision/homography.h"

namespace omnilivo {

CurrentCameraPose currentCameraPose(const NavState& x, const Eigen::Isometry3d& T_b_c,
                                    const Eigen::Vector3d& p_w) {
  CurrentCameraPose pose;
  pose.R_w_b = x.R_w_b;
  pose.R_c_b = T_b_c.linear().transpose();
  const Eigen::Vector3d t_c_b = -(pose.R_c_b * T_b_c.translation());
  const Eigen::Matrix3d R_c_w = pose.R_c_b * x.R_w_b.transpose();
  pose.T_c_w.linear() = R_c_w;
  pose.T_c_w.translation() = t_c_b - R_c_w * x.p_w;
  pose.p_b = x.R_w_b.transpose() * (p_w - x.p_w);
  pose.p_c = pose.R_c_b * pose.p_b + t_c_b;
  // p_b(x [+] d) = Exp(-dθ) R_w_b^T (p_w - p - dp) ~ p_b + hat(p_b) dθ - R_w_b^T dp.
  pose.J_pc_x.leftCols<3>() = pose.R_c_b * so3::hat(pose.p_b);
  pose.J_pc_x.rightCols<3>() = -R_c_w;
  return pose;
}

bool projectionJacobianDerivative(const CameraModel& camera, const Eigen::Vector3d& p_c,
                                  std::array<Eigen::Matrix<double, 2, 3>, 3>* dJ_dp) {
  const double h = 1e-5 * p_c.norm();
  if (!(h > 0.0) || !std::isfinite(h)) return false;
  for (int n = 0; n < 3; ++n) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d[n] = h;
    Eigen::Vector2d uv;
    Eigen::Matrix<double, 2, 3> J_plus, J_minus;
    const ProjectionStatus s_plus = camera.project(p_c + d, &uv, &J_plus);
    const ProjectionStatus s_minus = camera.project(p_c - d, &uv, &J_minus);
    const auto usable = [](ProjectionStatus s) {
      return s == ProjectionStatus::kOk || s == ProjectionStatus::kOutsideImage;
    };
    if (!usable(s_plus) || !usable(s_minus)) return false;
    (*dJ_dp)[n] = (J_plus - J_minus) / (2.0 * h);
  }
  return true;
}

ResidualStatus computeReferenceWarp(const Eigen::Vector3d& p_w, const Eigen::Vector3d& n_w,
                                    const ReferenceView& ref, const CameraModel& cam_j,
                                    const CurrentCameraPose& pose, int level, bool with_jacobian,
                                    ReferenceWarp* warp) {
  const CameraModel& cam_i = *ref.camera;
  const Eigen::Vector3d p_ci = ref.T_c_w * p_w;
  Eigen::Matrix<double, 2, 3> J_uvi_p;
  const ProjectionStatus status_i = cam_i.project(p_ci, &warp->uv_i, &J_uvi_p);
  if (status_i != ProjectionStatus::kOk) return ResidualStatus::kReferenceInvalid;

  // Eq. (7): T_cj_ci = T_cj_w(t_j) T_ci_w(t_i)^-1; Eq. (8): H_j_i for the plane in camera i.
  const Eigen::Isometry3d T_cj_ci = relativeTransform(ref.T_c_w, pose.T_c_w);
  Eigen::Vector3d n_ci;
  double d_ci;
  transformPlane(ref.T_c_w, n_w, n_w.dot(p_w), &n_ci, &d_ci);
  const auto homography = makePlaneHomography(T_cj_ci, n_ci, d_ci);
  if (!homography) return ResidualStatus::kDegenerateWarp;
  const ProjectionStatus status_w =
      affineWarp(cam_i, cam_j, *homography, warp->uv_i, level, &warp->A_j_i, &warp->uv_j);
  if (status_w != ProjectionStatus::kOk && status_w != ProjectionStatus::kOutsideImage) {
    return ResidualStatus::kDegenerateWarp;
  }
  const double det = warp->A_j_i.determinant();
  if (!std::isfinite(det) || !(std::abs(det) > 1e-12)) return ResidualStatus::kDegenerateWarp;
  warp->B = warp->A_j_i.inverse() * std::ldexp(1.0, level);
  if (!with_jacobian) return ResidualStatus::kOk;

  // D_i, D_j: d uv / d (plane coordinates) in cameras i and j.
  Eigen::Matrix<double, 3, 2> E;
  E.col(0) = n_w.unitOrthogonal();
  E.col(1) = n_w.cross(E.col(0)).normalized();
  Eigen::Vector2d uv_j;
  Eigen::Matrix<double, 2, 3> J_uvj_p;
  const ProjectionStatus status_j = cam_j.project(pose.p_c, &uv_j, &J_uvj_p);
  if (status_j != ProjectionStatus::kOk && status_j != ProjectionStatus::kOutsideImage) {
    return ResidualStatus::kDegenerateWarp;
  }
  const Eigen::Matrix3d R_cj_w = pose.T_c_w.linear();
  const Eigen::Matrix2d D_i = J_uvi_p * ref.T_c_w.linear() * E;
  const Eigen::Matrix2d D_j = J_uvj_p * R_cj_w * E;
  const double det_j = D_j.determinant();
  if (!std::isfinite(det_j) || !(std::abs(det_j) > 1e-12 * D_j.squaredNorm())) {
    return ResidualStatus::kDegenerateWarp;
  }
  const Eigen::Matrix2d D_j_inv = D_j.inverse();
  const Eigen::Matrix2d B = D_i * D_j_inv;
  std::array<Eigen::Matrix<double, 2, 3>, 3> dJ_dp;
  if (!projectionJacobianDerivative(cam_j, pose.p_c, &dJ_dp)) {
    return ResidualStatus::kDegenerateWarp;
  }
  const Eigen::Matrix3d R_b_w = pose.R_w_b.transpose();
  for (int m = 0; m < 6; ++m) {
    const Eigen::Vector3d dp_c = pose.J_pc_x.col(m);
    const Eigen::Matrix<double, 2, 3> dJ =
        dJ_dp[0] * dp_c.x() + dJ_dp[1] * dp_c.y() + dJ_dp[2] * dp_c.z();
    Eigen::Matrix2d dD_j = dJ * R_cj_w * E;
    if (m < 3) {
      // R_cj_w(x [+] d) = R_c_b Exp(-dθ) R_w_b^T: d R_cj_w / d dθ_m = -R_c_b hat(e_m) R_w_b^T.
      const Eigen::Matrix3d dR = -pose.R_c_b * so3::hat(Eigen::Vector3d::Unit(m)) * R_b_w;
      dD_j += J_uvj_p * dR * E;
    }
    warp->dB_dx[m] = -B * dD_j * D_j_inv;
  }
  return ResidualStatus::kOk;
}

}  // namespace omnilivo
