// Eq. (7)-(8): relative transform, plane-induced homography (also between cameras looking
// 90-180 deg apart) and the affine warp it induces through distorted cameras.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>

#include "estimator/vision/image/homography.h"
#include "tests/vision/vision_generators.h"

namespace omnilivo {
namespace {

using vision_test::genUniform;
using vision_test::genUnitVector;

// A direction in camera coordinates making at most max_angle with +z.
rc::Gen<Eigen::Vector3d> genDirectionInFront(double max_angle) {
  return rc::gen::map(
      rc::gen::tuple(genUniform(std::cos(max_angle), 1.0), genUniform(0, 2 * vision_test::kPi)),
      [](const std::tuple<double, double>& t) {
        const double z = std::get<0>(t), phi = std::get<1>(t);
        const double s = std::sqrt(std::max(0.0, 1 - z * z));
        return Eigen::Vector3d(s * std::cos(phi), s * std::sin(phi), z);
      });
}

Eigen::Isometry3d makePose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

/// Two cameras both seeing a world point X_w in front of them, with any relative rotation.
struct TwoViews {
  Eigen::Isometry3d T_ci_w, T_cj_w;
  Eigen::Vector3d X_w;
};

rc::Gen<TwoViews> genTwoViews(double max_view_angle, double min_relative_angle = 0.0) {
  return rc::gen::exec([=] {
    TwoViews v;
    const Eigen::Isometry3d T_w_ci = *vision_test::genPose(10.0);
    const Eigen::Vector3d X_ci = *genDirectionInFront(max_view_angle) * *genUniform(0.2, 50.0);
    v.X_w = T_w_ci * X_ci;
    // Camera j: any orientation relative to i (min_relative_angle..180 deg), placed so that X is
    // in front of it: X_cj is drawn first and the centre follows.
    const Eigen::Matrix3d R_ci_cj = *vision_test::genRotation(min_relative_angle, vision_test::kPi);
    const Eigen::Matrix3d R_w_cj = T_w_ci.linear() * R_ci_cj;
    const Eigen::Vector3d X_cj = *genDirectionInFront(max_view_angle) * *genUniform(0.2, 50.0);
    const Eigen::Isometry3d T_w_cj = makePose(R_w_cj, v.X_w - R_w_cj * X_cj);
    v.T_ci_w = T_w_ci.inverse();
    v.T_cj_w = T_w_cj.inverse();
    return v;
  });
}

RC_GTEST_PROP(Homography, RelativeTransformMapsCameraIToCameraJ, ()) {
  const Eigen::Isometry3d T_ci_w = *vision_test::genPose(), T_cj_w = *vision_test::genPose();
  const Eigen::Vector3d X_w = *vision_test::genVector(-20, 20);
  const Eigen::Isometry3d T_cj_ci = relativeTransform(T_ci_w, T_cj_w);  // Eq. (7)
  RC_ASSERT((T_cj_ci * (T_ci_w * X_w) - T_cj_w * X_w).norm() <= 1e-12 * (1 + X_w.norm() + 20));
}

RC_GTEST_PROP(Homography, TransformedPlaneKeepsItsPoints, ()) {
  const Eigen::Isometry3d T_b_a = *vision_test::genPose();
  const Eigen::Vector3d n_a = *genUnitVector();
  const double d_a = *genUniform(-10, 10);
  const Eigen::Vector3d X_a = n_a * d_a + n_a.unitOrthogonal() * *genUniform(-5, 5) +
                              n_a.cross(n_a.unitOrthogonal()) * *genUniform(-5, 5);
  Eigen::Vector3d n_b;
  double d_b;
  transformPlane(T_b_a, n_a, d_a, &n_b, &d_b);
  RC_ASSERT(std::abs(n_b.norm() - 1) < 1e-12);
  RC_ASSERT(std::abs(n_b.dot(T_b_a * X_a) - d_b) < 1e-11 * (1 + X_a.norm() + 10));
}

// Eq. (8): H maps the point's normalised coordinates in camera i to those in camera j, for random
// planes through it and any camera pair seeing it (including views 90-180 deg apart).
RC_GTEST_PROP(Homography, MapsNormalisedCoordinatesOfPlanePoints, ()) {
  const bool far_apart = *rc::gen::arbitrary<bool>();
  const TwoViews v = *genTwoViews(vision_test::deg(85), far_apart ? vision_test::deg(90) : 0.0);
  const Eigen::Vector3d n_w = *genUnitVector();
  const double d_w = n_w.dot(v.X_w);  // the plane passes through X
  Eigen::Vector3d n_ci;
  double d_ci;
  transformPlane(v.T_ci_w, n_w, d_w, &n_ci, &d_ci);
  const Eigen::Vector3d X_ci = v.T_ci_w * v.X_w, X_cj = v.T_cj_w * v.X_w;
  // Not seen edge-on from camera i (|d| / |X| is the cosine between the ray and the normal):
  // below that the homography is ill-conditioned by construction.
  RC_PRE(std::abs(d_ci) > 0.05 * X_ci.norm());
  const Eigen::Isometry3d T_cj_ci = relativeTransform(v.T_ci_w, v.T_cj_w);
  const double relative_angle = Eigen::AngleAxisd(T_cj_ci.linear()).angle();
  RC_CLASSIFY(relative_angle > vision_test::deg(90), "cameras >90 deg apart");
  const std::optional<PlaneHomography> h = makePlaneHomography(T_cj_ci, n_ci, d_ci);
  RC_ASSERT(h.has_value());
  const Eigen::Vector3d m_i = X_ci / X_ci.z(), m_j = X_cj / X_cj.z();
  const Eigen::Vector3d q = h->H_j_i * m_i;
  RC_ASSERT(std::abs(q.z() - X_cj.z() / X_ci.z()) <= 1e-9 * std::abs(q.z()) + 1e-12);
  const Eigen::Vector3d m_j_pred = q / q.z();
  RC_LOG() << "m_j=" << m_j.transpose() << " pred=" << m_j_pred.transpose() << "\n";
  RC_ASSERT((m_j_pred - m_j).norm() <= 1e-9 * m_j.norm());
}

TEST(Homography, DegeneratePlanesAreRejected) {
  const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  EXPECT_FALSE(makePlaneHomography(T, Eigen::Vector3d::UnitZ(), 0.0).has_value());
  EXPECT_FALSE(makePlaneHomography(T, Eigen::Vector3d::Zero(), 1.0).has_value());
  EXPECT_FALSE(makePlaneHomography(T, Eigen::Vector3d::UnitZ(), std::nan("")).has_value());
  // A non-unit normal is normalised together with d: same plane.
  const auto h = makePlaneHomography(T, Eigen::Vector3d(0, 0, 2), 4.0);
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(h->n_ci.norm(), 1.0, 1e-15);
  EXPECT_NEAR(h->d_ci, 2.0, 1e-15);
}

// Two distorted cameras seeing a plane point; the reference pixel of camera i and its plane.
struct WarpCase {
  CameraCalib calib_i, calib_j;
  Eigen::Isometry3d T_cj_ci;
  Eigen::Vector3d n_ci;
  double d_ci;
  Eigen::Vector2d uv_i;
};

rc::Gen<WarpCase> genWarpCase() {
  return rc::gen::exec([] {
    WarpCase w;
    w.calib_i = *vision_test::genRealisticCalib(64, 800);
    w.calib_j = *vision_test::genRealisticCalib(64, 800);
    const auto cam_i = vision_test::makeModelOrFail(w.calib_i);
    w.uv_i =
        Eigen::Vector2d(*genUniform(0, w.calib_i.width - 1), *genUniform(0, w.calib_i.height - 1));
    Eigen::Vector3d f_i;
    RC_ASSERT(cam_i->unproject(w.uv_i, &f_i));
    const Eigen::Vector3d X_ci = f_i * *genUniform(0.5, 20.0);
    // Plane normal facing camera i within 75 deg of the ray.
    const Eigen::Matrix3d R_tilt = *vision_test::genRotation(0, vision_test::deg(75));
    w.n_ci = R_tilt * (-f_i);
    w.d_ci = w.n_ci.dot(X_ci);
    // Camera j: any orientation, X in front of it within 60 deg of its axis.
    const Eigen::Matrix3d R_cj_ci = *vision_test::genRotation();
    const Eigen::Vector3d X_cj =
        *genDirectionInFront(vision_test::deg(60)) * *genUniform(0.5, 20.0);
    w.T_cj_ci = makePose(R_cj_ci, X_cj - R_cj_ci * X_ci);
    return w;
  });
}

// d uv_j / d uv_i (chain rule through unproject -> H -> project) matches central differences of
// the full pixel mapping; A at level L is that times 2^L.
RC_GTEST_PROP(Homography, AffineWarpMatchesCentralDifferences, ()) {
  const WarpCase w = *genWarpCase();
  const auto cam_i = vision_test::makeModelOrFail(w.calib_i);
  const auto cam_j = vision_test::makeModelOrFail(w.calib_j);
  const auto h = makePlaneHomography(w.T_cj_ci, w.n_ci, w.d_ci);
  RC_ASSERT(h.has_value());
  Eigen::Vector2d uv_j;
  Eigen::Matrix2d J;
  const ProjectionStatus s = mapPixel(*cam_i, *cam_j, *h, w.uv_i, &uv_j, &J);
  RC_CLASSIFY(s == ProjectionStatus::kOk, "lands in image j");
  RC_PRE(s == ProjectionStatus::kOk || s == ProjectionStatus::kOutsideImage);
  // The mapped pixel is the projection of the plane point.
  Eigen::Vector3d f_i;
  RC_ASSERT(cam_i->unproject(w.uv_i, &f_i));
  const Eigen::Vector3d X_ci = f_i * (w.d_ci / w.n_ci.dot(f_i));
  Eigen::Vector2d uv_j_direct;
  RC_ASSERT(cam_j->project(w.T_cj_ci * X_ci, &uv_j_direct) == s);
  RC_ASSERT((uv_j_direct - uv_j).norm() <= 1e-8 * (1 + uv_j.norm()));

  const double h_px = 1e-4;
  Eigen::Matrix2d J_num;
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d d = Eigen::Vector2d::Zero();
    d[k] = h_px;
    Eigen::Vector2d up, um;
    const ProjectionStatus sp = mapPixel(*cam_i, *cam_j, *h, w.uv_i + d, &up);
    const ProjectionStatus sm = mapPixel(*cam_i, *cam_j, *h, w.uv_i - d, &um);
    RC_PRE(sp != ProjectionStatus::kInvalid && sp != ProjectionStatus::kBehind &&
           sm != ProjectionStatus::kInvalid && sm != ProjectionStatus::kBehind);
    J_num.col(k) = (up - um) / (2 * h_px);
  }
  RC_LOG() << vision_test::describe(w.calib_i) << "\n"
           << vision_test::describe(w.calib_j) << "\nJ=\n"
           << J << "\nJ_num=\n"
           << J_num << "\n";
  RC_ASSERT((J - J_num).norm() <= 1e-5 * J.norm() + 1e-7);

  const int level = *vision_test::genInt(0, 4);
  Eigen::Matrix2d A;
  Eigen::Vector2d uv_j_a;
  RC_ASSERT(affineWarp(*cam_i, *cam_j, *h, w.uv_i, level, &A, &uv_j_a) == s);
  RC_ASSERT(uv_j_a == uv_j);
  RC_ASSERT((A - J * std::ldexp(1.0, level)).norm() <= 1e-12 * A.norm());
}

// The homography of the identity transform is the identity, so A = 2^L I for the same camera.
TEST(Homography, IdentityWarp) {
  const CameraCalib c = vision_test::makeCalib(CameraModelType::kPinholeEquidistant, 640, 0.75, 100,
                                               0.5, 0.5, 1.0, {0.01, -0.004, 0.001, 0});
  const auto cam = makeCameraModel(c);
  const auto h =
      makePlaneHomography(Eigen::Isometry3d::Identity(), Eigen::Vector3d(0.3, 0, -1), -4);
  ASSERT_TRUE(h.has_value());
  Eigen::Matrix2d A;
  Eigen::Vector2d uv_j;
  ASSERT_EQ(affineWarp(*cam, *cam, *h, Eigen::Vector2d(100, 80), 1, &A, &uv_j),
            ProjectionStatus::kOk);
  EXPECT_LE((A - 2 * Eigen::Matrix2d::Identity()).norm(), 1e-9) << A;
  EXPECT_LE((uv_j - Eigen::Vector2d(100, 80)).norm(), 1e-9);
}

// A ray that meets the plane behind camera i (or runs parallel to it) has no warp.
TEST(Homography, PlaneBehindReferenceCameraIsInvalid) {
  const CameraCalib c = vision_test::makeCalib(CameraModelType::kPinholeRadtan, 640, 0.75, 90, 0.5,
                                               0.5, 1.0, {0, 0, 0, 0});
  const auto cam = makeCameraModel(c);
  // Plane z = -2 (behind camera i): n = (0, 0, 1), d = -2.
  const auto behind =
      makePlaneHomography(Eigen::Isometry3d::Identity(), Eigen::Vector3d::UnitZ(), -2);
  Eigen::Vector2d uv_j;
  Eigen::Matrix2d J;
  EXPECT_EQ(mapPixel(*cam, *cam, *behind, Eigen::Vector2d(320, 240), &uv_j, &J),
            ProjectionStatus::kInvalid);
  // Plane x = 1 seen along its own direction at the principal point: parallel ray.
  const auto parallel =
      makePlaneHomography(Eigen::Isometry3d::Identity(), Eigen::Vector3d::UnitX(), 1);
  EXPECT_EQ(mapPixel(*cam, *cam, *parallel, Eigen::Vector2d(c.cx, c.cy), &uv_j, &J),
            ProjectionStatus::kInvalid);
  // Camera j turned around: the plane point is behind it.
  Eigen::Isometry3d T_cj_ci = Eigen::Isometry3d::Identity();
  T_cj_ci.linear() =
      Eigen::AngleAxisd(vision_test::kPi, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const auto turned = makePlaneHomography(T_cj_ci, Eigen::Vector3d::UnitZ(), 3);
  EXPECT_EQ(mapPixel(*cam, *cam, *turned, Eigen::Vector2d(320, 240), &uv_j, &J),
            ProjectionStatus::kBehind);
}

}  // namespace
}  // namespace omnilivo
