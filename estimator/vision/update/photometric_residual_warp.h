#pragma once
// Geometry behind photometric_residual.h: the current camera's pose from the body state with
// its Jacobian, and the reference patch warp W_H (Eq. 7-8) with its derivative w.r.t. the
// current body pose error [dθ, dp] (right perturbation of R_w_b).
//
// The warp: with E a basis of the plane's tangent space at p (n_w^T E = 0),
//   D_i = J_pi_i(p_ci) R_ci_w E,  D_j = J_pi_j(p_cj) R_cj_w E   (d uv / d plane coordinates),
// the homography map of Eq. (8), uv_i -> pi_j(H_j_i pi_i^-1(uv_i)), has the derivative
// d uv_j / d uv_i = D_j D_i^-1 at uv_i (p itself is the plane point there, so no unprojection is
// needed): A_j_i = D_j D_i^-1 2^L is homography.h's affineWarp, and the reference offsets per
// current offset are B = A_j_i^-1 2^L = D_i D_j^-1. Its derivative w.r.t. the current pose,
//   d B / d x_m = -B (d D_j / d x_m) D_j^-1,
//   d D_j / d x_m = (d J_pi_j / d p_c [d p_c / d x_m]) R_cj_w E + J_pi_j (d R_cj_w / d x_m) E,
// is analytic: D_i is constant (reference pose in the past) and d J_pi / d p_c is the
// projection's second derivative (camera_model_hessian.h).

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/core/state.h"
#include "estimator/vision/camera/camera_model.h"
#include "estimator/vision/update/photometric_residual.h"

namespace omnilivo {

/// T_c_w = (T_w_b T_b_c)^-1 for the state's body pose, the point in B and C, and
/// J_pc_x = d p_c / d [dθ, dp] = [R_c_b hat(p_b), -R_c_w].
struct CurrentCameraPose {
  Eigen::Isometry3d T_c_w = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d R_c_b = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R_w_b = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_c = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 3, 6> J_pc_x = Eigen::Matrix<double, 3, 6>::Zero();
};
CurrentCameraPose currentCameraPose(const NavState& x, const Eigen::Isometry3d& T_b_c,
                                    const Eigen::Vector3d& p_w);

/// The reference patch warp at level L for one point.
struct ReferenceWarp {
  Eigen::Vector2d uv_i = Eigen::Vector2d::Zero();       // pi_i(T_ci_w p), level-0 pixels
  Eigen::Vector2d uv_j = Eigen::Vector2d::Zero();       // its image in camera j through H (level 0)
  Eigen::Matrix2d A_j_i = Eigen::Matrix2d::Identity();  // affineWarp(..., level L)
  Eigen::Matrix2d B = Eigen::Matrix2d::Identity();      // A_j_i^-1 2^L: level-L offsets j -> i
  std::array<Eigen::Matrix2d, 6> dB_dx;                 // d B / d [dθ, dp] (if asked)
  // Kept for addReferenceWarpJacobian: the plane's tangent basis E (world) and D_j^-1.
  Eigen::Matrix<double, 3, 2> E_w = Eigen::Matrix<double, 3, 2>::Zero();
  Eigen::Matrix2d D_j_inv = Eigen::Matrix2d::Identity();
};

/// Eq. (7)-(8) and affineWarp (homography.h) from camera i at ref.T_c_w to camera j at
/// pose.T_c_w, for the plane (n_w, n_w^T p_w) (n_w unit). with_jacobian fills dB_dx. Status:
/// kOk, kReferenceInvalid (p not projecting into camera i), kDegenerateWarp (p does not project
/// into camera j, the plane passes through a camera centre or is seen edge-on: singular D_i/D_j).
ResidualStatus computeReferenceWarp(const Eigen::Vector3d& p_w, const Eigen::Vector3d& n_w,
                                    const ReferenceView& ref, const CameraModel& cam_j,
                                    const CurrentCameraPose& pose, int level, bool with_jacobian,
                                    ReferenceWarp* warp);

/// The same with camera j's projection of pose.p_c already done (uv_j, J_uvj_p = its Jacobian).
ResidualStatus computeReferenceWarp(const Eigen::Vector3d& p_w, const Eigen::Vector3d& n_w,
                                    const ReferenceView& ref, const CameraModel& cam_j,
                                    const CurrentCameraPose& pose, const Eigen::Vector2d& uv_j,
                                    const Eigen::Matrix<double, 2, 3>& J_uvj_p, int level,
                                    bool with_jacobian, ReferenceWarp* warp);

/// dB_dx of a warp computeReferenceWarp filled without its Jacobian (same pose, camera j and
/// J_uvj_p), so a caller can reject on B first. kDegenerateWarp when camera j has no Hessian.
ResidualStatus addReferenceWarpJacobian(const CameraModel& cam_j, const CurrentCameraPose& pose,
                                        const Eigen::Matrix<double, 2, 3>& J_uvj_p,
                                        ReferenceWarp* warp);

}  // namespace omnilivo
