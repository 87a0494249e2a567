#include "estimator/lidar/map_error.h"

#include <algorithm>
#include <array>
#include <functional>
#include <unordered_map>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/StdVector>

namespace omnilivo {

std::array<int, 6> poseIndices(const StateLayout& layout) {
  const int r = layout.rot().offset;
  const int p = layout.pos().offset;
  return {r, r + 1, r + 2, p, p + 1, p + 2};
}

Matrix6d mapPoseCovariance(const std::vector<PointToPlaneTerm>& terms,
                           const std::vector<double>& weights, const Eigen::Matrix3d& R_w_b,
                           const Eigen::Vector3d& p_w_b, bool with_plane_fit) {
  Matrix6d sigma = Matrix6d::Zero();
  if (terms.empty() || weights.size() != terms.size()) return sigma;
  // (a) The anchors: one shared displacement of the map, averaged over the matched points.
  Matrix6d anchor = Matrix6d::Zero();
  for (const PointToPlaneTerm& t : terms) {
    if (t.cov_anchor_w != nullptr) anchor += *t.cov_anchor_w;
  }
  anchor /= static_cast<double>(terms.size());
  sigma = anchorPoseCovariance(R_w_b, p_w_b, anchor);
  if (!with_plane_fit) return sigma;
  // (b) The plane fits: one G_j per plane, planes numbered in order of first appearance (sums
  // run in term order, so the result does not depend on where the planes live in memory).
  std::unordered_map<const Plane*, int> group_of;
  std::vector<const Plane*> group_plane;
  std::vector<Matrix6d, Eigen::aligned_allocator<Matrix6d>> G;
  Matrix6d A = Matrix6d::Zero();
  Eigen::Matrix<double, 6, 1> h;
  Eigen::Matrix<double, 1, 6> J_nq;
  for (size_t i = 0; i < terms.size(); ++i) {
    const PointToPlaneTerm& t = terms[i];
    const double w = weights[i];
    h << t.J_r_rot.transpose(), t.J_r_pos.transpose();
    if (!(w > 0.0) || !h.allFinite()) continue;
    A.noalias() += (w * h) * h.transpose();
    if (t.plane == nullptr) continue;
    const auto [it, added] = group_of.emplace(t.plane, static_cast<int>(G.size()));
    if (added) {
      G.push_back(Matrix6d::Zero());
      group_plane.push_back(t.plane);
    }
    J_nq << (t.p_w - t.plane->q_w).transpose(), -t.plane->n_w.transpose();
    G[static_cast<size_t>(it->second)].noalias() += (w * h) * J_nq;
  }
  Matrix6d B = Matrix6d::Zero();
  for (size_t j = 0; j < G.size(); ++j) {
    B.noalias() += G[j] * group_plane[j]->cov_nq * G[j].transpose();
  }
  // A^+ through its eigen-decomposition (directions without information get none).
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(0.5 * (A + A.transpose()));
  if (es.info() != Eigen::Success) return sigma;
  const double floor = 1e-12 * std::max(1e-300, es.eigenvalues().maxCoeff());
  Eigen::Matrix<double, 6, 1> inv = Eigen::Matrix<double, 6, 1>::Zero();
  for (int i = 0; i < 6; ++i) {
    if (es.eigenvalues()(i) > floor) inv(i) = 1.0 / es.eigenvalues()(i);
  }
  const Matrix6d A_pinv = es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
  const Matrix6d fit = A_pinv * B * A_pinv;
  sigma += 0.5 * (fit + fit.transpose());
  return sigma;
}

Matrix6d clampToPrior(const Matrix6d& sigma_m, const Eigen::MatrixXd& P, const StateLayout& layout,
                      double max_fraction) {
  const Matrix6d zero = Matrix6d::Zero();
  if (!sigma_m.allFinite() || P.rows() != layout.dim() || P.cols() != layout.dim()) return zero;
  const std::array<int, 6> idx = poseIndices(layout);
  // S^-1 = the pose block of P^-1 (the Schur complement of the pose block, inverted).
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(layout.dim(), 6);
  for (int i = 0; i < 6; ++i) E(idx[i], i) = 1.0;
  const Eigen::LLT<Eigen::MatrixXd> llt_P(P);
  if (llt_P.info() != Eigen::Success) return zero;
  const Matrix6d S_inv = E.transpose() * llt_P.solve(E);
  const Eigen::LLT<Matrix6d> llt_S_inv(0.5 * (S_inv + S_inv.transpose()));
  if (llt_S_inv.info() != Eigen::Success) return zero;
  // S = (S^-1)^-1 = L L^T.
  const Matrix6d S = llt_S_inv.solve(Matrix6d::Identity());
  const Eigen::LLT<Matrix6d> llt_S(0.5 * (S + S.transpose()));
  if (llt_S.info() != Eigen::Success) return zero;
  const Matrix6d L = llt_S.matrixL();
  const Matrix6d L_inv = L.triangularView<Eigen::Lower>().solve(Matrix6d::Identity());
  const Matrix6d M = L_inv * sigma_m * L_inv.transpose();
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(0.5 * (M + M.transpose()));
  if (es.info() != Eigen::Success) return zero;
  const Eigen::Matrix<double, 6, 1> lambda = es.eigenvalues().cwiseMax(0.0).cwiseMin(max_fraction);
  const Matrix6d clamped =
      L * es.eigenvectors() * lambda.asDiagonal() * es.eigenvectors().transpose() * L.transpose();
  return 0.5 * (clamped + clamped.transpose());
}

void addPoseCovariance(const Matrix6d& sigma, double sign, const StateLayout& layout,
                       Eigen::MatrixXd* P) {
  const std::array<int, 6> idx = poseIndices(layout);
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) (*P)(idx[i], idx[j]) += sign * sigma(i, j);
  }
}

}  // namespace omnilivo
