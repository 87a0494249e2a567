#pragma once
// Shared helpers of the LiDAR map tests: planes and noisy samples on them, deterministic.

#include <algorithm>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <random>
#include <vector>

#include "estimator/core/state.h"
#include "estimator/lidar/map/point_covariance.h"

namespace omnilivo::test {

/// Central-difference Jacobian d f(x [+] dx) / d dx at dx = 0 over every error-state block
/// (step h); f maps a NavState to a fixed-size vector.
template <typename F>
Eigen::MatrixXd numericStateJacobian(const NavState& x, const StateLayout& layout, F f,
                                     double h = 1e-6) {
  const int n = layout.dim();
  Eigen::MatrixXd J;
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd dx = Eigen::VectorXd::Zero(n);
    dx(i) = h;
    const Eigen::VectorXd fp = f(boxplus(x, dx, layout));
    dx(i) = -h;
    const Eigen::VectorXd fm = f(boxplus(x, dx, layout));
    if (i == 0) J.resize(fp.size(), n);
    J.col(i) = (fp - fm) / (2.0 * h);
  }
  return J;
}

/// Two unit vectors spanning the plane orthogonal to unit n (columns).
inline Eigen::Matrix<double, 3, 2> tangentBasis(const Eigen::Vector3d& n) {
  const Eigen::Vector3d a =
      std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  Eigen::Matrix<double, 3, 2> B;
  B.col(0) = n.cross(a).normalized();
  B.col(1) = n.cross(B.col(0));
  return B;
}

inline Eigen::Vector3d randomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Vector3d v(g(rng), g(rng), g(rng));
  while (v.norm() < 1e-6) v = Eigen::Vector3d(g(rng), g(rng), g(rng));
  return v.normalized();
}

/// A random n x n symmetric positive definite matrix with stds around `scale`.
inline Eigen::MatrixXd randomSpd(std::mt19937_64& rng, int n, double scale) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < A.size(); ++i) A.data()[i] = g(rng);
  return scale * scale * (A * A.transpose() / n + 0.05 * Eigen::MatrixXd::Identity(n, n));
}

/// A draw from N(0, cov) (cov symmetric positive definite).
inline Eigen::Vector3d sampleGaussian(const Eigen::Matrix3d& cov, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Matrix3d L = cov.llt().matrixL();
  return L * Eigen::Vector3d(g(rng), g(rng), g(rng));
}

/// Points on the axis-aligned rectangle {coordinate `axis` = value} spanning [lo, hi] in the
/// other two axes ((axis + 1) % 3 outer, (axis + 2) % 3 inner) with spacing `step`, each with
/// covariance sigma^2 I and no noise added.
inline std::vector<PointWithCov> axisPlane(int axis, double value, const Eigen::Vector3d& lo,
                                           const Eigen::Vector3d& hi, double step, double sigma) {
  const int a = (axis + 1) % 3;
  const int b = (axis + 2) % 3;
  std::vector<PointWithCov> out;
  for (double u = lo(a); u <= hi(a) + 1e-9; u += step) {
    for (double v = lo(b); v <= hi(b) + 1e-9; v += step) {
      PointWithCov p;
      p.p_w(axis) = value;
      p.p_w(a) = u;
      p.p_w(b) = v;
      p.cov_w = sigma * sigma * Eigen::Matrix3d::Identity();
      out.push_back(p);
    }
  }
  return out;
}

/// Points on a square patch (half-size `half`) of the plane through `center` with normal n, on a
/// regular `side` x `side` grid, each with covariance sigma^2 I and no noise added.
inline std::vector<PointWithCov> gridOnPlane(const Eigen::Vector3d& center,
                                             const Eigen::Vector3d& n, double half, int side,
                                             double sigma) {
  const Eigen::Matrix<double, 3, 2> B = tangentBasis(n.normalized());
  std::vector<PointWithCov> out;
  for (int i = 0; i < side; ++i) {
    for (int j = 0; j < side; ++j) {
      const double u = side == 1 ? 0.0 : -half + 2.0 * half * i / (side - 1);
      const double v = side == 1 ? 0.0 : -half + 2.0 * half * j / (side - 1);
      PointWithCov p;
      p.p_w = center + B * Eigen::Vector2d(u, v);
      p.cov_w = sigma * sigma * Eigen::Matrix3d::Identity();
      out.push_back(p);
    }
  }
  return out;
}

/// |a - b| / |b| (Frobenius; 0 for two empty matrices, |b| floored at 1e-12).
inline double relativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.size() == 0 && b.size() == 0) return 0.0;
  return (a - b).norm() / std::max(1e-12, b.norm());
}

}  // namespace omnilivo::test
