#pragma once
// SE(3) on Eigen::Isometry3d with tangent xi = [theta; rho] (rotation first, matching the error
// state order dtheta, dp). Exp(xi) = [Exp(theta), Jl(theta) rho; 0, 1]. Right perturbation as in
// the paper's ESIKF (Alg. 1): T [+] d = T Exp(d). Jacobians come back through optional pointers.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/core/so3.h"

namespace omnilivo::se3 {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

namespace detail {

/// (2t - 3 sin t + t cos t) / (2 t^5) = sum_{k>=2} (-1)^k (k-1) t^(2k-4) / (2k+1)!.
inline double q3Coefficient(double theta) {
  if (theta < so3::detail::kSeriesAngle) {
    const double t2 = theta * theta;
    double factorial = 120.0;  // 5!
    double power = 1.0;
    double sum = 0.0;
    for (int k = 2; k < 13; ++k) {
      sum += ((k % 2 == 0) ? 1.0 : -1.0) * (k - 1) * power / factorial;
      power *= t2;
      factorial *= (2.0 * k + 2.0) * (2.0 * k + 3.0);
    }
    return sum;
  }
  const double t2 = theta * theta;
  return (2.0 * theta - 3.0 * std::sin(theta) + theta * std::cos(theta)) / (2.0 * t2 * t2 * theta);
}

/// (t^2 + 2 cos t - 2) / (2 t^4) = sum_{n>=0} (-1)^n t^(2n) / (2n+4)!.
inline double q2Coefficient(double theta) {
  if (theta < so3::detail::kSeriesAngle) return so3::detail::invFactorialSeries(theta * theta, 4);
  const double t2 = theta * theta;
  return (t2 + 2.0 * std::cos(theta) - 2.0) / (2.0 * t2 * t2);
}

}  // namespace detail

/// The off-diagonal block of the left Jacobian (Barfoot, "State Estimation for Robotics", 7.86):
/// Jl(xi) = [Jl(theta), 0; Q(theta, rho), Jl(theta)].
inline Eigen::Matrix3d leftJacobianQ(const Eigen::Vector3d& theta, const Eigen::Vector3d& rho) {
  const double t = theta.norm();
  const Eigen::Matrix3d Th = so3::hat(theta);
  const Eigen::Matrix3d Rh = so3::hat(rho);
  const Eigen::Matrix3d ThRh = Th * Rh;
  const Eigen::Matrix3d RhTh = Rh * Th;
  const Eigen::Matrix3d ThRhTh = ThRh * Th;
  const double c1 = so3::detail::tMinusSinOverT3(t);
  const double c2 = detail::q2Coefficient(t);
  const double c3 = detail::q3Coefficient(t);
  return 0.5 * Rh + c1 * (ThRh + RhTh + ThRhTh) + c2 * (Th * ThRh + RhTh * Th - 3.0 * ThRhTh) +
         c3 * (ThRhTh * Th + Th * ThRhTh);
}

/// 4x4 matrix [hat(theta), rho; 0, 0].
inline Eigen::Matrix4d hat(const Vector6d& xi) {
  Eigen::Matrix4d X = Eigen::Matrix4d::Zero();
  X.topLeftCorner<3, 3>() = so3::hat(xi.head<3>());
  X.topRightCorner<3, 1>() = xi.tail<3>();
  return X;
}

/// Inverse of hat: [vee(top-left 3x3); top-right column].
inline Vector6d vee(const Eigen::Matrix4d& X) {
  Vector6d xi;
  xi << so3::vee(X.topLeftCorner<3, 3>()), X.topRightCorner<3, 1>();
  return xi;
}

/// Ad_T for xi = [theta; rho]: T Exp(xi) T^-1 = Exp(Ad_T xi); Ad_T = [R, 0; hat(t) R, R].
inline Matrix6d adjoint(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d R = T.linear();
  Matrix6d Ad;
  Ad.topLeftCorner<3, 3>() = R;
  Ad.topRightCorner<3, 3>().setZero();
  Ad.bottomLeftCorner<3, 3>() = so3::hat(T.translation()) * R;
  Ad.bottomRightCorner<3, 3>() = R;
  return Ad;
}

/// Left Jacobian: Exp(xi + d) ~ Exp(Jl d) Exp(xi).
inline Matrix6d leftJacobian(const Vector6d& xi) {
  const Eigen::Matrix3d Jl = so3::leftJacobian(xi.head<3>());
  Matrix6d J;
  J.topLeftCorner<3, 3>() = Jl;
  J.topRightCorner<3, 3>().setZero();
  J.bottomLeftCorner<3, 3>() = leftJacobianQ(xi.head<3>(), xi.tail<3>());
  J.bottomRightCorner<3, 3>() = Jl;
  return J;
}

/// Right Jacobian Jr(xi) = Jl(-xi): Exp(xi + d) ~ Exp(xi) Exp(Jr d).
inline Matrix6d rightJacobian(const Vector6d& xi) { return leftJacobian(-xi); }

/// Jl(xi)^-1 = [Jl^-1, 0; -Jl^-1 Q Jl^-1, Jl^-1] (rotation part |theta| < 2 pi).
inline Matrix6d leftJacobianInverse(const Vector6d& xi) {
  const Eigen::Matrix3d Jl_inv = so3::leftJacobianInverse(xi.head<3>());
  Matrix6d J;
  J.topLeftCorner<3, 3>() = Jl_inv;
  J.topRightCorner<3, 3>().setZero();
  J.bottomLeftCorner<3, 3>() = -Jl_inv * leftJacobianQ(xi.head<3>(), xi.tail<3>()) * Jl_inv;
  J.bottomRightCorner<3, 3>() = Jl_inv;
  return J;
}

/// Jr(xi)^-1 = Jl(-xi)^-1.
inline Matrix6d rightJacobianInverse(const Vector6d& xi) { return leftJacobianInverse(-xi); }

/// Exp(xi) = [Exp(theta), Jl(theta) rho; 0, 1]; optionally J_T_xi = Jr(xi).
inline Eigen::Isometry3d exp(const Vector6d& xi, Matrix6d* J_T_xi = nullptr) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = so3::exp(xi.head<3>());
  T.translation() = so3::leftJacobian(xi.head<3>()) * xi.tail<3>();
  if (J_T_xi != nullptr) *J_T_xi = rightJacobian(xi);
  return T;
}

/// Log(T) with |theta| <= pi; optionally J_xi_T = Jr^-1(Log T): Log(T Exp(d)) ~ Log(T) + J d.
inline Vector6d log(const Eigen::Isometry3d& T, Matrix6d* J_xi_T = nullptr) {
  Vector6d xi;
  xi.head<3>() = so3::log(T.linear());
  xi.tail<3>() = so3::leftJacobianInverse(xi.head<3>()) * T.translation();
  if (J_xi_T != nullptr) *J_xi_T = rightJacobianInverse(xi);
  return xi;
}

/// T^-1; optionally J = -Ad_T (right perturbations of input and output).
inline Eigen::Isometry3d inverse(const Eigen::Isometry3d& T, Matrix6d* J_inv_T = nullptr) {
  if (J_inv_T != nullptr) *J_inv_T = -adjoint(T);
  Eigen::Isometry3d T_inv = Eigen::Isometry3d::Identity();
  T_inv.linear() = T.linear().transpose();
  T_inv.translation() = -(T_inv.linear() * T.translation());
  return T_inv;
}

/// T_a T_b; optionally J_ab_a = Ad_{T_b^-1}, J_ab_b = I (right perturbations).
inline Eigen::Isometry3d compose(const Eigen::Isometry3d& T_a, const Eigen::Isometry3d& T_b,
                                 Matrix6d* J_ab_a = nullptr, Matrix6d* J_ab_b = nullptr) {
  if (J_ab_a != nullptr) *J_ab_a = adjoint(inverse(T_b));
  if (J_ab_b != nullptr) J_ab_b->setIdentity();
  return T_a * T_b;
}

/// T [+] d = T Exp(d); optionally J_out_T = Ad_{Exp(d)}^-1 = Ad_{Exp(-d)}, J_out_d = Jr(d).
inline Eigen::Isometry3d boxplus(const Eigen::Isometry3d& T, const Vector6d& d,
                                 Matrix6d* J_out_T = nullptr, Matrix6d* J_out_d = nullptr) {
  const Eigen::Isometry3d T_d = exp(d, J_out_d);
  if (J_out_T != nullptr) *J_out_T = adjoint(inverse(T_d));
  return T * T_d;
}

/// T_a [-] T_b = Log(T_b^-1 T_a) = delta; optionally J_delta_a = Jr^-1(delta),
/// J_delta_b = -Jl^-1(delta) (right perturbations of T_a and T_b).
inline Vector6d boxminus(const Eigen::Isometry3d& T_a, const Eigen::Isometry3d& T_b,
                         Matrix6d* J_delta_a = nullptr, Matrix6d* J_delta_b = nullptr) {
  const Vector6d delta = log(inverse(T_b) * T_a);
  if (J_delta_a != nullptr) *J_delta_a = rightJacobianInverse(delta);
  if (J_delta_b != nullptr) *J_delta_b = -leftJacobianInverse(delta);
  return delta;
}

/// out = T p = R p + t. J_out_T = [-R hat(p), R] for T [+] d, J_out_p = R.
inline Eigen::Vector3d act(const Eigen::Isometry3d& T, const Eigen::Vector3d& p,
                           Eigen::Matrix<double, 3, 6>* J_out_T = nullptr,
                           Eigen::Matrix3d* J_out_p = nullptr) {
  const Eigen::Matrix3d R = T.linear();
  if (J_out_T != nullptr) {
    J_out_T->leftCols<3>() = -R * so3::hat(p);
    J_out_T->rightCols<3>() = R;
  }
  if (J_out_p != nullptr) *J_out_p = R;
  return R * p + T.translation();
}

}  // namespace omnilivo::se3
