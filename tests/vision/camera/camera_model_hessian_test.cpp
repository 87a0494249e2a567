// The projection's second derivative (camera_model_hessian.h) equals central differences of the
// analytic projection Jacobian, for random radtan and equidistant cameras, random points in the
// models' domain, and the fixed cases on and near the optical axis.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <array>
#include <cmath>

#include "estimator/vision/camera/camera_model.h"
#include "estimator/vision/camera/camera_model_hessian.h"
#include "tests/vision/vision_generators.h"

namespace omnilivo {
namespace {

using Hessian = std::array<Eigen::Matrix<double, 2, 3>, 3>;

bool usable(ProjectionStatus s) {
  return s == ProjectionStatus::kOk || s == ProjectionStatus::kOutsideImage;
}

// d J / d p_k by central differences of project()'s analytic Jacobian, step h = 1e-5 |p|.
bool numericHessian(const CameraModel& cam, const Eigen::Vector3d& p, Hessian* H) {
  const double h = 1e-5 * p.norm();
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d dp = Eigen::Vector3d::Zero();
    dp[k] = h;
    Eigen::Vector2d uv;
    Eigen::Matrix<double, 2, 3> J_plus, J_minus;
    if (!usable(cam.project(p + dp, &uv, &J_plus)) || !usable(cam.project(p - dp, &uv, &J_minus))) {
      return false;
    }
    (*H)[k] = (J_plus - J_minus) / (2 * h);
  }
  return true;
}

double maxDifference(const Hessian& a, const Hessian& b, double* scale) {
  double diff = 0.0;
  *scale = 0.0;
  for (int k = 0; k < 3; ++k) {
    diff = std::max(diff, (a[k] - b[k]).cwiseAbs().maxCoeff());
    *scale = std::max(*scale, a[k].cwiseAbs().maxCoeff());
  }
  return diff;
}

RC_GTEST_PROP(CameraModelHessian, EqualsCentralDifferencesOfTheJacobian, ()) {
  const CameraCalib calib = *vision_test::genRealisticCalib();
  const auto cam = vision_test::makeModelOrFail(calib);
  // A point in the field of view (up to ~60 deg off axis) at 0.1-50 m.
  const double z = *vision_test::genUniform(0.1, 50.0);
  const double ext = std::tan(vision_test::deg(60.0));
  const Eigen::Vector3d p(*vision_test::genUniform(-ext, ext) * z,
                          *vision_test::genUniform(-ext, ext) * z, z);
  Eigen::Vector2d uv;
  RC_PRE(usable(cam->project(p, &uv)));
  Hessian analytic, numeric;
  RC_ASSERT(projectionHessian(*cam, p, &analytic));
  RC_PRE(numericHessian(*cam, p, &numeric));
  double scale;
  const double diff = maxDifference(analytic, numeric, &scale);
  RC_LOG() << vision_test::describe(calib) << "\np=" << p.transpose() << " diff " << diff
           << " scale " << scale << "\n";
  RC_ASSERT(diff <= 1e-6 * scale + 1e-9);
}

// On the optical axis and close to it (the fisheye's 0/0 and its small-r series), both models.
TEST(CameraModelHessian, OnAndNearTheOpticalAxis) {
  for (const CameraCalib& calib : vision_test::opticalAxisCalibs()) {
    const auto cam = makeCameraModel(calib);
    ASSERT_NE(cam, nullptr);
    for (const Eigen::Vector3d& p :
         {Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(1e-9, -2e-9, 2), Eigen::Vector3d(1e-4, 3e-4, 1),
          Eigen::Vector3d(9e-4, -2e-4, 1), Eigen::Vector3d(1.1e-3, 0, 1),
          Eigen::Vector3d(0.3, -0.2, 1)}) {
      Hessian analytic, numeric;
      ASSERT_TRUE(projectionHessian(*cam, p, &analytic));
      ASSERT_TRUE(numericHessian(*cam, p, &numeric));
      double scale;
      const double diff = maxDifference(analytic, numeric, &scale);
      EXPECT_LE(diff, 1e-6 * scale + 1e-7)
          << static_cast<int>(calib.model) << " p " << p.transpose();
    }
  }
}

TEST(CameraModelHessian, RejectsPointsBehindOrNotFinite) {
  const auto cam = makeCameraModel(vision_test::makeCalib(CameraModelType::kPinholeRadtan, 320,
                                                          0.75, 90, 0.5, 0.5, 1.0, {0, 0, 0, 0}));
  Hessian H;
  EXPECT_FALSE(projectionHessian(*cam, Eigen::Vector3d(0, 0, -1), &H));
  EXPECT_FALSE(projectionHessian(*cam, Eigen::Vector3d(std::nan(""), 0, 1), &H));
}

}  // namespace
}  // namespace omnilivo
