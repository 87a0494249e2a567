#pragma once
// Consistency of the estimator: the normalised estimation error squared (NEES) of a pose estimate
// against ground truth, and its Monte Carlo summary over N runs with chi-square bands (Bar-Shalom,
// Li, Kirubarajan 2001, Sec. 5.4.2). Errors are taken in the estimator's error-state frames
// (estimator/core/state.h, boxplus: R <- R Exp(dθ), p <- p + dp), so the truth is est ⊞ δ:
//   orientation  dθ = Log(R_est^T R_gt)   (right perturbation, body frame)
//   position     dp = p_gt - p_est        (world frame)
// and the covariance blocks are read through StateLayout::rot()/pos() (no hard-coded indices).

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimator/core/state.h"

namespace omnilivo {

/// NEES of one estimate; NaN where the covariance block is not positive definite.
struct PoseNees {
  double position = std::numeric_limits<double>::quiet_NaN();     // dp^T P_pp^-1 dp, 3 dof
  double orientation = std::numeric_limits<double>::quiet_NaN();  // dθ^T P_θθ^-1 dθ, 3 dof
  double pose = std::numeric_limits<double>::quiet_NaN();  // [dθ; dp] with cross terms, 6 dof
};

/// The pose error [dθ; dp] of `est` w.r.t. the truth (R_w_b_gt, p_w_gt), frames as above.
Eigen::Matrix<double, 6, 1> poseError(const NavState& est, const Eigen::Matrix3d& R_w_b_gt,
                                      const Eigen::Vector3d& p_w_gt);

/// NEES of `est` with covariance P (layout.dim() square) against the truth.
PoseNees computePoseNees(const NavState& est, const Eigen::MatrixXd& P, const StateLayout& layout,
                         const Eigen::Matrix3d& R_w_b_gt, const Eigen::Vector3d& p_w_gt);

/// e^T S^-1 e through an LDLT of S; NaN when S is not symmetric positive definite or e, S are not
/// finite.
double normalizedSquaredError(const Eigen::VectorXd& e, const Eigen::MatrixXd& S);

/// A two-sided probability region [lo, hi] for an average of chi-square draws.
struct NeesBand {
  double lo = 0.0, hi = 0.0;
  bool contains(double v) const { return v >= lo && v <= hi; }
};

/// The band holding the average of `samples` independent chi2(dof) draws with probability
/// `confidence`: [Q((1-c)/2; samples dof), Q((1+c)/2; samples dof)] / samples.
NeesBand averageNeesBand(int samples, int dof, double confidence = 0.95);

/// Monte Carlo NEES over runs x steps (Bar-Shalom's ANEES): at each step the average over runs,
/// which is chi2(runs dof) / runs for a consistent filter.
struct NeesSummary {
  int runs = 0;
  int steps = 0;          // steps used: common to all runs and finite in all of them
  int steps_skipped = 0;  // common steps dropped because some run had a non-finite NEES
  int dof = 0;
  double confidence = 0.95;
  std::vector<double> average_by_step;                     // over runs, one per step used
  double mean = std::numeric_limits<double>::quiet_NaN();  // over steps of average_by_step
  double median = std::numeric_limits<double>::quiet_NaN();
  NeesBand step_band;             // averageNeesBand(runs, dof): where one step's average lies
  double fraction_in_band = 0.0;  // of the steps whose average lies in step_band
  // averageNeesBand(runs * steps, dof): the band of `mean` if every draw were independent; draws
  // of one run are correlated in time, so this is narrower than the real spread of `mean`.
  NeesBand mean_band_independent;
};

/// nees[run][step] (runs are cut to the shortest one); dof of each draw.
NeesSummary summarizeNees(const std::vector<std::vector<double>>& nees, int dof,
                          double confidence = 0.95);

/// One line: "<label>: ANEES mean 2.91 (dof 3), median ..., 95% band per step [.., ..], 93% of
/// 40 steps inside".
std::string formatNeesSummary(const std::string& label, const NeesSummary& s);

}  // namespace omnilivo
