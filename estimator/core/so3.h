#pragma once
// SO(3) on plain Eigen matrices: hat/vee, Exp/Log, left/right Jacobians, boxplus/boxminus with
// the right perturbation of FAST-LIO and the paper's ESIKF (Alg. 1: x [+] dx = x * Exp(dx)).
// Every map with a Jacobian returns it through an optional pointer (no cost when not asked).
// Accurate to ~1e-15 at theta -> 0 (series branches) and at theta -> pi (Log takes the axis from
// R + R^T there). Jr^-1 / Jl^-1 need |w| < 2 pi (they are singular at 2 pi).

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <array>
#include <cmath>

namespace omnilivo::so3 {

namespace detail {

/// Below this angle the closed-form coefficients cancel (relative error ~1e-16 / theta^k); their
/// series, summed to ~1 ulp, are used instead.
inline constexpr double kSeriesAngle = 1.0;

/// 1 / (2n + offset)! for n = 0..10 (offset 1..4), built at compile time with the recurrence
/// c_{n+1} = c_n / ((2n + offset + 1)(2n + offset + 2)).
constexpr std::array<double, 11> invFactorialCoefficients(int offset) {
  std::array<double, 11> c{};
  double factorial = 1.0;
  for (int k = 2; k <= offset; ++k) factorial *= k;
  c[0] = 1.0 / factorial;
  for (int n = 0; n < 10; ++n) {
    const double a = 2.0 * n + offset + 1.0;
    c[static_cast<size_t>(n) + 1] = c[static_cast<size_t>(n)] / (a * (a + 1.0));
  }
  return c;
}
inline constexpr std::array<std::array<double, 11>, 4> kInvFactorial = {
    invFactorialCoefficients(1), invFactorialCoefficients(2), invFactorialCoefficients(3),
    invFactorialCoefficients(4)};

/// sum_{n>=0} (-1)^n theta^(2n) / (2n + offset)!  (offset 1: sin t/t, 2: (1-cos t)/t^2,
/// 3: (t-sin t)/t^3, 4: (t^2+2cos t-2)/(2t^4)), offset in 1..4. Accurate to ~1 ulp for
/// theta <= kSeriesAngle. Horner on the tabulated coefficients: no division (so3::exp runs this
/// for every LiDAR point's undistortion).
inline double invFactorialSeries(double theta2, int offset) {
  const std::array<double, 11>& c = kInvFactorial[static_cast<size_t>(offset - 1)];
  double sum = c[10];
  for (int n = 9; n >= 0; --n) sum = c[static_cast<size_t>(n)] - theta2 * sum;
  return sum;
}

/// sin(t)/t.
inline double sinc(double theta) {
  return theta < kSeriesAngle ? invFactorialSeries(theta * theta, 1) : std::sin(theta) / theta;
}

/// (1 - cos t) / t^2, written as 2 sin^2(t/2) / t^2 (no cancellation).
inline double oneMinusCosOverT2(double theta) {
  if (theta < kSeriesAngle) return invFactorialSeries(theta * theta, 2);
  const double s = std::sin(0.5 * theta);
  return 2.0 * s * s / (theta * theta);
}

/// (t - sin t) / t^3.
inline double tMinusSinOverT3(double theta) {
  return theta < kSeriesAngle ? invFactorialSeries(theta * theta, 3)
                              : (theta - std::sin(theta)) / (theta * theta * theta);
}

/// 1/t^2 - (1 + cos t) / (2 t sin t) = 1/t^2 - cot(t/2) / (2t): the W^2 coefficient of Jr^-1.
/// Finite for t < 2 pi (including t = pi); singular at 2 pi, where Jr itself is singular.
inline double jrInverseCoefficient(double theta) {
  if (theta < kSeriesAngle) {
    // sum_{n>=1} (-1)^(n+1) B_2n / (2n)! t^(2n-2) (B: Bernoulli numbers); terms shrink by
    // (t / 2pi)^2 each, 12 terms reach 1 ulp at t = 1.
    static constexpr double kCoefficients[] = {1.0 / 12.0,
                                               1.0 / 720.0,
                                               1.0 / 30240.0,
                                               1.0 / 1209600.0,
                                               1.0 / 47900160.0,
                                               5.284190138687493e-10,
                                               1.3382536530684679e-11,
                                               3.3896802963225827e-13,
                                               8.586062056277845e-15,
                                               2.174868698558062e-16,
                                               5.5090028283602295e-18,
                                               1.3954464685812522e-19};
    const double t2 = theta * theta;
    double sum = 0.0;
    for (int n = 11; n >= 0; --n) sum = sum * t2 + kCoefficients[n];
    return sum;
  }
  const double half = 0.5 * theta;
  return 1.0 / (theta * theta) - std::cos(half) / (2.0 * theta * std::sin(half));
}

}  // namespace detail

/// Skew-symmetric matrix: hat(w) * v = w x v.
inline Eigen::Matrix3d hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d W;
  W << 0.0, -w.z(), w.y(),  //
      w.z(), 0.0, -w.x(),   //
      -w.y(), w.x(), 0.0;
  return W;
}

/// Inverse of hat; reads the skew-symmetric part (exact inverse for skew-symmetric input).
inline Eigen::Vector3d vee(const Eigen::Matrix3d& W) {
  return 0.5 * Eigen::Vector3d(W(2, 1) - W(1, 2), W(0, 2) - W(2, 0), W(1, 0) - W(0, 1));
}

/// Right Jacobian Jr(w) = I - (1-cos t)/t^2 W + (t-sin t)/t^3 W^2: Exp(w+d) ~ Exp(w) Exp(Jr d).
inline Eigen::Matrix3d rightJacobian(const Eigen::Vector3d& w) {
  const double theta = w.norm();
  const Eigen::Matrix3d W = hat(w);
  return Eigen::Matrix3d::Identity() - detail::oneMinusCosOverT2(theta) * W +
         detail::tMinusSinOverT3(theta) * W * W;
}

/// Left Jacobian Jl(w) = Jr(-w) = Exp(w) Jr(w): Exp(w+d) ~ Exp(Jl d) Exp(w).
inline Eigen::Matrix3d leftJacobian(const Eigen::Vector3d& w) {
  const double theta = w.norm();
  const Eigen::Matrix3d W = hat(w);
  return Eigen::Matrix3d::Identity() + detail::oneMinusCosOverT2(theta) * W +
         detail::tMinusSinOverT3(theta) * W * W;
}

/// Jr^-1(w) = I + W/2 + (1/t^2 - (1+cos t)/(2 t sin t)) W^2; valid for |w| < 2 pi.
inline Eigen::Matrix3d rightJacobianInverse(const Eigen::Vector3d& w) {
  const Eigen::Matrix3d W = hat(w);
  return Eigen::Matrix3d::Identity() + 0.5 * W + detail::jrInverseCoefficient(w.norm()) * W * W;
}

/// Jl^-1(w) = Jr^-1(-w); valid for |w| < 2 pi.
inline Eigen::Matrix3d leftJacobianInverse(const Eigen::Vector3d& w) {
  const Eigen::Matrix3d W = hat(w);
  return Eigen::Matrix3d::Identity() - 0.5 * W + detail::jrInverseCoefficient(w.norm()) * W * W;
}

/// Exp(w) by Rodrigues' formula; optionally J_R_w = Jr(w) (right perturbation of the output).
inline Eigen::Matrix3d exp(const Eigen::Vector3d& w, Eigen::Matrix3d* J_R_w = nullptr) {
  const double theta = w.norm();
  const double b = detail::oneMinusCosOverT2(theta);
  // I + a W + b W^2 (W = hat(w)) entry by entry: W^2 = w w^T - |w|^2 I has the off-diagonal
  // w_i w_j and the diagonal -(w_j^2 + w_k^2). Each entry of the product W * W has two non-zero
  // terms, so these are its values bit for bit, without the 27 multiplications (every LiDAR
  // point's undistortion runs this).
  const double x = w.x(), y = w.y(), z = w.z();
  const double xy = x * y, xz = x * z, yz = y * z;
  const double d0 = -(z * z) - y * y, d1 = -(z * z) - x * x, d2 = -(y * y) - x * x;
  // I + s W + c W^2 for the coefficients (s, c).
  const auto series = [&](double s, double c) {
    Eigen::Matrix3d M;
    M << 1.0 + c * d0, -(s * z) + c * xy, s * y + c * xz,  //
        s * z + c * xy, 1.0 + c * d1, -(s * x) + c * yz,   //
        -(s * y) + c * xz, s * x + c * yz, 1.0 + c * d2;
    return M;
  };
  if (J_R_w != nullptr) *J_R_w = series(-b, detail::tMinusSinOverT3(theta));
  return series(detail::sinc(theta), b);
}

/// Log(R) with |w| <= pi; optionally J_w_R = Jr^-1(Log R): Log(R Exp(d)) ~ Log(R) + J d.
/// The angle comes from atan2(|skew|, cos) (accurate everywhere); the axis from the skew part
/// below 2pi/3 and from the symmetric part R + R^T above it, with the sign from the skew part.
/// At theta = pi exactly either of the two equivalent axes may be returned.
inline Eigen::Vector3d log(const Eigen::Matrix3d& R, Eigen::Matrix3d* J_w_R = nullptr) {
  const Eigen::Vector3d s = vee(R);  // sin(theta) * axis
  const double cos_theta = 0.5 * (R.trace() - 1.0);
  const double sin_theta = s.norm();
  const double theta = std::atan2(sin_theta, cos_theta);
  Eigen::Vector3d w;
  if (cos_theta > -0.5) {
    // theta < 2pi/3: sin(theta) >= 0.87, the skew part is well conditioned.
    const double theta_over_sin =
        theta < 1e-6 ? 1.0 + theta * theta / 6.0 : theta / sin_theta;  // arcsin(x)/x near 0
    w = theta_over_sin * s;
  } else {
    // (R + R^T)/2 = cos(t) I + (1 - cos(t)) a a^T; its best column gives +-a.
    const Eigen::Matrix3d S = 0.5 * (R + R.transpose());
    const double one_minus_cos = 1.0 - cos_theta;  // in [1.5, 2]
    Eigen::Index k = 0;
    const Eigen::Vector3d aa_diag =
        (S.diagonal().array() - cos_theta) / one_minus_cos;  // a_i^2, the largest >= 1/3
    aa_diag.maxCoeff(&k);
    Eigen::Vector3d axis = (S.col(k) - cos_theta * Eigen::Vector3d::Unit(k)) / one_minus_cos;
    axis.normalize();
    if (axis.dot(s) < 0.0) axis = -axis;
    w = theta * axis;
  }
  if (J_w_R != nullptr) *J_w_R = rightJacobianInverse(w);
  return w;
}

/// R [+] d = R Exp(d). Optional Jacobians for right perturbations: J_out_R = Exp(d)^T,
/// J_out_d = Jr(d).
inline Eigen::Matrix3d boxplus(const Eigen::Matrix3d& R, const Eigen::Vector3d& d,
                               Eigen::Matrix3d* J_out_R = nullptr,
                               Eigen::Matrix3d* J_out_d = nullptr) {
  const Eigen::Matrix3d R_d = exp(d, J_out_d);
  if (J_out_R != nullptr) *J_out_R = R_d.transpose();
  return R * R_d;
}

/// R_a [-] R_b = Log(R_b^T R_a) = delta. Optional Jacobians for right perturbations of R_a and
/// R_b: J_delta_a = Jr^-1(delta), J_delta_b = -Jl^-1(delta).
inline Eigen::Vector3d boxminus(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b,
                                Eigen::Matrix3d* J_delta_a = nullptr,
                                Eigen::Matrix3d* J_delta_b = nullptr) {
  const Eigen::Vector3d delta = log(R_b.transpose() * R_a);
  if (J_delta_a != nullptr) *J_delta_a = rightJacobianInverse(delta);
  if (J_delta_b != nullptr) *J_delta_b = -leftJacobianInverse(delta);
  return delta;
}

/// Rotates a point: out = R p. J_out_R = -R hat(p) (right perturbation), J_out_p = R.
inline Eigen::Vector3d act(const Eigen::Matrix3d& R, const Eigen::Vector3d& p,
                           Eigen::Matrix3d* J_out_R = nullptr, Eigen::Matrix3d* J_out_p = nullptr) {
  if (J_out_R != nullptr) *J_out_R = -R * hat(p);
  if (J_out_p != nullptr) *J_out_p = R;
  return R * p;
}

/// Nearest rotation in the Frobenius norm (polar factor via SVD, det = +1), for re-orthonormalising
/// a rotation that drifted after many products. Non-finite input gives non-finite output.
inline Eigen::Matrix3d normalize(const Eigen::Matrix3d& R) {
  if (!R.allFinite()) return R;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU();
  const Eigen::Matrix3d& V = svd.matrixV();
  if ((U * V.transpose()).determinant() < 0.0) U.col(2) = -U.col(2);
  return U * V.transpose();
}

}  // namespace omnilivo::so3
