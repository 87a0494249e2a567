#include "estimator/lidar/update/map_epochs.h"

#include <array>
#include <limits>

#include <Eigen/Cholesky>

#include "estimator/lidar/map/point_covariance.h"

namespace omnilivo {
namespace {

Matrix6d symmetricPart(const Matrix6d& M) { return 0.5 * (M + M.transpose()); }

/// E^T M: the [dθ; dp] rows of M.
Eigen::MatrixXd poseRows(const Eigen::MatrixXd& M, const StateLayout& layout) {
  const std::array<int, 6> idx = poseIndices(layout);
  Eigen::MatrixXd out(6, M.cols());
  for (int i = 0; i < 6; ++i) out.row(i) = M.row(idx[i]);
  return out;
}

}  // namespace

int MapEpochs::slotOf(int id) const {
  for (size_t k = 0; k < ids_.size(); ++k) {
    if (ids_[k] == id) return static_cast<int>(k);
  }
  return -1;
}

int MapEpochs::addEpoch(const NavState& x, const Eigen::MatrixXd& P, const StateLayout& layout,
                        int64_t t_ns) {
  const int n = layout.dim();
  if (C_.rows() != n) clear();  // a new layout: nothing tracked belongs to it
  if (C_.rows() != n) C_.resize(n, 0);
  const Matrix6d J = worldAnchorJacobian(x.R_w_b, x.p_w);
  const Eigen::MatrixXd PE = poseRows(P, layout).transpose();  // P E (P symmetric)
  const Matrix6d P_pp = poseRows(PE, layout);
  const Eigen::MatrixXd cov_new_old = J * poseRows(C_, layout);  // J E^T Cov(δx, a_f)
  const Eigen::Index k6 = C_.cols();
  C_.conservativeResize(n, k6 + 6);
  C_.rightCols(6) = PE * J.transpose();
  S_.conservativeResize(k6 + 6, k6 + 6);
  S_.block(k6, 0, 6, k6) = cov_new_old;
  S_.block(0, k6, k6, 6) = cov_new_old.transpose();
  S_.block<6, 6>(k6, k6) = symmetricPart(J * P_pp * J.transpose());
  ids_.push_back(next_id_);
  current_ = next_id_;
  current_start_ns_ = t_ns;
  return next_id_++;
}

void MapEpochs::keepSlots(const std::vector<int>& slots) {
  const Eigen::Index k6 = 6 * static_cast<Eigen::Index>(slots.size());
  Eigen::MatrixXd C(C_.rows(), k6);
  Eigen::MatrixXd S(k6, k6);
  std::vector<int> ids;
  for (size_t a = 0; a < slots.size(); ++a) {
    const Eigen::Index ia = 6 * static_cast<Eigen::Index>(a);
    const Eigen::Index sa = 6 * static_cast<Eigen::Index>(slots[a]);
    C.middleCols(ia, 6) = C_.middleCols(sa, 6);
    for (size_t b = 0; b < slots.size(); ++b) {
      S.block<6, 6>(ia, 6 * static_cast<Eigen::Index>(b)) =
          S_.block<6, 6>(sa, 6 * static_cast<Eigen::Index>(slots[b]));
    }
    ids.push_back(ids_[static_cast<size_t>(slots[a])]);
  }
  C_ = std::move(C);
  S_ = std::move(S);
  ids_ = std::move(ids);
}

void MapEpochs::retain(const std::map<int, int>& voxels_per_epoch) {
  std::vector<int> slots;
  for (size_t k = 0; k < ids_.size(); ++k) {
    const auto it = voxels_per_epoch.find(ids_[k]);
    if (it != voxels_per_epoch.end() && it->second > 0) slots.push_back(static_cast<int>(k));
  }
  if (slots.size() != ids_.size()) keepSlots(slots);
}

std::pair<int, int> MapEpochs::mergeCandidate(int max_epochs) const {
  if (numEpochs() <= max_epochs || numEpochs() < 2) return {-1, -1};
  // The neighbours in time whose anchors differ least: min trace Cov(a_k - a_k+1).
  double best = std::numeric_limits<double>::infinity();
  int best_k = 0;
  for (int k = 0; k + 1 < numEpochs(); ++k) {
    const Eigen::Index a = 6 * k, b = 6 * (k + 1);
    const double d = S_.block<6, 6>(a, a).trace() + S_.block<6, 6>(b, b).trace() -
                     2.0 * S_.block<6, 6>(a, b).trace();
    if (d < best) {
      best = d;
      best_k = k;
    }
  }
  const int earlier = ids_[static_cast<size_t>(best_k)];
  const int later = ids_[static_cast<size_t>(best_k + 1)];
  // The open epoch keeps its id: new voxels keep joining it.
  if (later == current_) return {earlier, later};
  return {later, earlier};
}

void MapEpochs::merge(int from, int into) {
  const int s_from = slotOf(from);
  if (s_from < 0 || slotOf(into) < 0 || from == into) return;
  std::vector<int> slots;
  for (int k = 0; k < numEpochs(); ++k) {
    if (k != s_from) slots.push_back(k);
  }
  keepSlots(slots);
}

void MapEpochs::clear() {
  ids_.clear();
  current_ = -1;
  current_start_ns_ = 0;
  C_.resize(C_.rows(), 0);
  S_.resize(0, 0);
}

EpochRelativeUpdate MapEpochs::enter(const MapErrorModel& model, const StateLayout& layout,
                                     const NavState& x, Eigen::MatrixXd* P) const {
  EpochRelativeUpdate u;
  const int n = layout.dim();
  if (C_.rows() != n || P->rows() != n || P->cols() != n) return u;
  u.relative.P_prior = *P;
  Eigen::MatrixXd C_xm = Eigen::MatrixXd::Zero(n, 6);       // Cov(δx, m)
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(6, S_.cols());  // Cov(m, a)
  std::vector<std::pair<int, const Matrix6d*>> seen;        // (slot, M_e)
  for (const EpochMixing& mix : model.mixing) {
    const int s = slotOf(mix.epoch);
    if (s < 0 || !mix.M.allFinite()) continue;
    C_xm.noalias() += C_.middleCols(6 * s, 6) * mix.M.transpose();
    N.noalias() += mix.M * S_.middleRows(6 * s, 6);
    seen.emplace_back(s, &mix.M);
  }
  if (seen.empty()) return u;
  // Σ_m = Σ_{e,f} M_e Cov(a_e, a_f) M_f^T + Σ_fit (f independent of δx and a).
  const Matrix6d sigma_fit = model.sigma_fit.allFinite() ? model.sigma_fit : Matrix6d::Zero();
  Matrix6d sigma_m = sigma_fit;
  for (const auto& [s, M] : seen) sigma_m.noalias() += N.middleCols(6 * s, 6) * M->transpose();
  sigma_m = symmetricPart(sigma_m);
  const Eigen::MatrixXd P_rel = mapRelativePrior(*P, C_xm, sigma_m, layout);
  if (!P_rel.allFinite() || Eigen::LLT<Eigen::MatrixXd>(P_rel).info() != Eigen::Success) return u;
  u.active = true;
  u.relative.hold_out = false;
  u.relative.sigma_m = sigma_m;
  u.relative.x_prior = x;
  u.relative.P_rel = P_rel;
  u.relative.C = C_xm;
  // Cov(y, a) = Cov(δx, a) - E Cov(m, a).
  u.cov_y_a = C_;
  const std::array<int, 6> idx = poseIndices(layout);
  for (int i = 0; i < 6; ++i) u.cov_y_a.row(idx[i]) -= N.row(i);
  *P = P_rel;
  return u;
}

void MapEpochs::leave(const EpochRelativeUpdate& u, const StateLayout& layout, NavState* x,
                      Eigen::MatrixXd* P) {
  if (!u.active) {
    if (C_.cols() == 0 || u.relative.P_prior.rows() != P->rows()) return;
    const Eigen::MatrixXd reduction = u.relative.P_prior - *P;
    C_ -= reduction * u.relative.P_prior.ldlt().solve(C_);
    return;
  }
  applyMapErrorCorrelation(u.relative.x_prior, u.relative.P_prior, u.relative.P_rel, u.relative.C,
                           layout, x, P, &u.cov_y_a, &C_);
}

}  // namespace omnilivo
