#pragma once
// One linearisation of a measurement for the ESIKF (esikf.h), in compact normal-equation form:
// the residual rows r_i with Jacobian rows h_i over a few named error-state blocks (the LiDAR
// update uses rot+pos, the vision update rot, pos and the tau blocks), accumulated as
//   A = H^T W H,  b = H^T W r,  chi2 = r^T W r,  W = diag(1 / var_i).
// H never has layout.dim() columns and m rows need not be stored: the filter only needs A and b.
// Fill it with addRow()/addRows(), or set the fields directly (e.g. from a fixed-size
// accumulation of your own); rows must then count the rows summed in.
// Sign convention: r(x_check [+] dx) ~= r(x_check) + H dx, and the update drives r to zero.

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimator/core/state.h"

namespace omnilivo {

struct LinearizedMeasurement {
  /// The error-state blocks that H's columns span, in this order (disjoint, from the layout).
  std::vector<StateBlock> blocks;
  Eigen::MatrixXd HtWH;  // cols x cols, cols = sum of block sizes
  Eigen::VectorXd HtWr;  // cols
  double chi2 = 0.0;     // sum r_i^2 / var_i
  double sum_sq = 0.0;   // sum r_i^2 (unweighted, for the paper's e = |r|^2 / n of Alg. 1)
  int rows = 0;

  LinearizedMeasurement() = default;
  /// Empty accumulator over `blocks`.
  explicit LinearizedMeasurement(std::vector<StateBlock> blocks_in);

  /// Total number of Jacobian columns (sum of the block sizes).
  int cols() const { return static_cast<int>(HtWr.size()); }

  /// Adds one row: residual r, Jacobian row h (1 x cols) and noise variance var > 0. A row with
  /// a non-finite value or var <= 0 is not added and returns false (counted by the caller).
  template <typename Derived>
  bool addRow(const Eigen::MatrixBase<Derived>& h, double r, double var) {
    if (h.size() != cols() || !(var > 0.0) || !std::isfinite(r) || !std::isfinite(var) ||
        !h.allFinite()) {
      return false;
    }
    const double w = 1.0 / var;
    const auto h_col = h.transpose();
    HtWH.noalias() += (w * h_col) * h;
    HtWr.noalias() += (w * r) * h_col;
    chi2 += w * r * r;
    sum_sq += r * r;
    ++rows;
    return true;
  }

  /// Stacked rows at once: H (m x cols), r (m), var (m). Rows that addRow would reject are
  /// skipped; returns the number added.
  int addRows(const Eigen::MatrixXd& H, const Eigen::VectorXd& r, const Eigen::VectorXd& var);

  /// Why this measurement cannot be used with `layout` ("" when it can): blocks outside the
  /// layout or overlapping, sizes that do not match, non-finite values.
  std::string checkAgainst(const StateLayout& layout) const;
};

}  // namespace omnilivo
