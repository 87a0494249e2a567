#include "estimator/vision/update/patch_noise.h"

#include <cmath>

#include <Eigen/LU>

namespace omnilivo {

namespace {

// Small fixed-capacity scratch (no heap allocation): k <= kMaxShared shared-error columns.
constexpr int kMaxShared = 4;
constexpr int kMaxGram = 16;
using SharedMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxShared, kMaxShared>;
using SharedVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxShared, 1>;
using CrossMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxGram, kMaxShared>;
using GramMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxGram, kMaxGram>;

}  // namespace

bool patchNormalEquationsFromGram(const Eigen::Ref<const Eigen::MatrixXd>& M, int m,
                                  const Eigen::Ref<const Eigen::VectorXd>& sigmas, double var,
                                  Eigen::MatrixXd* HtWH, Eigen::VectorXd* HtWr, double* chi2) {
  const int k_all = static_cast<int>(sigmas.size());
  const int dim = m + k_all + 1;
  if (!(var > 0.0) || !std::isfinite(var) || m < 0 || M.rows() != dim || M.cols() != dim ||
      !M.allFinite() || !sigmas.allFinite() || (k_all > 0 && !(sigmas.minCoeff() >= 0.0))) {
    return false;
  }
  const double w = 1.0 / var;
  const int ir = m + k_all;  // r's index in M
  *HtWH = w * M.topLeftCorner(m, m);
  *HtWr = w * M.block(0, ir, m, 1);
  *chi2 = w * M(ir, ir);
  // The shared-error columns with a noise of their own.
  int idx[kMaxShared];
  int k = 0;
  for (int i = 0; i < k_all; ++i) {
    if (!(sigmas(i) > 0.0)) continue;
    if (k == kMaxShared) return false;
    idx[k++] = m + i;
  }
  if (k == 0) return true;
  // Woodbury: R^-1 = w I - w^2 G S^-1 G^T, S = Σ^-1 + w G^T G.
  SharedMatrix S(k, k);
  CrossMatrix HtG(m, k);  // w H^T G
  SharedVector Gtr(k);    // w G^T r
  for (int a = 0; a < k; ++a) {
    for (int b = 0; b < k; ++b) S(a, b) = w * M(idx[a], idx[b]);
    const double sigma = sigmas(idx[a] - m);
    S(a, a) += 1.0 / (sigma * sigma);
    for (int i = 0; i < m; ++i) HtG(i, a) = w * M(i, idx[a]);
    Gtr(a) = w * M(idx[a], ir);
  }
  const SharedMatrix S_inv = S.inverse();
  const CrossMatrix HtG_S_inv = HtG * S_inv;
  *HtWH -= HtG_S_inv * HtG.transpose();
  *HtWr -= HtG_S_inv * Gtr;
  *chi2 -= Gtr.dot(S_inv * Gtr);
  return HtWH->allFinite() && HtWr->allFinite() && std::isfinite(*chi2);
}

bool patchNormalEquations(const Eigen::Ref<const Eigen::MatrixXd>& H,
                          const Eigen::Ref<const Eigen::VectorXd>& r,
                          const Eigen::Ref<const Eigen::MatrixXd>& G, double var,
                          const Eigen::Ref<const Eigen::VectorXd>& sigmas, Eigen::MatrixXd* HtWH,
                          Eigen::VectorXd* HtWr, double* chi2) {
  const int m = static_cast<int>(H.cols()), k = static_cast<int>(G.cols());
  if (H.rows() != r.size() || G.rows() != r.size() || G.cols() != sigmas.size() ||
      m + k + 1 > kMaxGram || !H.allFinite() || !r.allFinite() || !G.allFinite()) {
    return false;
  }
  // M = [H G r]^T [H G r] by column dot products, one triangle: at these sizes (tens of rows,
  // <= ~10 columns) the blocked GEMM path's packing costs more than the products.
  const auto column = [&](int c) -> Eigen::Ref<const Eigen::VectorXd> {
    if (c < m) return H.col(c);
    if (c < m + k) return G.col(c - m);
    return r;
  };
  const int dim = m + k + 1;
  GramMatrix M(dim, dim);
  for (int a = 0; a < dim; ++a) {
    const Eigen::Ref<const Eigen::VectorXd> ca = column(a);
    for (int b = a; b < dim; ++b) M(a, b) = M(b, a) = ca.dot(column(b));
  }
  return patchNormalEquationsFromGram(M, m, sigmas, var, HtWH, HtWr, chi2);
}

bool patchNormalEquations(const Eigen::Ref<const Eigen::MatrixXd>& H,
                          const Eigen::Ref<const Eigen::VectorXd>& r,
                          const Eigen::Ref<const Eigen::MatrixX2d>& G, double var,
                          double sigma_shift_px, Eigen::MatrixXd* HtWH, Eigen::VectorXd* HtWr,
                          double* chi2) {
  if (!(sigma_shift_px >= 0.0) || !std::isfinite(sigma_shift_px)) return false;
  // G maps into the general form's Ref without a copy; sigma 0 drops both columns there.
  return patchNormalEquations(H, r, G, var, Eigen::Vector2d::Constant(sigma_shift_px), HtWH, HtWr,
                              chi2);
}

}  // namespace omnilivo
