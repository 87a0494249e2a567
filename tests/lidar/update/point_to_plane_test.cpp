// Point-to-plane residual (point_to_plane.h, paper Eq. 16): Jacobian w.r.t. the error state
// against central differences of r(x [+] dx), and the variance J_nq Σ_nq J_nq^T + n^T Σ_p n.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "estimator/core/state.h"
#include "estimator/lidar/update/point_to_plane.h"
#include "tests/core/lie_test_util.h"
#include "tests/lidar/lidar_test_util.h"

namespace omnilivo {
namespace {

using test::genRotation;
using test::genTranslation;
using test::genUniform;

Plane randomPlane(uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  Plane plane;
  plane.n_w = test::randomUnit(rng);
  plane.q_w = Eigen::Vector3d(u(rng), u(rng), u(rng));
  Eigen::Matrix<double, 6, 6> A;
  for (int i = 0; i < 36; ++i) A(i) = 0.01 * u(rng);
  plane.cov_nq = A * A.transpose();
  plane.radius = 1.0;
  return plane;
}

// d r / d dx over the whole error state (rot and pos columns from the layout, the rest zero)
// equals central differences of r(x [+] dx), at random states including theta ~ 0 and ~ pi.
RC_GTEST_PROP(PointToPlane, JacobianMatchesCentralDifferences, ()) {
  const int num_cameras = *rc::gen::inRange(0, 4);
  const StateLayout layout(num_cameras);
  NavState x;
  x.R_w_b = *genRotation();
  x.p_w = *genTranslation();
  x.v_w = *genTranslation();
  x.tau.assign(num_cameras, 1.0);
  Eigen::Isometry3d T_b_l = Eigen::Isometry3d::Identity();
  T_b_l.linear() = *genRotation();
  T_b_l.translation() = *genTranslation() * 0.05;
  const Eigen::Vector3d p_l = *genTranslation() * 3.0;
  const Plane plane = randomPlane(*rc::gen::arbitrary<uint64_t>());
  const Eigen::Matrix3d cov = 1e-4 * Eigen::Matrix3d::Identity();

  const PointToPlaneTerm t = pointToPlane(plane, p_l, T_b_l, x.R_w_b, x.p_w, cov);
  Eigen::RowVectorXd J = Eigen::RowVectorXd::Zero(layout.dim());
  scatterJacobian(t, layout, J);

  const double r_direct = plane.n_w.dot(x.R_w_b * (T_b_l * p_l) + x.p_w - plane.q_w);
  RC_ASSERT(std::abs(t.r - r_direct) <= 1e-12 * (1.0 + std::abs(r_direct)));

  const Eigen::RowVectorXd J_num =
      test::numericStateJacobian(x, layout, [&](const NavState& xs) {
        return Eigen::VectorXd::Constant(1,
                                         pointToPlane(plane, p_l, T_b_l, xs.R_w_b, xs.p_w, cov).r);
      }).row(0);
  test::tagAngle(so3::log(x.R_w_b).norm());
  test::checkClose(J, J_num, 1e-6, 1e-6, "dr/dx");
}

// sigma_r^2 = J_nq Σ_nq J_nq^T + n^T Σ_p n with J_nq the central-difference Jacobian of
// r = n^T (p - q) w.r.t. [n; q] at fixed p.
RC_GTEST_PROP(PointToPlane, VarianceFromPlaneAndPointCovariance, ()) {
  const Plane plane = randomPlane(*rc::gen::arbitrary<uint64_t>());
  const Eigen::Vector3d p_w = *genTranslation();
  const Eigen::Vector3d axis = *test::genAxis();
  const Eigen::Matrix3d cov_p = 1e-4 * Eigen::Matrix3d::Identity() + 1e-3 * axis * axis.transpose();
  auto r_of = [&](const Eigen::Matrix<double, 6, 1>& d) {
    const Eigen::Vector3d n = plane.n_w + d.head<3>();
    const Eigen::Vector3d q = plane.q_w + d.tail<3>();
    return Eigen::Matrix<double, 1, 1>(n.dot(p_w - q) - plane.n_w.dot(p_w - plane.q_w));
  };
  const Eigen::Matrix<double, 1, 6> J_nq = test::numericJacobian<1, 6>(r_of);
  const double expected =
      (J_nq * plane.cov_nq * J_nq.transpose())(0, 0) + plane.n_w.dot(cov_p * plane.n_w);
  const double got = pointToPlaneVariance(plane, p_w, cov_p);
  RC_ASSERT(std::abs(got - expected) <= 1e-8 * expected + 1e-14);
}

TEST(PointToPlane, ScatterLeavesOtherBlocksZero) {
  const StateLayout layout(2);
  PointToPlaneTerm t;
  t.J_r_rot << 1, 2, 3;
  t.J_r_pos << 4, 5, 6;
  Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(layout.dim());
  scatterJacobian(t, layout, row);
  EXPECT_EQ(row.segment(layout.rot().offset, 3), t.J_r_rot);
  EXPECT_EQ(row.segment(layout.pos().offset, 3), t.J_r_pos);
  EXPECT_DOUBLE_EQ(row.cwiseAbs().sum(), 21.0);
}

}  // namespace
}  // namespace omnilivo
