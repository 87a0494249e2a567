#pragma once
// The plane fit of a growing cluster (plane_fit.h) from running sums, so that a node's refit
// (every refit_every new points, octree) costs the same whatever its size instead of a pass over
// all its points. Per point, with a_i = p_i - o (o: the first point, which keeps the sums
// accurate far from the origin) and Σ_i its covariance:
//   Σ a_i, Σ a_i a_i^T                         -> centroid and C (Eq. 14), as clusterMoments
//   T0 = Σ Σ_i, T1_k = Σ a_ik Σ_i, T2_kl = Σ a_ik a_il Σ_i  -> Σ_nq (fitPlane)
// fitPlane's sums over the points are linear in Σ_i and at most quadratic in d_i = a_i - m
// (m = q - o), so they follow from these moments: with W(x) = Σ_i (d_i·x) Σ_i and
// V(x, y) = Σ_i (d_i·x)(d_i·y) Σ_i,
//   W(x) = A1(x) - (m·x) T0,  V(x, y) = A2(x, y) - (m·x) A1(y) - (m·y) A1(x) + (m·x)(m·y) T0,
//   A1(x) = Σ_k x_k T1_k,  A2(x, y) = Σ_kl x_k y_l T2_kl,
//   Σ_i F_i Σ_i   row j   = g_j (n^T W(u_j) + u_j^T W(n)),
//   Σ_i F_i Σ_i F_i^T (j,k) = g_j g_k (n^T V(u_j,u_k) n + n^T V(u_j,n) u_k + u_j^T V(n,u_k) n
//                                      + u_j^T V(n,n) u_k),
// g_j = 1 / (N (λ_min - λ_j)), F_i and the rest as in fitPlane. The centroid, C and its
// eigen-decomposition are clusterMoments' bit for bit (the same sums in the same order); Σ_nq
// equals fitPlane's up to rounding.

#include <Eigen/Core>

#include "estimator/lidar/map/plane_fit.h"

namespace omnilivo {

class PlaneFitSums {
 public:
  /// Adds one point (in the order clusterMoments would see it).
  void add(const PointWithCov& p);
  int count() const { return n_; }
  /// clusterMoments of the added points.
  ClusterMoments moments() const;
  /// fitPlane of the added points at `moments` (this->moments()).
  Plane plane(const ClusterMoments& moments) const;

 private:
  int n_ = 0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_outer_ = Eigen::Matrix3d::Zero();
  // Row e: entry e of Σ_i's upper triangle (xx, xy, xz, yy, yz, zz); columns: its sums weighted
  // by 1 (T0), a_k (T1_k, k = x, y, z) and a_k a_l (T2_kl: xx, xy, xz, yy, yz, zz). One rank-one
  // update per point; any W or V above is this matrix times a 10-vector of weights.
  Eigen::Matrix<double, 6, 10> weighted_ = Eigen::Matrix<double, 6, 10>::Zero();
};

}  // namespace omnilivo
