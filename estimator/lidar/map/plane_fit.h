#pragma once
// Plane fit of a point cluster with its uncertainty (paper Eq. 14-15; Yuan et al. 2022, Sec.
// III-B). Centroid q and sample covariance C (Eq. 14); the cluster is a plane when the smallest
// eigenvalue of C is below the planarity threshold, the normal n being its eigenvector (Eq. 15).
// The 6x6 covariance of [n; q] is propagated to first order from the points' covariances:
//   Σ_nq = Σ_i J_i Σ_i J_i^T,  J_i = [d n / d p_i; d q / d p_i] = [U F_i; I / N],
//   row m of F_i = (p_i - q)^T (u_m n^T + n u_m^T) / (N (λ_min - λ_m)) for m != min, 0 for min.
// Σ_nq has rank <= 5: n stays unit, so its covariance has no component along n.

#include <Eigen/Core>
#include <vector>

#include "estimator/lidar/map/point_covariance.h"

namespace omnilivo {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// A fitted plane: n^T (p - q) = 0 with the covariance of [n; q]. Eigenvalues ascending.
struct Plane {
  Eigen::Vector3d n_w = Eigen::Vector3d::UnitZ();         // unit normal (sign arbitrary)
  Eigen::Vector3d q_w = Eigen::Vector3d::Zero();          // centroid (Eq. 14)
  Matrix6d cov_nq = Matrix6d::Zero();                     // covariance of [n; q]
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();  // of C, ascending: λ_min, λ_mid, λ_max
  double radius = 0.0;  // sqrt(λ_max): the extent used by the projection check of association
  int num_points = 0;
  /// Signed distance n^T (p - q) (Eq. 15/16).
  double signedDistance(const Eigen::Vector3d& p_w) const { return n_w.dot(p_w - q_w); }
};

/// Centroid, C (Eq. 14) and its eigen-decomposition of a cluster (no planarity decision).
struct ClusterMoments {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Matrix3d eigenvectors = Eigen::Matrix3d::Identity();  // columns, ascending eigenvalues
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();
  int num_points = 0;
};
ClusterMoments clusterMoments(const std::vector<PointWithCov>& points);
/// The same from the sums over the points of d = p - origin: Σ d, Σ d d^T (accumulated in that
/// order, origin the first point, they give clusterMoments' result bit for bit).
ClusterMoments clusterMomentsFromSums(const Eigen::Vector3d& origin, const Eigen::Vector3d& sum,
                                      const Eigen::Matrix3d& sum_outer, int num_points);

/// The plane test of Eq. (15): λ_min < planarity_threshold (and λ_mid > λ_min, so the normal is
/// defined). Needs >= 3 points.
bool isPlanar(const ClusterMoments& moments, double planarity_threshold);

/// d [n; q] / d p_i (6x3) at the fit `moments` for one member point p_i (Yuan et al., Eq. 9-11).
Eigen::Matrix<double, 6, 3> planeJacobianWrtPoint(const ClusterMoments& moments,
                                                  const Eigen::Vector3d& p_i);

/// The plane of the moments (normal, centroid, eigenvalues, radius, count) with Σ_nq zero: what
/// fitPlane and PlaneFitSums::plane fill in before the covariance.
Plane planeOfMoments(const ClusterMoments& moments);

/// Fits the plane with its covariance Σ_nq, whatever the planarity (check isPlanar first).
Plane fitPlane(const std::vector<PointWithCov>& points, const ClusterMoments& moments);

}  // namespace omnilivo
