// Camera models: round trip, analytic Jacobians, status of points behind / outside / beyond the
// lens model's fold, factory validation.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <limits>

#include "estimator/vision/camera/camera_model.h"
#include "estimator/vision/camera/pinhole_equidistant.h"
#include "estimator/vision/camera/pinhole_radtan.h"
#include "tests/vision/vision_generators.h"

namespace omnilivo {
namespace {

using vision_test::angleBetween;
using vision_test::describe;
using vision_test::genUniform;

// A point whose undistorted normalised coordinates cover the image and a margin beyond it.
rc::Gen<Eigen::Vector3d> genPointNearFov(const CameraCalib& c, double margin) {
  // Undistorted half extents are at most tan(60 deg) for these generators; cover them generously.
  const double ext = std::tan(vision_test::deg(62.0)) * margin;
  return rc::gen::map(
      rc::gen::tuple(genUniform(-ext, ext), genUniform(-ext, ext), genUniform(0.05, 100.0)),
      [](const std::tuple<double, double, double>& t) {
        const double z = std::get<2>(t);
        return Eigen::Vector3d(std::get<0>(t) * z, std::get<1>(t) * z, z);
      });
}

Eigen::Matrix<double, 2, 3> numericJacobian(const CameraModel& cam, const Eigen::Vector3d& p) {
  Eigen::Matrix<double, 2, 3> J;
  const double h = 1e-6 * std::max(1.0, p.norm());
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d dp = Eigen::Vector3d::Zero();
    dp[k] = h;
    Eigen::Vector2d up, um;
    cam.project(p + dp, &up);
    cam.project(p - dp, &um);
    J.col(k) = (up - um) / (2 * h);
  }
  return J;
}

// unproject(project(p)) lies on p's ray for points in front and inside the image.
RC_GTEST_PROP(CameraModel, RoundTripInsideImage, ()) {
  const CameraCalib calib = *vision_test::genRealisticCalib();
  const auto cam = vision_test::makeModelOrFail(calib);
  const Eigen::Vector3d p = *genPointNearFov(calib, 1.0);
  Eigen::Vector2d uv;
  RC_PRE(cam->project(p, &uv) == ProjectionStatus::kOk);
  RC_ASSERT(cam->inImage(uv));
  Eigen::Vector3d f;
  RC_ASSERT(cam->unproject(uv, &f));
  RC_ASSERT(std::abs(f.norm() - 1.0) < 1e-12);
  RC_ASSERT(f.z() > 0.0);
  const double angle = angleBetween(f, p);
  RC_LOG() << describe(calib) << " p=" << p.transpose() << " angle=" << angle << "\n";
  RC_ASSERT(angle < 1e-9);
}

// Every pixel of a realistic camera's border (and a band 2% beyond it) unprojects, and projects
// back onto itself: the lens model is invertible over the whole image.
RC_GTEST_PROP(CameraModel, RealisticCamerasUnprojectWholeBorder, ()) {
  const CameraCalib calib = *vision_test::genRealisticCalib(64, 640);
  const auto cam = vision_test::makeModelOrFail(calib);
  const double mu = 0.02 * calib.width, mv = 0.02 * calib.height;
  const int n = 64;
  for (int side = 0; side < 4; ++side) {
    for (int k = 0; k <= n; ++k) {
      const double s = static_cast<double>(k) / n;
      const double u0 = -mu + s * (calib.width - 1 + 2 * mu);
      const double v0 = -mv + s * (calib.height - 1 + 2 * mv);
      const Eigen::Vector2d uv = side == 0   ? Eigen::Vector2d(u0, -mv)
                                 : side == 1 ? Eigen::Vector2d(u0, calib.height - 1 + mv)
                                 : side == 2 ? Eigen::Vector2d(-mu, v0)
                                             : Eigen::Vector2d(calib.width - 1 + mu, v0);
      Eigen::Vector3d f;
      const bool unprojected = cam->unproject(uv, &f);
      if (!unprojected) RC_LOG() << describe(calib) << " uv=" << uv.transpose() << "\n";
      RC_ASSERT(unprojected);
      Eigen::Vector2d uv_back;
      RC_ASSERT(cam->project(f * 3.0, &uv_back) == ProjectionStatus::kOutsideImage);
      RC_ASSERT((uv_back - uv).norm() < 1e-7);
    }
  }
}

// Pixels outside the image unproject to rays that project back outside, never kOk.
RC_GTEST_PROP(CameraModel, OutsidePixelsAreReportedOutside, ()) {
  const CameraCalib calib = *vision_test::genRealisticCalib();
  const auto cam = vision_test::makeModelOrFail(calib);
  const double w = calib.width - 1, h = calib.height - 1;
  // Band of up to 2% beyond one edge (or a corner).
  const int where = *vision_test::genInt(0, 8);
  const double du = *genUniform(1e-3, 0.02 * calib.width),
               dv = *genUniform(1e-3, 0.02 * calib.height);
  const double u_in = *genUniform(0, w), v_in = *genUniform(0, h);
  const double u_left = -du, u_right = w + du, v_top = -dv, v_bottom = h + dv;
  const Eigen::Vector2d uv_out[8] = {{u_left, v_in},     {u_right, v_in},    {u_in, v_top},
                                     {u_in, v_bottom},   {u_left, v_top},    {u_right, v_top},
                                     {u_left, v_bottom}, {u_right, v_bottom}};
  const Eigen::Vector2d uv = uv_out[where];
  Eigen::Vector3d f;
  RC_ASSERT(cam->unproject(uv, &f));
  const double depth = *genUniform(0.1, 100.0);
  Eigen::Vector2d uv_back;
  RC_ASSERT(cam->project(f * depth, &uv_back) == ProjectionStatus::kOutsideImage);
  RC_ASSERT((uv_back - uv).norm() < 1e-7);
  RC_ASSERT(!cam->inImage(uv_back));
}

// The border shrinks the accepted region: a pixel within `border` of an edge is kOutsideImage.
RC_GTEST_PROP(CameraModel, BorderIsHonoured, ()) {
  const CameraCalib calib = *vision_test::genRealisticCalib();
  const auto cam = vision_test::makeModelOrFail(calib);
  const double border = *genUniform(1.0, 10.0);
  const double u = *genUniform(0, calib.width - 1), v = *genUniform(0, calib.height - 1);
  Eigen::Vector3d f;
  RC_ASSERT(cam->unproject(Eigen::Vector2d(u, v), &f));
  Eigen::Vector2d uv;
  const ProjectionStatus s = cam->project(f * 2.0, &uv, nullptr, border);
  const bool inside =
      u >= border && v >= border && u <= calib.width - 1 - border && v <= calib.height - 1 - border;
  // Skip points within round-off of the border line.
  RC_PRE(std::min({std::abs(u - border), std::abs(v - border),
                   std::abs(u - (calib.width - 1 - border)),
                   std::abs(v - (calib.height - 1 - border))}) > 1e-6);
  RC_ASSERT(s == (inside ? ProjectionStatus::kOk : ProjectionStatus::kOutsideImage));
}

// Points behind (or too close to) the camera plane are kBehind; never a projection.
RC_GTEST_PROP(CameraModel, PointsBehindAreBehind, ()) {
  const CameraCalib calib = *vision_test::genRealisticCalib();
  const auto cam = vision_test::makeModelOrFail(calib);
  const double z = *rc::gen::oneOf(genUniform(-100.0, 0.0),
                                   rc::gen::element(0.0, -0.0, 0.5 * CameraModel::kMinDepth));
  const Eigen::Vector3d p(*genUniform(-50, 50), *genUniform(-50, 50), z);
  Eigen::Vector2d uv;
  RC_ASSERT(cam->project(p, &uv) == ProjectionStatus::kBehind);
}

// Any point in front: kOk implies inside the image and on the ray of the pixel's unprojection,
// also for lenses whose radial map folds inside the image (the aliased rays must not be kOk).
RC_GTEST_PROP(CameraModel, NeverASilentProjection, ()) {
  const CameraCalib calib =
      *rc::gen::oneOf(vision_test::genRealisticCalib(), vision_test::genFoldingRadtanCalib());
  const auto cam = vision_test::makeModelOrFail(calib);
  const Eigen::Vector3d p = *rc::gen::oneOf(
      genPointNearFov(calib, 0.8), genPointNearFov(calib, 2.0), genPointNearFov(calib, 20.0));
  Eigen::Vector2d uv;
  const ProjectionStatus s = cam->project(p, &uv);
  RC_CLASSIFY(s == ProjectionStatus::kOk, "ok");
  RC_CLASSIFY(s == ProjectionStatus::kOutsideImage, "outside");
  RC_CLASSIFY(s == ProjectionStatus::kInvalid, "beyond model");
  RC_ASSERT(s != ProjectionStatus::kBehind);
  if (s == ProjectionStatus::kOk || s == ProjectionStatus::kOutsideImage) {
    RC_ASSERT(cam->inImage(uv) == (s == ProjectionStatus::kOk));
    Eigen::Vector3d f;
    if (cam->unproject(uv, &f)) {
      RC_LOG() << describe(calib) << " p=" << p.transpose() << "\n";
      RC_ASSERT(angleBetween(f, p) < 1e-9);
    } else {
      RC_ASSERT(s == ProjectionStatus::kOutsideImage);  // only far outside may fail to invert
    }
  }
}

// The analytic J_uv_p matches central differences for points in the model's domain.
RC_GTEST_PROP(CameraModel, JacobianMatchesCentralDifferences, ()) {
  const CameraCalib calib = *vision_test::genRealisticCalib();
  const auto cam = vision_test::makeModelOrFail(calib);
  const Eigen::Vector3d p = *genPointNearFov(calib, 1.5);
  Eigen::Vector2d uv;
  Eigen::Matrix<double, 2, 3> J;
  const ProjectionStatus s = cam->project(p, &uv, &J);
  RC_PRE(s == ProjectionStatus::kOk || s == ProjectionStatus::kOutsideImage);
  Eigen::Vector2d uv_no_j;
  RC_ASSERT(cam->project(p, &uv_no_j) == s);
  RC_ASSERT(uv_no_j == uv);
  const Eigen::Matrix<double, 2, 3> J_num = numericJacobian(*cam, p);
  RC_LOG() << describe(calib) << "\np=" << p.transpose() << "\nJ=\n"
           << J << "\nJ_num=\n"
           << J_num << "\n";
  RC_ASSERT((J - J_num).norm() <= 1e-6 * J.norm() + 1e-9);
}

// Jacobian right at (and within 1e-9 of) the optical axis, where the fisheye's theta_d / r is 0/0.
TEST(CameraModel, JacobianOnOpticalAxis) {
  for (const CameraCalib& calib : vision_test::opticalAxisCalibs()) {
    const auto cam = makeCameraModel(calib);
    ASSERT_NE(cam, nullptr);
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(1e-9, -2e-9, 2),
                                     Eigen::Vector3d(1e-5, 3e-5, 1)}) {
      Eigen::Vector2d uv;
      Eigen::Matrix<double, 2, 3> J;
      ASSERT_EQ(cam->project(p, &uv, &J), ProjectionStatus::kOk);
      EXPECT_LE((J - numericJacobian(*cam, p)).norm(), 1e-6 * J.norm()) << J;
    }
  }
}

TEST(CameraModel, PrincipalPointAndKnownValues) {
  // radtan by hand: x = 0.2, y = -0.1, r2 = 0.05, radial = 1 + 0.1*0.05 + 0.01*0.0025
  CameraCalib c = vision_test::makeCalib(CameraModelType::kPinholeRadtan, 640, 0.75, 90, 0.5, 0.5,
                                         1.0, {0.1, 0.01, 0.002, -0.003});
  c.fx = 400, c.fy = 410, c.cx = 320, c.cy = 240;
  auto cam = makeCameraModel(c);
  ASSERT_NE(cam, nullptr);
  Eigen::Vector2d uv;
  ASSERT_EQ(cam->project(Eigen::Vector3d(0, 0, 5), &uv), ProjectionStatus::kOk);
  EXPECT_NEAR((uv - Eigen::Vector2d(320, 240)).norm(), 0.0, 1e-12);
  const double x = 0.2, y = -0.1, r2 = 0.05, radial = 1 + 0.1 * r2 + 0.01 * r2 * r2;
  const double xd = x * radial + 2 * 0.002 * x * y + -0.003 * (r2 + 2 * x * x);
  const double yd = y * radial + 0.002 * (r2 + 2 * y * y) + 2 * -0.003 * x * y;
  ASSERT_EQ(cam->project(Eigen::Vector3d(0.4, -0.2, 2), &uv), ProjectionStatus::kOk);
  EXPECT_NEAR(uv.x(), 400 * xd + 320, 1e-10);
  EXPECT_NEAR(uv.y(), 410 * yd + 240, 1e-10);

  // equidistant by hand: theta = atan(|(x, y)|).
  c.model = CameraModelType::kPinholeEquidistant;
  c.distortion = {0.01, -0.002, 0.0005, -0.0001};
  cam = makeCameraModel(c);
  ASSERT_NE(cam, nullptr);
  const double r = std::hypot(x, y), th = std::atan(r), t2 = th * th;
  const double thd =
      th * (1 + 0.01 * t2 - 0.002 * t2 * t2 + 0.0005 * t2 * t2 * t2 - 0.0001 * t2 * t2 * t2 * t2);
  ASSERT_EQ(cam->project(Eigen::Vector3d(0.4, -0.2, 2), &uv), ProjectionStatus::kOk);
  EXPECT_NEAR(uv.x(), 400 * thd / r * x + 320, 1e-10);
  EXPECT_NEAR(uv.y(), 410 * thd / r * y + 240, 1e-10);
}

// k1 = -0.3, k2 = 0 folds at r = 1/sqrt(0.9) (slope 0.05 at r^2 = 0.95/0.9): the ray at x/z = 1.5
// would land at x_d = 1.5 (1 - 0.675) = 0.4875, well inside the image, and must be kInvalid.
TEST(CameraModel, RadtanFoldIsInvalidNotAliased) {
  CameraCalib c;
  c.model = CameraModelType::kPinholeRadtan;
  c.width = 640, c.height = 480, c.fx = c.fy = 320 / 0.6, c.cx = 319.5, c.cy = 239.5;
  c.distortion = {-0.3, 0.0, 0.0, 0.0};
  const auto cam = makeCameraModel(c);
  ASSERT_NE(cam, nullptr);
  const auto* radtan = dynamic_cast<const PinholeRadtanCamera*>(cam.get());
  ASSERT_NE(radtan, nullptr);
  EXPECT_NEAR(radtan->maxRadiusSquared(), 0.95 / 0.9, 1e-12);
  Eigen::Vector2d uv;
  EXPECT_EQ(cam->project(Eigen::Vector3d(1.5, 0, 1), &uv), ProjectionStatus::kInvalid);
  EXPECT_EQ(cam->project(Eigen::Vector3d(0.6, 0, 1), &uv), ProjectionStatus::kOk);
  // Pixels beyond the usable image radius (x_d > 0.7020) cannot be unprojected.
  Eigen::Vector3d f;
  EXPECT_FALSE(cam->unproject(Eigen::Vector2d(319.5 + 0.705 * c.fx, 239.5), &f));
  EXPECT_TRUE(cam->unproject(Eigen::Vector2d(319.5 + 0.69 * c.fx, 239.5), &f));
}

TEST(CameraModel, EquidistantFoldIsInvalid) {
  CameraCalib c;
  c.model = CameraModelType::kPinholeEquidistant;
  c.width = 640, c.height = 480, c.fx = c.fy = 300, c.cx = 319.5, c.cy = 239.5;
  // d theta_d / d theta = 1 - 0.9 theta^2 reaches kMinSlope = 0.05 at theta = sqrt(0.95 / 0.9).
  c.distortion = {-0.3, 0.0, 0.0, 0.0};
  const auto cam = makeCameraModel(c);
  const auto* equi = dynamic_cast<const PinholeEquidistantCamera*>(cam.get());
  ASSERT_NE(equi, nullptr);
  EXPECT_NEAR(equi->maxTheta(), std::sqrt(0.95 / 0.9), 1e-9);
  Eigen::Vector2d uv;
  EXPECT_EQ(cam->project(Eigen::Vector3d(std::tan(1.2), 0, 1), &uv), ProjectionStatus::kInvalid);
  EXPECT_EQ(cam->project(Eigen::Vector3d(std::tan(1.0), 0, 1), &uv), ProjectionStatus::kOk);
}

TEST(CameraModel, NonFiniteInputs) {
  const CameraCalib c = vision_test::makeCalib(CameraModelType::kPinholeEquidistant, 640, 0.75, 90,
                                               0.5, 0.5, 1.0, {0, 0, 0, 0});
  const auto cam = makeCameraModel(c);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::Vector2d uv;
  Eigen::Vector3d f;
  EXPECT_EQ(cam->project(Eigen::Vector3d(nan, 0, 1), &uv), ProjectionStatus::kInvalid);
  EXPECT_EQ(cam->project(Eigen::Vector3d(0, 0, inf), &uv), ProjectionStatus::kInvalid);
  EXPECT_FALSE(cam->unproject(Eigen::Vector2d(nan, 3), &f));
  EXPECT_FALSE(cam->unproject(Eigen::Vector2d(1e300, 3), &f));
}

TEST(CameraModel, FactoryRejectsBadCalibration) {
  CameraCalib good = vision_test::makeCalib(CameraModelType::kPinholeRadtan, 640, 0.75, 90, 0.5,
                                            0.5, 1.0, {0, 0, 0, 0});
  good.name = "cam_front";
  std::string error;
  EXPECT_NE(makeCameraModel(good, &error), nullptr);
  EXPECT_NE(dynamic_cast<PinholeRadtanCamera*>(makeCameraModel(good).get()), nullptr);
  good.model = CameraModelType::kPinholeEquidistant;
  EXPECT_NE(dynamic_cast<PinholeEquidistantCamera*>(makeCameraModel(good).get()), nullptr);

  CameraCalib bad = good;
  bad.fx = 0;
  EXPECT_EQ(makeCameraModel(bad, &error), nullptr);
  EXPECT_NE(error.find("fx"), std::string::npos) << error;
  EXPECT_NE(error.find("cam_front"), std::string::npos) << error;
  bad = good;
  bad.width = -3;
  EXPECT_EQ(makeCameraModel(bad, &error), nullptr);
  EXPECT_NE(error.find("width=-3"), std::string::npos) << error;
  bad = good;
  bad.distortion[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(makeCameraModel(bad, &error), nullptr);
  EXPECT_NE(error.find("distortion[2]"), std::string::npos) << error;
  EXPECT_EQ(makeCameraModel(bad), nullptr);  // no error sink: still no crash
}

}  // namespace
}  // namespace omnilivo
