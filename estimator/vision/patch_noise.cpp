#include "estimator/vision/patch_noise.h"

#include <cmath>

#include <Eigen/LU>

namespace omnilivo {

bool patchNormalEquations(const Eigen::Ref<const Eigen::MatrixXd>& H,
                          const Eigen::Ref<const Eigen::VectorXd>& r,
                          const Eigen::Ref<const Eigen::MatrixX2d>& G, double var,
                          double sigma_shift_px, Eigen::MatrixXd* HtWH, Eigen::VectorXd* HtWr,
                          double* chi2) {
  if (!(var > 0.0) || !std::isfinite(var) || !(sigma_shift_px >= 0.0) ||
      !std::isfinite(sigma_shift_px) || H.rows() != r.size() || G.rows() != r.size() ||
      !H.allFinite() || !r.allFinite() || !G.allFinite()) {
    return false;
  }
  const double w = 1.0 / var;
  *HtWH = w * (H.transpose() * H);
  *HtWr = w * (H.transpose() * r);
  *chi2 = w * r.squaredNorm();
  if (sigma_shift_px == 0.0) return true;
  // Woodbury: R^-1 = w I - w^2 G S^-1 G^T, S = Σ_s^-1 + w G^T G.
  Eigen::Matrix2d S = w * (G.transpose() * G);
  S.diagonal().array() += 1.0 / (sigma_shift_px * sigma_shift_px);
  const Eigen::Matrix2d S_inv = S.inverse();
  const Eigen::MatrixX2d HtG = w * (H.transpose() * G);  // m x 2
  const Eigen::Vector2d Gtr = w * (G.transpose() * r);
  *HtWH -= HtG * S_inv * HtG.transpose();
  *HtWr -= HtG * (S_inv * Gtr);
  *chi2 -= Gtr.dot(S_inv * Gtr);
  return HtWH->allFinite() && HtWr->allFinite() && std::isfinite(*chi2);
}

}  // namespace omnilivo
