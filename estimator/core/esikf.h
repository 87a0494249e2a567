#pragma once
// Error-state iterated Kalman filter update over a StateLayout (FAST-LIO2 Eq. 18; paper Alg. 1).
// Given the prior (x̂, P̂) and a measurement that linearises itself at any x̌, it iterates
//   x̌ <- x̌ [+] dx,  dx = -K r - (I - K H) J^-1 (x̌ [-] x̂),
//   K = (H^T W H + P^-1)^-1 H^T W,  P = J^-1 P̂ J^-T,
// where J = d((x̌ [+] d) [-] x̂)/dd at 0 is Jr^-1(x̌ [-] x̂ |rot) on the rotation block and I
// elsewhere (so J^-1 = Jr there; note J^-1 (x̌ [-] x̂) = x̌ [-] x̂ since Jr(e) e = e). The prior
// term makes every iteration a Gauss-Newton step on |r|_W^2 + |x [-] x̂|_P̂^-1^2.
//
// The gain is computed in the compact form of the measurement's blocks (S: the selection of
// its columns, A = H^T W H, M = S^T P S, G = (I + A M)^-1; Woodbury, no P^-1 needed):
//   K r = P S G b,  K H = P S G A S^T.
// Posterior from the last linearisation in Joseph form, (I - K H) P (I - K H)^T + K W^-1 K^T
// (= P S G A G^T S^T P for the second term), which is a sum of PSD terms; it is then symmetrised
// and eigenvalues below psd_floor_rel * lambda_max are raised to it (esikf_covariance.h), so P
// stays symmetric positive definite. As in FAST-LIO2, P is not re-projected from x̌_last to the
// tangent at x̌_last [+] dx_last (dx_last is below the thresholds at convergence).

#include <functional>
#include <string>

#include <Eigen/Core>

#include "estimator/core/esikf_measurement.h"
#include "estimator/core/state.h"

namespace omnilivo {

struct EsikfConfig {
  int max_iterations = 10;          // paper Alg. 1: l_max = 10 (FAST-LIO uses 4 for LiDAR)
  double rot_threshold_deg = 1e-3;  // converged when |dθ| < this (paper Alg. 1: 0.001 deg) ...
  double pos_threshold_mm = 1e-2;   // ... and |dp| < this (paper Alg. 1: 0.01 mm)
  /// Paper Alg. 1 (used by the vision update): stop as soon as the cost of a new linearisation
  /// is above the previous one, and return the previous (lower-cost) linearisation point with
  /// its posterior covariance, as FAST-LIVO2 does. Off: iterate to convergence or the maximum.
  bool stop_on_cost_rise = false;
  enum class Cost {
    kWeighted,     // chi2 / rows = sum r_i^2 / var_i / m
    kMeanSquared,  // sum r_i^2 / m (the paper's e = |r|^2 / n_meas)
  };
  Cost cost = Cost::kWeighted;
  double psd_floor_rel = 1e-14;  // posterior eigenvalues are kept >= this * lambda_max
};

enum class EsikfOutcome {
  kConverged,      // the last increment was below both thresholds
  kMaxIterations,  // stopped at max_iterations
  kCostRose,       // stop_on_cost_rise: a linearisation cost more than the previous one
  kRowsLost,       // a later iteration returned no valid rows: stopped with what was solved
  kSkippedNoRows,  // the first linearisation had no valid rows: x, P untouched
  kSkippedInvalid  // the measurement was malformed (blocks, sizes, NaN): x, P untouched
};
const char* toString(EsikfOutcome outcome);

struct EsikfReport {
  EsikfOutcome outcome = EsikfOutcome::kSkippedNoRows;
  bool updated = false;       // x and P were changed
  bool converged = false;     // outcome == kConverged
  int iterations = 0;         // linearisations that produced a step
  int rows = 0;               // rows of the linearisation the posterior comes from
  double initial_cost = 0.0;  // cost at x̂ (first linearisation), per EsikfConfig::cost
  double final_cost = 0.0;    // cost at the linearisation the posterior comes from
  int psd_eigenvalues_raised = 0;
  std::string message;  // why it was skipped or stopped early; empty otherwise
};

/// Linearises the measurement at x_check. Fills `out` (constructed with its blocks, see
/// LinearizedMeasurement) and returns true; returns false, or leaves out.rows == 0, when there
/// are no valid rows (e.g. no point found a plane). `iteration` counts from 1, so a model may
/// re-associate only on some iterations.
using MeasurementFunction =
    std::function<bool(const NavState& x_check, int iteration, LinearizedMeasurement& out)>;

/// Iterated update of (x, P) in place; see the header comment. P must be layout.dim() square.
EsikfReport esikfUpdate(NavState& x, Eigen::MatrixXd& P, const StateLayout& layout,
                        const MeasurementFunction& measure, const EsikfConfig& config = {});

}  // namespace omnilivo
