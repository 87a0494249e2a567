#include "validation/metrics/nees.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Cholesky>

#include "estimator/core/so3.h"
#include "validation/metrics/chi_square.h"

namespace omnilivo {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

Eigen::Matrix<double, 6, 1> poseError(const NavState& est, const Eigen::Matrix3d& R_w_b_gt,
                                      const Eigen::Vector3d& p_w_gt) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = so3::log(est.R_w_b.transpose() * R_w_b_gt);  // R_gt = R_est Exp(dθ)
  e.tail<3>() = p_w_gt - est.p_w;                            // p_gt = p_est + dp
  return e;
}

double normalizedSquaredError(const Eigen::VectorXd& e, const Eigen::MatrixXd& S) {
  if (S.rows() != e.size() || S.cols() != e.size() || !e.allFinite() || !S.allFinite()) {
    return kNaN;
  }
  const Eigen::MatrixXd S_sym = 0.5 * (S + S.transpose());
  const Eigen::LLT<Eigen::MatrixXd> llt(S_sym);
  if (llt.info() != Eigen::Success) return kNaN;
  const Eigen::VectorXd w = llt.matrixL().solve(e);
  return w.squaredNorm();
}

PoseNees computePoseNees(const NavState& est, const Eigen::MatrixXd& P, const StateLayout& layout,
                         const Eigen::Matrix3d& R_w_b_gt, const Eigen::Vector3d& p_w_gt) {
  PoseNees n;
  if (P.rows() != layout.dim() || P.cols() != layout.dim()) return n;
  const Eigen::Matrix<double, 6, 1> e = poseError(est, R_w_b_gt, p_w_gt);
  const StateBlock& rot = layout.rot();
  const StateBlock& pos = layout.pos();
  const Eigen::MatrixXd P_rr = P.block(rot.offset, rot.offset, rot.size, rot.size);
  const Eigen::MatrixXd P_pp = P.block(pos.offset, pos.offset, pos.size, pos.size);
  Eigen::MatrixXd P_pose(6, 6);
  P_pose.topLeftCorner(3, 3) = P_rr;
  P_pose.bottomRightCorner(3, 3) = P_pp;
  P_pose.topRightCorner(3, 3) = P.block(rot.offset, pos.offset, rot.size, pos.size);
  P_pose.bottomLeftCorner(3, 3) = P.block(pos.offset, rot.offset, pos.size, rot.size);
  n.orientation = normalizedSquaredError(e.head<3>(), P_rr);
  n.position = normalizedSquaredError(e.tail<3>(), P_pp);
  n.pose = normalizedSquaredError(e, P_pose);
  return n;
}

NeesBand averageNeesBand(int samples, int dof, double confidence) {
  NeesBand b{kNaN, kNaN};
  if (samples < 1 || dof < 1 || !(confidence > 0.0 && confidence < 1.0)) return b;
  const double k = static_cast<double>(samples) * dof;
  b.lo = chiSquareQuantile(0.5 * (1.0 - confidence), k) / samples;
  b.hi = chiSquareQuantile(0.5 * (1.0 + confidence), k) / samples;
  return b;
}

NeesSummary summarizeNees(const std::vector<std::vector<double>>& nees, int dof,
                          double confidence) {
  NeesSummary s;
  s.runs = static_cast<int>(nees.size());
  s.dof = dof;
  s.confidence = confidence;
  if (nees.empty()) return s;
  size_t common = nees.front().size();
  for (const auto& run : nees) common = std::min(common, run.size());
  for (size_t k = 0; k < common; ++k) {
    double sum = 0.0;
    bool finite = true;
    for (const auto& run : nees) {
      finite = finite && std::isfinite(run[k]);
      sum += run[k];
    }
    if (!finite) {
      ++s.steps_skipped;
      continue;
    }
    s.average_by_step.push_back(sum / s.runs);
  }
  s.steps = static_cast<int>(s.average_by_step.size());
  s.step_band = averageNeesBand(s.runs, dof, confidence);
  if (s.steps == 0) return s;
  s.mean = 0.0;
  int inside = 0;
  for (double a : s.average_by_step) {
    s.mean += a / s.steps;
    if (s.step_band.contains(a)) ++inside;
  }
  s.fraction_in_band = static_cast<double>(inside) / s.steps;
  std::vector<double> sorted = s.average_by_step;
  std::sort(sorted.begin(), sorted.end());
  const size_t m = sorted.size() / 2;
  s.median = sorted.size() % 2 == 1 ? sorted[m] : 0.5 * (sorted[m - 1] + sorted[m]);
  s.mean_band_independent = averageNeesBand(s.runs * s.steps, dof, confidence);
  return s;
}

std::string formatNeesSummary(const std::string& label, const NeesSummary& s) {
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "%s: ANEES over %d runs x %d steps (dof %d): mean %.3f, median %.3f; %.0f%% band "
                "per step [%.3f, %.3f], %.0f%% of steps inside; band of the mean if independent "
                "[%.3f, %.3f]",
                label.c_str(), s.runs, s.steps, s.dof, s.mean, s.median, 100.0 * s.confidence,
                s.step_band.lo, s.step_band.hi, 100.0 * s.fraction_in_band,
                s.mean_band_independent.lo, s.mean_band_independent.hi);
  return buf;
}

}  // namespace omnilivo
