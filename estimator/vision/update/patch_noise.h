#pragma once
// The noise of one patch's photometric rows (vio_update.h). Eq. (19-20) give each row the
// variance var; the rows of one patch also share errors that are not pixel noise: the reference
// pose (its own estimation error), the map point's plane, interpolation and rendering make the
// whole patch appear shifted by a few tenths of a pixel, the same shift for all of its samples.
// Modelled as a random shift s ~ N(0, sigma_s^2 I_2) (level-0 pixels) of the current patch:
//   R = var I_n + G Σ_s G^T,   G = d r / d s (PhotometricRows::J_shift, n x 2),
// so a patch tells at most where it is to within sigma_s, however many samples it has. The
// normal equations use R^-1 by Woodbury, with S = Σ_s^-1 + G^T G / var (2 x 2):
//   R^-1 = I / var - (G / var) S^-1 (G / var)^T.
// sigma_s = 0 gives back R = var I (the paper's rows, independent).
// A patch's brightness can also differ from the exposure model by a factor of its own (shading
// that changes with the view or with lights that do not dim alike, sky at the patch's edge): a
// relative gain error e ~ N(0, sigma_g^2) of the current patch, d r / d e = tau_cur I'_cur, one
// more column of G (the general form below), so that a patch tells tau to within ~sigma_g.

#include <Eigen/Core>

namespace omnilivo {

/// The per-patch sums of the normal equations: HtWH = H^T R^-1 H, HtWr = H^T R^-1 r,
/// chi2 = r^T R^-1 r. Fails (false, nothing written) on a non-finite input or a var <= 0.
/// H is n x m, r and the rows of G n long; HtWH (m x m) and HtWr (m) are overwritten.
bool patchNormalEquations(const Eigen::Ref<const Eigen::MatrixXd>& H,
                          const Eigen::Ref<const Eigen::VectorXd>& r,
                          const Eigen::Ref<const Eigen::MatrixX2d>& G, double var,
                          double sigma_shift_px, Eigen::MatrixXd* HtWH, Eigen::VectorXd* HtWr,
                          double* chi2);

/// The general form: R = var I + G diag(sigmas^2) G^T with G n x k and sigmas k (>= 0; a column
/// with sigma 0 adds nothing). The shift form above is G = J_shift, sigmas = (s, s).
bool patchNormalEquations(const Eigen::Ref<const Eigen::MatrixXd>& H,
                          const Eigen::Ref<const Eigen::VectorXd>& r,
                          const Eigen::Ref<const Eigen::MatrixXd>& G, double var,
                          const Eigen::Ref<const Eigen::VectorXd>& sigmas, Eigen::MatrixXd* HtWH,
                          Eigen::VectorXd* HtWr, double* chi2);

/// The same sums from the Gram matrix M = [H G r]^T [H G r] ((m + k + 1) square: H's m columns,
/// then G's k, then r): all the rows enter only through M (patch_gram.h forms it from
/// a patch's few sample features). sigmas has k entries, at most 4 with sigma > 0, and
/// m + k + 1 <= 16 in the dense forms above (fixed scratch, no allocation). Fails as above (also
/// on a wrong size or beyond those limits).
bool patchNormalEquationsFromGram(const Eigen::Ref<const Eigen::MatrixXd>& M, int m,
                                  const Eigen::Ref<const Eigen::VectorXd>& sigmas, double var,
                                  Eigen::MatrixXd* HtWH, Eigen::VectorXd* HtWr, double* chi2);

}  // namespace omnilivo
