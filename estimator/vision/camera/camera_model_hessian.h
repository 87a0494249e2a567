#pragma once
// Second derivative of the projection pi_c (camera_model.h): d J_uv_p / d p_c, analytic for the
// pinhole-radtan and pinhole-equidistant models, for the derivative of the homography-induced
// patch warp w.r.t. the current pose (photometric_residual_warp.h, Eq. 7-8 and 10b).
//   uv = F d(n(p)),  n(p) = (X/Z, Y/Z),  J_uv_p = F J_d(n) J_n(p),
//   d J_uv_p / d p_k = F [ (d J_d / d x J_n(0,k) + d J_d / d y J_n(1,k)) J_n + J_d d J_n / d p_k ].

#include <array>

#include <Eigen/Core>

#include "estimator/vision/camera/camera_model.h"

namespace omnilivo {

/// (*dJ_dp)[k] = d J_uv_p / d p_c[k] (2x3 each) at p_c, the exact derivative of
/// CameraModel::project's Jacobian where project() succeeds (kOk or kOutsideImage); the model's
/// parameters come from camera.calib(). False (output untouched) for a non-finite p_c or
/// z < CameraModel::kMinDepth.
bool projectionHessian(const CameraModel& camera, const Eigen::Vector3d& p_c,
                       std::array<Eigen::Matrix<double, 2, 3>, 3>* dJ_dp);

}  // namespace omnilivo
