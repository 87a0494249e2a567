// Point uncertainty: range/bearing structure in L and its transport to W (point_covariance.h).

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Eigenvalues>

#include "estimator/core/state.h"
#include "estimator/lidar/map/point_covariance.h"
#include "tests/core/lie_test_util.h"
#include "tests/lidar/lidar_test_util.h"

namespace omnilivo {
namespace {

using test::genRotation;
using test::genTranslation;
using test::genUniform;

rc::Gen<Eigen::Vector3d> genLidarPoint() {
  return rc::gen::map(rc::gen::tuple(test::genAxis(), genUniform(0.3, 80.0)),
                      [](const std::tuple<Eigen::Vector3d, double>& t) {
                        return Eigen::Vector3d(std::get<0>(t) * std::get<1>(t));
                      });
}

// sigma_r^2 along the beam, (r sin sigma_b)^2 on the two directions across it.
RC_GTEST_PROP(PointCovariance, RangeAlongBeamBearingAcross, ()) {
  const Eigen::Vector3d p_l = *genLidarPoint();
  PointNoiseConfig noise;
  noise.sigma_range_m = *genUniform(0.001, 0.1);
  noise.sigma_bearing_rad = *genUniform(1e-5, 0.01);
  const Eigen::Matrix3d C = lidarPointCovariance(p_l, noise);
  const double r = p_l.norm();
  const Eigen::Vector3d d = p_l / r;
  const double var_r = noise.sigma_range_m * noise.sigma_range_m;
  const double var_b = std::pow(r * std::sin(noise.sigma_bearing_rad), 2);
  RC_ASSERT((C - C.transpose()).norm() <= 1e-15 * C.norm());
  RC_ASSERT(std::abs(d.dot(C * d) - var_r) <= 1e-12 * (var_r + var_b));
  const Eigen::Matrix<double, 3, 2> B = test::tangentBasis(d);
  const Eigen::Matrix2d across = B.transpose() * C * B;
  RC_ASSERT((across - var_b * Eigen::Matrix2d::Identity()).norm() <= 1e-12 * (var_r + var_b));
  RC_ASSERT((B.transpose() * C * d).norm() <= 1e-12 * (var_r + var_b));
}

TEST(PointCovariance, ZeroRangeIsIsotropicRangeNoise) {
  PointNoiseConfig noise;
  const Eigen::Matrix3d C = lidarPointCovariance(Eigen::Vector3d::Zero(), noise);
  EXPECT_TRUE(C.isApprox(noise.sigma_range_m * noise.sigma_range_m * Eigen::Matrix3d::Identity()));
}

TEST(PointCovariance, ValidateNamesTheField) {
  PointNoiseConfig bad;
  bad.sigma_range_m = -1.0;
  ASSERT_TRUE(validate(bad).has_value());
  EXPECT_NE(validate(bad)->find("sigma_range_m"), std::string::npos);
  bad = PointNoiseConfig{};
  bad.sigma_bearing_rad = std::nan("");
  ASSERT_TRUE(validate(bad).has_value());
  EXPECT_NE(validate(bad)->find("sigma_bearing_rad"), std::string::npos);
  EXPECT_FALSE(validate(PointNoiseConfig{}).has_value());
}

// The world covariance equals J Σ J^T with J the central-difference Jacobian of
// p_w(x [+] dx) = R_w_b Exp(dθ) p_b + p_w_b + dp over the whole error state, plus the rotated
// sensor covariance; the pose covariance is read through the layout (with cameras present).
RC_GTEST_PROP(PointCovariance, WorldCovarianceMatchesNumericPoseJacobian, ()) {
  const int num_cameras = *rc::gen::inRange(0, 4);
  const StateLayout layout(num_cameras);
  NavState x;
  x.R_w_b = *genRotation();
  x.p_w = *genTranslation();
  x.tau.assign(num_cameras, 1.0);
  const Eigen::Matrix3d R_b_l = *genRotation();
  const Eigen::Vector3d t_b_l = *genTranslation();
  const Eigen::Vector3d p_l = *genLidarPoint();
  const Eigen::Vector3d p_b = R_b_l * p_l + t_b_l;

  // A random SPD full covariance (so rot-pos cross terms and other blocks are non-zero).
  Eigen::MatrixXd A(layout.dim(), layout.dim());
  for (int i = 0; i < A.size(); ++i) A(i) = *genUniform(-0.1, 0.1);
  const Eigen::MatrixXd P =
      A * A.transpose() + 1e-4 * Eigen::MatrixXd::Identity(A.rows(), A.rows());

  const Eigen::Matrix3d cov_l = lidarPointCovariance(p_l, PointNoiseConfig{});
  const Eigen::Matrix<double, 6, 6> cov_pose = poseCovariance(P, layout);
  const Eigen::Matrix3d cov_w = worldPointCovariance(cov_l, R_b_l, p_b, x.R_w_b, &cov_pose);

  const Eigen::MatrixXd J = test::numericStateJacobian(
      x, layout, [&](const NavState& xs) { return Eigen::VectorXd(xs.R_w_b * p_b + xs.p_w); });
  const Eigen::Matrix3d R_w_l = x.R_w_b * R_b_l;
  const Eigen::Matrix3d expected = R_w_l * cov_l * R_w_l.transpose() + J * P * J.transpose();
  test::checkClose(cov_w, expected, 1e-7 * (1.0 + expected.norm()), 1e-6, "cov_w");
  RC_ASSERT(cov_w == cov_w.transpose());  // symmetric exactly (the plane fit sums these)
  // The per-scan form with the sensor part on its own gives the same.
  Eigen::Matrix3d sensor_part;
  const Eigen::Matrix3d cov_w2 =
      WorldPointCovariance(R_b_l, x.R_w_b, &cov_pose)(cov_l, p_b, &sensor_part);
  RC_ASSERT(cov_w2 == cov_w);
  test::checkClose(sensor_part, Eigen::Matrix3d(R_w_l * cov_l * R_w_l.transpose()), 1e-15, 1e-9,
                   "sensor part");

  // Without the pose covariance only the rotated sensor covariance remains.
  const Eigen::Matrix3d cov_sensor = worldPointCovariance(cov_l, R_b_l, p_b, x.R_w_b);
  test::checkClose(cov_sensor, Eigen::Matrix3d(R_w_l * cov_l * R_w_l.transpose()), 1e-15, 1e-9,
                   "cov_sensor");
}

}  // namespace
}  // namespace omnilivo
