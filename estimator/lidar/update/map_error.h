#pragma once
// The map's own error seen from the pose, for a consistent covariance. Registering a scan to the
// map gives the pose relative to the map; the map itself is off by (a) the error of the poses its
// scans were inserted at and (b) the noise of its plane fits (Eq. 14-15), and the pose is off by
// the same amount. This error is common to every scan matched to that map, so it cannot be
// averaged away scan after scan; the pose-equivalent map covariance of a scan's matches is
//   Σ_m = G Ā G^T + A^+ B A^+
//   (a) Ā = mean over the matched points of their voxels' anchors (worldAnchorCovariance),
//       G = anchorPoseCovariance's [R_w_b^T, 0; -hat(p_w_b), I] at the current pose;
//   (b) the least-squares pose error induced by the plane errors δ[n; q] (Σ_nq of each plane):
//       A = Σ_i w_i h_i h_i^T,  B = Σ_planes G_j Σ_nq,j G_j^T,  G_j = Σ_{i on j} w_i h_i J_nq,i,
//       J_nq,i = [(p_i - q)^T, -n^T] (Eq. 16 differentiated w.r.t. the plane), h_i = [J_r_rot,
//       J_r_pos]^T, w_i the update's weight of point i. Planes are taken as independent of each
//       other, the points of one plane as fully correlated through it.
// Pose blocks are 6x6 in the order [dθ; dp] (poseCovariance()).

#include <array>
#include <vector>

#include <Eigen/Core>

#include "estimator/core/state.h"
#include "estimator/lidar/update/point_to_plane.h"

namespace omnilivo {

/// Σ_m of the terms (weights[i] belongs to terms[i]) at the pose (R_w_b, p_w_b); part (b) only
/// when `with_plane_fit`. Terms without an anchor count as anchor 0.
Matrix6d mapPoseCovariance(const std::vector<PointToPlaneTerm>& terms,
                           const std::vector<double>& weights, const Eigen::Matrix3d& R_w_b,
                           const Eigen::Vector3d& p_w_b, bool with_plane_fit);

/// The same map error split by anchor epoch (map_epochs.h): m = Σ_e M_e a_e + f, a_e the
/// world twist of epoch e's anchor, f ~ N(0, sigma_fit) the plane-fit part (b). The least-squares
/// pose error a displacement of epoch e's voxels produces is M_e = A^+ A_e G, A_e = Σ_{i in e}
/// α_{i,e} w_i h_i h_i^T (G, A, h_i, w_i as above; α_{i,e} the share of epoch e in term i's
/// voxel, voxel_map.h AnchorShare; Σ_e M_e = G where A has full rank and every voxel has
/// shares). Terms without shares add to A only (their map is exact). Epochs in order of first
/// appearance in `terms`.
struct EpochMixing {
  int epoch = -1;
  Matrix6d M = Matrix6d::Zero();
};
struct MapErrorModel {
  std::vector<EpochMixing> mixing;
  Matrix6d sigma_fit = Matrix6d::Zero();
};
MapErrorModel mapErrorModel(const std::vector<PointToPlaneTerm>& terms,
                            const std::vector<double>& weights, const Eigen::Matrix3d& R_w_b,
                            const Eigen::Vector3d& p_w_b, bool with_plane_fit);

/// Σ_m limited so that P - E Σ E^T (E: the rot/pos columns) keeps at least (1 - max_fraction)
/// of the Schur complement S of P's pose block: with S = L L^T, the eigenvalues of
/// L^-1 Σ_m L^-T are clamped to [0, max_fraction]. Then P - E Σ E^T stays positive definite.
/// Zero when P is not positive definite or Σ_m is not finite.
Matrix6d clampToPrior(const Matrix6d& sigma_m, const Eigen::MatrixXd& P, const StateLayout& layout,
                      double max_fraction);

/// The state indices of [dθ; dp] (the pose columns E), in poseCovariance()'s order.
std::array<int, 6> poseIndices(const StateLayout& layout);

/// P += sign * E Σ E^T at the rot/pos blocks.
void addPoseCovariance(const Matrix6d& sigma, double sign, const StateLayout& layout,
                       Eigen::MatrixXd* P);

}  // namespace omnilivo
