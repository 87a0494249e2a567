#include "estimator/vision/update/photometric_residual_warp.h"

#include <cmath>

#include <Eigen/LU>

#include "estimator/core/so3.h"
#include "estimator/vision/camera/camera_model_hessian.h"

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

ResidualStatus computeReferenceWarp(const Eigen::Vector3d& p_w, const Eigen::Vector3d& n_w,
                                    const ReferenceView& ref, const CameraModel& cam_j,
                                    const CurrentCameraPose& pose, int level, bool with_jacobian,
                                    ReferenceWarp* warp) {
  Eigen::Vector2d uv_j;
  Eigen::Matrix<double, 2, 3> J_uvj_p;
  const ProjectionStatus status_j = cam_j.project(pose.p_c, &uv_j, &J_uvj_p);
  if (status_j != ProjectionStatus::kOk && status_j != ProjectionStatus::kOutsideImage) {
    return ResidualStatus::kDegenerateWarp;
  }
  return computeReferenceWarp(p_w, n_w, ref, cam_j, pose, uv_j, J_uvj_p, level, with_jacobian,
                              warp);
}

ResidualStatus computeReferenceWarp(const Eigen::Vector3d& p_w, const Eigen::Vector3d& n_w,
                                    const ReferenceView& ref, const CameraModel& cam_j,
                                    const CurrentCameraPose& pose, const Eigen::Vector2d& uv_j,
                                    const Eigen::Matrix<double, 2, 3>& J_uvj_p, int level,
                                    bool with_jacobian, ReferenceWarp* warp) {
  const CameraModel& cam_i = *ref.camera;
  const Eigen::Vector3d p_ci = ref.T_c_w * p_w;
  Eigen::Matrix<double, 2, 3> J_uvi_p;
  const ProjectionStatus status_i = cam_i.project(p_ci, &warp->uv_i, &J_uvi_p);
  if (status_i != ProjectionStatus::kOk) return ResidualStatus::kReferenceInvalid;
  warp->uv_j = uv_j;

  // Eq. (7)-(8): the plane n^T X = d seen from camera i (d = n_ci^T p_ci) and from camera j; it
  // must not pass through either centre (makePlaneHomography's |d| >= 1e-9).
  const Eigen::Matrix3d& R_ci_w = ref.T_c_w.linear();
  const Eigen::Matrix3d R_cj_w = pose.T_c_w.linear();
  const double d_ci = (R_ci_w * n_w).dot(p_ci), d_cj = (R_cj_w * n_w).dot(pose.p_c);
  if (!(std::abs(d_ci) >= 1e-9) || !(std::abs(d_cj) >= 1e-9)) {
    return ResidualStatus::kDegenerateWarp;
  }
  Eigen::Matrix<double, 3, 2> E;
  E.col(0) = n_w.unitOrthogonal();
  E.col(1) = n_w.cross(E.col(0)).normalized();
  const Eigen::Matrix<double, 3, 2> Ei = R_ci_w * E, Ej = R_cj_w * E;
  const Eigen::Matrix2d D_i = J_uvi_p * Ei;
  const Eigen::Matrix2d D_j = J_uvj_p * Ej;
  const auto regular = [](const Eigen::Matrix2d& D) {
    const double det = D.determinant();
    return std::isfinite(det) && std::abs(det) > 1e-12 * D.squaredNorm();
  };
  if (!regular(D_i) || !regular(D_j)) return ResidualStatus::kDegenerateWarp;
  warp->E_w = E;
  warp->D_j_inv = D_j.inverse();
  warp->A_j_i = D_j * D_i.inverse() * std::ldexp(1.0, level);
  warp->B = D_i * warp->D_j_inv;
  if (!with_jacobian) return ResidualStatus::kOk;
  return addReferenceWarpJacobian(cam_j, pose, J_uvj_p, warp);
}

ResidualStatus addReferenceWarpJacobian(const CameraModel& cam_j, const CurrentCameraPose& pose,
                                        const Eigen::Matrix<double, 2, 3>& J_uvj_p,
                                        ReferenceWarp* warp) {
  const Eigen::Matrix<double, 3, 2>& E = warp->E_w;
  const Eigen::Matrix<double, 3, 2> Ej = pose.T_c_w.linear() * E;
  const Eigen::Matrix2d& D_j_inv = warp->D_j_inv;
  std::array<Eigen::Matrix<double, 2, 3>, 3> dJ_dp;
  if (!projectionHessian(cam_j, pose.p_c, &dJ_dp)) return ResidualStatus::kDegenerateWarp;
  // d D_j / d x_m from the moving point (all m) and the moving rotation (m < 3):
  // R_cj_w(x [+] d) = R_c_b Exp(-dθ) R_w_b^T, so d (R_cj_w E) / d dθ_m = -R_c_b hat(e_m) R_b_w E.
  const Eigen::Matrix<double, 3, 2> Eb = pose.R_w_b.transpose() * E;  // R_b_w E
  const Eigen::Matrix<double, 2, 3> J_R_c_b = J_uvj_p * pose.R_c_b;
  const Eigen::Matrix2d minus_B = -warp->B;
  for (int m = 0; m < 6; ++m) {
    const Eigen::Vector3d dp_c = pose.J_pc_x.col(m);
    const Eigen::Matrix<double, 2, 3> dJ =
        dJ_dp[0] * dp_c.x() + dJ_dp[1] * dp_c.y() + dJ_dp[2] * dp_c.z();
    Eigen::Matrix2d dD_j = dJ * Ej;
    if (m < 3) {
      // hat(e_m) Eb = e_m x Eb (column-wise).
      Eigen::Matrix<double, 3, 2> eXEb;
      eXEb.col(0) = Eigen::Vector3d::Unit(m).cross(Eb.col(0));
      eXEb.col(1) = Eigen::Vector3d::Unit(m).cross(Eb.col(1));
      dD_j.noalias() -= J_R_c_b * eXEb;
    }
    warp->dB_dx[m] = minus_B * dD_j * D_j_inv;
  }
  return ResidualStatus::kOk;
}

}  // namespace omnilivo
