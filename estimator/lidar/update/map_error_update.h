#pragma once
// The LiDAR update with a map whose error is correlated with the prior's, for consistency.
// A scan measures the pose relative to the map, y = δx - E m (E: the rot/pos columns, m the
// map's pose-equivalent error, Cov(m) = Σ_m from map_error.h). With C = Cov(δx, m):
//   Cov(y)     = P - C E^T - E C^T + E Σ_m E^T               (mapRelativePrior)
//   Cov(δx, y) = P - C E^T,  A = Cov(δx, y) Cov(y)^-1
// so the ESIKF run on (x̂, Cov(y)) gives the relative increment Δy and posterior Cov(y)^+, and
// the Schmidt (consider) update of the state is (applyMapErrorCorrelation)
//   x = x̂ ⊞ A Δy,   P = P^- - A (Cov(y) - Cov(y)^+) A^T,
// the x-marginal of the joint Kalman update of [δx; m] (the map itself is not corrected).
// Iterated: the ESIKF relinearises at the relative iterates x̂ ⊞ Δy_k while the state ends at
// x̂ ⊞ A Δy; the residuals' linearisation point and the result agree while A Δy ≈ Δy (A = I for
// the hold-out; the other rows of A Δy are the correlated states' share of the correction).
// C (mapErrorCrossCovariance), with correlation ρ:
//   pose only:   C = ρ E Σ_m               (ρ = 1: the hold-out P = (P^- - E Σ_m E^T)^+ +
//                                           E Σ_m E^T, A = I; ρ = 0: independent noise)
//   whole state: C = ρ P E P_pp^-1 Σ_m     (m = ρ Σ_m P_pp^-1 E^T δx + independent part: the
//                                           other states, e.g. the velocity whose error made
//                                           the map's, share it through their correlation
//                                           with the pose; the same pose rows as pose only)

#include <Eigen/Core>

#include "estimator/core/state.h"
#include "estimator/lidar/map/plane_fit.h"  // Matrix6d

namespace omnilivo {

/// C = Cov(δx, m), n x 6; see above. `whole_state` false: pose rows only.
Eigen::MatrixXd mapErrorCrossCovariance(const Eigen::MatrixXd& P, const Matrix6d& sigma_m,
                                        double rho, bool whole_state, const StateLayout& layout);

/// Cov(y) = P - C E^T - E C^T + E Σ_m E^T. Positive definite when Σ_m is clamped by
/// clampToPrior with a fraction < 1 and ρ in [0, 1].
Eigen::MatrixXd mapRelativePrior(const Eigen::MatrixXd& P, const Eigen::MatrixXd& C,
                                 const Matrix6d& sigma_m, const StateLayout& layout);

/// Turns the ESIKF result on the relative prior (*x: x̂ ⊞ Δy, *P: Cov(y)^+) into the state's
/// update, given the prior (x_prior, P_prior), C and P_rel = mapRelativePrior(P_prior, C, Σ_m).
/// *P comes back symmetric. With consider parameters a (map_epochs.h): given Cov(y, a)
/// (`cov_y_a`), *cov_x_a = Cov(δx, a) becomes the posterior's, Cov(δx, a) - A K_y H Cov(y, a)
/// with K_y H = (Cov(y) - Cov(y)^+) Cov(y)^-1 (a itself is not updated).
void applyMapErrorCorrelation(const NavState& x_prior, const Eigen::MatrixXd& P_prior,
                              const Eigen::MatrixXd& P_rel, const Eigen::MatrixXd& C,
                              const StateLayout& layout, NavState* x, Eigen::MatrixXd* P,
                              const Eigen::MatrixXd* cov_y_a = nullptr,
                              Eigen::MatrixXd* cov_x_a = nullptr);

/// The prior kept while an update runs on the map-relative prior (enterMapRelative ..
/// leaveMapRelative around the ESIKF, the LiDAR's or the cameras').
struct MapRelativeUpdate {
  bool hold_out = true;  // ρ = 1, pose rows: P^- - E Σ_m E^T and back (Schmidt form, A = I)
  Matrix6d sigma_m = Matrix6d::Zero();
  NavState x_prior;  // the rest only when !hold_out
  Eigen::MatrixXd P_prior, P_rel, C;
};

/// Saves (x, P) and sets *P = Cov(y) for Σ_m (already clamped by clampToPrior), ρ and the mode.
MapRelativeUpdate enterMapRelative(const Matrix6d& sigma_m, double rho, bool whole_state,
                                   const StateLayout& layout, const NavState& x,
                                   Eigen::MatrixXd* P);

/// After the update on Cov(y) (or none: then *x, *P come back as the prior): the state's
/// update, by the hold-out or applyMapErrorCorrelation.
void leaveMapRelative(const MapRelativeUpdate& u, const StateLayout& layout, NavState* x,
                      Eigen::MatrixXd* P);

}  // namespace omnilivo
