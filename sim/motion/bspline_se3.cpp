#include "sim/motion/bspline_se3.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include <Eigen/Geometry>

#include "estimator/core/so3.h"

namespace omnilivo {
namespace {

/// Cumulative cubic basis (Sommer et al. Eq. 5 with the cumulative matrix):
/// lambda = C [1 u u^2 u^3]^T, rows j = 1..3 (lambda_0 = 1 is not needed).
struct CumulativeBasis {
  Eigen::Vector3d value, d_du, d2_du2;
};

CumulativeBasis evaluateBasis(double u) {
  static const Eigen::Matrix<double, 3, 4> C = (Eigen::Matrix<double, 3, 4>() << 5, 3, -3, 1,  //
                                                1, 3, 3, -2,                                   //
                                                0, 0, 0, 1)
                                                   .finished() /
                                               6.0;
  CumulativeBasis b;
  b.value = C * Eigen::Vector4d(1.0, u, u * u, u * u * u);
  b.d_du = C * Eigen::Vector4d(0.0, 1.0, 2.0 * u, 3.0 * u * u);
  b.d2_du2 = C * Eigen::Vector4d(0.0, 0.0, 2.0, 6.0 * u);
  return b;
}

/// Knot value of control points (a, b, c) for u = 0: a Exp(5/6 Log(a^T b)) Exp(1/6 Log(b^T c)).
Eigen::Matrix3d rotationAtKnot(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b,
                               const Eigen::Matrix3d& c) {
  return a * so3::exp(5.0 / 6.0 * so3::log(a.transpose() * b)) *
         so3::exp(1.0 / 6.0 * so3::log(b.transpose() * c));
}

/// Natural end conditions: zero second difference of the control points at both ends.
void applyRotationEndConditions(std::vector<Eigen::Matrix3d>* R) {
  const size_t n = R->size();
  auto& c = *R;
  c[0] = c[1] * so3::exp(-so3::log(c[1].transpose() * c[2]));
  c[n - 1] = c[n - 2] * so3::exp(so3::log(c[n - 3].transpose() * c[n - 2]));
}

/// Solves c_k + 4 c_{k+1} + c_{k+2} = 6 p_k (k = 0..K-1) with natural ends (Thomas algorithm on
/// the unknowns c_2..c_{K-1}; c_1 = p_0 and c_K = p_{K-1} follow from the end conditions).
std::vector<Eigen::Vector3d> solvePositionControls(const std::vector<Eigen::Vector3d>& p) {
  const size_t K = p.size();
  std::vector<Eigen::Vector3d> c(K + 2, Eigen::Vector3d::Zero());
  c[1] = p[0];
  c[K] = p[K - 1];
  const size_t m = K >= 2 ? K - 2 : 0;  // unknowns c_2..c_{K-1}, equations k = 1..K-2
  if (m > 0) {
    std::vector<double> diag(m, 4.0);
    std::vector<Eigen::Vector3d> rhs(m);
    for (size_t i = 0; i < m; ++i) rhs[i] = 6.0 * p[i + 1];
    rhs[0] -= c[1];
    rhs[m - 1] -= c[K];
    for (size_t i = 1; i < m; ++i) {  // forward elimination, off-diagonals are 1
      const double w = 1.0 / diag[i - 1];
      diag[i] -= w;
      rhs[i] -= w * rhs[i - 1];
    }
    c[m + 1] = rhs[m - 1] / diag[m - 1];
    for (size_t i = m - 1; i-- > 0;) c[i + 2] = (rhs[i] - c[i + 3]) / diag[i];
  }
  c[0] = 2.0 * c[1] - c[2];
  c[K + 1] = 2.0 * c[K] - c[K - 1];
  return c;
}

}  // namespace

Result<BSplineSE3> BSplineSE3::create(double t0_s, double dt_s, std::vector<Eigen::Matrix3d> R_ctrl,
                                      std::vector<Eigen::Vector3d> p_ctrl) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s) || !std::isfinite(t0_s)) {
    return Error{"BSplineSE3: knot spacing dt must be positive and finite, got " +
                 std::to_string(dt_s)};
  }
  if (R_ctrl.size() != p_ctrl.size() || R_ctrl.size() < 4) {
    return Error{"BSplineSE3: need >= 4 control points with as many rotations as positions, got " +
                 std::to_string(R_ctrl.size()) + " rotations and " + std::to_string(p_ctrl.size()) +
                 " positions"};
  }
  BSplineSE3 s;
  s.t0_s_ = t0_s;
  s.dt_s_ = dt_s;
  s.R_ctrl_ = std::move(R_ctrl);
  s.p_ctrl_ = std::move(p_ctrl);
  return s;
}

Result<BSplineSE3> BSplineSE3::interpolateKnots(double t0_s, double dt_s,
                                                const std::vector<Eigen::Matrix3d>& R_knot,
                                                const std::vector<Eigen::Vector3d>& p_knot,
                                                double rot_tol_rad) {
  const size_t K = p_knot.size();
  if (K < 2 || R_knot.size() != K) {
    return Error{
        "BSplineSE3::InterpolateKnots: need >= 2 knot poses with as many rotations as "
        "positions, got " +
        std::to_string(R_knot.size()) + " rotations and " + std::to_string(K) + " positions"};
  }
  std::vector<Eigen::Vector3d> p_ctrl = solvePositionControls(p_knot);

  std::vector<Eigen::Matrix3d> R_ctrl(K + 2);
  for (size_t k = 0; k < K; ++k) R_ctrl[k + 1] = R_knot[k];
  applyRotationEndConditions(&R_ctrl);
  // Jacobi iteration with over-relaxation 1.5: in the linear limit the knot map has eigenvalues
  // in [1/3, 1], so the error contracts by at least 1/2 per sweep.
  constexpr double kRelax = 1.5;
  constexpr int kMaxSweeps = 500;
  std::vector<Eigen::Vector3d> residual(K);
  for (int sweep = 0; sweep < kMaxSweeps; ++sweep) {
    double max_res = 0.0;
    for (size_t k = 0; k < K; ++k) {
      const Eigen::Matrix3d R_k = rotationAtKnot(R_ctrl[k], R_ctrl[k + 1], R_ctrl[k + 2]);
      residual[k] = so3::log(R_k.transpose() * R_knot[k]);
      max_res = std::max(max_res, residual[k].norm());
    }
    if (max_res <= rot_tol_rad) break;
    if (!std::isfinite(max_res) || sweep + 1 == kMaxSweeps) {
      return Error{"BSplineSE3::InterpolateKnots: rotation fit did not converge (residual " +
                   std::to_string(max_res) +
                   " rad); are neighbouring knot rotations more than "
                   "pi/2 apart?"};
    }
    for (size_t k = 0; k < K; ++k) R_ctrl[k + 1] = R_ctrl[k + 1] * so3::exp(kRelax * residual[k]);
    applyRotationEndConditions(&R_ctrl);
  }
  return create(t0_s, dt_s, std::move(R_ctrl), std::move(p_ctrl));
}

PoseDerivatives BSplineSE3::evaluate(double t_s) const {
  const double t = std::clamp(t_s, t_min(), t_max());
  const double x = (t - t0_s_) / dt_s_;
  const int s = std::clamp(static_cast<int>(std::floor(x)), 0, num_segments() - 1);
  PoseDerivatives out = evaluateSegment(s, x - s);
  out.t_s = t;
  return out;
}

PoseDerivatives BSplineSE3::evaluateSegment(int segment, double u) const {
  const int s = std::clamp(segment, 0, num_segments() - 1);
  const CumulativeBasis b = evaluateBasis(u);
  const double inv_dt = 1.0 / dt_s_;

  PoseDerivatives out;
  out.t_s = t0_s_ + (s + u) * dt_s_;
  out.p_w = p_ctrl_[s];
  Eigen::Matrix3d R = R_ctrl_[s];
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();
  Eigen::Vector3d alpha = Eigen::Vector3d::Zero();
  for (int j = 1; j <= 3; ++j) {
    const Eigen::Vector3d dp = p_ctrl_[s + j] - p_ctrl_[s + j - 1];
    const double lam = b.value[j - 1];
    const double lam_dot = b.d_du[j - 1] * inv_dt;
    const double lam_ddot = b.d2_du2[j - 1] * inv_dt * inv_dt;
    out.p_w += lam * dp;
    out.v_w += lam_dot * dp;
    out.a_w += lam_ddot * dp;

    // Sommer et al. Eq. (38)-(39), body frame: with A_j = Exp(lam_j d_j),
    // omega_j = A_j^T omega_{j-1} + lam_dot d_j,
    // alpha_j = A_j^T alpha_{j-1} + lam_ddot d_j + (A_j^T omega_{j-1}) x (lam_dot d_j).
    const Eigen::Vector3d d = so3::log(R_ctrl_[s + j - 1].transpose() * R_ctrl_[s + j]);
    const Eigen::Matrix3d A = so3::exp(lam * d);
    const Eigen::Vector3d omega_rot = A.transpose() * omega;
    omega = omega_rot + lam_dot * d;
    alpha = A.transpose() * alpha + lam_ddot * d + omega_rot.cross(lam_dot * d);
    R = R * A;
  }
  out.R_w_b = R;
  out.omega_b = omega;
  out.alpha_b = alpha;
  return out;
}

}  // namespace omnilivo
