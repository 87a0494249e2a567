#include "estimator/core/esikf.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include <Eigen/LU>

#include "estimator/core/esikf_covariance.h"
#include "estimator/core/math_constants.h"
#include "estimator/core/so3.h"

namespace omnilivo {

const char* toString(EsikfOutcome outcome) {
  switch (outcome) {
    case EsikfOutcome::kConverged:
      return "converged";
    case EsikfOutcome::kMaxIterations:
      return "max_iterations";
    case EsikfOutcome::kCostRose:
      return "cost_rose";
    case EsikfOutcome::kRowsLost:
      return "rows_lost";
    case EsikfOutcome::kSkippedNoRows:
      return "skipped_no_rows";
    case EsikfOutcome::kSkippedInvalid:
      return "skipped_invalid";
  }
  return "?";
}

namespace {

/// One linearisation solved: the increment and what the posterior needs.
struct Step {
  Eigen::VectorXd dx;
  Eigen::MatrixXd P;    // J^-1 P̂ J^-T at this linearisation
  Eigen::MatrixXd PS;   // P S (n x s)
  Eigen::MatrixXd GA;   // G A (s x s), symmetric in exact arithmetic
  Eigen::MatrixXd GAG;  // G A G^T (s x s)
};

/// Gathers the columns of `M` at the measurement's blocks (M S).
Eigen::MatrixXd selectCols(const Eigen::MatrixXd& M, const std::vector<StateBlock>& blocks, int s) {
  Eigen::MatrixXd out(M.rows(), s);
  int c = 0;
  for (const StateBlock& b : blocks) {
    out.middleCols(c, b.size) = M.middleCols(b.offset, b.size);
    c += b.size;
  }
  return out;
}

/// Gathers the rows of `M` at the measurement's blocks (S^T M).
Eigen::MatrixXd selectRows(const Eigen::MatrixXd& M, const std::vector<StateBlock>& blocks, int s) {
  Eigen::MatrixXd out(s, M.cols());
  int c = 0;
  for (const StateBlock& b : blocks) {
    out.middleRows(c, b.size) = M.middleRows(b.offset, b.size);
    c += b.size;
  }
  return out;
}

/// FAST-LIO2 Eq. (18) at one linearisation point, in the compact form of the header comment.
Step solveStep(const Eigen::MatrixXd& P_prior, const Eigen::VectorXd& e_prior,
               const StateLayout& layout, const LinearizedMeasurement& m) {
  const int s = m.cols();
  Step step;
  // P = J^-1 P̂ J^-T with J^-1 = Jr(e_rot) on the rotation block (identity elsewhere).
  const StateBlock& rot = layout.rot();
  const Eigen::Matrix3d Jr = so3::rightJacobian(rot.of(e_prior));
  step.P = P_prior;
  step.P.middleRows(rot.offset, 3) = Jr * P_prior.middleRows(rot.offset, 3);
  step.P.middleCols(rot.offset, 3) = step.P.middleCols(rot.offset, 3) * Jr.transpose();
  // J^-1 e: Jr(e_rot) e_rot = e_rot, kept explicit for clarity.
  Eigen::VectorXd Jinv_e = e_prior;
  rot.of(Jinv_e) = Jr * rot.of(e_prior);

  step.PS = selectCols(step.P, m.blocks, s);
  const Eigen::MatrixXd M = selectRows(step.PS, m.blocks, s);  // S^T P S
  const Eigen::MatrixXd I_AM = Eigen::MatrixXd::Identity(s, s) + m.HtWH * M;
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(I_AM);
  const Eigen::MatrixXd G = lu.inverse();
  step.GA = G * m.HtWH;
  step.GAG = step.GA * G.transpose();
  const Eigen::VectorXd St_e = selectRows(Jinv_e, m.blocks, s);
  step.dx = -step.PS * (G * m.HtWr) - Jinv_e + step.PS * (step.GA * St_e);
  return step;
}

/// Joseph form (I - K H) P (I - K H)^T + K W^-1 K^T with K H = P S G A S^T.
Eigen::MatrixXd josephPosterior(const Step& step, const std::vector<StateBlock>& blocks) {
  const Eigen::Index n = step.P.rows();
  Eigen::MatrixXd L = Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd KH_cols = step.PS * step.GA;  // the non-zero columns of K H
  int c = 0;
  for (const StateBlock& b : blocks) {
    L.middleCols(b.offset, b.size) -= KH_cols.middleCols(c, b.size);
    c += b.size;
  }
  Eigen::MatrixXd P_post = L * step.P * L.transpose();
  P_post.noalias() += step.PS * step.GAG * step.PS.transpose();
  return P_post;
}

double costOf(const LinearizedMeasurement& m, EsikfConfig::Cost kind) {
  if (m.rows <= 0) return std::numeric_limits<double>::infinity();
  return (kind == EsikfConfig::Cost::kWeighted ? m.chi2 : m.sum_sq) / m.rows;
}

}  // namespace

EsikfReport esikfUpdate(NavState& x, Eigen::MatrixXd& P, const StateLayout& layout,
                        const MeasurementFunction& measure, const EsikfConfig& config) {
  EsikfReport report;
  if (P.rows() != layout.dim() || P.cols() != layout.dim() ||
      static_cast<int>(x.tau.size()) != layout.numCameras()) {
    report.outcome = EsikfOutcome::kSkippedInvalid;
    report.message = "esikf: state or covariance size does not match the layout";
    return report;
  }
  const NavState x_prior = x;
  const Eigen::MatrixXd P_prior = P;
  NavState x_check = x_prior;
  NavState x_last_lin = x_prior;  // where the accepted linearisation was taken
  Step last_step;
  std::vector<StateBlock> last_blocks;
  bool have_step = false;
  double cost_last = std::numeric_limits<double>::infinity();
  report.outcome = EsikfOutcome::kMaxIterations;

  const int max_iterations = std::max(1, config.max_iterations);
  for (int it = 1; it <= max_iterations; ++it) {
    LinearizedMeasurement m;
    const bool ok = measure(x_check, it, m);
    std::string problem;
    if (ok && m.rows > 0) problem = m.checkAgainst(layout);
    const bool no_rows = !ok || m.rows <= 0;
    if (no_rows || !problem.empty()) {
      if (!have_step) {
        report.outcome = no_rows ? EsikfOutcome::kSkippedNoRows : EsikfOutcome::kSkippedInvalid;
        report.message = no_rows ? "esikf: the measurement has no valid rows; update skipped"
                                 : "esikf: " + problem + "; update skipped";
        return report;
      }
      report.outcome = EsikfOutcome::kRowsLost;
      std::ostringstream os;
      os << "esikf: iteration " << it << ": " << (no_rows ? "no valid rows" : problem)
         << "; kept iteration " << it - 1;
      report.message = os.str();
      break;
    }
    const double cost = costOf(m, config.cost);
    if (it == 1) report.initial_cost = cost;
    if (config.stop_on_cost_rise && have_step && cost > cost_last) {
      x_check = x_last_lin;  // Alg. 1: return the lower-cost linearisation point
      report.outcome = EsikfOutcome::kCostRose;
      std::ostringstream os;
      os << "esikf: cost rose at iteration " << it << " (" << cost << " > " << cost_last
         << "); kept the linearisation of iteration " << it - 1;
      report.message = os.str();
      break;
    }
    const Eigen::VectorXd e_prior = boxminus(x_check, x_prior, layout);
    Step step = solveStep(P_prior, e_prior, layout, m);
    if (!step.dx.allFinite()) {
      if (!have_step) {
        report.outcome = EsikfOutcome::kSkippedInvalid;
        report.message = "esikf: the increment is not finite; update skipped";
        return report;
      }
      report.outcome = EsikfOutcome::kRowsLost;
      report.message = "esikf: the increment is not finite; kept the previous iteration";
      break;
    }
    cost_last = cost;
    x_last_lin = x_check;
    last_step = std::move(step);
    last_blocks = m.blocks;
    have_step = true;
    report.iterations = it;
    report.rows = m.rows;
    report.final_cost = cost;

    x_check = boxplus(x_check, last_step.dx, layout);
    const double dtheta_deg = layout.rot().of(last_step.dx).norm() * kRadToDeg;
    const double dp_mm = layout.pos().of(last_step.dx).norm() * 1e3;
    if (dtheta_deg < config.rot_threshold_deg && dp_mm < config.pos_threshold_mm) {
      report.outcome = EsikfOutcome::kConverged;
      break;
    }
  }
  Eigen::MatrixXd P_post = josephPosterior(last_step, last_blocks);
  const int raised = symmetrizeAndClampPsd(P_post, config.psd_floor_rel);
  if (raised < 0) {
    report.outcome = EsikfOutcome::kSkippedInvalid;
    report.message = "esikf: the posterior covariance is not finite; update skipped";
    report.iterations = 0;
    return report;
  }
  report.psd_eigenvalues_raised = raised;
  report.converged = report.outcome == EsikfOutcome::kConverged;
  report.updated = true;
  x = x_check;
  x.t_ns = x_prior.t_ns;
  P = P_post;
  return report;
}

}  // namespace omnilivo
