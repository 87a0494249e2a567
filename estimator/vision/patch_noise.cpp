#include "estimator/vision/patch_noise.h"

#include <cmath>

#include <Eigen/LU>

namespace omnilivo {

bool patchNormalEquations(const Eigen::Ref<const Eigen::MatrixXd>& H,
                          const Eigen::Ref<const Eigen::VectorXd>& r,
                          const Eigen::Ref<const Eigen::MatrixXd>& G, double var,
                          const Eigen::Ref<const Eigen::VectorXd>& sigmas, Eigen::MatrixXd* HtWH,
                          Eigen::VectorXd* HtWr, double* chi2) {
  if (!(var > 0.0) || !std::isfinite(var) || H.rows() != r.size() || G.rows() != r.size() ||
      G.cols() != sigmas.size() || !H.allFinite() || !r.allFinite() || !G.allFinite() ||
      !sigmas.allFinite() || (sigmas.size() > 0 && !(sigmas.minCoeff() >= 0.0))) {
    return false;
  }
  const double w = 1.0 / var;
  // Column dot products, one triangle: at these sizes (tens of rows, <= ~10 columns) the
  // blocked GEMM path's packing costs more than the products.
  const int m = static_cast<int>(H.cols());
  HtWH->resize(m, m);
  HtWr->resize(m);
  for (int a = 0; a < m; ++a) {
    for (int b = a; b < m; ++b) (*HtWH)(a, b) = (*HtWH)(b, a) = w * H.col(a).dot(H.col(b));
    (*HtWr)(a) = w * H.col(a).dot(r);
  }
  *chi2 = w * r.squaredNorm();
  // The columns with a noise of their own.
  int k = 0;
  for (int i = 0; i < sigmas.size(); ++i) k += sigmas(i) > 0.0 ? 1 : 0;
  if (k == 0) return true;
  Eigen::MatrixXd Gk(G.rows(), k);
  Eigen::VectorXd inv_var(k);
  for (int i = 0, c = 0; i < sigmas.size(); ++i) {
    if (!(sigmas(i) > 0.0)) continue;
    Gk.col(c) = G.col(i);
    inv_var(c++) = 1.0 / (sigmas(i) * sigmas(i));
  }
  // Woodbury: R^-1 = w I - w^2 G S^-1 G^T, S = Σ^-1 + w G^T G.
  Eigen::MatrixXd S = w * (Gk.transpose() * Gk);
  S.diagonal() += inv_var;
  const Eigen::MatrixXd S_inv = S.inverse();
  const Eigen::MatrixXd HtG = w * (H.transpose() * Gk);  // m x k
  const Eigen::VectorXd Gtr = w * (Gk.transpose() * r);
  *HtWH -= HtG * S_inv * HtG.transpose();
  *HtWr -= HtG * (S_inv * Gtr);
  *chi2 -= Gtr.dot(S_inv * Gtr);
  return HtWH->allFinite() && HtWr->allFinite() && std::isfinite(*chi2);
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
