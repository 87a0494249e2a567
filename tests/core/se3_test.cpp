// SE(3) with xi = [theta; rho]: round trips, adjoint, Jacobian identities and every analytic
// Jacobian against central differences on the manifold (tiny angles, random, near pi).

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>

#include "estimator/core/se3.h"
#include "tests/core/lie_test_util.h"

namespace omnilivo {
namespace {

using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Matrix4d;
using Eigen::Vector3d;
using se3::Matrix6d;
using se3::Vector6d;
using test::checkClose;
using test::kJacAtol;
using test::kJacRtol;
using test::kPi;

/// Tangent-space difference on SE(3) for numeric Jacobians of pose-valued maps.
Vector6d poseDiff(const Isometry3d& T_a, const Isometry3d& T_b) { return se3::boxminus(T_a, T_b); }

// ---------------------------------------------------------------- algebra and round trips

RC_GTEST_PROP(Se3, HatVeeRoundTrip, ()) {
  const Vector6d xi = *test::genTangent(test::genAngle(10.0));
  test::tagAngle(xi.head<3>().norm());
  RC_ASSERT(se3::vee(se3::hat(xi)) == xi);
  const Matrix4d X = se3::hat(xi);
  RC_ASSERT(X.row(3).isZero(0.0));
}

RC_GTEST_PROP(Se3, ExpMatchesMatrixExponential, ()) {
  const Vector6d xi = *test::genTangent(test::genAngle(3.0 * kPi));
  test::tagAngle(xi.head<3>().norm());
  const Matrix4d T_expected = se3::hat(xi).exp();
  checkClose(se3::exp(xi).matrix(), T_expected, 1e-12, 1e-12, "Exp(xi) = expm(hat(xi))");
}

RC_GTEST_PROP(Se3, ExpOfLogIsIdentity, ()) {
  const Isometry3d T = *test::genPose();
  const Vector6d xi = se3::log(T);
  test::tagAngle(xi.head<3>().norm());
  checkClose(se3::exp(xi).matrix(), T.matrix(), 1e-12, 1e-13, "Exp(Log(T))");
}

RC_GTEST_PROP(Se3, LogOfExpIsIdentityBelowPi, ()) {
  const Vector6d xi = *test::genTangent(test::genAngle(kPi, {1e-10, 1e-6, 1e-3}));
  test::tagAngle(xi.head<3>().norm());
  checkClose(se3::log(se3::exp(xi)), xi, 1e-12, 1e-12, "Log(Exp(xi))");
}

RC_GTEST_PROP(Se3, AdjointConjugatesExp, ()) {
  const Isometry3d T = *test::genPose();
  const Vector6d xi = *test::genTangent();
  test::tagAngle(xi.head<3>().norm());
  const Isometry3d lhs = T * se3::exp(xi) * T.inverse();
  const Isometry3d rhs = se3::exp(se3::adjoint(T) * xi);
  checkClose(lhs.matrix(), rhs.matrix(), 1e-11, 1e-12, "T Exp(xi) T^-1 = Exp(Ad_T xi)");
  // Ad is a homomorphism: Ad_{T T2} = Ad_T Ad_{T2}, and Ad_{T^-1} = Ad_T^-1.
  const Isometry3d T2 = *test::genPose();
  checkClose(se3::adjoint(T * T2), Matrix6d(se3::adjoint(T) * se3::adjoint(T2)), 1e-12, 1e-12,
             "Ad_{T T2}");
  checkClose(Matrix6d(se3::adjoint(T) * se3::adjoint(se3::inverse(T))), Matrix6d::Identity(), 1e-12,
             0.0, "Ad_T Ad_{T^-1}");
}

RC_GTEST_PROP(Se3, BoxplusBoxminusRoundTrip, ()) {
  const Isometry3d T = *test::genPose();
  const Vector6d d = *test::genTangent(test::genAngle(kPi, {1e-6, 1e-3}));
  test::tagAngle(d.head<3>().norm());
  checkClose(se3::boxminus(se3::boxplus(T, d), T), d, 1e-11, 1e-11, "(T [+] d) [-] T = d");
}

// ---------------------------------------------------------------- Jacobian identities

RC_GTEST_PROP(Se3, JacobiansTimesInversesAreIdentity, ()) {
  const Vector6d xi = *test::genTangent(test::genAngle(2.0 * kPi - 0.5));
  test::tagAngle(xi.head<3>().norm());
  checkClose(Matrix6d(se3::rightJacobian(xi) * se3::rightJacobianInverse(xi)), Matrix6d::Identity(),
             1e-11, 0.0, "Jr Jr^-1");
  checkClose(Matrix6d(se3::leftJacobian(xi) * se3::leftJacobianInverse(xi)), Matrix6d::Identity(),
             1e-11, 0.0, "Jl Jl^-1");
}

RC_GTEST_PROP(Se3, LeftAndRightJacobiansAreRelated, ()) {
  const Vector6d xi = *test::genTangent(test::genAngle(3.0 * kPi));
  test::tagAngle(xi.head<3>().norm());
  checkClose(se3::leftJacobian(xi), se3::rightJacobian(-xi), 0.0, 0.0, "Jl(xi) = Jr(-xi)");
  // Independent of how Q is written: Jl(xi) = Ad_{Exp(xi)} Jr(xi).
  checkClose(se3::leftJacobian(xi), Matrix6d(se3::adjoint(se3::exp(xi)) * se3::rightJacobian(xi)),
             1e-12, 1e-12, "Jl = Ad_Exp Jr");
}

// ---------------------------------------------------------------- Jacobians vs. differences

RC_GTEST_PROP(Se3, ExpJacobianMatchesCentralDifferences, ()) {
  const Vector6d xi = *test::genTangent(test::genAngle(3.0 * kPi));
  Matrix6d J;
  const Isometry3d T = se3::exp(xi, &J);
  test::tagAngle(xi.head<3>().norm());
  const Matrix6d J_num =
      test::numericJacobian<6, 6>([&](const Vector6d& h) { return poseDiff(se3::exp(xi + h), T); });
  checkClose(J, J_num, kJacAtol, kJacRtol, "d Exp / d xi");
}

RC_GTEST_PROP(Se3, LogJacobianMatchesCentralDifferences, ()) {
  const Isometry3d T = se3::exp(*test::genTangent(test::genAngleForLog()));
  Matrix6d J;
  const Vector6d xi = se3::log(T, &J);
  test::tagAngle(xi.head<3>().norm());
  const Matrix6d J_num = test::numericJacobian<6, 6>(
      [&](const Vector6d& h) { return Vector6d(se3::log(T * se3::exp(h)) - xi); });
  checkClose(J, J_num, kJacAtol, kJacRtol, "d Log / d T");
}

RC_GTEST_PROP(Se3, BoxplusJacobiansMatchCentralDifferences, ()) {
  const Isometry3d T = *test::genPose();
  const Vector6d d = *test::genTangent(test::genAngle(3.0 * kPi));
  Matrix6d J_T, J_d;
  const Isometry3d out = se3::boxplus(T, d, &J_T, &J_d);
  test::tagAngle(d.head<3>().norm());
  const Matrix6d J_T_num = test::numericJacobian<6, 6>(
      [&](const Vector6d& h) { return poseDiff(se3::boxplus(T * se3::exp(h), d), out); });
  const Matrix6d J_d_num = test::numericJacobian<6, 6>(
      [&](const Vector6d& h) { return poseDiff(se3::boxplus(T, d + h), out); });
  checkClose(J_T, J_T_num, kJacAtol, kJacRtol, "d boxplus / d T");
  checkClose(J_d, J_d_num, kJacAtol, kJacRtol, "d boxplus / d d");
}

RC_GTEST_PROP(Se3, BoxminusJacobiansMatchCentralDifferences, ()) {
  const Isometry3d T_b = *test::genPose();
  const Isometry3d T_a = T_b * se3::exp(*test::genTangent(test::genAngleForLog()));
  Matrix6d J_a, J_b;
  const Vector6d delta = se3::boxminus(T_a, T_b, &J_a, &J_b);
  test::tagAngle(delta.head<3>().norm());
  const Matrix6d J_a_num = test::numericJacobian<6, 6>(
      [&](const Vector6d& h) { return Vector6d(se3::boxminus(T_a * se3::exp(h), T_b) - delta); });
  const Matrix6d J_b_num = test::numericJacobian<6, 6>(
      [&](const Vector6d& h) { return Vector6d(se3::boxminus(T_a, T_b * se3::exp(h)) - delta); });
  checkClose(J_a, J_a_num, kJacAtol, kJacRtol, "d boxminus / d T_a");
  checkClose(J_b, J_b_num, kJacAtol, kJacRtol, "d boxminus / d T_b");
}

RC_GTEST_PROP(Se3, ActJacobiansMatchCentralDifferences, ()) {
  const Isometry3d T = *test::genPose();
  const Vector3d p = *test::genTranslation();
  Eigen::Matrix<double, 3, 6> J_T;
  Matrix3d J_p;
  const Vector3d out = se3::act(T, p, &J_T, &J_p);
  test::tagAngle(so3::log(T.linear()).norm());
  RC_ASSERT((out - T * p).norm() <= 1e-13);
  const Eigen::Matrix<double, 3, 6> J_T_num = test::numericJacobian<3, 6>(
      [&](const Vector6d& h) { return Vector3d(se3::act(T * se3::exp(h), p) - out); });
  const Matrix3d J_p_num = test::numericJacobian<3, 3>(
      [&](const Vector3d& h) { return Vector3d(se3::act(T, p + h) - out); });
  checkClose(J_T, J_T_num, kJacAtol, kJacRtol, "d (T p) / d T");
  checkClose(J_p, J_p_num, kJacAtol, kJacRtol, "d (T p) / d p");
}

RC_GTEST_PROP(Se3, InverseAndComposeJacobiansMatchCentralDifferences, ()) {
  const Isometry3d T_a = *test::genPose();
  const Isometry3d T_b = *test::genPose();
  test::tagAngle(so3::log(T_a.linear()).norm());
  Matrix6d J_inv, J_a, J_b;
  const Isometry3d T_inv = se3::inverse(T_a, &J_inv);
  checkClose(T_inv.matrix(), T_a.inverse().matrix(), 1e-13, 0.0, "inverse");
  const Isometry3d T_ab = se3::compose(T_a, T_b, &J_a, &J_b);
  const Matrix6d J_inv_num = test::numericJacobian<6, 6>(
      [&](const Vector6d& h) { return poseDiff(se3::inverse(T_a * se3::exp(h)), T_inv); });
  const Matrix6d J_a_num = test::numericJacobian<6, 6>(
      [&](const Vector6d& h) { return poseDiff(se3::compose(T_a * se3::exp(h), T_b), T_ab); });
  const Matrix6d J_b_num = test::numericJacobian<6, 6>(
      [&](const Vector6d& h) { return poseDiff(se3::compose(T_a, T_b * se3::exp(h)), T_ab); });
  checkClose(J_inv, J_inv_num, kJacAtol, kJacRtol, "d T^-1 / d T");
  checkClose(J_a, J_a_num, kJacAtol, kJacRtol, "d (T_a T_b) / d T_a");
  checkClose(J_b, J_b_num, kJacAtol, kJacRtol, "d (T_a T_b) / d T_b");
}

// ---------------------------------------------------------------- fixed values

TEST(Se3Fixed, PureTranslationAndHalfTurn) {
  Vector6d xi;
  xi << 0, 0, 0, 1, 2, 3;
  const Isometry3d T = se3::exp(xi);
  EXPECT_EQ(T.linear(), Matrix3d::Identity());
  EXPECT_EQ(T.translation(), Vector3d(1, 2, 3));
  EXPECT_EQ(se3::log(T), xi);

  // A half turn about z with rho along z: a screw, translation = rho (Jl leaves the axis alone).
  xi << 0, 0, kPi, 0, 0, 2;
  const Isometry3d S = se3::exp(xi);
  EXPECT_LT((S.translation() - Vector3d(0, 0, 2)).norm(), 1e-15);
  EXPECT_LT((S * Vector3d(1, 0, 0) - Vector3d(-1, 0, 2)).norm(), 1e-15);
  const Vector6d back = se3::log(S);
  EXPECT_NEAR(std::abs(back(2)), kPi, 1e-15);
}

TEST(Se3Fixed, TinyAngleWithTranslation) {
  Vector6d xi;
  xi << 1e-12, 0, 0, 0, 1, 0;
  const Isometry3d T = se3::exp(xi);
  // Jl(theta) rho = rho + theta x rho / 2 to first order.
  EXPECT_LT((T.translation() - Vector3d(0, 1, 0.5e-12)).norm(), 1e-20);
  EXPECT_LT((se3::log(T) - xi).norm(), 1e-20);
  EXPECT_EQ(se3::rightJacobian(Vector6d::Zero()), Matrix6d::Identity());
}

TEST(Se3Fixed, QCoefficientsMatchLongDoubleAcrossTheSeriesSwitch) {
  for (const double theta : {0.5, 0.75, 1.0 - 1e-9, 1.0, 1.0 + 1e-9, 1.5, 2.5, 3.1}) {
    const long double t = theta;
    const long double t2 = t * t;
    const long double q2 = (t2 + 2.0L * std::cos(t) - 2.0L) / (2.0L * t2 * t2);
    const long double q3 = (2.0L * t - 3.0L * std::sin(t) + t * std::cos(t)) / (2.0L * t2 * t2 * t);
    // Just above the switch the double closed forms still cancel to ~1e-14 relative.
    EXPECT_NEAR(se3::detail::q2Coefficient(theta), q2, 1e-14 * q2) << theta;
    EXPECT_NEAR(se3::detail::q3Coefficient(theta), q3, 5e-14 * q3) << theta;
  }
}

}  // namespace
}  // namespace omnilivo
