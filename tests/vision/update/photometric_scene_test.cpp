// Residuals vanish at the true state: a plane textured in 3D (the same radiance for every
// camera) is rendered analytically into the reference camera at its past pose and the current
// camera now, with different exposures and vignetting (I = t B / V); Eq. (9) and Eq. (10) at
// the true state and true exposures are zero up to a bound computed from the images:
//   |r_k| <= tau-scaled (M_i / 4 + M_j / 4 + delta_k (|grad_i| + M_i delta_k)) + 1e-3
// (bilinear interpolation error of each image, M = max second difference over the footprint,
// and the first-order error delta_k of any affine warp, measured against the exact plane
// mapping with the test's own numeric derivative, as in tests/vision/image/patch_warp_test.cpp).
// A perturbed pose or a wrong exposure breaks the bound, so the bound can fail.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>

#include "estimator/vision/image/homography.h"
#include "estimator/vision/image/interpolation.h"
#include "estimator/vision/update/photometric_residual.h"
#include "tests/vision/photometric_test_util.h"

namespace omnilivo {
namespace {

using photometric_test::deg;
using photometric_test::genUniform;
using photometric_test::PlaneTexture;

struct Scene {
  CameraCalib calib_i, calib_j;
  ResidualKind kind = ResidualKind::kCrossView;
  int cam_i = 0, cam_j = 1, level = 0;
  Eigen::Isometry3d T_b_cj = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_w_b = Eigen::Isometry3d::Identity();   // true current body pose
  Eigen::Isometry3d T_w_ci = Eigen::Isometry3d::Identity();  // reference camera, past
  double t_i = 1.0, t_j = 1.0;  // exposure times of the reference and the current image
  PlaneTexture tex;
  Eigen::Vector3d X_w = Eigen::Vector3d::Zero();
};

rc::Gen<Scene> genScene() {
  return rc::gen::exec([] {
    Scene s;
    s.kind = *rc::gen::arbitrary<bool>() ? ResidualKind::kCrossView : ResidualKind::kIntraCamera;
    const auto rig = photometric_test::leftFrontRightRig();
    s.cam_j = *vision_test::genInt(0, 3);
    s.cam_i = s.kind == ResidualKind::kIntraCamera ? s.cam_j : (s.cam_j + 1) % 3;
    s.calib_j = *photometric_test::genSmallCalib();
    s.calib_i =
        s.kind == ResidualKind::kIntraCamera ? s.calib_j : *photometric_test::genSmallCalib();
    s.level = *vision_test::genInt(0, 2);
    s.T_b_cj = rig[s.cam_j];
    s.T_w_b = *vision_test::genPose(3.0);
    const Eigen::Isometry3d T_w_cj = s.T_w_b * s.T_b_cj;
    const auto cam_j = vision_test::makeModelOrFail(s.calib_j);
    const Eigen::Vector2d uv_j(*genUniform(50, 110), *genUniform(42, 78));
    Eigen::Vector3d f_j;
    RC_ASSERT(cam_j->unproject(uv_j, &f_j));
    const double dist_j = *genUniform(1.5, 4.0);
    s.X_w = T_w_cj * (f_j * dist_j);
    const Eigen::Vector3d n_w = T_w_cj.linear() * (*vision_test::genRotation(0, deg(40)) * -f_j);
    // The reference camera at its past pose: up to 15 deg and 0.4 m away from camera j now.
    s.T_w_ci = T_w_cj * photometric_test::smallMotion(*vision_test::genRotation(0, deg(15)),
                                                      *vision_test::genVector(-0.4, 0.4));
    s.t_i = *genUniform(0.5, 2.0);
    s.t_j = *genUniform(0.5, 2.0);
    // At least 48 pixels per wavelength (before foreshortening) in both cameras at this level.
    const double dist_i = (s.T_w_ci.inverse() * s.X_w).norm();
    const double metres_per_px =
        std::max(dist_i / s.calib_i.fx, dist_j / s.calib_j.fx) * (1 << s.level);
    s.tex = PlaneTexture::through(s.X_w, n_w, 2 * photometric_test::kPi / (48.0 * metres_per_px));
    return s;
  });
}

struct SceneResult {
  ResidualStatus status = ResidualStatus::kInvalidInput;
  double max_abs_r = 0, max_tol = 0, max_excess = -1e300;
};

// Evaluates the residual of scene s at state x (tau of the state for both cameras as given)
// against the bound computed at the true geometry.
SceneResult evaluate(const Scene& s, const NavState& x, double stored_tau_ref) {
  SceneResult out;
  const auto cam_i = makeCameraModel(s.calib_i);
  const auto cam_j = makeCameraModel(s.calib_j);
  const int L = s.level, S = 1 << L;
  const Eigen::Isometry3d T_w_cj = s.T_w_b * s.T_b_cj;
  const Eigen::Isometry3d T_ci_w = s.T_w_ci.inverse(), T_cj_w = T_w_cj.inverse();
  // The exact plane mapping j -> i and its derivative at uv_j (the test's own).
  Eigen::Vector3d n_cj;
  double d_cj;
  transformPlane(T_cj_w, s.tex.n_w, s.tex.d_w, &n_cj, &d_cj);
  const auto H_i_j = makePlaneHomography(relativeTransform(T_cj_w, T_ci_w), n_cj, d_cj);
  if (!H_i_j) return out;
  Eigen::Vector2d uv_i, uv_j;
  if (cam_i->project(T_ci_w * s.X_w, &uv_i) != ProjectionStatus::kOk ||
      cam_j->project(T_cj_w * s.X_w, &uv_j) != ProjectionStatus::kOk) {
    return out;
  }
  auto exact_i = [&](const Eigen::Vector2d& uv, Eigen::Vector2d* uv_out) {
    return mapPixel(*cam_j, *cam_i, *H_i_j, uv, uv_out) != ProjectionStatus::kInvalid;
  };
  Eigen::Matrix2d J_ij;
  for (int c = 0; c < 2; ++c) {
    Eigen::Vector2d d = Eigen::Vector2d::Zero(), up, um;
    d[c] = 1e-3;
    if (!exact_i(uv_j + d, &up) || !exact_i(uv_j - d, &um)) return out;
    J_ij.col(c) = (up - um) / 2e-3;
  }
  const int n_side = kDefaultPatchSize, half = n_side / 2;
  std::vector<Eigen::Vector2d> q, p_exact, p_lin;
  for (int y = 0; y < n_side; ++y) {
    for (int xk = 0; xk < n_side; ++xk) {
      const Eigen::Vector2d o(xk - half, y - half);
      q.push_back(uv_j / S + o);
      Eigen::Vector2d e;
      if (!exact_i(uv_j + o * S, &e)) return out;
      p_exact.push_back(e / S);
      p_lin.push_back((uv_i + J_ij * o * S) / S);
    }
  }
  std::vector<Eigen::Vector2d> foot_i = p_exact;
  foot_i.insert(foot_i.end(), p_lin.begin(), p_lin.end());
  // Images: level L only (lower levels unused by a level-L residual), the scene drawn around the
  // footprints.
  auto make_pyramid = [&](const CameraModel& cam, const cv::Mat& level_image) {
    auto pyr = std::make_shared<ImagePyramid>();
    for (int l = 0; l < L; ++l) {
      pyr->levels.push_back(cv::Mat::zeros(photometric_test::levelSize(cam.height(), l),
                                           photometric_test::levelSize(cam.width(), l), CV_32FC1));
    }
    pyr->levels.push_back(level_image);
    return pyr;
  };
  const cv::Mat img_i = photometric_test::renderPlaneNormalised(
      *cam_i, s.T_w_ci, s.tex, s.t_i, L, photometric_test::boundingBox(foot_i, 4));
  const cv::Mat img_j = photometric_test::renderPlaneNormalised(
      *cam_j, T_w_cj, s.tex, s.t_j, L, photometric_test::boundingBox(q, 3));
  const auto pyr_i = make_pyramid(*cam_i, img_i), pyr_j = make_pyramid(*cam_j, img_j);

  ReferenceView ref;
  ref.cam_id = s.cam_i;
  ref.camera = cam_i.get();
  ref.image = pyr_i.get();
  ref.T_c_w = T_ci_w;
  ref.tau = stored_tau_ref;
  CurrentView cur;
  cur.cam_id = s.cam_j;
  cur.camera = cam_j.get();
  cur.image = pyr_j.get();
  cur.T_b_c = s.T_b_cj;
  ResidualOptions options;
  options.level = L;
  PhotometricRows rows;
  out.status = photometricResidual(s.kind, s.X_w, s.tex.n_w, ref, cur, x, options, &rows);
  if (out.status != ResidualStatus::kOk) return out;

  // The bound, in radiance units (tau I' = B).
  const double tau_i = 1.0 / s.t_i, tau_j = 1.0 / s.t_j;
  const double M_i = tau_i * photometric_test::maxSecondDifference(
                                 img_i, photometric_test::boundingBox(foot_i, 1));
  const double M_j =
      tau_j * photometric_test::maxSecondDifference(img_j, photometric_test::boundingBox(q, 1));
  for (int k = 0; k < n_side * n_side; ++k) {
    double value;
    Eigen::RowVector2d grad;
    if (!interpolateBilinear(img_i, p_exact[k], &value, &grad)) return out;
    const double delta = (p_lin[k] - p_exact[k]).norm();
    const double tol = M_i / 4 + M_j / 4 + delta * (tau_i * grad.norm() + M_i * delta) + 1e-3;
    out.max_abs_r = std::max(out.max_abs_r, std::abs(rows.r(k)));
    out.max_tol = std::max(out.max_tol, tol);
    out.max_excess = std::max(out.max_excess, std::abs(rows.r(k)) - tol);
  }
  return out;
}

// The true state: body pose, tau_j = 1/t_j and (Cross-View: state's tau_i, intra: the
// stored reference tau) = 1/t_i.
NavState trueState(const Scene& s) {
  std::vector<double> tau(3, 1.0);
  tau[s.cam_j] = 1.0 / s.t_j;
  if (s.kind == ResidualKind::kCrossView) tau[s.cam_i] = 1.0 / s.t_i;
  return photometric_test::makeState(s.T_w_b, tau);
}

RC_GTEST_PROP(PhotometricScene, ResidualVanishesAtTrueState, ()) {
  const Scene s = *genScene();
  // Cross-View reads tau_i from the state: a wrong stored tau must not matter there.
  const double stored_tau_ref = s.kind == ResidualKind::kCrossView ? 3.3 : 1.0 / s.t_i;
  const SceneResult result = evaluate(s, trueState(s), stored_tau_ref);
  RC_PRE(result.status == ResidualStatus::kOk);
  RC_CLASSIFY(s.kind == ResidualKind::kCrossView, "cross-view");
  RC_CLASSIFY(s.level > 0, "level 1");
  RC_LOG() << vision_test::describe(s.calib_i) << "\n"
           << vision_test::describe(s.calib_j) << "\nmax |r| " << result.max_abs_r << " max tol "
           << result.max_tol << "\n";
  RC_ASSERT(result.max_excess <= 0.0);
}

// A fixed scene: the bound holds at the truth with room to spare; a 1 deg rotation of the body,
// a 3 cm shift or a 10% exposure error breaks it.
TEST(PhotometricScene, PerturbedStateBreaksTheBound) {
  for (ResidualKind kind : {ResidualKind::kCrossView, ResidualKind::kIntraCamera}) {
    Scene s;
    s.kind = kind;
    s.cam_j = 1;
    s.cam_i = kind == ResidualKind::kCrossView ? 0 : 1;
    s.calib_j = photometric_test::smallCalib(CameraModelType::kPinholeRadtan, 90,
                                             {-0.1, 0.01, 1e-4, -2e-4}, {0.2, 0.02, 0});
    s.calib_i = kind == ResidualKind::kCrossView
                    ? photometric_test::smallCalib(CameraModelType::kPinholeEquidistant, 95,
                                                   {0.01, -0.003, 0, 0}, {0.3, 0, 0})
                    : s.calib_j;
    s.T_b_cj = photometric_test::leftFrontRightRig()[1];
    s.T_w_b = photometric_test::smallMotion(
        Eigen::AngleAxisd(deg(30), Eigen::Vector3d::UnitZ()).toRotationMatrix(),
        Eigen::Vector3d(1, 2, 0.5));
    const Eigen::Isometry3d T_w_cj = s.T_w_b * s.T_b_cj;
    const auto cam_j = makeCameraModel(s.calib_j);
    Eigen::Vector3d f_j;
    ASSERT_TRUE(cam_j->unproject(Eigen::Vector2d(83.3, 57.8), &f_j));
    s.X_w = T_w_cj * (2.5 * f_j);
    const Eigen::Vector3d n_w =
        T_w_cj.linear() * (Eigen::AngleAxisd(deg(25), Eigen::Vector3d::UnitY()) * -f_j);
    s.T_w_ci =
        T_w_cj *
        photometric_test::smallMotion(
            Eigen::AngleAxisd(deg(12), Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(),
            Eigen::Vector3d(0.2, -0.1, 0.15));
    s.t_i = 0.7;
    s.t_j = 1.4;
    s.tex = PlaneTexture::through(s.X_w, n_w, 2 * photometric_test::kPi / (48.0 * 2.5 / 80.0));
    const NavState truth = trueState(s);
    const SceneResult good = evaluate(s, truth, 1.0 / s.t_i);
    ASSERT_EQ(good.status, ResidualStatus::kOk);
    EXPECT_LE(good.max_excess, 0.0);
    EXPECT_LT(good.max_tol, 3.0);

    NavState rotated = truth;
    rotated.R_w_b = truth.R_w_b * Eigen::AngleAxisd(deg(1), Eigen::Vector3d::UnitZ());
    NavState shifted = truth;
    shifted.p_w += Eigen::Vector3d(0, 0.03, 0.0);
    NavState exposed = truth;
    exposed.tau[s.cam_j] *= 1.1;
    for (const NavState& wrong : {rotated, shifted, exposed}) {
      const SceneResult bad = evaluate(s, wrong, 1.0 / s.t_i);
      ASSERT_EQ(bad.status, ResidualStatus::kOk);
      EXPECT_GT(bad.max_excess, 3.0) << "kind " << static_cast<int>(kind);
    }
  }
}

}  // namespace
}  // namespace omnilivo
