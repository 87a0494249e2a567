#include "estimator/lidar/map/plane_fit_sums.h"

#include <algorithm>
#include <cmath>

namespace omnilivo {
namespace {

using Vector10d = Eigen::Matrix<double, 10, 1>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// The symmetric 3x3 of an upper triangle (xx, xy, xz, yy, yz, zz).
Eigen::Matrix3d matrixOf(const Vector6d& s) {
  Eigen::Matrix3d M;
  M << s(0), s(1), s(2), s(1), s(3), s(4), s(2), s(4), s(5);
  return M;
}

/// The weights of the 10 columns (plane_fit_sums.h) that give
///   V(x, y) = A2(x, y) - (m·x) A1(y) - (m·y) A1(x) + (m·x)(m·y) T0.
Vector10d weightsOfV(const Eigen::Vector3d& x, const Eigen::Vector3d& y, const Eigen::Vector3d& m) {
  const double m_x = m.dot(x), m_y = m.dot(y);
  Vector10d g;
  g(0) = m_x * m_y;
  g.segment<3>(1) = -(m_x * y + m_y * x);
  // A2(x, y) = Σ_kl x_k y_l T2_kl over the unordered pairs (T2_kl = T2_lk).
  g(4) = x(0) * y(0);
  g(5) = x(0) * y(1) + x(1) * y(0);
  g(6) = x(0) * y(2) + x(2) * y(0);
  g(7) = x(1) * y(1);
  g(8) = x(1) * y(2) + x(2) * y(1);
  g(9) = x(2) * y(2);
  return g;
}

/// The same for W(x) = A1(x) - (m·x) T0.
Vector10d weightsOfW(const Eigen::Vector3d& x, const Eigen::Vector3d& m) {
  Vector10d g = Vector10d::Zero();
  g(0) = -m.dot(x);
  g.segment<3>(1) = x;
  return g;
}

}  // namespace

void PlaneFitSums::add(const PointWithCov& p) {
  if (n_ == 0) origin_ = p.p_w;
  const Eigen::Vector3d a = p.p_w - origin_;
  sum_ += a;
  sum_outer_.noalias() += a * a.transpose();  // as clusterMoments
  const Eigen::Matrix3d& S = p.cov_w;
  Vector6d s;
  s << S(0, 0), 0.5 * (S(0, 1) + S(1, 0)), 0.5 * (S(0, 2) + S(2, 0)), S(1, 1),
      0.5 * (S(1, 2) + S(2, 1)), S(2, 2);
  Vector10d w;
  w << 1.0, a(0), a(1), a(2), a(0) * a(0), a(0) * a(1), a(0) * a(2), a(1) * a(1), a(1) * a(2),
      a(2) * a(2);
  weighted_.noalias() += s * w.transpose();
  ++n_;
}

ClusterMoments PlaneFitSums::moments() const {
  return clusterMomentsFromSums(origin_, sum_, sum_outer_, n_);
}

Plane PlaneFitSums::plane(const ClusterMoments& moments) const {
  Plane plane = planeOfMoments(moments);
  if (n_ <= 0) return plane;
  const Eigen::Matrix3d& U = moments.eigenvectors;
  const Eigen::Vector3d n = U.col(0);
  const Eigen::Vector3d u[2] = {U.col(1), U.col(2)};
  const double N = n_;
  const Eigen::Vector2d inv_gap(1.0 / (N * (moments.eigenvalues(0) - moments.eigenvalues(1))),
                                1.0 / (N * (moments.eigenvalues(0) - moments.eigenvalues(2))));
  const Eigen::Vector3d m = sum_ / N;  // q - o
  // Columns: W(n), W(u_1), W(u_2), V(n, n), V(u_1, n), V(u_2, n), V(u_1, u_1), V(u_1, u_2),
  // V(u_2, u_2) (plane_fit_sums.h), all from one product.
  Eigen::Matrix<double, 10, 9> G;
  G.col(0) = weightsOfW(n, m);
  G.col(1) = weightsOfW(u[0], m);
  G.col(2) = weightsOfW(u[1], m);
  G.col(3) = weightsOfV(n, n, m);
  G.col(4) = weightsOfV(u[0], n, m);
  G.col(5) = weightsOfV(u[1], n, m);
  G.col(6) = weightsOfV(u[0], u[0], m);
  G.col(7) = weightsOfV(u[0], u[1], m);
  G.col(8) = weightsOfV(u[1], u[1], m);
  // Coefficient-wise (lazyProduct): at 6 x 10 x 9 Eigen's default product takes the blocked
  // GEMM path, 2.8k instructions a call instead of ~0.6k.
  const Eigen::Matrix<double, 6, 9> WV = weighted_.lazyProduct(G);
  const Eigen::Matrix3d W_n = matrixOf(WV.col(0));
  const Eigen::Matrix3d V_nn = matrixOf(WV.col(3));
  const Eigen::Matrix3d V_un[2] = {matrixOf(WV.col(4)), matrixOf(WV.col(5))};
  Eigen::Matrix<double, 2, 3> sum_FS;
  for (int j = 0; j < 2; ++j) {
    const Eigen::Matrix3d W_u = matrixOf(WV.col(1 + j));
    sum_FS.row(j) = inv_gap(j) * ((W_u * n).transpose() + (W_n * u[j]).transpose());
  }
  Eigen::Matrix2d sum_FSF;
  const int uu[2][2] = {{6, 7}, {7, 8}};
  for (int j = 0; j < 2; ++j) {
    for (int k = j; k < 2; ++k) {
      const Eigen::Matrix3d V_uu = matrixOf(WV.col(uu[j][k]));
      const double q =
          n.dot(V_uu * n) + n.dot(V_un[j] * u[k]) + u[j].dot(V_un[k] * n) + u[j].dot(V_nn * u[k]);
      sum_FSF(j, k) = sum_FSF(k, j) = inv_gap(j) * inv_gap(k) * q;
    }
  }
  // Assembled as fitPlane does.
  const Eigen::Matrix<double, 3, 2> U2 = U.rightCols<2>();
  Matrix6d cov;
  cov.topLeftCorner<3, 3>() = U2 * sum_FSF * U2.transpose();
  cov.topRightCorner<3, 3>() = U2 * sum_FS / N;
  cov.bottomLeftCorner<3, 3>() = cov.topRightCorner<3, 3>().transpose();
  cov.bottomRightCorner<3, 3>() = matrixOf(weighted_.col(0)) / (N * N);
  plane.cov_nq = 0.5 * (cov + cov.transpose());
  return plane;
}

}  // namespace omnilivo
