#include "estimator/lidar/map/plane_fit.h"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace omnilivo {

ClusterMoments clusterMoments(const std::vector<PointWithCov>& points) {
  if (points.empty()) return ClusterMoments{};
  // Shift by the first point before accumulating: C stays accurate far from the origin.
  const Eigen::Vector3d origin = points.front().p_w;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_outer = Eigen::Matrix3d::Zero();
  for (const PointWithCov& p : points) {
    const Eigen::Vector3d d = p.p_w - origin;
    sum += d;
    sum_outer.noalias() += d * d.transpose();
  }
  return clusterMomentsFromSums(origin, sum, sum_outer, static_cast<int>(points.size()));
}

ClusterMoments clusterMomentsFromSums(const Eigen::Vector3d& origin, const Eigen::Vector3d& sum,
                                      const Eigen::Matrix3d& sum_outer, int num_points) {
  ClusterMoments m;
  m.num_points = num_points;
  if (num_points <= 0) return m;
  const double inv_n = 1.0 / m.num_points;
  const Eigen::Vector3d mean_d = sum * inv_n;
  m.centroid = origin + mean_d;
  Eigen::Matrix3d C = sum_outer * inv_n - mean_d * mean_d.transpose();  // Eq. (14)
  C = 0.5 * (C + C.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  m.eigenvalues = es.eigenvalues();
  m.eigenvectors = es.eigenvectors();
  return m;
}

bool isPlanar(const ClusterMoments& moments, double planarity_threshold) {
  if (moments.num_points < 3) return false;
  const Eigen::Vector3d& l = moments.eigenvalues;
  return l(0) < planarity_threshold && l(1) - l(0) > 1e-12 * (1.0 + l(2)) && l.allFinite();
}

Eigen::Matrix<double, 6, 3> planeJacobianWrtPoint(const ClusterMoments& moments,
                                                  const Eigen::Vector3d& p_i) {
  const Eigen::Matrix3d& U = moments.eigenvectors;
  const Eigen::Vector3d n = U.col(0);
  const double N = moments.num_points;
  const Eigen::RowVector3d dp = (p_i - moments.centroid).transpose();
  Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
  for (int m = 1; m < 3; ++m) {
    const Eigen::Vector3d u_m = U.col(m);
    const double gap = N * (moments.eigenvalues(0) - moments.eigenvalues(m));
    F.row(m) = dp * (u_m * n.transpose() + n * u_m.transpose()) / gap;
  }
  Eigen::Matrix<double, 6, 3> J;
  J.topRows<3>() = U * F;
  J.bottomRows<3>() = Eigen::Matrix3d::Identity() / N;
  return J;
}

Plane planeOfMoments(const ClusterMoments& moments) {
  Plane plane;
  plane.n_w = moments.eigenvectors.col(0);
  plane.q_w = moments.centroid;
  plane.eigenvalues = moments.eigenvalues;
  plane.radius = std::sqrt(std::max(0.0, moments.eigenvalues(2)));
  plane.num_points = moments.num_points;
  return plane;
}

Plane fitPlane(const std::vector<PointWithCov>& points, const ClusterMoments& moments) {
  Plane plane = planeOfMoments(moments);
  // Σ_nq = Σ_i J_i Σ_i J_i^T with J_i = [U F_i; I / N] (planeJacobianWrtPoint), summed in
  // factors: F_i's first row is zero, its rows m = 1, 2 are
  //   f_m = ((p_i - q)·u_m n^T + (p_i - q)·n u_m^T) / (N (λ_min - λ_m)),
  // so with F2_i = [f_1; f_2] (2x3) and U2 = [u_1, u_2],
  //   Σ_nn = U2 (Σ_i F2_i Σ_i F2_i^T) U2^T,  Σ_nq = U2 (Σ_i F2_i Σ_i) / N,  Σ_qq = Σ_i Σ_i / N^2.
  const Eigen::Matrix3d& U = moments.eigenvectors;
  const Eigen::Vector3d n = U.col(0);
  const double N = moments.num_points;
  const Eigen::Vector2d inv_gap(1.0 / (N * (moments.eigenvalues(0) - moments.eigenvalues(1))),
                                1.0 / (N * (moments.eigenvalues(0) - moments.eigenvalues(2))));
  Eigen::Matrix2d sum_FSF = Eigen::Matrix2d::Zero();
  Eigen::Matrix<double, 2, 3> sum_FS = Eigen::Matrix<double, 2, 3>::Zero();
  Eigen::Matrix3d sum_S = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 2, 3> F;
  for (const PointWithCov& p : points) {
    const Eigen::Vector3d d = p.p_w - moments.centroid;
    const double d_n = d.dot(n);
    for (int m = 0; m < 2; ++m) {
      const Eigen::Vector3d u_m = U.col(m + 1);
      F.row(m) = inv_gap(m) * (d.dot(u_m) * n + d_n * u_m).transpose();
    }
    const Eigen::Matrix<double, 2, 3> FS = F * p.cov_w;
    sum_FS += FS;
    sum_FSF.noalias() += FS * F.transpose();
    sum_S += p.cov_w;
  }
  const Eigen::Matrix<double, 3, 2> U2 = U.rightCols<2>();
  Matrix6d cov;
  cov.topLeftCorner<3, 3>() = U2 * (0.5 * (sum_FSF + sum_FSF.transpose())) * U2.transpose();
  cov.topRightCorner<3, 3>() = U2 * sum_FS / N;
  cov.bottomLeftCorner<3, 3>() = cov.topRightCorner<3, 3>().transpose();
  cov.bottomRightCorner<3, 3>() = sum_S / (N * N);
  plane.cov_nq = 0.5 * (cov + cov.transpose());
  return plane;
}

}  // namespace omnilivo
