// Plane fit with covariance (plane_fit.h, paper Eq. 14-15, Yuan et al. 2022): the analytic
// d[n; q]/dp_i against central differences, the structure of Σ_nq, and its consistency (NEES).

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdio>

#include "estimator/lidar/map/plane_fit.h"
#include "estimator/lidar/map/plane_fit_sums.h"
#include "tests/core/lie_test_util.h"
#include "tests/lidar/lidar_test_util.h"

namespace omnilivo {
namespace {

using test::genUniform;

/// A noisy planar cluster of `count` points (1 m patch, 1 cm noise) from a seed.
std::vector<PointWithCov> noisyCluster(uint64_t seed, int count) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  const Eigen::Vector3d n = test::randomUnit(rng);
  const Eigen::Matrix<double, 3, 2> B = test::tangentBasis(n);
  const Eigen::Vector3d c(3.0 * u(rng), 3.0 * u(rng), 3.0 * u(rng));
  std::vector<PointWithCov> pts;
  for (int i = 0; i < count; ++i) {
    PointWithCov p;
    p.cov_w = 1e-4 * Eigen::Matrix3d::Identity();
    p.p_w = c + B * Eigen::Vector2d(u(rng), u(rng)) + test::sampleGaussian(p.cov_w, rng);
    pts.push_back(p);
  }
  return pts;
}

// d n / d p_i and d q / d p_i (Yuan et al., Eq. 9-11) equal central differences of the refit.
RC_GTEST_PROP(PlaneFit, JacobianWrtPointMatchesCentralDifferences, ()) {
  const uint64_t seed = *rc::gen::arbitrary<uint64_t>();
  const int count = *rc::gen::inRange(4, 60);
  const int i = *rc::gen::inRange(0, count);
  std::vector<PointWithCov> pts = noisyCluster(seed, count);
  const ClusterMoments m = clusterMoments(pts);
  RC_PRE(m.eigenvalues(1) - m.eigenvalues(0) > 1e-3);  // a well-defined normal
  const Eigen::Vector3d n0 = m.eigenvectors.col(0);
  const Eigen::Matrix<double, 6, 3> J = planeJacobianWrtPoint(m, pts[i].p_w);

  auto nq = [&](const Eigen::Vector3d& d) {
    std::vector<PointWithCov> moved = pts;
    moved[i].p_w += d;
    const ClusterMoments mm = clusterMoments(moved);
    Eigen::Vector3d n = mm.eigenvectors.col(0);
    if (n.dot(n0) < 0.0) n = -n;
    Eigen::Matrix<double, 6, 1> out;
    out << n - n0, mm.centroid - m.centroid;
    return out;
  };
  const Eigen::Matrix<double, 6, 3> J_num = test::numericJacobian<6, 3>(nq, 1e-6);
  test::checkClose(J, J_num, 1e-6, 1e-5, "d[n;q]/dp_i");
}

// Σ_nq is symmetric PSD, has no variance along n (n stays unit) and Σ_qq = Σ Σ_i / N^2.
RC_GTEST_PROP(PlaneFit, CovarianceStructure, ()) {
  const std::vector<PointWithCov> pts =
      noisyCluster(*rc::gen::arbitrary<uint64_t>(), *rc::gen::inRange(5, 60));
  const ClusterMoments m = clusterMoments(pts);
  RC_PRE(isPlanar(m, 0.01));
  const Plane plane = fitPlane(pts, m);
  const Matrix6d& S = plane.cov_nq;
  RC_ASSERT((S - S.transpose()).norm() <= 1e-15 * S.norm());
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(S);
  RC_ASSERT(es.eigenvalues().minCoeff() >= -1e-14 * es.eigenvalues().maxCoeff());
  const Eigen::Matrix3d Snn = S.topLeftCorner<3, 3>();
  RC_ASSERT(std::abs(plane.n_w.dot(Snn * plane.n_w)) <= 1e-12 * Snn.norm());
  Eigen::Matrix3d qq = Eigen::Matrix3d::Zero();
  for (const PointWithCov& p : pts) qq += p.cov_w;
  qq /= double(pts.size()) * double(pts.size());
  const Eigen::Matrix3d Sqq = S.bottomRightCorner<3, 3>();
  RC_ASSERT((Sqq - qq).norm() <= 1e-12 * qq.norm());
  RC_ASSERT(std::abs(plane.n_w.norm() - 1.0) < 1e-12);
}

// fitPlane sums Σ_nq in factors; it equals Σ_i J_i Σ_i J_i^T with the per-point Jacobian
// (planeJacobianWrtPoint), on clusters with random (anisotropic) point covariances.
RC_GTEST_PROP(PlaneFit, FactoredCovarianceEqualsThePerPointSum, ()) {
  std::vector<PointWithCov> pts =
      noisyCluster(*rc::gen::arbitrary<uint64_t>(), *rc::gen::inRange(5, 80));
  for (PointWithCov& p : pts) {
    Eigen::Matrix3d A;
    for (int i = 0; i < 9; ++i) A(i) = *genUniform(-0.01, 0.01);
    p.cov_w = A * A.transpose() + 1e-6 * Eigen::Matrix3d::Identity();
  }
  const ClusterMoments m = clusterMoments(pts);
  RC_PRE(m.eigenvalues(1) - m.eigenvalues(0) > 1e-4);
  Matrix6d expected = Matrix6d::Zero();
  for (const PointWithCov& p : pts) {
    const Eigen::Matrix<double, 6, 3> J = planeJacobianWrtPoint(m, p.p_w);
    expected += J * p.cov_w * J.transpose();
  }
  const Matrix6d cov = fitPlane(pts, m).cov_nq;
  RC_ASSERT((cov - expected).norm() <= 1e-10 * expected.norm());
}

// The running sums give clusterMoments bit for bit and fitPlane's Σ_nq up to rounding (each
// block against its own scale: Σ_nn is orders below Σ_qq), on planar and non-planar clusters
// with anisotropic point covariances, near and far (1 km) from the origin.
RC_GTEST_PROP(PlaneFit, RunningSumsEqualTheFitOverThePoints, ()) {
  std::vector<PointWithCov> pts =
      noisyCluster(*rc::gen::arbitrary<uint64_t>(), *rc::gen::inRange(3, 120));
  const Eigen::Vector3d shift = *rc::gen::element(0.0, 1000.0) * Eigen::Vector3d(0.6, -0.8, 0.3);
  const double thickness = *rc::gen::element(0.0, 0.05, 0.3);  // 0.3 m: not a plane
  for (PointWithCov& p : pts) {
    Eigen::Matrix3d A;
    for (int i = 0; i < 9; ++i) A(i) = *genUniform(-0.01, 0.01);
    p.cov_w = A * A.transpose() + 1e-6 * Eigen::Matrix3d::Identity();
    p.p_w += shift + thickness * Eigen::Vector3d(*genUniform(-1.0, 1.0), *genUniform(-1.0, 1.0),
                                                 *genUniform(-1.0, 1.0));
  }
  PlaneFitSums sums;
  for (const PointWithCov& p : pts) sums.add(p);
  RC_ASSERT(sums.count() == static_cast<int>(pts.size()));
  const ClusterMoments m = clusterMoments(pts);
  const ClusterMoments from_sums = sums.moments();
  RC_ASSERT(from_sums.centroid == m.centroid);
  RC_ASSERT(from_sums.eigenvalues == m.eigenvalues);
  RC_ASSERT(from_sums.eigenvectors == m.eigenvectors);
  RC_PRE(m.eigenvalues(1) - m.eigenvalues(0) > 1e-4);
  const Plane expected = fitPlane(pts, m);
  const Plane plane = sums.plane(m);
  RC_ASSERT(plane.n_w == expected.n_w && plane.q_w == expected.q_w);
  RC_ASSERT(plane.num_points == expected.num_points && plane.radius == expected.radius);
  const Matrix6d& c = plane.cov_nq;
  const Matrix6d& e = expected.cov_nq;
  const Matrix6d diff = c - e;
  const double nn = e.topLeftCorner<3, 3>().norm(), qq = e.bottomRightCorner<3, 3>().norm();
  const double d_nn = diff.topLeftCorner<3, 3>().norm(),
               d_qq = diff.bottomRightCorner<3, 3>().norm();
  const double d_nq = diff.topRightCorner<3, 3>().norm();
  RC_ASSERT(d_nn <= 1e-9 * nn);
  RC_ASSERT(d_qq <= 1e-9 * qq);
  // The cross block against its Cauchy-Schwarz scale (it is 0 up to rounding when every point
  // has the same isotropic covariance).
  RC_ASSERT(d_nq <= 1e-9 * std::sqrt(nn * qq));
  RC_TAG(thickness < 0.3 ? "planar" : "thick");
}

/// Two-sided chi-square quantile by Wilson-Hilferty (accurate to < 0.1% for dof >= 100).
double chi2Quantile(double dof, double z) {
  const double a = 2.0 / (9.0 * dof);
  return dof * std::pow(1.0 - a + z * std::sqrt(a), 3);
}

struct NeesResult {
  double mean_nees3 = 0.0;  // [tangent part of dn (2), n^T dq (1)]: the plane itself, 3 DoF
  double mean_nees5 = 0.0;  // [tangent part of dn (2), dq (3)]: all of [n, q] but |n| = 1, 5 DoF
  double mean_nees_normal = 0.0;  // the tangent part of dn alone, 2 DoF
  double mean_nees_offset = 0.0;  // n^T dq alone, 1 DoF
};

/// Monte Carlo over `draws` random planes seen by a LiDAR: a fixed set of true points per draw,
/// noise drawn from each point's range/bearing covariance, the fit's error against the truth
/// normalised by the fit's own Σ_nq. The truth of q is the mean of the true points.
NeesResult planeNees(uint64_t seed, int draws, int points, double half_size,
                     const PointNoiseConfig& noise) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> range(3.0, 10.0);
  NeesResult out;
  for (int k = 0; k < draws; ++k) {
    const Eigen::Vector3d n = test::randomUnit(rng);
    const Eigen::Matrix<double, 3, 2> B = test::tangentBasis(n);
    const Eigen::Vector3d c(5.0 * u(rng), 5.0 * u(rng), 5.0 * u(rng));
    // Sensor on the normal's side, up to ~60 deg incidence.
    Eigen::Vector3d view = n + 1.7 * B * Eigen::Vector2d(u(rng), u(rng)) / std::sqrt(2.0);
    const Eigen::Vector3d sensor = c + range(rng) * view.normalized();
    std::vector<PointWithCov> pts;
    Eigen::Vector3d q_true = Eigen::Vector3d::Zero();
    for (int i = 0; i < points; ++i) {
      const Eigen::Vector3d p_true =
          c + B * Eigen::Vector2d(half_size * u(rng), half_size * u(rng));
      PointWithCov p;
      p.cov_w = lidarPointCovariance(p_true - sensor, noise);  // sensor axes = world axes
      p.p_w = p_true + test::sampleGaussian(p.cov_w, rng);
      pts.push_back(p);
      q_true += p_true / points;
    }
    const ClusterMoments m = clusterMoments(pts);
    const Plane plane = fitPlane(pts, m);
    Eigen::Vector3d n_est = plane.n_w;
    if (n_est.dot(n) < 0.0) n_est = -n_est;  // n and -n are the same plane; Σ_nq is sign-even
    const Eigen::Vector3d dq = plane.q_w - q_true;

    Eigen::Matrix<double, 3, 6> J3 = Eigen::Matrix<double, 3, 6>::Zero();
    J3.topLeftCorner<2, 3>() = B.transpose();
    J3.block<1, 3>(2, 3) = n.transpose();
    const Eigen::Vector3d e3(B.col(0).dot(n_est), B.col(1).dot(n_est), n.dot(dq));
    const Eigen::Matrix3d S3 = J3 * plane.cov_nq * J3.transpose();
    out.mean_nees3 += e3.dot(S3.ldlt().solve(e3)) / draws;
    const Eigen::Vector2d e2 = e3.head<2>();
    out.mean_nees_normal += e2.dot(S3.topLeftCorner<2, 2>().ldlt().solve(e2)) / draws;
    out.mean_nees_offset += e3(2) * e3(2) / S3(2, 2) / draws;

    Eigen::Matrix<double, 5, 6> J5 = Eigen::Matrix<double, 5, 6>::Zero();
    J5.topLeftCorner<2, 3>() = B.transpose();
    J5.bottomRightCorner<3, 3>().setIdentity();
    Eigen::Matrix<double, 5, 1> e5;
    e5 << B.transpose() * n_est, dq;
    const Eigen::Matrix<double, 5, 5> S5 = J5 * plane.cov_nq * J5.transpose();
    out.mean_nees5 += e5.dot(S5.ldlt().solve(e5)) / draws;
  }
  return out;
}

// The fit recovers random planes within its predicted covariance: the NEES averaged over 1000
// draws lies in the two-sided 99% chi-square band (3 DoF for the plane, 5 DoF for [n, q]).
// Noise 1 cm range / 0.1 deg bearing, 30 points on a 0.8 m patch at 3-10 m: first order holds.
TEST(PlaneFit, NeesInsideChiSquareBand) {
  constexpr int kDraws = 1000;
  PointNoiseConfig noise;
  noise.sigma_range_m = 0.01;
  const NeesResult r = planeNees(20240611, kDraws, 30, 0.4, noise);
  const double z = 2.5758;  // 99.5% normal quantile
  const double lo3 = chi2Quantile(3.0 * kDraws, -z) / kDraws;
  const double hi3 = chi2Quantile(3.0 * kDraws, z) / kDraws;
  const double lo5 = chi2Quantile(5.0 * kDraws, -z) / kDraws;
  const double hi5 = chi2Quantile(5.0 * kDraws, z) / kDraws;
  std::printf("[plane NEES] 3 DoF: %.3f in [%.3f, %.3f]; 5 DoF: %.3f in [%.3f, %.3f] (%d draws)\n",
              r.mean_nees3, lo3, hi3, r.mean_nees5, lo5, hi5, kDraws);
  EXPECT_GT(r.mean_nees3, lo3);
  EXPECT_LT(r.mean_nees3, hi3);
  EXPECT_GT(r.mean_nees5, lo5);
  EXPECT_LT(r.mean_nees5, hi5);
}

// At map-like settings (2 cm range noise, 20 points on a 0.5 m voxel) the first-order
// covariance is optimistic for the normal (its error beyond first order) and exact for the offset:
// n^T q is linear in the points, so Σ_qq = Σ Σ_i / N^2 holds exactly and the offset's NEES is
// chi-square whatever the noise (the independent check). The normal's NEES lies above its 99%
// band, and its excess over the dof is held within twice its measured value.
TEST(PlaneFit, NeesAtMapSettingsIsOptimisticForTheNormalOnly) {
  constexpr int kDraws = 1000;
  const NeesResult r = planeNees(7, kDraws, 20, 0.25, PointNoiseConfig{});
  const double z = 2.5758;  // 99.5% normal quantile
  const double lo1 = chi2Quantile(1.0 * kDraws, -z) / kDraws;
  const double hi1 = chi2Quantile(1.0 * kDraws, z) / kDraws;
  const double hi2 = chi2Quantile(2.0 * kDraws, z) / kDraws;
  std::printf(
      "[plane NEES, 2 cm / 0.5 m voxel / 20 pts] 3 DoF: %.3f; 5 DoF: %.3f; offset (1 DoF): %.3f "
      "in [%.3f, %.3f]; normal (2 DoF): %.3f, band upper %.3f, excess over the dof %.3f\n",
      r.mean_nees3, r.mean_nees5, r.mean_nees_offset, lo1, hi1, r.mean_nees_normal, hi2,
      r.mean_nees_normal - 2.0);
  EXPECT_GT(r.mean_nees_offset, lo1);
  EXPECT_LT(r.mean_nees_offset, hi1);
  EXPECT_GT(r.mean_nees_normal, hi2);
  EXPECT_LT(r.mean_nees_normal, 2.5);  // an excess over the dof of about twice the measured one
}

TEST(PlaneFit, PlanarityRejectsCornerAndAcceptsPlane) {
  std::vector<PointWithCov> corner;
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j) {
      PointWithCov a, b;
      a.p_w = Eigen::Vector3d(0.0, 0.05 * i, 0.05 * j);  // wall x = 0
      b.p_w = Eigen::Vector3d(0.05 * i, 0.0, 0.05 * j);  // wall y = 0
      corner.push_back(a);
      corner.push_back(b);
    }
  }
  EXPECT_FALSE(isPlanar(clusterMoments(corner), 0.0025));
  const auto flat =
      test::gridOnPlane(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 1, 0), 0.25, 8, 0.01);
  EXPECT_TRUE(isPlanar(clusterMoments(flat), 0.0025));
  // Collinear points have no normal: rejected whatever the threshold.
  std::vector<PointWithCov> line;
  for (int i = 0; i < 10; ++i) {
    PointWithCov p;
    p.p_w = Eigen::Vector3d(0.1 * i, 0.2 * i, 0.0);
    line.push_back(p);
  }
  EXPECT_FALSE(isPlanar(clusterMoments(line), 1.0));
}

}  // namespace
}  // namespace omnilivo
