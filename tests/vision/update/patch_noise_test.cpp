// The per-patch shift noise of the VIO rows (estimator/vision/update/patch_noise.h): the Woodbury
// form equals the dense R^-1 = (var I + sigma_s^2 G G^T)^-1, sigma_s = 0 gives the independent
// rows, and a patch's information along its own shift directions never exceeds Σ_s^-1; the general
// form (a relative gain column beside the shift, each with its own sigma) equals its dense inverse.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "estimator/vision/update/patch_noise.h"

namespace omnilivo {
namespace {

struct Patch {
  Eigen::MatrixXd H;
  Eigen::VectorXd r;
  Eigen::MatrixX2d G;
  double var = 0.0, sigma = 0.0;
};

/// n rows (4..64), m columns (6..9), gradients of image-like size (tens of intensity / px).
Patch genPatch() {
  std::mt19937_64 rng(*rc::gen::arbitrary<uint64_t>());
  std::normal_distribution<double> g(0.0, 1.0);
  const int n = *rc::gen::inRange(4, 65), m = *rc::gen::inRange(6, 10);
  Patch p;
  p.H.resize(n, m);
  p.r.resize(n);
  p.G.resize(n, 2);
  for (int i = 0; i < p.H.size(); ++i) p.H.data()[i] = 50.0 * g(rng);
  for (int i = 0; i < n; ++i) p.r(i) = 10.0 * g(rng);
  for (int i = 0; i < p.G.size(); ++i) p.G.data()[i] = 30.0 * g(rng);
  p.var = *rc::gen::inRange(100, 1001);
  p.sigma = *rc::gen::element(0.0, 0.05, 0.3, 1.0, 3.0);
  return p;
}

RC_GTEST_PROP(PatchNoise, WoodburyEqualsTheDenseInverse, ()) {
  const Patch p = genPatch();
  Eigen::MatrixXd HtWH;
  Eigen::VectorXd HtWr;
  double chi2 = 0.0;
  RC_ASSERT(patchNormalEquations(p.H, p.r, p.G, p.var, p.sigma, &HtWH, &HtWr, &chi2));
  const int n = static_cast<int>(p.r.size());
  const Eigen::MatrixXd R =
      p.var * Eigen::MatrixXd::Identity(n, n) + p.sigma * p.sigma * p.G * p.G.transpose();
  const Eigen::LLT<Eigen::MatrixXd> llt(R);
  const Eigen::MatrixXd RiH = llt.solve(p.H);
  const Eigen::VectorXd Rir = llt.solve(p.r);
  const Eigen::MatrixXd dense_HtWH = p.H.transpose() * RiH;
  const double scale = dense_HtWH.norm();
  RC_ASSERT((HtWH - dense_HtWH).norm() <= 1e-9 * scale);
  RC_ASSERT((HtWr - p.H.transpose() * Rir).norm() <= 1e-9 * (p.H.transpose() * Rir).norm() + 1e-12);
  RC_ASSERT(std::abs(chi2 - p.r.dot(Rir)) <= 1e-9 * p.r.dot(Rir));
}

RC_GTEST_PROP(PatchNoise, ZeroShiftSigmaGivesIndependentRows, ()) {
  Patch p = genPatch();
  p.sigma = 0.0;
  Eigen::MatrixXd HtWH;
  Eigen::VectorXd HtWr;
  double chi2 = 0.0;
  RC_ASSERT(patchNormalEquations(p.H, p.r, p.G, p.var, p.sigma, &HtWH, &HtWr, &chi2));
  RC_ASSERT((HtWH - p.H.transpose() * p.H / p.var).norm() <= 1e-12 * HtWH.norm());
  RC_ASSERT(std::abs(chi2 - p.r.squaredNorm() / p.var) <= 1e-12 * chi2);
}

/// A Jacobian that only moves the patch (H = G A): the patch's information about A's two
/// directions is at most Σ_s^-1 = I / sigma_s^2 however many rows it has, and never more than
/// the independent rows' H^T H / var.
RC_GTEST_PROP(PatchNoise, ShiftInformationIsCappedBySigma, ()) {
  Patch p = genPatch();
  p.sigma = *rc::gen::element(0.1, 0.5, 2.0);
  const Eigen::Matrix2d A = Eigen::Matrix2d::Identity();
  const Eigen::MatrixXd H = p.G * A;
  Eigen::MatrixXd HtWH;
  Eigen::VectorXd HtWr;
  double chi2 = 0.0;
  RC_ASSERT(patchNormalEquations(H, p.r, p.G, p.var, p.sigma, &HtWH, &HtWr, &chi2));
  const Eigen::Matrix2d cap = Eigen::Matrix2d::Identity() / (p.sigma * p.sigma);
  const double max_excess =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(HtWH - cap).eigenvalues().maxCoeff();
  RC_ASSERT(max_excess <= 1e-9 * cap(0, 0));
  const Eigen::Matrix2d independent = H.transpose() * H / p.var;
  RC_ASSERT(
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(independent - HtWH).eigenvalues().minCoeff() >=
      -1e-9 * independent.norm());
}

// The general form (shift and gain columns, each with its own sigma, zeros dropped) equals the
// dense R^-1 = (var I + G diag(sigmas^2) G^T)^-1; all sigmas 0 gives the independent rows.
RC_GTEST_PROP(PatchNoise, GeneralFormEqualsTheDenseInverse, ()) {
  const Patch p = genPatch();
  const int n = static_cast<int>(p.r.size());
  const int k = *rc::gen::inRange(1, 4);
  std::mt19937_64 rng(*rc::gen::arbitrary<uint64_t>());
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd G(n, k);
  for (int i = 0; i < G.size(); ++i) G.data()[i] = 30.0 * g(rng);
  Eigen::VectorXd sigmas(k);
  for (int i = 0; i < k; ++i) sigmas(i) = *rc::gen::element(0.0, 0.02, 0.3, 2.0);
  Eigen::MatrixXd HtWH;
  Eigen::VectorXd HtWr;
  double chi2 = 0.0;
  RC_ASSERT(patchNormalEquations(p.H, p.r, G, p.var, sigmas, &HtWH, &HtWr, &chi2));
  const Eigen::MatrixXd R = p.var * Eigen::MatrixXd::Identity(n, n) +
                            G * sigmas.array().square().matrix().asDiagonal() * G.transpose();
  const Eigen::LLT<Eigen::MatrixXd> llt(R);
  const Eigen::MatrixXd dense_HtWH = p.H.transpose() * llt.solve(p.H);
  const Eigen::VectorXd dense_HtWr = p.H.transpose() * llt.solve(p.r);
  const double dense_chi2 = p.r.dot(llt.solve(p.r));
  RC_ASSERT((HtWH - dense_HtWH).norm() <= 1e-8 * dense_HtWH.norm());
  RC_ASSERT((HtWr - dense_HtWr).norm() <= 1e-8 * dense_HtWr.norm() + 1e-12);
  RC_ASSERT(std::abs(chi2 - dense_chi2) <= 1e-8 * dense_chi2);
  // Bad sigmas or a G of the wrong size: refused.
  Eigen::VectorXd negative = sigmas;
  negative(0) = -0.1;
  RC_ASSERT(!patchNormalEquations(p.H, p.r, G, p.var, negative, &HtWH, &HtWr, &chi2));
  RC_ASSERT(!patchNormalEquations(p.H, p.r, G.topRows(n - 1), p.var, sigmas, &HtWH, &HtWr, &chi2));
}

TEST(PatchNoise, BadInputWritesNothing) {
  const Eigen::MatrixXd H = Eigen::MatrixXd::Ones(4, 6);
  const Eigen::VectorXd r = Eigen::VectorXd::Ones(4);
  const Eigen::MatrixX2d G = Eigen::MatrixX2d::Ones(4, 2);
  Eigen::MatrixXd HtWH;
  Eigen::VectorXd HtWr;
  double chi2 = -1.0;
  EXPECT_FALSE(patchNormalEquations(H, r, G, 0.0, 0.5, &HtWH, &HtWr, &chi2));
  EXPECT_FALSE(patchNormalEquations(H, r, G, 100.0, -1.0, &HtWH, &HtWr, &chi2));
  Eigen::VectorXd r_nan = r;
  r_nan(2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(patchNormalEquations(H, r_nan, G, 100.0, 0.5, &HtWH, &HtWr, &chi2));
  EXPECT_FALSE(
      patchNormalEquations(H, Eigen::VectorXd::Ones(3), G, 100.0, 0.5, &HtWH, &HtWr, &chi2));
  EXPECT_EQ(HtWH.size(), 0);
  EXPECT_EQ(chi2, -1.0);
}

}  // namespace
}  // namespace omnilivo
