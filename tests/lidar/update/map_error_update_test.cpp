// The Schmidt (consider) LiDAR update with a correlated map error
// (lidar/update/map_error_update.h): on a linear-Gaussian model it must be the state's marginal of
// the joint Kalman update of the state and the map error, for every correlation ρ, and reduce to
// the hold-out at ρ = 1.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <random>

#include "estimator/core/so3.h"
#include "estimator/lidar/update/map_error.h"
#include "estimator/lidar/update/map_error_update.h"
#include "tests/lidar/lidar_test_util.h"

namespace omnilivo {
namespace {

using test::randomSpd;
using test::relativeError;

struct Case {
  StateLayout layout{0};
  NavState x_prior;
  Eigen::MatrixXd P;  // prior of the state's error
  Matrix6d sigma_m;   // the map's error, clamped to the prior
  Eigen::MatrixXd H;  // rows of the measurement on [dθ; dp], relative to the map
  Eigen::MatrixXd R;  // measurement noise
  Eigen::VectorXd r;  // observed residual
  Eigen::MatrixXd E;  // n x 6: the pose columns
};

Case drawCase() {
  Case c;
  const int cams = *rc::gen::inRange(0, 3);
  c.layout = StateLayout(cams);
  std::mt19937_64 rng(*rc::gen::arbitrary<uint64_t>());
  std::normal_distribution<double> g(0.0, 1.0);
  const int n = c.layout.dim();
  c.x_prior.tau.assign(static_cast<size_t>(cams), 1.0);
  c.x_prior.R_w_b = so3::exp(Eigen::Vector3d(g(rng), g(rng), g(rng)));
  c.x_prior.p_w = Eigen::Vector3d(g(rng), g(rng), g(rng));
  c.P = randomSpd(rng, n, 0.1);
  // Σ_m of any size, clamped to at most 90 % of the prior's pose part (as lidar_update.cpp does).
  const Eigen::MatrixXd S = randomSpd(rng, 6, 0.1 * std::exp(g(rng)));
  c.sigma_m = clampToPrior(Matrix6d(S), c.P, c.layout, 0.9);
  const int rows = *rc::gen::inRange(1, 12);
  c.H.resize(rows, 6);
  for (int i = 0; i < c.H.size(); ++i) c.H.data()[i] = g(rng);
  c.R = Eigen::MatrixXd::Zero(rows, rows);
  for (int i = 0; i < rows; ++i) c.R(i, i) = 1e-4 * std::exp(2.0 * g(rng));
  c.r.resize(rows);
  for (int i = 0; i < rows; ++i) c.r(i) = 0.1 * g(rng);
  c.E = Eigen::MatrixXd::Zero(n, 6);
  const int idx[6] = {c.layout.rot().offset, c.layout.rot().offset + 1, c.layout.rot().offset + 2,
                      c.layout.pos().offset, c.layout.pos().offset + 1, c.layout.pos().offset + 2};
  for (int i = 0; i < 6; ++i) c.E(idx[i], i) = 1.0;
  return c;
}

/// The Kalman update of the relative error y with prior P_rel: Δy and Cov(y)^+ as the ESIKF
/// gives them for a linear measurement r = H E^T y + v.
void relativeUpdate(const Case& c, const Eigen::MatrixXd& P_rel, Eigen::VectorXd* dy,
                    Eigen::MatrixXd* P_post) {
  const Eigen::MatrixXd Hy = c.H * c.E.transpose();
  const Eigen::MatrixXd S = Hy * P_rel * Hy.transpose() + c.R;
  const Eigen::MatrixXd K =
      P_rel * Hy.transpose() * S.ldlt().solve(Eigen::MatrixXd::Identity(S.rows(), S.cols()));
  *dy = K * c.r;
  *P_post = P_rel - K * S * K.transpose();
}

/// The state's marginal of the joint update of z = [δx; m], Cov(δx, m) = C, with
/// r = H (E^T δx - m) + v.
void jointUpdate(const Case& c, const Eigen::MatrixXd& C, Eigen::VectorXd* dx,
                 Eigen::MatrixXd* P_post) {
  const int n = c.layout.dim();
  Eigen::MatrixXd Pz = Eigen::MatrixXd::Zero(n + 6, n + 6);
  Pz.topLeftCorner(n, n) = c.P;
  Pz.topRightCorner(n, 6) = C;
  Pz.bottomLeftCorner(6, n) = C.transpose();
  Pz.bottomRightCorner(6, 6) = c.sigma_m;
  Eigen::MatrixXd Hz(c.H.rows(), n + 6);
  Hz << c.H * c.E.transpose(), -c.H;
  const Eigen::MatrixXd S = Hz * Pz * Hz.transpose() + c.R;
  const Eigen::MatrixXd K =
      Pz * Hz.transpose() * S.ldlt().solve(Eigen::MatrixXd::Identity(S.rows(), S.cols()));
  *dx = (K * c.r).head(n);
  *P_post = (Pz - K * S * K.transpose()).topLeftCorner(n, n);
}

double drawRho() {
  const int pick = *rc::gen::inRange(0, 4);
  return pick == 0 ? 0.0 : pick == 1 ? 1.0 : *rc::gen::inRange(0, 1001) / 1000.0;
}

RC_GTEST_PROP(MapErrorUpdate, IsTheJointKalmanUpdatesStateMarginal, ()) {
  const Case c = drawCase();
  const double rho = drawRho();
  const bool whole_state = *rc::gen::arbitrary<bool>();
  const Eigen::MatrixXd C = mapErrorCrossCovariance(c.P, c.sigma_m, rho, whole_state, c.layout);
  const Eigen::MatrixXd P_rel = mapRelativePrior(c.P, C, c.sigma_m, c.layout);
  Eigen::VectorXd dy;
  Eigen::MatrixXd P;
  relativeUpdate(c, P_rel, &dy, &P);
  NavState x = boxplus(c.x_prior, dy, c.layout);
  applyMapErrorCorrelation(c.x_prior, c.P, P_rel, C, c.layout, &x, &P);

  Eigen::VectorXd dx_joint;
  Eigen::MatrixXd P_joint;
  jointUpdate(c, C, &dx_joint, &P_joint);
  const Eigen::VectorXd dx = boxminus(x, c.x_prior, c.layout);
  RC_ASSERT(relativeError(dx, dx_joint) < 1e-6);
  RC_ASSERT(relativeError(P, P_joint) < 1e-8);
  RC_ASSERT((P - P.transpose()).norm() == 0.0);
  // The update never increases the covariance: P^- - P is positive semidefinite.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(c.P - P);
  RC_ASSERT(es.eigenvalues().minCoeff() > -1e-10 * c.P.norm());
}

/// The cross-covariance as specified: pose rows ρ Σ_m in both modes; the other rows zero (pose
/// only) or ρ P_xp P_pp^-1 Σ_m (whole state). The joint prior [P C; C^T Σ_m] is a covariance.
RC_GTEST_PROP(MapErrorUpdate, CrossCovarianceSharesThePoseRows, ()) {
  const Case c = drawCase();
  const double rho = drawRho();
  const bool whole_state = *rc::gen::arbitrary<bool>();
  const Eigen::MatrixXd C = mapErrorCrossCovariance(c.P, c.sigma_m, rho, whole_state, c.layout);
  RC_ASSERT(relativeError(c.E.transpose() * C, rho * c.sigma_m) < 1e-9);
  const int n = c.layout.dim();
  const Eigen::MatrixXd P_pp = c.E.transpose() * c.P * c.E;
  const Eigen::MatrixXd expected =
      whole_state ? Eigen::MatrixXd(rho * c.P * c.E * P_pp.inverse() * c.sigma_m)
                  : Eigen::MatrixXd(rho * c.E * c.sigma_m);
  RC_ASSERT((C - expected).norm() <= 1e-9 * std::max(1e-12, c.sigma_m.norm()));
  Eigen::MatrixXd Pz(n + 6, n + 6);
  Pz << c.P, C, C.transpose(), c.sigma_m;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Pz);
  RC_ASSERT(es.eigenvalues().minCoeff() > -1e-12 * Pz.norm());
}

/// ρ = 1 on the pose rows is the hold-out: Cov(y) = P^- - E Σ_m E^T, x = x̂ ⊞ Δy and
/// P = Cov(y)^+ + E Σ_m E^T (lidar_update.cpp takes this path directly).
RC_GTEST_PROP(MapErrorUpdate, FullCorrelationIsTheHoldOut, ()) {
  const Case c = drawCase();
  const Eigen::MatrixXd C = mapErrorCrossCovariance(c.P, c.sigma_m, 1.0, false, c.layout);
  const Eigen::MatrixXd P_rel = mapRelativePrior(c.P, C, c.sigma_m, c.layout);
  RC_ASSERT(relativeError(P_rel, c.P - c.E * c.sigma_m * c.E.transpose()) < 1e-12);
  Eigen::VectorXd dy;
  Eigen::MatrixXd P;
  relativeUpdate(c, P_rel, &dy, &P);
  const Eigen::MatrixXd P_expected = P + c.E * c.sigma_m * c.E.transpose();
  const NavState x_rel = boxplus(c.x_prior, dy, c.layout);
  NavState x = x_rel;
  applyMapErrorCorrelation(c.x_prior, c.P, P_rel, C, c.layout, &x, &P);
  RC_ASSERT(boxminus(x, x_rel, c.layout).norm() < 1e-9 * std::max(1e-9, dy.norm()));
  RC_ASSERT(relativeError(P, P_expected) < 1e-9);
}

/// Cov(y) stays positive definite for every ρ and both modes once Σ_m is clamped to the prior.
RC_GTEST_PROP(MapErrorUpdate, RelativePriorIsPositiveDefinite, ()) {
  const Case c = drawCase();
  const Eigen::MatrixXd C =
      mapErrorCrossCovariance(c.P, c.sigma_m, drawRho(), *rc::gen::arbitrary<bool>(), c.layout);
  const Eigen::MatrixXd P_rel = mapRelativePrior(c.P, C, c.sigma_m, c.layout);
  RC_ASSERT(Eigen::LLT<Eigen::MatrixXd>(P_rel).info() == Eigen::Success);
}

/// enter/leave around an update that changed nothing give the prior back (the hold-out up to
/// the rounding of - Σ_m + Σ_m); around a linear update they are applyMapErrorCorrelation.
RC_GTEST_PROP(MapErrorUpdate, EnterAndLeaveWrapTheRelativeUpdate, ()) {
  const Case c = drawCase();
  const double rho = drawRho();
  const bool whole_state = *rc::gen::arbitrary<bool>();
  NavState x = c.x_prior;
  Eigen::MatrixXd P = c.P;
  const MapRelativeUpdate u = enterMapRelative(c.sigma_m, rho, whole_state, c.layout, x, &P);
  RC_ASSERT(u.hold_out == (rho == 1.0 && !whole_state));
  const Eigen::MatrixXd C = mapErrorCrossCovariance(c.P, c.sigma_m, rho, whole_state, c.layout);
  const Eigen::MatrixXd P_rel = mapRelativePrior(c.P, C, c.sigma_m, c.layout);
  RC_ASSERT(relativeError(P, P_rel) < 1e-12);
  {
    NavState x_same = x;
    Eigen::MatrixXd P_same = P;
    leaveMapRelative(u, c.layout, &x_same, &P_same);
    RC_ASSERT(boxminus(x_same, c.x_prior, c.layout).norm() == 0.0);
    RC_ASSERT(relativeError(P_same, c.P) < 1e-14);
  }
  Eigen::VectorXd dy;
  const Eigen::MatrixXd P_entered = P;
  relativeUpdate(c, P_entered, &dy, &P);
  x = boxplus(c.x_prior, dy, c.layout);
  leaveMapRelative(u, c.layout, &x, &P);
  Eigen::VectorXd dx_joint;
  Eigen::MatrixXd P_joint;
  jointUpdate(c, C, &dx_joint, &P_joint);
  RC_ASSERT(relativeError(boxminus(x, c.x_prior, c.layout), dx_joint) < 1e-6);
  RC_ASSERT(relativeError(P, P_joint) < 1e-8);
}

}  // namespace
}  // namespace omnilivo
