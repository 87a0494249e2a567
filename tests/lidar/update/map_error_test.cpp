// The map-error model of the LiDAR update (lidar/update/map_error.h, point_covariance.h): the
// anchor covariance of a scan inserted at an uncertain pose and its transport to another pose,
// checked against Monte Carlo draws of the exact (nonlinear) transforms with a chi-square band; the
// plane-fit part against Monte Carlo plane errors; the clamp against the prior.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "estimator/core/so3.h"
#include "estimator/lidar/map/point_covariance.h"
#include "estimator/lidar/update/map_error.h"

namespace omnilivo {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// A random SPD 6x6 with stds around `scale` (rank-deficient-ish when `thin`).
Matrix6d randomCovariance(std::mt19937_64& rng, double scale) {
  std::normal_distribution<double> g(0.0, 1.0);
  Matrix6d A;
  for (int i = 0; i < 36; ++i) A.data()[i] = g(rng);
  return scale * scale * (A * A.transpose() / 6.0 + 0.05 * Matrix6d::Identity());
}

Vector6d sample(const Matrix6d& cov, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Vector6d z;
  for (int i = 0; i < 6; ++i) z(i) = g(rng);
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(cov);
  return es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() * z;
}

Eigen::Matrix3d randomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return so3::exp(2.0 * Eigen::Vector3d(g(rng), g(rng), g(rng)));
}

/// Planes with random normals around the origin, each with a random Σ_nq.
std::vector<Plane> randomPlanes(std::mt19937_64& rng, int count) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Plane> planes(static_cast<size_t>(count));
  for (Plane& pl : planes) {
    pl.n_w = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    pl.q_w = Eigen::Vector3d(5 * g(rng), 5 * g(rng), g(rng));
    pl.cov_nq = randomCovariance(rng, 2e-3);
  }
  return planes;
}

/// 1-4 matched points near `pl`'s centre with their Jacobians at (R_w_b, p_w_b) and weights.
void addTermsOn(const Plane& pl, const Eigen::Matrix3d& R_w_b, const Eigen::Vector3d& p_w_b,
                const std::vector<AnchorShare>* shares, std::mt19937_64& rng,
                std::vector<PointToPlaneTerm>* terms, std::vector<double>* weights) {
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0, k = *rc::gen::inRange(1, 5); i < k; ++i) {
    PointToPlaneTerm t;
    t.plane = &pl;
    t.anchor_shares = shares;
    t.p_w = pl.q_w + 0.3 * Eigen::Vector3d(g(rng), g(rng), g(rng));
    const Eigen::Vector3d p_b = R_w_b.transpose() * (t.p_w - p_w_b);
    t.J_r_rot = -pl.n_w.transpose() * R_w_b * so3::hat(p_b);
    t.J_r_pos = pl.n_w.transpose();
    terms->push_back(t);
    weights->push_back(1.0 / (1e-4 * (1.0 + std::abs(g(rng)))));
  }
}

/// 6-11 random planes with 1-4 terms each (no anchors) at a random pose.
struct TermsOnPlanes {
  std::vector<Plane> planes;  // the terms point into it (its buffer moves with the struct)
  Eigen::Matrix3d R_w_b;
  Eigen::Vector3d p_w_b;
  std::vector<PointToPlaneTerm> terms;
  std::vector<double> weights;
};
TermsOnPlanes randomTermsOnPlanes(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  TermsOnPlanes out;
  out.planes = randomPlanes(rng, *rc::gen::inRange(6, 12));
  out.R_w_b = randomRotation(rng);
  out.p_w_b = Eigen::Vector3d(g(rng), g(rng), 0.0);
  for (const Plane& pl : out.planes) {
    addTermsOn(pl, out.R_w_b, out.p_w_b, nullptr, rng, &out.terms, &out.weights);
  }
  return out;
}

// The average of `draws` chi2(dof) draws leaves mean +- 5 sd with probability < 1e-6.
template <int kDof>
bool averageIsChiSquare(double sum, int draws) {
  const double mean = sum / draws;
  const double sd = std::sqrt(2.0 * kDof / draws);
  return std::abs(mean - kDof) < 5.0 * sd + 0.02 * kDof;  // + linearisation slack
}

/// A point inserted at a pose drawn around (R_w_b, p_w_b) moves by φ x p_w + t with [φ; t] of
/// covariance worldAnchorCovariance: the NEES of the exact displacement averages to 3.
RC_GTEST_PROP(MapError, AnchorCovarianceMatchesMonteCarloDisplacement, ()) {
  std::mt19937_64 rng(*rc::gen::arbitrary<uint64_t>());
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Matrix3d R_w_b = randomRotation(rng);
  const Eigen::Vector3d p_w_b(5 * g(rng), 5 * g(rng), g(rng));
  const Eigen::Vector3d p_b(10 * g(rng), 10 * g(rng), 3 * g(rng));
  const Matrix6d cov_pose = randomCovariance(rng, 1e-3);
  const Matrix6d anchor = worldAnchorCovariance(R_w_b, p_w_b, cov_pose);
  const Eigen::Vector3d p_w = R_w_b * p_b + p_w_b;
  Eigen::Matrix<double, 3, 6> K;  // d = φ x p_w + t
  K << -so3::hat(p_w), Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d cov_d = K * anchor * K.transpose();
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(cov_d);
  constexpr int kDraws = 1000;
  double sum = 0.0;
  for (int k = 0; k < kDraws; ++k) {
    const Vector6d e = sample(cov_pose, rng);
    const Eigen::Vector3d moved = R_w_b * so3::exp(e.head<3>()) * p_b + p_w_b + e.tail<3>();
    const Eigen::Vector3d d = moved - p_w;
    sum += d.dot(ldlt.solve(d));
  }
  RC_ASSERT(averageIsChiSquare<3>(sum, kDraws));
}

/// Registering to a map displaced by the exact twist (Exp(φ), t) moves the pose by
/// dθ = Log(R^T Exp(φ) R), dp = Exp(φ) p + t - p: its NEES under anchorPoseCovariance averages
/// to 6; and at the insertion pose the transport gives back the pose covariance.
RC_GTEST_PROP(MapError, AnchorTransportMatchesMonteCarloPoseError, ()) {
  std::mt19937_64 rng(*rc::gen::arbitrary<uint64_t>());
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Matrix3d R_ins = randomRotation(rng);
  const Eigen::Vector3d p_ins(5 * g(rng), 5 * g(rng), g(rng));
  const Matrix6d cov_pose = randomCovariance(rng, 1e-3);
  const Matrix6d anchor = worldAnchorCovariance(R_ins, p_ins, cov_pose);
  const Matrix6d back = anchorPoseCovariance(R_ins, p_ins, anchor);
  RC_ASSERT((back - cov_pose).norm() < 1e-9 * cov_pose.norm());

  const Eigen::Matrix3d R_now = randomRotation(rng);
  const Eigen::Vector3d p_now(5 * g(rng), 5 * g(rng), g(rng));
  const Matrix6d cov_now = anchorPoseCovariance(R_now, p_now, anchor);
  const Eigen::LDLT<Matrix6d> ldlt(cov_now);
  constexpr int kDraws = 1000;
  double sum = 0.0;
  for (int k = 0; k < kDraws; ++k) {
    const Vector6d tw = sample(anchor, rng);
    const Eigen::Matrix3d D = so3::exp(tw.head<3>());
    Vector6d e;
    e.head<3>() = so3::log(R_now.transpose() * D * R_now);
    e.tail<3>() = D * p_now + tw.tail<3>() - p_now;
    sum += e.dot(ldlt.solve(e));
  }
  RC_ASSERT(averageIsChiSquare<6>(sum, kDraws));
}

/// Part (b): the least-squares pose error A^-1 Σ w h δr with δr_i = J_nq,i δ[n; q]_plane, planes
/// drawn independently from their Σ_nq, has the covariance mapPoseCovariance reports (no anchor).
RC_GTEST_PROP(MapError, PlaneFitPartMatchesMonteCarloPoseError, ()) {
  std::mt19937_64 rng(*rc::gen::arbitrary<uint64_t>());
  const TermsOnPlanes drawn = randomTermsOnPlanes(rng);
  const auto& [planes, R_w_b, p_w_b, terms, weights] = drawn;
  const Matrix6d sigma = mapPoseCovariance(terms, weights, R_w_b, p_w_b, true);
  Matrix6d A = Matrix6d::Zero();
  Vector6d h;
  for (size_t i = 0; i < terms.size(); ++i) {
    h << terms[i].J_r_rot.transpose(), terms[i].J_r_pos.transpose();
    A += weights[i] * h * h.transpose();
  }
  const Eigen::LDLT<Matrix6d> ldlt_A(A);
  const Eigen::LDLT<Matrix6d> ldlt_s(sigma);
  RC_PRE(ldlt_s.isPositive() && ldlt_s.info() == Eigen::Success);
  constexpr int kDraws = 400;
  double sum = 0.0;
  std::vector<Vector6d> d_nq(planes.size());
  for (int k = 0; k < kDraws; ++k) {
    for (size_t j = 0; j < planes.size(); ++j) d_nq[j] = sample(planes[j].cov_nq, rng);
    Vector6d b = Vector6d::Zero();
    for (size_t i = 0; i < terms.size(); ++i) {
      const size_t j = static_cast<size_t>(terms[i].plane - planes.data());
      Eigen::Matrix<double, 1, 6> J_nq;
      J_nq << (terms[i].p_w - planes[j].q_w).transpose(), -planes[j].n_w.transpose();
      h << terms[i].J_r_rot.transpose(), terms[i].J_r_pos.transpose();
      b += weights[i] * h * J_nq.dot(d_nq[j]);
    }
    const Vector6d e = ldlt_A.solve(b);
    sum += e.dot(ldlt_s.solve(e));
  }
  RC_ASSERT(averageIsChiSquare<6>(sum, kDraws));
}

/// Part (b) equals its definition written out densely (map_error.h): A^+ B A^+ with
/// B = Σ_j G_j Σ_nq,j G_j^T, G_j = Σ_{i on j} w_i h_i [(p_i - q_j)^T, -n_j^T], for planes with
/// one matched point (the rank-one path) and with several.
RC_GTEST_PROP(MapError, PlaneFitPartEqualsTheDenseFormula, ()) {
  std::mt19937_64 rng(*rc::gen::arbitrary<uint64_t>());
  const TermsOnPlanes drawn = randomTermsOnPlanes(rng);
  const auto& [planes, R_w_b, p_w_b, terms, weights] = drawn;
  // Shuffled: the terms of one plane need not be adjacent.
  std::vector<size_t> order(terms.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<PointToPlaneTerm> shuffled;
  std::vector<double> shuffled_w;
  for (size_t i : order) {
    shuffled.push_back(terms[i]);
    shuffled_w.push_back(weights[i]);
  }
  Matrix6d A = Matrix6d::Zero(), B = Matrix6d::Zero();
  std::vector<Matrix6d> G(planes.size(), Matrix6d::Zero());
  Vector6d h;
  for (size_t i = 0; i < shuffled.size(); ++i) {
    const PointToPlaneTerm& t = shuffled[i];
    h << t.J_r_rot.transpose(), t.J_r_pos.transpose();
    A += shuffled_w[i] * h * h.transpose();
    Eigen::Matrix<double, 1, 6> J_nq;
    J_nq << (t.p_w - t.plane->q_w).transpose(), -t.plane->n_w.transpose();
    G[static_cast<size_t>(t.plane - planes.data())] += shuffled_w[i] * h * J_nq;
  }
  for (size_t j = 0; j < planes.size(); ++j) B += G[j] * planes[j].cov_nq * G[j].transpose();
  const Matrix6d A_inv = A.inverse();
  const Matrix6d expected = A_inv * B * A_inv;
  RC_PRE(A.ldlt().isPositive() && expected.allFinite());
  const Matrix6d sigma = mapPoseCovariance(shuffled, shuffled_w, R_w_b, p_w_b, true);
  RC_ASSERT((sigma - expected).norm() <= 1e-7 * expected.norm());
}

/// The split by epoch (mapErrorModel): displacing each voxel by the share-weighted mix of its
/// epochs' world twists Σ_k α_k a_k moves the least-squares pose by Σ_e M_e a_e (first order,
/// from the plane geometry); Σ_e M_e = G when every voxel has shares; the plane-fit part is
/// mapPoseCovariance's.
RC_GTEST_PROP(MapError, EpochMixingIsTheLeastSquaresPoseShiftOfDisplacedPlanes, ()) {
  std::mt19937_64 rng(*rc::gen::arbitrary<uint64_t>());
  std::normal_distribution<double> g(0.0, 1.0);
  const int num_epochs = *rc::gen::inRange(1, 4);
  const bool all_tracked = *rc::gen::arbitrary<bool>();
  const std::vector<Plane> planes = randomPlanes(rng, *rc::gen::inRange(6, 12));
  const Eigen::Matrix3d R_w_b = randomRotation(rng);
  const Eigen::Vector3d p_w_b(g(rng), g(rng), 0.0);
  std::vector<Vector6d> twist(static_cast<size_t>(num_epochs));
  for (Vector6d& a : twist) a = 1e-3 * Vector6d::NullaryExpr([&] { return g(rng); });
  // Per plane (voxel): no shares (untracked) or 1-3 shares of distinct epochs.
  std::vector<std::vector<AnchorShare>> shares(planes.size());
  for (std::vector<AnchorShare>& s : shares) {
    if (!all_tracked && *rc::gen::inRange(0, 3) == 0) continue;
    for (int e = 0; e < num_epochs; ++e) {
      if (s.empty() || *rc::gen::arbitrary<bool>()) s.push_back({e, *rc::gen::inRange(1, 40)});
    }
  }
  std::vector<PointToPlaneTerm> terms;
  std::vector<double> weights;
  for (size_t j = 0; j < planes.size(); ++j) {
    addTermsOn(planes[j], R_w_b, p_w_b, shares[j].empty() ? nullptr : &shares[j], rng, &terms,
               &weights);
  }
  const MapErrorModel model = mapErrorModel(terms, weights, R_w_b, p_w_b, true);
  // The pose that zeroes the displaced residuals in least squares: δ = -A^-1 Σ w h δr, with
  // δr_i = -n^T (φ_e x p_i + t_e) the residual against plane i displaced by its epoch's twist.
  Matrix6d A = Matrix6d::Zero();
  Vector6d b = Vector6d::Zero(), h;
  for (size_t i = 0; i < terms.size(); ++i) {
    const PointToPlaneTerm& t = terms[i];
    h << t.J_r_rot.transpose(), t.J_r_pos.transpose();
    A += weights[i] * h * h.transpose();
    if (t.anchor_shares == nullptr) continue;
    Vector6d a = Vector6d::Zero();
    double total = 0.0;
    for (const AnchorShare& s : *t.anchor_shares) total += s.points;
    for (const AnchorShare& s : *t.anchor_shares) {
      a += (s.points / total) * twist[static_cast<size_t>(s.epoch)];
    }
    const double dr = -t.plane->n_w.dot(a.head<3>().cross(t.p_w) + a.tail<3>());
    b -= weights[i] * h * dr;
  }
  const Vector6d shift = A.ldlt().solve(b);
  Vector6d mixed = Vector6d::Zero();
  Matrix6d sum_M = Matrix6d::Zero();
  for (const EpochMixing& mix : model.mixing) {
    RC_ASSERT(mix.epoch >= 0 && mix.epoch < num_epochs);
    mixed += mix.M * twist[static_cast<size_t>(mix.epoch)];
    sum_M += mix.M;
  }
  RC_ASSERT((mixed - shift).norm() <= 1e-6 * std::max(1e-9, shift.norm()));
  if (all_tracked) {
    // A^+ A = I up to rounding, which grows with A's condition number (six planes of one point
    // each give a nearly singular A).
    const Eigen::Matrix<double, 6, 1> eig =
        Eigen::SelfAdjointEigenSolver<Matrix6d>(A).eigenvalues();
    const double cond = eig(5) / std::max(1e-300, eig(0));
    RC_ASSERT((sum_M - anchorPoseJacobian(R_w_b, p_w_b)).norm() < 1e-6 + 1e-14 * cond);
  }
  const Matrix6d fit = mapPoseCovariance(terms, weights, R_w_b, p_w_b, true) -
                       mapPoseCovariance(terms, weights, R_w_b, p_w_b, false);
  RC_ASSERT((model.sigma_fit - fit).norm() <= 1e-9 * std::max(1e-30, fit.norm()));
}

/// The clamp keeps P - E Σ E^T positive definite, never exceeds Σ_m, and leaves a Σ_m that is
/// small against the prior unchanged.
RC_GTEST_PROP(MapError, ClampKeepsThePriorPositiveAndShrinksOnly, ()) {
  std::mt19937_64 rng(*rc::gen::arbitrary<uint64_t>());
  const StateLayout layout(*rc::gen::inRange(0, 3));
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd B(layout.dim(), layout.dim());
  for (int i = 0; i < B.size(); ++i) B.data()[i] = g(rng);
  const Eigen::MatrixXd P = 1e-4 * (B * B.transpose() / layout.dim() +
                                    0.01 * Eigen::MatrixXd::Identity(layout.dim(), layout.dim()));
  const double scale = *rc::gen::element(1e-4, 1e-2, 1.0);
  const Matrix6d sigma_m = randomCovariance(rng, scale);
  const double fraction = 0.9;
  const Matrix6d used = clampToPrior(sigma_m, P, layout, fraction);
  Eigen::MatrixXd P_rel = P;
  addPoseCovariance(used, -1.0, layout, &P_rel);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es_rel(P_rel);
  RC_ASSERT(es_rel.eigenvalues().minCoeff() > 0.0);
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es_diff(sigma_m - used);
  RC_ASSERT(es_diff.eigenvalues().minCoeff() > -1e-9 * sigma_m.norm());
  RC_ASSERT(Eigen::SelfAdjointEigenSolver<Matrix6d>(used).eigenvalues().minCoeff() >
            -1e-12 * (1.0 + used.norm()));
  // Adding it back restores P.
  addPoseCovariance(used, 1.0, layout, &P_rel);
  RC_ASSERT((P_rel - P).norm() < 1e-12 * P.norm());
  // The Schur complement of P's pose block is >= lambda_min(P) I: a Σ_m below
  // fraction * lambda_min(P) is not clamped.
  const double lambda_min_P = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P).eigenvalues()(0);
  const double lambda_max_m = Eigen::SelfAdjointEigenSolver<Matrix6d>(sigma_m).eigenvalues()(5);
  if (lambda_max_m < fraction * lambda_min_P) {
    RC_ASSERT((used - sigma_m).norm() < 1e-6 * sigma_m.norm());
  }
  RC_TAG(lambda_max_m < fraction * lambda_min_P ? "unclamped" : "clamped");
}

TEST(MapError, ClampOfAnInvalidPriorIsZero) {
  const StateLayout layout(0);
  const Eigen::MatrixXd P = -Eigen::MatrixXd::Identity(layout.dim(), layout.dim());
  EXPECT_EQ(clampToPrior(Matrix6d::Identity(), P, layout, 0.9), Matrix6d::Zero());
  Matrix6d bad = Matrix6d::Identity();
  bad(0, 0) = NAN;
  EXPECT_EQ(clampToPrior(bad, Eigen::MatrixXd::Identity(layout.dim(), layout.dim()), layout, 0.9),
            Matrix6d::Zero());
  EXPECT_EQ(mapPoseCovariance({}, {}, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), true),
            Matrix6d::Zero());
}

}  // namespace
}  // namespace omnilivo
