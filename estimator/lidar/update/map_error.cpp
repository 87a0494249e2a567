#include "estimator/lidar/update/map_error.h"

#include <algorithm>
#include <array>
#include <functional>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/StdVector>

#include "estimator/core/flat_hash_map.h"
#include "estimator/lidar/map/point_covariance.h"

namespace omnilivo {

std::array<int, 6> poseIndices(const StateLayout& layout) {
  const int r = layout.rot().offset;
  const int p = layout.pos().offset;
  return {r, r + 1, r + 2, p, p + 1, p + 2};
}

namespace {

/// A = Σ_i w_i h_i h_i^T and, with `with_plane_fit`, B = Σ_planes G_j Σ_nq,j G_j^T (map_error.h);
/// per epoch A_e (epochs in order of first appearance).
struct NormalParts {
  Matrix6d A = Matrix6d::Zero();
  Matrix6d B = Matrix6d::Zero();
  std::vector<int> epochs;
  std::vector<Matrix6d, Eigen::aligned_allocator<Matrix6d>> A_e;
};

NormalParts normalParts(const std::vector<PointToPlaneTerm>& terms,
                        const std::vector<double>& weights, bool with_plane_fit, bool per_epoch) {
  NormalParts out;
  // Groups numbered in order of first appearance in the terms (so the result does not depend on
  // where planes and voxels live in memory): the plane fits, one G_j per plane; the voxels, one
  // A_v = Σ_{i in v} w_i h_i h_i^T each, split over the voxel's epochs after the loop.
  FlatHashMap<const Plane*, int> group_of;
  std::vector<const Plane*> group_plane;
  FlatHashMap<const std::vector<AnchorShare>*, int> voxel_of;
  std::vector<const std::vector<AnchorShare>*> voxel_shares;
  group_of.reserve(terms.size());
  if (per_epoch) voxel_of.reserve(terms.size());
  // The groups first, so that each array below is allocated once: each usable term's plane and
  // voxel group (-1: none; a term without weight or with a non-finite Jacobian is skipped).
  std::vector<char> usable(terms.size(), 0);
  std::vector<int> plane_group(terms.size(), -1), voxel_group(terms.size(), -1);
  for (size_t i = 0; i < terms.size(); ++i) {
    const PointToPlaneTerm& t = terms[i];
    if (!(weights[i] > 0.0) || !t.J_r_rot.allFinite() || !t.J_r_pos.allFinite()) continue;
    usable[i] = 1;
    if (with_plane_fit && t.plane != nullptr) {
      const auto [group, added] = group_of.emplace(t.plane, static_cast<int>(group_plane.size()));
      if (added) group_plane.push_back(t.plane);
      plane_group[i] = *group;
    }
    if (per_epoch && t.anchor_shares != nullptr) {
      const auto [group, added] =
          voxel_of.emplace(t.anchor_shares, static_cast<int>(voxel_shares.size()));
      if (added) voxel_shares.push_back(t.anchor_shares);
      voxel_group[i] = *group;
    }
  }
  // Per plane j, G_j = Σ_i w_i h_i J_nq,i with J_nq,i = [(p_i - q_j)^T, -n_j^T]
  //   = [Σ_i w_i h_i (p_i - q_j)^T, -(Σ_i w_i h_i) n_j^T] = K_j L_j,
  //   K_j = Σ_i w_i h_i z_i^T (6 x 4), z_i = [p_i - q_j; 1], L_j = [I, 0; 0, -n_j^T] (4 x 6),
  // so G_j Σ_nq,j G_j^T = K_j M_j K_j^T with the 4 x 4 M_j = L_j Σ_nq,j L_j^T (half the work of
  // the 6 x 6 products). Most planes hold one matched point (a voxel's plane sees one or two
  // points of a scan): then K_j = w h z^T and the term is (z^T M_j z) (w h)(w h)^T. Each term's
  // w h h^T goes to its voxel's A_v only (or to the rest); A = Σ_v A_v + rest, one outer product
  // per term.
  using Matrix64 = Eigen::Matrix<double, 6, 4>;
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  std::vector<Matrix64, Eigen::aligned_allocator<Matrix64>> K(group_plane.size(), Matrix64::Zero());
  std::vector<int> first_term(group_plane.size(), -1), group_terms(group_plane.size(), 0);
  std::vector<Matrix6d, Eigen::aligned_allocator<Matrix6d>> A_v(voxel_shares.size(),
                                                                Matrix6d::Zero());
  Matrix6d A_rest = Matrix6d::Zero();
  Vector6 h;
  for (size_t i = 0; i < terms.size(); ++i) {
    if (!usable[i]) continue;
    const PointToPlaneTerm& t = terms[i];
    h << t.J_r_rot.transpose(), t.J_r_pos.transpose();
    const Vector6 wh = weights[i] * h;
    Matrix6d& A_of = voxel_group[i] >= 0 ? A_v[static_cast<size_t>(voxel_group[i])] : A_rest;
    A_of.noalias() += wh * h.transpose();
    if (plane_group[i] < 0) continue;
    const size_t j = static_cast<size_t>(plane_group[i]);
    if (group_terms[j]++ == 0) first_term[j] = static_cast<int>(i);
    K[j].leftCols<3>().noalias() += wh * (t.p_w - t.plane->q_w).transpose();
    K[j].col(3) += wh;
  }
  out.A = A_rest;
  for (const Matrix6d& A : A_v) out.A += A;
  // The voxel moves with Σ_k (points_k / total) a_k: each share takes its part of A_v.
  FlatHashMap<int, int> slot_of;
  for (size_t v = 0; v < voxel_shares.size(); ++v) {
    const std::vector<AnchorShare>& shares = *voxel_shares[v];
    double total = 0.0;
    for (const AnchorShare& share : shares) total += std::max(0, share.points);
    for (const AnchorShare& share : shares) {
      if (share.epoch < 0 || share.points <= 0) continue;
      const auto [slot, added] = slot_of.emplace(share.epoch, static_cast<int>(out.epochs.size()));
      if (added) {
        out.epochs.push_back(share.epoch);
        out.A_e.push_back(Matrix6d::Zero());
      }
      out.A_e[static_cast<size_t>(*slot)] += (share.points / total) * A_v[v];
    }
  }
  Eigen::Matrix4d M;
  Matrix64 KM;
  for (size_t j = 0; j < group_plane.size(); ++j) {
    const Plane& plane = *group_plane[j];
    const Eigen::Vector3d& n = plane.n_w;
    M.topLeftCorner<3, 3>() = plane.cov_nq.topLeftCorner<3, 3>();
    M.topRightCorner<3, 1>().noalias() = -plane.cov_nq.topRightCorner<3, 3>() * n;
    M.bottomLeftCorner<1, 3>() = M.topRightCorner<3, 1>().transpose();
    M(3, 3) = n.dot(plane.cov_nq.bottomRightCorner<3, 3>() * n);
    if (group_terms[j] == 1) {
      const PointToPlaneTerm& t = terms[static_cast<size_t>(first_term[j])];
      Eigen::Vector4d z;
      z << t.p_w - plane.q_w, 1.0;
      const Vector6 wh = K[j].col(3);
      const Vector6 cwh = z.dot(M * z) * wh;  // formed first (see lidar_update.cpp's accumulate)
      out.B.noalias() += cwh * wh.transpose();
      continue;
    }
    KM.noalias() = K[j] * M;
    out.B.noalias() += KM * K[j].transpose();
  }
  return out;
}

/// A^+ through its eigen-decomposition (directions without information get none); false when
/// the decomposition fails.
bool pseudoInverse(const Matrix6d& A, Matrix6d* A_pinv) {
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(0.5 * (A + A.transpose()));
  if (es.info() != Eigen::Success) return false;
  const double floor = 1e-12 * std::max(1e-300, es.eigenvalues().maxCoeff());
  Eigen::Matrix<double, 6, 1> inv = Eigen::Matrix<double, 6, 1>::Zero();
  for (int i = 0; i < 6; ++i) {
    if (es.eigenvalues()(i) > floor) inv(i) = 1.0 / es.eigenvalues()(i);
  }
  *A_pinv = es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
  return true;
}

Matrix6d symmetric(const Matrix6d& M) { return 0.5 * (M + M.transpose()); }

}  // namespace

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
  // (b) The plane fits.
  const NormalParts parts = normalParts(terms, weights, true, false);
  Matrix6d A_pinv;
  if (!pseudoInverse(parts.A, &A_pinv)) return sigma;
  sigma += symmetric(A_pinv * parts.B * A_pinv);
  return sigma;
}

MapErrorModel mapErrorModel(const std::vector<PointToPlaneTerm>& terms,
                            const std::vector<double>& weights, const Eigen::Matrix3d& R_w_b,
                            const Eigen::Vector3d& p_w_b, bool with_plane_fit) {
  MapErrorModel model;
  if (terms.empty() || weights.size() != terms.size()) return model;
  const NormalParts parts = normalParts(terms, weights, with_plane_fit, true);
  Matrix6d A_pinv;
  if (!pseudoInverse(parts.A, &A_pinv)) return model;
  const Matrix6d G = anchorPoseJacobian(R_w_b, p_w_b);
  for (size_t e = 0; e < parts.epochs.size(); ++e) {
    model.mixing.push_back(EpochMixing{parts.epochs[e], A_pinv * parts.A_e[e] * G});
  }
  if (with_plane_fit) model.sigma_fit = symmetric(A_pinv * parts.B * A_pinv);
  return model;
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
