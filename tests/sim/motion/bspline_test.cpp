// Properties of the cumulative cubic SE(3) B-spline: analytic derivatives equal central
// differences, C2 continuity across knots, knot interpolation.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "estimator/core/so3.h"
#include "sim/motion/bspline_se3.h"
#include "tests/sim/motion/motion_gen.h"

namespace omnilivo {
namespace {

using motion_test::randomSpline;
using motion_test::real;

/// Body rate from orientations at t -+ h: Log(R(t-h)^T R(t+h)) / 2h (second order in h).
Eigen::Vector3d numericOmega(const BSplineSE3& s, double t, double h) {
  return so3::log(s.evaluate(t - h).R_w_b.transpose() * s.evaluate(t + h).R_w_b) / (2.0 * h);
}

/// A time strictly inside a segment (u in [0.02, 0.98]) so central differences do not straddle
/// a knot, where the third derivative jumps.
double interiorTime(const BSplineSE3& s) {
  const int seg = *rc::gen::inRange(0, s.num_segments());
  return s.t_min() + (seg + real(0.02, 0.98)) * s.dt();
}

bool near(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double rel) {
  return (a - b).norm() <= rel * (1.0 + b.norm());
}

RC_GTEST_PROP(BSplineSE3, VelocityAndAccelerationMatchCentralDifferences, ()) {
  const BSplineSE3 s = randomSpline(4, 10, 1.0);
  const double t = interiorTime(s);
  const double h = 1e-5 * s.dt();
  const PoseDerivatives x = s.evaluate(t);
  const Eigen::Vector3d v_num = (s.evaluate(t + h).p_w - s.evaluate(t - h).p_w) / (2.0 * h);
  const Eigen::Vector3d a_num = (s.evaluate(t + h).v_w - s.evaluate(t - h).v_w) / (2.0 * h);
  RC_ASSERT(near(x.v_w, v_num, 1e-6));
  RC_ASSERT(near(x.a_w, a_num, 1e-6));
}

RC_GTEST_PROP(BSplineSE3, AngularVelocityAndAccelerationMatchCentralDifferences, ()) {
  const BSplineSE3 s = randomSpline(4, 10, 1.2);
  const double t = interiorTime(s);
  const double h = 1e-5 * s.dt();
  const PoseDerivatives x = s.evaluate(t);
  const Eigen::Vector3d w_num = numericOmega(s, t, h);
  const Eigen::Vector3d alpha_num =
      (s.evaluate(t + h).omega_b - s.evaluate(t - h).omega_b) / (2.0 * h);
  RC_ASSERT(near(x.omega_b, w_num, 1e-6));
  RC_ASSERT(near(x.alpha_b, alpha_num, 1e-6));
  RC_ASSERT((x.R_w_b.transpose() * x.R_w_b - Eigen::Matrix3d::Identity()).norm() < 1e-12);
}

RC_GTEST_PROP(BSplineSE3, C2ContinuousAcrossKnots, ()) {
  const BSplineSE3 s = randomSpline(5, 10, 1.2);
  const int seg = *rc::gen::inRange(0, s.num_segments() - 1);
  const PoseDerivatives left = s.evaluateSegment(seg, 1.0);
  const PoseDerivatives right = s.evaluateSegment(seg + 1, 0.0);
  RC_ASSERT(near(left.p_w, right.p_w, 1e-12));
  RC_ASSERT(near(left.v_w, right.v_w, 1e-12));
  RC_ASSERT(near(left.a_w, right.a_w, 1e-12));
  RC_ASSERT(so3::log(left.R_w_b.transpose() * right.R_w_b).norm() < 1e-12);
  RC_ASSERT(near(left.omega_b, right.omega_b, 1e-10));
  RC_ASSERT(near(left.alpha_b, right.alpha_b, 1e-10));
}

RC_GTEST_PROP(BSplineSE3, InterpolateKnotsPassesThroughEveryKnot, ()) {
  const int K = *rc::gen::inRange(2, 40);
  const double dt = real(0.02, 0.5);
  std::vector<Eigen::Matrix3d> R(K);
  std::vector<Eigen::Vector3d> p(K);
  R[0] = so3::exp(motion_test::vec(-3.0, 3.0));
  p[0] = motion_test::vec(-5.0, 5.0);
  for (int k = 1; k < K; ++k) {
    R[k] = R[k - 1] * so3::exp(motion_test::vec(-0.4, 0.4));
    p[k] = p[k - 1] + motion_test::vec(-1.0, 1.0);
  }
  const Result<BSplineSE3> s = BSplineSE3::interpolateKnots(1.0, dt, R, p);
  RC_ASSERT(s.ok());
  RC_ASSERT(s->num_segments() == std::max(K - 1, 1));
  for (int k = 0; k < K; ++k) {
    const PoseDerivatives x = s->evaluate(1.0 + k * dt);
    RC_ASSERT((x.p_w - p[k]).norm() < 1e-9 * (1.0 + p[k].norm()));
    RC_ASSERT(so3::log(x.R_w_b.transpose() * R[k]).norm() < 1e-9);
  }
}

TEST(BSplineSE3, ConstantControlPointsGiveARestingSpline) {
  const std::vector<Eigen::Matrix3d> R(6, so3::exp(Eigen::Vector3d(0.3, -0.2, 1.0)));
  const std::vector<Eigen::Vector3d> p(6, Eigen::Vector3d(1, 2, 3));
  const BSplineSE3 s = BSplineSE3::create(0.0, 0.1, R, p).value();
  const PoseDerivatives x = s.evaluate(0.17);
  EXPECT_LT((x.p_w - p[0]).norm(), 1e-12);
  EXPECT_LT(x.v_w.norm() + x.a_w.norm() + x.omega_b.norm() + x.alpha_b.norm(), 1e-12);
  EXPECT_NEAR(s.t_max(), 0.3, 1e-12);
}

TEST(BSplineSE3, RejectsBadInput) {
  const std::vector<Eigen::Matrix3d> R(3, Eigen::Matrix3d::Identity());
  const std::vector<Eigen::Vector3d> p(3, Eigen::Vector3d::Zero());
  EXPECT_FALSE(BSplineSE3::create(0.0, 0.1, R, p).ok());  // too few
  const std::vector<Eigen::Matrix3d> R4(4, Eigen::Matrix3d::Identity());
  const std::vector<Eigen::Vector3d> p4(4, Eigen::Vector3d::Zero());
  EXPECT_FALSE(BSplineSE3::create(0.0, 0.0, R4, p4).ok());  // dt
  EXPECT_FALSE(BSplineSE3::create(0.0, 0.1, R4, p).ok());   // size mismatch
  EXPECT_FALSE(BSplineSE3::interpolateKnots(0.0, 0.1, {Eigen::Matrix3d::Identity()},
                                            {Eigen::Vector3d::Zero()})
                   .ok());
}

}  // namespace
}  // namespace omnilivo
