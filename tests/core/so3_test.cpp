// SO(3): round trips, Jacobian identities and every analytic Jacobian against central
// differences on the manifold, at identity, tiny angles, random rotations and near pi.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>

#include "estimator/core/so3.h"
#include "tests/core/lie_test_util.h"

namespace omnilivo {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using test::checkClose;
using test::kJacAtol;
using test::kJacRtol;
using test::kPi;

// ---------------------------------------------------------------- algebra and round trips

RC_GTEST_PROP(So3, HatVeeRoundTripAndCrossProduct, ()) {
  const Vector3d w = *test::genRotationVector(test::genAngle(10.0));
  const Vector3d v = *test::genTranslation();
  test::tagAngle(w.norm());
  RC_ASSERT(so3::vee(so3::hat(w)) == w);
  checkClose(so3::hat(w) * v, w.cross(v), 1e-12, 1e-12, "hat(w) v = w x v");
  checkClose(so3::hat(w).transpose(), -so3::hat(w), 0.0, 0.0, "hat is skew");
}

RC_GTEST_PROP(So3, ExpIsARotationAndMatchesMatrixExponential, ()) {
  const Vector3d w = *test::genRotationVector(test::genAngle(3.0 * kPi));
  const Matrix3d R = so3::exp(w);
  test::tagAngle(w.norm());
  checkClose(R.transpose() * R, Matrix3d::Identity(), 1e-14, 0.0, "R^T R = I");
  RC_ASSERT(std::abs(R.determinant() - 1.0) < 1e-14);
  const Matrix3d W = so3::hat(w);
  checkClose(R, Matrix3d(W.exp()), 1e-13, 0.0, "Rodrigues = matrix exponential");
}

// exp writes I + a W + b W^2 entry by entry (so3.h); the matrix form with the product W * W
// gives the same bits, the Jacobian too.
RC_GTEST_PROP(So3, ExpEntriesEqualTheMatrixFormBitForBit, ()) {
  const Vector3d w = *test::genRotationVector(test::genAngle(3.0 * kPi));
  test::tagAngle(w.norm());
  const double theta = w.norm();
  const Matrix3d W = so3::hat(w);
  const Matrix3d W2 = W * W;
  const double b = so3::detail::oneMinusCosOverT2(theta);
  const Matrix3d R_expected = Matrix3d::Identity() + so3::detail::sinc(theta) * W + b * W2;
  const Matrix3d J_expected =
      Matrix3d::Identity() - b * W + so3::detail::tMinusSinOverT3(theta) * W2;
  Matrix3d J;
  const Matrix3d R = so3::exp(w, &J);
  RC_ASSERT(R == R_expected);
  RC_ASSERT(J == J_expected);
}

RC_GTEST_PROP(So3, ExpOfLogIsIdentity, ()) {
  const Matrix3d R = *test::genRotation();
  const Vector3d w = so3::log(R);
  test::tagAngle(w.norm());
  RC_ASSERT(w.norm() <= kPi + 1e-15);
  checkClose(so3::exp(w), R, 1e-14, 0.0, "Exp(Log(R))");
}

RC_GTEST_PROP(So3, LogOfExpIsIdentityBelowPi, ()) {
  const Vector3d w = *test::genRotationVector();
  const Vector3d w_back = so3::log(so3::exp(w));
  test::tagAngle(w.norm());
  if (std::abs(w.norm() - kPi) < 1e-14) {
    // Both +w and -w are logarithms of a half turn.
    const Vector3d w_signed = w_back.dot(w) >= 0.0 ? w : Vector3d(-w);
    checkClose(w_back, w_signed, 1e-14, 0.0, "Log(Exp(w)) at pi, up to sign");
  } else {
    // Including pi - 1e-10: the axis comes from the symmetric part there.
    checkClose(w_back, w, 1e-14, 1e-14, "Log(Exp(w))");
  }
}

RC_GTEST_PROP(So3, BoxplusBoxminusRoundTrip, ()) {
  const Matrix3d R = *test::genRotation();
  const Vector3d d = *test::genRotationVector(test::genAngle(kPi, {1e-6, 1e-3}));
  test::tagAngle(d.norm());
  checkClose(so3::boxminus(so3::boxplus(R, d), R), d, 1e-12, 1e-12, "(R [+] d) [-] R = d");
  const Matrix3d R_b = *test::genRotation();
  checkClose(so3::boxplus(R_b, so3::boxminus(R, R_b)), R, 1e-13, 0.0, "R_b [+] (R [-] R_b) = R");
}

RC_GTEST_PROP(So3, NormalizeProjectsOntoTheNearestRotation, ()) {
  const Matrix3d R = *test::genRotation();
  test::tagAngle(so3::log(R).norm());
  checkClose(so3::normalize(R), R, 1e-14, 0.0, "normalize(R) = R");
  // A drifted rotation (symmetric error, as from accumulated products) comes back orthonormal.
  const Vector3d e = *test::genTranslation();
  const Matrix3d drift = R * (Matrix3d::Identity() + 1e-7 * (e * e.transpose()));
  const Matrix3d R_n = so3::normalize(drift);
  checkClose(R_n.transpose() * R_n, Matrix3d::Identity(), 1e-14, 0.0, "orthonormal");
  RC_ASSERT(std::abs(R_n.determinant() - 1.0) < 1e-14);
  checkClose(R_n, R, 1e-12, 0.0, "polar factor of R (I + sym) is R");
}

// ---------------------------------------------------------------- Jacobian identities

RC_GTEST_PROP(So3, JacobiansTimesInversesAreIdentity, ()) {
  // Jr is invertible for |w| < 2 pi; go beyond pi too.
  const Vector3d w = *test::genRotationVector(test::genAngle(2.0 * kPi - 0.5));
  test::tagAngle(w.norm());
  checkClose(so3::rightJacobian(w) * so3::rightJacobianInverse(w), Matrix3d::Identity(), 1e-12, 0.0,
             "Jr Jr^-1");
  checkClose(so3::leftJacobian(w) * so3::leftJacobianInverse(w), Matrix3d::Identity(), 1e-12, 0.0,
             "Jl Jl^-1");
}

RC_GTEST_PROP(So3, LeftJacobianIsRightJacobianOfMinus, ()) {
  const Vector3d w = *test::genRotationVector(test::genAngle(2.0 * kPi - 0.5));
  test::tagAngle(w.norm());
  checkClose(so3::leftJacobian(w), so3::rightJacobian(-w), 1e-15, 0.0, "Jl(w) = Jr(-w)");
  checkClose(so3::leftJacobianInverse(w), so3::rightJacobianInverse(-w), 1e-15, 0.0,
             "Jl^-1(w) = Jr^-1(-w)");
  checkClose(so3::leftJacobian(w), Matrix3d(so3::exp(w) * so3::rightJacobian(w)), 1e-14, 0.0,
             "Jl(w) = Exp(w) Jr(w)");
}

// ---------------------------------------------------------------- Jacobians vs. differences

RC_GTEST_PROP(So3, ExpJacobianMatchesCentralDifferences, ()) {
  const Vector3d w = *test::genRotationVector(test::genAngle(3.0 * kPi));
  Matrix3d J;
  const Matrix3d R = so3::exp(w, &J);
  test::tagAngle(w.norm());
  const Matrix3d J_num = test::numericJacobian<3, 3>(
      [&](const Vector3d& h) { return so3::log(R.transpose() * so3::exp(w + h)); });
  checkClose(J, J_num, kJacAtol, kJacRtol, "d Exp / d w");
  checkClose(J, so3::rightJacobian(w), 1e-15, 0.0, "exp's J = rightJacobian");
}

RC_GTEST_PROP(So3, LogJacobianMatchesCentralDifferences, ()) {
  const Matrix3d R = so3::exp(*test::genRotationVector(test::genAngleForLog()));
  Matrix3d J;
  const Vector3d w = so3::log(R, &J);
  test::tagAngle(w.norm());
  const Matrix3d J_num = test::numericJacobian<3, 3>(
      [&](const Vector3d& h) { return Vector3d(so3::log(R * so3::exp(h)) - w); });
  checkClose(J, J_num, kJacAtol, kJacRtol, "d Log / d R");
}

RC_GTEST_PROP(So3, BoxplusJacobiansMatchCentralDifferences, ()) {
  const Matrix3d R = *test::genRotation();
  const Vector3d d = *test::genRotationVector(test::genAngle(3.0 * kPi));
  Matrix3d J_R, J_d;
  const Matrix3d out = so3::boxplus(R, d, &J_R, &J_d);
  test::tagAngle(d.norm());
  const Matrix3d J_R_num = test::numericJacobian<3, 3>([&](const Vector3d& h) {
    return so3::log(out.transpose() * so3::boxplus(R * so3::exp(h), d));
  });
  const Matrix3d J_d_num = test::numericJacobian<3, 3>(
      [&](const Vector3d& h) { return so3::log(out.transpose() * so3::boxplus(R, d + h)); });
  checkClose(J_R, J_R_num, kJacAtol, kJacRtol, "d boxplus / d R");
  checkClose(J_d, J_d_num, kJacAtol, kJacRtol, "d boxplus / d d");
}

RC_GTEST_PROP(So3, BoxminusJacobiansMatchCentralDifferences, ()) {
  const Matrix3d R_b = *test::genRotation();
  const Matrix3d R_a = R_b * so3::exp(*test::genRotationVector(test::genAngleForLog()));
  Matrix3d J_a, J_b;
  const Vector3d delta = so3::boxminus(R_a, R_b, &J_a, &J_b);
  test::tagAngle(delta.norm());
  const Matrix3d J_a_num = test::numericJacobian<3, 3>(
      [&](const Vector3d& h) { return Vector3d(so3::boxminus(R_a * so3::exp(h), R_b) - delta); });
  const Matrix3d J_b_num = test::numericJacobian<3, 3>(
      [&](const Vector3d& h) { return Vector3d(so3::boxminus(R_a, R_b * so3::exp(h)) - delta); });
  checkClose(J_a, J_a_num, kJacAtol, kJacRtol, "d boxminus / d R_a");
  checkClose(J_b, J_b_num, kJacAtol, kJacRtol, "d boxminus / d R_b");
}

RC_GTEST_PROP(So3, ActJacobiansMatchCentralDifferences, ()) {
  const Matrix3d R = *test::genRotation();
  const Vector3d p = *test::genTranslation();
  Matrix3d J_R, J_p;
  const Vector3d out = so3::act(R, p, &J_R, &J_p);
  test::tagAngle(so3::log(R).norm());
  const Matrix3d J_R_num = test::numericJacobian<3, 3>(
      [&](const Vector3d& h) { return Vector3d(so3::act(R * so3::exp(h), p) - out); });
  const Matrix3d J_p_num = test::numericJacobian<3, 3>(
      [&](const Vector3d& h) { return Vector3d(so3::act(R, p + h) - out); });
  checkClose(J_R, J_R_num, kJacAtol, kJacRtol, "d (R p) / d R");
  checkClose(J_p, J_p_num, kJacAtol, kJacRtol, "d (R p) / d p");
}

// ---------------------------------------------------------------- fixed values

TEST(So3Fixed, HalfTurnAboutX) {
  const Matrix3d R = so3::exp(Vector3d(kPi, 0, 0));
  EXPECT_TRUE(R.isApprox(Vector3d(1, -1, -1).asDiagonal().toDenseMatrix(), 1e-15));
  const Vector3d w = so3::log(Vector3d(1, -1, -1).asDiagonal().toDenseMatrix());
  EXPECT_NEAR(std::abs(w.x()), kPi, 1e-15);
  EXPECT_EQ(w.y(), 0.0);
  EXPECT_EQ(w.z(), 0.0);
}

TEST(So3Fixed, HalfTurnAboutDiagonalAndJustBelow) {
  const Vector3d a = Vector3d(1, 1, 0).normalized();
  const Matrix3d R_pi = 2.0 * a * a.transpose() - Matrix3d::Identity();
  const Vector3d w_pi = so3::log(R_pi);
  EXPECT_NEAR(w_pi.norm(), kPi, 1e-15);
  EXPECT_NEAR(std::abs(w_pi.normalized().dot(a)), 1.0, 1e-15);
  const Vector3d w = (kPi - 1e-8) * a;
  EXPECT_LT((so3::log(so3::exp(w)) - w).norm(), 1e-14);
}

TEST(So3Fixed, QuarterTurnAboutZ) {
  const Matrix3d R = so3::exp(Vector3d(0, 0, kPi / 2));
  EXPECT_LT((R * Vector3d::UnitX() - Vector3d::UnitY()).norm(), 1e-15);
  EXPECT_LT((so3::log(R) - Vector3d(0, 0, kPi / 2)).norm(), 1e-15);
}

TEST(So3Fixed, TinyAngle) {
  const Vector3d w(1e-12, -2e-12, 3e-12);
  const Matrix3d R = so3::exp(w);
  EXPECT_TRUE(R.isApprox(Matrix3d::Identity() + so3::hat(w), 1e-16));
  EXPECT_LT((so3::log(R) - w).norm(), 1e-27);
  EXPECT_EQ(so3::exp(Vector3d::Zero()), Matrix3d::Identity());
  EXPECT_EQ(so3::log(Matrix3d::Identity()), Vector3d::Zero());
  EXPECT_EQ(so3::rightJacobian(Vector3d::Zero()), Matrix3d::Identity());
  EXPECT_EQ(so3::rightJacobianInverse(Vector3d::Zero()), Matrix3d::Identity());
}

TEST(So3Fixed, CoefficientsMatchLongDoubleAcrossTheSeriesSwitch) {
  // Long double closed forms are accurate to < 1e-16 relative for theta >= 0.5.
  for (const double theta : {0.5, 0.75, 1.0 - 1e-9, 1.0, 1.0 + 1e-9, 1.5, 2.5, 3.1}) {
    const long double t = theta;
    const long double sinc = std::sin(t) / t;
    const long double b = (1.0L - std::cos(t)) / (t * t);
    const long double d = (t - std::sin(t)) / (t * t * t);
    const long double e = 1.0L / (t * t) - (1.0L + std::cos(t)) / (2.0L * t * std::sin(t));
    EXPECT_NEAR(so3::detail::sinc(theta), sinc, 1e-15 * sinc) << theta;
    EXPECT_NEAR(so3::detail::oneMinusCosOverT2(theta), b, 1e-15 * b) << theta;
    EXPECT_NEAR(so3::detail::tMinusSinOverT3(theta), d, 2e-15 * d) << theta;
    EXPECT_NEAR(so3::detail::jrInverseCoefficient(theta), e, 2e-15 * e) << theta;
  }
}

TEST(So3Fixed, NonFiniteInputDoesNotCrash) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(so3::exp(Vector3d(nan, 0, 0)).allFinite());
  EXPECT_FALSE(so3::log(Matrix3d::Constant(nan)).allFinite());
  EXPECT_FALSE(so3::normalize(Matrix3d::Constant(nan)).allFinite());
}

}  // namespace
}  // namespace omnilivo
