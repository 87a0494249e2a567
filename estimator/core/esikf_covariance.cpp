#include "estimator/core/esikf_covariance.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace omnilivo {

void symmetrize(Eigen::MatrixXd& P) {
  const Eigen::MatrixXd S = 0.5 * (P + P.transpose());
  P = S;
}

int symmetrizeAndClampPsd(Eigen::MatrixXd& P, double floor_rel) {
  if (!P.allFinite()) return -1;
  symmetrize(P);
  if (P.rows() == 0) return 0;
  // The common case, P well inside the cone, without the eigen-decomposition: lambda_max <=
  // trace, so if P - s I has a Cholesky factor with s = floor_rel trace plus a rounding margin
  // (Cholesky is backward stable to ~n eps |P|), then lambda_min > floor and nothing is raised.
  const double trace = P.trace();
  if (trace > 0.0 && std::isfinite(trace)) {
    const double n_eps = static_cast<double>(P.rows()) * std::numeric_limits<double>::epsilon();
    Eigen::MatrixXd shifted = P;
    shifted.diagonal().array() -= (std::max(0.0, floor_rel) + 8.0 * n_eps) * trace;
    if (Eigen::LLT<Eigen::MatrixXd>(shifted).info() == Eigen::Success) return 0;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(P);
  if (eig.info() != Eigen::Success) return -1;
  const Eigen::VectorXd& lambda = eig.eigenvalues();  // ascending
  const double scale = std::max(lambda.maxCoeff(), std::numeric_limits<double>::min());
  const double floor = std::max(0.0, floor_rel) * scale;
  if (lambda.minCoeff() >= floor) return 0;
  int raised = 0;
  Eigen::VectorXd clamped = lambda;
  for (Eigen::Index i = 0; i < clamped.size(); ++i) {
    if (clamped(i) < floor) {
      clamped(i) = floor;
      ++raised;
    }
  }
  const Eigen::MatrixXd& V = eig.eigenvectors();
  P = V * clamped.asDiagonal() * V.transpose();
  symmetrize(P);
  return raised;
}

}  // namespace omnilivo
