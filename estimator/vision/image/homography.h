#pragma once
// Relative camera transform (Eq. 7), plane-induced homography (Eq. 8) and the affine patch warp it
// induces between two (distorted) cameras, as FAST-LIVO2's getWarpMatrixAffineHomography does.
// Frames: T_c_w maps world points into camera c (the paper's T^w_c). A plane is n^T X = d.

#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/vision/camera/camera_model.h"

namespace omnilivo {

/// Eq. (7): T_cj_ci = T_cj_w * T_ci_w^-1, maps points from camera i to camera j.
Eigen::Isometry3d relativeTransform(const Eigen::Isometry3d& T_ci_w,
                                    const Eigen::Isometry3d& T_cj_w);

/// The plane n_a^T X_a = d_a expressed in frame b: n_b = R_b_a n_a, d_b = d_a + n_b^T t_b_a.
void transformPlane(const Eigen::Isometry3d& T_b_a, const Eigen::Vector3d& n_a, double d_a,
                    Eigen::Vector3d* n_b, double* d_b);

/// Eq. (8) for the plane n_ci^T X_ci = d_ci (n_ci unit): H_j_i = R_j_i + t_j_i n_ci^T / d_ci maps
/// the normalised coordinates (x, y, 1) of a plane point in camera i to a multiple of its
/// coordinates in camera j; precisely H_j_i (X_ci / z_ci) = X_cj / z_ci.
struct PlaneHomography {
  Eigen::Matrix3d H_j_i;
  Eigen::Vector3d n_ci;
  double d_ci;
};

/// nullopt when the plane passes (numerically) through camera i's centre (|d_ci| < 1e-9) or the
/// input is not finite; n_ci is normalised here.
std::optional<PlaneHomography> makePlaneHomography(const Eigen::Isometry3d& T_cj_ci,
                                                   const Eigen::Vector3d& n_ci, double d_ci);

/// Full pixel mapping uv_i -> unproject (camera i) -> plane point -> project (camera j), lens
/// distortion included. J_uvj_uvi (optional) = d uv_j / d uv_i by the chain rule (analytic: the
/// unprojection's derivative is the inverse of the projection's 2x2 derivative on z = 1).
/// kInvalid if uv_i does not unproject or its ray meets the plane behind camera i (or parallel);
/// otherwise camera j's projection status (uv_j and J filled for kOk and kOutsideImage).
ProjectionStatus mapPixel(const CameraModel& cam_i, const CameraModel& cam_j,
                          const PlaneHomography& homography, const Eigen::Vector2d& uv_i,
                          Eigen::Vector2d* uv_j, Eigen::Matrix2d* J_uvj_uvi = nullptr,
                          double border = 0.0);

/// Affine patch warp at reference pixel uv_i (level-0 pixels): A_j_i = (d uv_j / d uv_i) 2^level_i,
/// i.e. it maps a displacement in pixels of image i's pyramid level `level_i` to level-0 pixels
/// of camera j (FAST-LIVO2's A_cur_ref, here analytic rather than from +-4 px differences).
/// Same status as mapPixel; A_j_i (and uv_j if given) filled for kOk and kOutsideImage.
ProjectionStatus affineWarp(const CameraModel& cam_i, const CameraModel& cam_j,
                            const PlaneHomography& homography, const Eigen::Vector2d& uv_i,
                            int level_i, Eigen::Matrix2d* A_j_i, Eigen::Vector2d* uv_j = nullptr);

}  // namespace omnilivo
