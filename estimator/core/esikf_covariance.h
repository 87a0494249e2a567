#pragma once
// Keeping a covariance symmetric positive (semi-)definite after filter algebra.

#include <Eigen/Core>

namespace omnilivo {

/// P <- (P + P^T) / 2, then, if an eigenvalue lies below floor = floor_rel * max(lambda_max,
/// tiny), raises every such eigenvalue to the floor (P = V max(Lambda, floor) V^T, symmetrised
/// again). With floor_rel = 0 tiny negative eigenvalues become 0 (PSD); floor_rel > 0 keeps P
/// positive definite. Returns how many eigenvalues were raised (0: P only symmetrised). A
/// non-finite P is left as it is and -1 is returned.
int symmetrizeAndClampPsd(Eigen::MatrixXd& P, double floor_rel);

/// (P + P^T) / 2 in place (exactly symmetric afterwards).
void symmetrize(Eigen::MatrixXd& P);

}  // namespace omnilivo
