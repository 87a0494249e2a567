#include "estimator/lidar/plane_fit.h"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace omnilivo {

ClusterMoments clusterMoments(const std::vector<PointWithCov>& points) {
  ClusterMoments m;
  m.num_points = static_cast<int>(points.size());
  if (points.empty()) return m;
  // Shift by the first point before accumulating: C stays accurate far from the origin.
  const Eigen::Vector3d origin = points.front().p_w;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_outer = Eigen::Matrix3d::Zero();
  for (const PointWithCov& p : points) {
    const Eigen::Vector3d d = p.p_w - origin;
    sum += d;
    sum_outer.noalias() += d * d.transpose();
  }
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

Plane fitPlane(const std::vector<PointWithCov>& points, const ClusterMoments& moments) {
  Plane plane;
  plane.n_w = moments.eigenvectors.col(0);
  plane.q_w = moments.centroid;
  plane.eigenvalues = moments.eigenvalues;
  plane.radius = std::sqrt(std::max(0.0, moments.eigenvalues(2)));
  plane.num_points = moments.num_points;
  Matrix6d cov = Matrix6d::Zero();
  for (const PointWithCov& p : points) {
    const Eigen::Matrix<double, 6, 3> J = planeJacobianWrtPoint(moments, p.p_w);
    cov.noalias() += J * p.cov_w * J.transpose();
  }
  plane.cov_nq = 0.5 * (cov + cov.transpose());
  return plane;
}

}  // namespace omnilivo
