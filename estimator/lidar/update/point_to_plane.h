#pragma once
// The LiDAR point-to-plane residual of paper Eq. (16) with its Jacobian w.r.t. the error state
// and its variance (Yuan et al. 2022, Eq. 12):
//   p_b = R_b_l p_l + t_b_l,  p_w = R_w_b p_b + p_w_b,  r = n^T (p_w - q)
//   d r / d dθ = -n^T R_w_b hat(p_b)   (right perturbation R_w_b Exp(dθ))
//   d r / d dp = n^T
//   sigma_r^2 = J_nq Σ_nq J_nq^T + n^T Σ_p n,  J_nq = [(p_w - q)^T, -n^T]
// The map association that picks the plane is VoxelMap::associate (voxel_map.h).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "estimator/core/state.h"
#include "estimator/lidar/map/plane_fit.h"
#include "estimator/lidar/map/point_covariance.h"
#include "estimator/lidar/map/voxel_map.h"

namespace omnilivo {

/// One scalar LiDAR measurement, linearised at the state it was built at.
struct PointToPlaneTerm {
  int point_index = -1;                                     // index into the scan it came from
  double r = 0.0;                                           // n^T (p_w - q), Eq. (16)
  Eigen::RowVector3d J_r_rot = Eigen::RowVector3d::Zero();  // d r / d dθ
  Eigen::RowVector3d J_r_pos = Eigen::RowVector3d::Zero();  // d r / d dp
  double variance = 0.0;                                    // sigma_r^2
  Eigen::Vector3d n_w = Eigen::Vector3d::UnitZ();           // the plane normal (for diagnostics)
  int plane_level = 0;
  // The plane matched (points into the map: valid until its next insertScan / prune) and its
  // share J_nq Σ_nq J_nq^T of `variance` (common to every point on that plane).
  const Plane* plane = nullptr;
  double plane_variance = 0.0;
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();  // the point in W at the linearisation
  const Matrix6d* cov_anchor_w = nullptr;         // the plane's voxel anchor (voxel_map.h)
  const std::vector<AnchorShare>* anchor_shares = nullptr;  // its voxel's (voxel_map.h)
  bool contested = false;      // another plane passed the association's gates as well
  double gate_variance = 0.0;  // sigma_r^2 with the gating covariance (VoxelMap::associate)
};

/// r, its Jacobians and variance for a point p_l (LiDAR frame) against `plane`.
/// cov_p_w is the point's measurement covariance in W (sensor noise only: the pose is in the
/// state; e.g. worldPointCovariance(cov_l, R_b_l, p_b, R_w_b) without the pose term).
PointToPlaneTerm pointToPlane(const Plane& plane, const Eigen::Vector3d& p_l,
                              const Eigen::Isometry3d& T_b_l, const Eigen::Matrix3d& R_w_b,
                              const Eigen::Vector3d& p_w_b, const Eigen::Matrix3d& cov_p_w);

/// Writes the term's Jacobian into a zeroed 1 x layout.dim() row at the rot() and pos() blocks.
void scatterJacobian(const PointToPlaneTerm& term, const StateLayout& layout,
                     Eigen::Ref<Eigen::RowVectorXd> row);

/// A LiDAR point in its own frame with its sensor covariance (lidarPointCovariance).
struct ScanPoint {
  Eigen::Vector3d p_l = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov_l = Eigen::Matrix3d::Zero();
};

/// Associates every point of a scan at the pose (R_w_b, p_w_b) and writes one term per matched
/// point into *terms (cleared first; its capacity is reused across ESIKF iterations). Gating
/// (VoxelMap::associate) uses the point covariance including the pose covariance `cov_pose`
/// ([dθ, dp], poseCovariance()) when given, as FAST-LIVO2 does; the returned variances use the
/// sensor noise only. Points that are non-finite or find no plane are left out; the indices of
/// the finite ones that found no plane go to *unmatched when given (ascending).
void buildPointToPlaneTerms(const VoxelMap& map, const std::vector<ScanPoint>& scan,
                            const Eigen::Isometry3d& T_b_l, const Eigen::Matrix3d& R_w_b,
                            const Eigen::Vector3d& p_w_b,
                            const Eigen::Matrix<double, 6, 6>* cov_pose,
                            std::vector<PointToPlaneTerm>* terms,
                            std::vector<int>* unmatched = nullptr);

/// Re-linearises terms built by buildPointToPlaneTerms from this scan at a new pose with the same
/// planes: r, p_w and d r / d dθ at (R_w_b, p_w_b); the variances are kept from the association
/// (they change with the pose only through the small move between iterations).
void relinearizePointToPlaneTerms(const std::vector<ScanPoint>& scan,
                                  const Eigen::Isometry3d& T_b_l, const Eigen::Matrix3d& R_w_b,
                                  const Eigen::Vector3d& p_w_b,
                                  std::vector<PointToPlaneTerm>* terms);

/// The terms at a new pose (R_w_b, p_w_b) close to the one they were associated at, searching
/// the map again only where the match can change: the points that found no plane (*unmatched),
/// the contested ones (another plane passed the gates, or the match came from a neighbour
/// voxel), those that moved into another root voxel (a surface on a voxel face has a plane
/// fitted on each side) and those whose residual left the gate (VoxelMapConfig::sigma_gate with
/// the association's gating variance). The others keep their plane, re-linearised
/// (relinearizePointToPlaneTerms). Both lists stay in point order; returns the number of points
/// searched again.
int refreshPointToPlaneTerms(const VoxelMap& map, const std::vector<ScanPoint>& scan,
                             const Eigen::Isometry3d& T_b_l, const Eigen::Matrix3d& R_w_b,
                             const Eigen::Vector3d& p_w_b,
                             const Eigen::Matrix<double, 6, 6>* cov_pose,
                             std::vector<PointToPlaneTerm>* terms, std::vector<int>* unmatched);

/// The same, returning a fresh vector.
std::vector<PointToPlaneTerm> buildPointToPlaneTerms(const VoxelMap& map,
                                                     const std::vector<ScanPoint>& scan,
                                                     const Eigen::Isometry3d& T_b_l,
                                                     const Eigen::Matrix3d& R_w_b,
                                                     const Eigen::Vector3d& p_w_b,
                                                     const Eigen::Matrix<double, 6, 6>* cov_pose);

/// The scan in world coordinates with world covariances (sensor noise + optional pose
/// covariance), ready for VoxelMap::insertScan after the update.
std::vector<PointWithCov> scanToWorld(const std::vector<ScanPoint>& scan,
                                      const Eigen::Isometry3d& T_b_l, const Eigen::Matrix3d& R_w_b,
                                      const Eigen::Vector3d& p_w_b,
                                      const Eigen::Matrix<double, 6, 6>* cov_pose);

}  // namespace omnilivo
