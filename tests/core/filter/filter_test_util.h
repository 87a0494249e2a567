#pragma once
// Generators and helpers shared by the filter tests (tests/core/filter).

#include <rapidcheck.h>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <vector>

#include "estimator/core/imu_data.h"
#include "estimator/core/so3.h"
#include "estimator/core/state.h"
#include "tests/core/lie_test_util.h"

namespace omnilivo::test {

inline Eigen::Vector3d genVector(double lo, double hi) {
  return Eigen::Vector3d(*genUniform(lo, hi), *genUniform(lo, hi), *genUniform(lo, hi));
}

/// A random filter state with `num_cameras` inverse exposures (rotation from genRotation: edge
/// cases near 0 and pi included).
inline NavState genNavState(int num_cameras) {
  NavState x;
  x.t_ns = *rc::gen::inRange<int64_t>(0, 1'000'000'000'000);
  x.R_w_b = *genRotation();
  x.p_w = genVector(-10, 10);
  x.v_w = genVector(-5, 5);
  x.bg = genVector(-0.1, 0.1);
  x.ba = genVector(-0.5, 0.5);
  x.g_w = Eigen::Vector3d(0, 0, -9.81) + genVector(-0.3, 0.3);
  for (int c = 0; c < num_cameras; ++c) x.tau.push_back(*genUniform(0.2, 5.0));
  return x;
}

/// A random symmetric positive definite n x n matrix with eigenvalues in [lo, hi] (log-uniform).
inline Eigen::MatrixXd genSpd(int n, double lo, double hi) {
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = *genUniform(-1, 1);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
  const Eigen::MatrixXd Q = qr.householderQ();
  Eigen::VectorXd lambda(n);
  for (int i = 0; i < n; ++i) lambda(i) = lo * std::pow(hi / lo, *genUniform(0, 1));
  Eigen::MatrixXd P = Q * lambda.asDiagonal() * Q.transpose();
  return 0.5 * (P + P.transpose());
}

inline double minEigenvalue(const Eigen::MatrixXd& P) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (P + P.transpose()))
      .eigenvalues()
      .minCoeff();
}
inline double maxEigenvalue(const Eigen::MatrixXd& P) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (P + P.transpose()))
      .eigenvalues()
      .maxCoeff();
}

/// Central differences of g: R^n -> R^m at 0 (g(0) need not be 0).
template <typename G>
Eigen::MatrixXd numericJacobianDyn(const G& g, int n, double h = 1e-6) {
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
  Eigen::MatrixXd J;
  for (int i = 0; i < n; ++i) {
    d.setZero();
    d(i) = h;
    const Eigen::VectorXd plus = g(d);
    d(i) = -h;
    const Eigen::VectorXd minus = g(d);
    if (i == 0) J.resize(plus.size(), n);
    J.col(i) = (plus - minus) / (2.0 * h);
  }
  return J;
}

/// Constant body rate omega_b and constant specific force f_b from (R0, p0, v0) under gravity
/// g_w, in closed form: R(t) = R0 Exp(w t), v(t) = v0 + g t + R0 t Jl(w t) f,
/// p(t) = p0 + v0 t + g t^2 / 2 + R0 t^2 Gamma2(w t) f.
struct ConstantTwistMotion {
  Eigen::Matrix3d R0 = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero(), v0 = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_b = Eigen::Vector3d::Zero(), f_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d g_w{0, 0, -9.81};
  int64_t t0_ns = 0;

  NavState at(int64_t t_ns) const {
    const double t = 1e-9 * static_cast<double>(t_ns - t0_ns);
    const Eigen::Vector3d phi = omega_b * t;
    const double theta = phi.norm();
    const Eigen::Matrix3d Phi = so3::hat(phi);
    const Eigen::Matrix3d Gamma2 = 0.5 * Eigen::Matrix3d::Identity() +
                                   so3::detail::tMinusSinOverT3(theta) * Phi +
                                   se3::detail::q2Coefficient(theta) * Phi * Phi;
    NavState x;
    x.t_ns = t_ns;
    x.R_w_b = R0 * so3::exp(phi);
    x.v_w = v0 + g_w * t + R0 * (t * so3::leftJacobian(phi) * f_b);
    x.p_w = p0 + v0 * t + 0.5 * t * t * g_w + R0 * (t * t * Gamma2 * f_b);
    x.g_w = g_w;
    return x;
  }

  /// Noise-free samples every period_ns over [t_begin_ns, t_end_ns] with the given biases.
  std::vector<ImuData> samples(int64_t t_begin_ns, int64_t t_end_ns, int64_t period_ns,
                               const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) const {
    std::vector<ImuData> out;
    for (int64_t t = t_begin_ns; t <= t_end_ns; t += period_ns) {
      out.push_back(ImuData{t, omega_b + bg, f_b + ba});
    }
    return out;
  }
};

}  // namespace omnilivo::test
