#include "estimator/lidar/update/map_error_update.h"

#include <array>

#include <Eigen/Cholesky>

#include "estimator/lidar/update/map_error.h"

namespace omnilivo {
namespace {

/// M E (n x 6): the pose columns of M.
Eigen::MatrixXd poseColumns(const Eigen::MatrixXd& M, const StateLayout& layout) {
  const std::array<int, 6> idx = poseIndices(layout);
  Eigen::MatrixXd out(M.rows(), 6);
  for (int j = 0; j < 6; ++j) out.col(j) = M.col(idx[j]);
  return out;
}

}  // namespace

Eigen::MatrixXd mapErrorCrossCovariance(const Eigen::MatrixXd& P, const Matrix6d& sigma_m,
                                        double rho, bool whole_state, const StateLayout& layout) {
  const int n = layout.dim();
  if (!whole_state) {
    Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, 6);
    const std::array<int, 6> idx = poseIndices(layout);
    for (int i = 0; i < 6; ++i) C.row(idx[i]) = rho * sigma_m.row(i);
    return C;
  }
  const Eigen::MatrixXd PE = poseColumns(P, layout);  // P E
  Matrix6d P_pp;
  const std::array<int, 6> idx = poseIndices(layout);
  for (int i = 0; i < 6; ++i) P_pp.row(i) = PE.row(idx[i]);
  // C = ρ P E P_pp^-1 Σ_m; P_pp^-1 Σ_m through a solve (P_pp is positive definite when P is).
  const Matrix6d B = P_pp.ldlt().solve(sigma_m);
  return rho * PE * B;
}

Eigen::MatrixXd mapRelativePrior(const Eigen::MatrixXd& P, const Eigen::MatrixXd& C,
                                 const Matrix6d& sigma_m, const StateLayout& layout) {
  Eigen::MatrixXd P_rel = P;
  const std::array<int, 6> idx = poseIndices(layout);
  for (int j = 0; j < 6; ++j) {
    P_rel.col(idx[j]) -= C.col(j);              // - C E^T
    P_rel.row(idx[j]) -= C.col(j).transpose();  // - E C^T
  }
  addPoseCovariance(sigma_m, 1.0, layout, &P_rel);
  return 0.5 * (P_rel + P_rel.transpose());
}

void applyMapErrorCorrelation(const NavState& x_prior, const Eigen::MatrixXd& P_prior,
                              const Eigen::MatrixXd& P_rel, const Eigen::MatrixXd& C,
                              const StateLayout& layout, NavState* x, Eigen::MatrixXd* P,
                              const Eigen::MatrixXd* cov_y_a, Eigen::MatrixXd* cov_x_a) {
  // Cov(δx, y) = P - C E^T; A = Cov(δx, y) Cov(y)^-1 = (Cov(y)^-1 Cov(δx, y)^T)^T.
  Eigen::MatrixXd cov_x_y = P_prior;
  const std::array<int, 6> idx = poseIndices(layout);
  for (int j = 0; j < 6; ++j) cov_x_y.col(idx[j]) -= C.col(j);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(P_rel);
  const Eigen::MatrixXd A = ldlt.solve(cov_x_y.transpose()).transpose();
  const Eigen::VectorXd dy = boxminus(*x, x_prior, layout);
  *x = boxplus(x_prior, A * dy, layout);
  const Eigen::MatrixXd reduction = P_rel - *P;  // K_y S K_y^T, positive semidefinite
  if (cov_y_a != nullptr && cov_x_a != nullptr && cov_x_a->cols() > 0) {
    // Cov(δx^+, a) = Cov(δx, a) - A K_y Cov(r, a), Cov(r, a) = H Cov(y, a).
    const Eigen::MatrixXd KH_cov_y_a = reduction * ldlt.solve(*cov_y_a);
    cov_x_a->noalias() -= A * KH_cov_y_a;
  }
  const Eigen::MatrixXd P_post = P_prior - A * reduction * A.transpose();
  *P = 0.5 * (P_post + P_post.transpose());  // (no aliasing: P_post is its own matrix)
}

MapRelativeUpdate enterMapRelative(const Matrix6d& sigma_m, double rho, bool whole_state,
                                   const StateLayout& layout, const NavState& x,
                                   Eigen::MatrixXd* P) {
  MapRelativeUpdate u;
  u.hold_out = rho == 1.0 && !whole_state;
  u.sigma_m = sigma_m;
  if (u.hold_out) {  // nothing kept but Σ_m: it is added back
    addPoseCovariance(sigma_m, -1.0, layout, P);
    return u;
  }
  u.x_prior = x;
  u.P_prior = *P;
  u.C = mapErrorCrossCovariance(*P, sigma_m, rho, whole_state, layout);
  u.P_rel = mapRelativePrior(*P, u.C, sigma_m, layout);
  *P = u.P_rel;
  return u;
}

void leaveMapRelative(const MapRelativeUpdate& u, const StateLayout& layout, NavState* x,
                      Eigen::MatrixXd* P) {
  if (u.hold_out) {
    addPoseCovariance(u.sigma_m, 1.0, layout, P);
    return;
  }
  applyMapErrorCorrelation(u.x_prior, u.P_prior, u.P_rel, u.C, layout, x, P);
}

}  // namespace omnilivo
