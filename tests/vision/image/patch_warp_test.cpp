// Patch sampling and the affine reference-patch warp (Eq. 10's W_H): exact on linear images, and
// on analytically rendered views of a textured plane the patch warped from camera i equals the
// patch sampled directly in camera j within a bound computed from the images themselves.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "estimator/vision/image/homography.h"
#include "estimator/vision/image/interpolation.h"
#include "estimator/vision/image/patch_warp.h"
#include "tests/vision/photometric_test_util.h"
#include "tests/vision/vision_generators.h"

namespace omnilivo {
namespace {

using photometric_test::maxSecondDifference;
using vision_test::deg;
using vision_test::genUniform;
using vision_test::linearImage;

TEST(PatchWarp, LayoutMatchesFastLivo2) {
  const cv::Mat img = linearImage(64, 48, 1.0, 100.0, 0.0);  // value = u + 100 v
  std::vector<float> patch;
  ASSERT_TRUE(samplePatch(img, Eigen::Vector2d(20, 30), 0, &patch));
  ASSERT_EQ(patch.size(), 64u);
  EXPECT_FLOAT_EQ(patch[0], 16 + 100 * 26);          // offset (-4, -4)
  EXPECT_FLOAT_EQ(patch[7], 23 + 100 * 26);          // offset (+3, -4)
  EXPECT_FLOAT_EQ(patch[4 * 8 + 4], 20 + 100 * 30);  // the centre sample
  EXPECT_FLOAT_EQ(patch[63], 23 + 100 * 33);         // offset (+3, +3)
  // Level 1: uv / 2 = (10, 15) in the level-1 image.
  ASSERT_TRUE(samplePatch(img, Eigen::Vector2d(20, 30), 1, &patch, 4));
  ASSERT_EQ(patch.size(), 16u);
  EXPECT_FLOAT_EQ(patch[0], 8 + 100 * 13);
  // Out of the image: zeros and false.
  EXPECT_FALSE(samplePatch(img, Eigen::Vector2d(1, 30), 0, &patch));
  EXPECT_EQ(patch[0], 0.f);
  EXPECT_FLOAT_EQ(patch[7], 4 + 100 * 26);
}

// On a linear image every warped sample is the image at uv_i / 2^level_i + A^-1 o 2^search_level.
RC_GTEST_PROP(PatchWarp, WarpSamplesTheAffineFootprint, ()) {
  const double a = *genUniform(-2, 2), b = *genUniform(-2, 2);
  const cv::Mat img = linearImage(200, 160, a, b, 300.0);
  const int level_i = *vision_test::genInt(0, 2), search_level = *vision_test::genInt(0, 2);
  const int patch_size = *rc::gen::element(4, 6, 8);
  const Eigen::Matrix2d A_j_i =
      Eigen::Rotation2Dd(*genUniform(-3.2, 3.2)).toRotationMatrix() *
      Eigen::Vector2d(*genUniform(0.5, 2.0), *genUniform(0.5, 2.0)).asDiagonal() *
      Eigen::Rotation2Dd(*genUniform(-3.2, 3.2)).toRotationMatrix();
  const Eigen::Vector2d uv_i(*genUniform(60, 140) * (1 << level_i),
                             *genUniform(50, 110) * (1 << level_i));
  std::vector<float> patch;
  RC_ASSERT(warpPatchAffine(A_j_i, img, uv_i, level_i, search_level, &patch, patch_size));
  RC_ASSERT(patch.size() == static_cast<size_t>(patch_size * patch_size));
  const int half = patch_size / 2;
  for (int y = 0; y < patch_size; ++y) {
    for (int x = 0; x < patch_size; ++x) {
      const Eigen::Vector2d p = uv_i / (1 << level_i) + A_j_i.inverse() *
                                                            Eigen::Vector2d(x - half, y - half) *
                                                            (1 << search_level);
      const double expected = a * p.x() + b * p.y() + 300.0;
      RC_ASSERT(std::abs(patch[y * patch_size + x] - expected) <= 1e-3);
    }
  }
}

TEST(PatchWarp, SingularWarpIsRejected) {
  const cv::Mat img = linearImage(64, 48, 1, 1, 0);
  std::vector<float> patch;
  EXPECT_FALSE(
      warpPatchAffine(Eigen::Matrix2d::Zero(), img, Eigen::Vector2d(30, 20), 0, 0, &patch));
  EXPECT_EQ(patch.size(), 64u);
  EXPECT_FALSE(warpPatchAffine(Eigen::Matrix2d::Identity() * std::nan(""), img,
                               Eigen::Vector2d(30, 20), 0, 0, &patch));
}

// ---- Analytic two-view rendering of a textured plane -------------------------------------------

struct PlaneTexture {
  Eigen::Vector3d n_w, origin_w, e1_w, e2_w;
  double d_w = 0, omega = 1;
  // Smooth texture in the plane's own coordinates (a, b), metres.
  double value(const Eigen::Vector3d& X_w) const {
    const double a = e1_w.dot(X_w - origin_w), b = e2_w.dot(X_w - origin_w);
    return 128.0 + 50.0 * std::sin(omega * a) * std::cos(0.7 * omega * b + 0.3) +
           20.0 * std::sin(0.45 * omega * (a - b) + 1.1);
  }
};

int levelSize(int size, int level) { return (size + (1 << level) - 1) >> level; }

// Image of camera (pose T_w_c) at pyramid `level` (pixel k at level-0 position k 2^level), drawn
// only inside roi (level pixels); 0 elsewhere and where the ray misses the plane.
cv::Mat renderPlane(const CameraModel& cam, const Eigen::Isometry3d& T_w_c, const PlaneTexture& tex,
                    int level, const cv::Rect& roi) {
  cv::Mat img(levelSize(cam.height(), level), levelSize(cam.width(), level), CV_32FC1,
              cv::Scalar(0));
  const cv::Rect r = roi & cv::Rect(0, 0, img.cols, img.rows);
  const Eigen::Vector3d c_w = T_w_c.translation();
  for (int v = r.y; v < r.y + r.height; ++v) {
    for (int u = r.x; u < r.x + r.width; ++u) {
      Eigen::Vector3d f_c;
      if (!cam.unproject(Eigen::Vector2d(u, v) * (1 << level), &f_c)) continue;
      const Eigen::Vector3d dir_w = T_w_c.linear() * f_c;
      const double s = (tex.d_w - tex.n_w.dot(c_w)) / tex.n_w.dot(dir_w);
      if (!(s > 0)) continue;
      img.at<float>(v, u) = static_cast<float>(tex.value(c_w + s * dir_w));
    }
  }
  return img;
}

// Bounding box (level pixels) of points, grown by `grow` pixels.
cv::Rect boundingBox(const std::vector<Eigen::Vector2d>& pts, int grow) {
  double u0 = 1e18, v0 = 1e18, u1 = -1e18, v1 = -1e18;
  for (const auto& p : pts) {
    u0 = std::min(u0, p.x()), v0 = std::min(v0, p.y());
    u1 = std::max(u1, p.x()), v1 = std::max(v1, p.y());
  }
  const int x0 = static_cast<int>(std::floor(u0)) - grow,
            y0 = static_cast<int>(std::floor(v0)) - grow;
  return cv::Rect(x0, y0, static_cast<int>(std::ceil(u1)) + grow - x0 + 1,
                  static_cast<int>(std::ceil(v1)) + grow - y0 + 1);
}

Eigen::Matrix3d lookAlong(const Eigen::Vector3d& z_w, double roll) {
  const Eigen::Vector3d z = z_w.normalized();
  const Eigen::Vector3d x0 = z.unitOrthogonal();
  const Eigen::Vector3d x = std::cos(roll) * x0 + std::sin(roll) * z.cross(x0);
  Eigen::Matrix3d R;
  R.col(0) = x, R.col(1) = z.cross(x), R.col(2) = z;
  return R;
}

struct TwoViewScene {
  CameraCalib calib_i, calib_j;
  Eigen::Isometry3d T_w_ci, T_w_cj;
  PlaneTexture tex;
  Eigen::Vector2d uv_i;
  int level_i = 0, search_level = 0;
};

rc::Gen<TwoViewScene> genScene() {
  return rc::gen::exec([] {
    TwoViewScene s;
    // Only the patches' neighbourhoods are rendered, so realistic image sizes cost nothing.
    s.calib_i = *vision_test::genRealisticCalib(96, 1280);
    s.calib_j = *vision_test::genRealisticCalib(96, 1280);
    s.level_i = *vision_test::genInt(0, 2);
    s.search_level = *vision_test::genInt(0, 2);
    s.T_w_ci = *vision_test::genPose(5.0);
    const auto cam_i = vision_test::makeModelOrFail(s.calib_i);
    s.uv_i = Eigen::Vector2d(*genUniform(0.3, 0.7) * s.calib_i.width,
                             *genUniform(0.3, 0.7) * s.calib_i.height);
    Eigen::Vector3d f_i;
    RC_ASSERT(cam_i->unproject(s.uv_i, &f_i));
    const double dist_i = *genUniform(1.5, 6.0);
    const Eigen::Vector3d X_w = s.T_w_ci * (f_i * dist_i);
    // Plane normal within 50 deg of the direction back to camera i.
    const Eigen::Vector3d n_w = s.T_w_ci.linear() * *vision_test::genRotation(0, deg(50)) * -f_i;
    s.tex.n_w = n_w;
    s.tex.d_w = n_w.dot(X_w);
    s.tex.origin_w = X_w + n_w.unitOrthogonal() * *genUniform(-1, 1);
    s.tex.e1_w = n_w.unitOrthogonal();
    s.tex.e2_w = n_w.cross(s.tex.e1_w);
    // Camera j: sees X from within 50 deg of the normal, 0.6-1.6 times as far, any roll, X up to
    // 10 deg off its optical axis.
    const Eigen::Vector3d view_w = *vision_test::genRotation(0, deg(50)) * n_w;
    const double dist_j = dist_i * *genUniform(0.6, 1.6);
    // At least 48 pixels per wavelength at X (before foreshortening) in both cameras at the
    // coarsest level used.
    const int coarsest = std::max(s.level_i, s.search_level);
    const double metres_per_px = std::max(dist_i / s.calib_i.fx, dist_j / s.calib_j.fx);
    s.tex.omega = 2 * vision_test::kPi / (48.0 * (1 << coarsest) * metres_per_px);
    const Eigen::Vector3d c_j = X_w + dist_j * view_w;
    const Eigen::Vector3d axis = *vision_test::genRotation(0, deg(10)) * -view_w;
    s.T_w_cj = Eigen::Isometry3d::Identity();
    s.T_w_cj.linear() = lookAlong(axis, *genUniform(0, 2 * vision_test::kPi));
    s.T_w_cj.translation() = c_j;
    return s;
  });
}

struct WarpComparison {
  bool ok = false;
  double max_error = 0, max_excess = -1e18, max_tol = 0;
  double interp_i = 0, interp_j = 0, max_affine = 0;  // the bound's terms
};

// Warps the patch of image i at uv_i into camera j and compares with camera j's own patch.
// Tolerance per sample k (intensity units), from the decomposition
//   warped_k - direct_k = [bilin_i(p_k) - c_i(p_k)] + [c_i(p_k) - c_i(p*_k)] + [c_j(q_k) -
//   bilin_j(q_k)]
// with c_* the continuous rendered intensity, q_k camera j's sample, p*_k its exact footprint in
// image i (through the plane, with both lens models) and p_k = uv_i + A^-1 o_k 2^S the affine
// footprint; c_i(p*_k) = c_j(q_k) because both see the same plane point.
//   * Bilinear interpolation error <= (max|c_uu| + max|c_vv|) / 8 per image; the maximum is taken
//     from second differences over the footprint and doubled (M / 4) to cover its variation
//     within a cell.
//   * The affine warp is first order, so even the correct A leaves p_k - p*_k = delta_k, the
//     Taylor remainder of the exact mapping. delta_k is measured against the test's own first-order
//     prediction p_k' = uv_i + J o_k 2^S, J = d uv_i / d uv_j by central differences (h = 1e-3 px)
//     of the exact inverse mapping, so a wrong A does not widen the bound. The intensity error is
//     then <= delta_k (|grad c_i(p*_k)| + M_i delta_k).
//   * 1e-3 for the float images and the O(h^2) error of J.
// `corrupt` (if given) replaces the computed A by corrupt(A), to show that a wrong warp fails the
// same bound.
using WarpCorruption = std::function<Eigen::Matrix2d(const Eigen::Matrix2d&)>;
WarpComparison compareWarp(const TwoViewScene& s, const WarpCorruption& corrupt = nullptr) {
  WarpComparison out;
  const auto cam_i = makeCameraModel(s.calib_i);
  const auto cam_j = makeCameraModel(s.calib_j);
  const Eigen::Isometry3d T_ci_w = s.T_w_ci.inverse(), T_cj_w = s.T_w_cj.inverse();
  const Eigen::Isometry3d T_cj_ci = relativeTransform(T_ci_w, T_cj_w);  // Eq. (7)
  Eigen::Vector3d n_ci, n_cj;
  double d_ci, d_cj;
  transformPlane(T_ci_w, s.tex.n_w, s.tex.d_w, &n_ci, &d_ci);
  transformPlane(T_cj_w, s.tex.n_w, s.tex.d_w, &n_cj, &d_cj);
  const auto H_j_i = makePlaneHomography(T_cj_ci, n_ci, d_ci);  // Eq. (8)
  const auto H_i_j = makePlaneHomography(T_cj_ci.inverse(), n_cj, d_cj);
  if (!H_j_i || !H_i_j) return out;
  Eigen::Matrix2d A;
  Eigen::Vector2d uv_j;
  const int S = s.search_level, Li = s.level_i;
  const double border = 8.0 * (1 << S);
  if (affineWarp(*cam_i, *cam_j, *H_j_i, s.uv_i, Li, &A, &uv_j) != ProjectionStatus::kOk ||
      !cam_j->inImage(uv_j, border)) {
    return out;
  }
  if (corrupt) A = corrupt(A);
  // Exact inverse mapping (level-0 pixels of j -> level-0 pixels of i) and its derivative.
  auto exact_i = [&](const Eigen::Vector2d& uv, Eigen::Vector2d* uv_i) {
    return mapPixel(*cam_j, *cam_i, *H_i_j, uv, uv_i) != ProjectionStatus::kInvalid;
  };
  Eigen::Matrix2d J_ij;
  const double h = 1e-3;
  for (int c = 0; c < 2; ++c) {
    Eigen::Vector2d d = Eigen::Vector2d::Zero(), up, um;
    d[c] = h;
    if (!exact_i(uv_j + d, &up) || !exact_i(uv_j - d, &um)) return out;
    J_ij.col(c) = (up - um) / (2 * h);
  }
  const int n = kDefaultPatchSize, half = n / 2;
  std::vector<Eigen::Vector2d> p_aff, p_lin, p_exact, q;
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      const Eigen::Vector2d o(x - half, y - half);
      q.push_back(uv_j / (1 << S) + o);
      p_aff.push_back(s.uv_i / (1 << Li) + A.inverse() * o * (1 << S));
      p_lin.push_back((s.uv_i + J_ij * o * (1 << S)) / (1 << Li));
      Eigen::Vector2d uv_i_exact;
      if (!exact_i(uv_j + o * (1 << S), &uv_i_exact)) return out;
      p_exact.push_back(uv_i_exact / (1 << Li));
    }
  }
  std::vector<Eigen::Vector2d> foot_i = p_exact, drawn_i = p_exact;
  foot_i.insert(foot_i.end(), p_lin.begin(), p_lin.end());
  drawn_i.insert(drawn_i.end(), p_aff.begin(), p_aff.end());
  const cv::Rect box_i = boundingBox(foot_i, 1), box_j = boundingBox(q, 1);
  const cv::Mat img_i = renderPlane(*cam_i, s.T_w_ci, s.tex, Li, boundingBox(drawn_i, 3));
  const cv::Mat img_j = renderPlane(*cam_j, s.T_w_cj, s.tex, S, boundingBox(q, 3));
  std::vector<float> warped, direct;
  if (!warpPatchAffine(A, img_i, s.uv_i, Li, S, &warped) || !samplePatch(img_j, uv_j, S, &direct)) {
    return out;
  }
  const double M_i = maxSecondDifference(img_i, box_i), M_j = maxSecondDifference(img_j, box_j);
  for (int k = 0; k < n * n; ++k) {
    double value;
    Eigen::RowVector2d grad;
    if (!interpolateBilinear(img_i, p_exact[k], &value, &grad)) return out;
    const double delta = (p_lin[k] - p_exact[k]).norm();
    const double affine = delta * (grad.norm() + M_i * delta);
    const double tol = M_i / 4 + M_j / 4 + affine + 1e-3;
    out.max_affine = std::max(out.max_affine, affine);
    const double error = std::abs(warped[k] - direct[k]);
    out.max_error = std::max(out.max_error, error);
    out.max_tol = std::max(out.max_tol, tol);
    out.max_excess = std::max(out.max_excess, error - tol);
  }
  out.interp_i = M_i / 4;
  out.interp_j = M_j / 4;
  out.ok = true;
  return out;
}

RC_GTEST_PROP(PatchWarp, WarpedReferencePatchMatchesTargetPatch, ()) {
  const TwoViewScene s = *genScene();
  const WarpComparison c = compareWarp(s);
  RC_PRE(c.ok);  // the patch is inside both images
  RC_CLASSIFY(s.level_i > 0 || s.search_level > 0, "pyramid levels");
  RC_TAG(c.max_tol < 1 ? "tol<1" : c.max_tol < 2 ? "tol<2" : c.max_tol < 5 ? "tol<5" : "tol>=5");
  RC_LOG() << vision_test::describe(s.calib_i) << "\n"
           << vision_test::describe(s.calib_j) << "\nuv_i=" << s.uv_i.transpose() << " levels "
           << s.level_i << "/" << s.search_level << " max error " << c.max_error << " max tol "
           << c.max_tol << " (interpolation " << c.interp_i << " + " << c.interp_j << ", affine "
           << c.max_affine << ")\n";
  RC_ASSERT(c.max_excess <= 0.0);
}

// A fixed scene where camera j is rolled by 60 deg and 1.4x closer: the true warp passes the
// bound with room to spare, while the identity warp, the transposed warp or a warp at the wrong
// level fails it: the bound is able to catch a wrong A.
TEST(PatchWarp, WrongWarpFailsTheBound) {
  TwoViewScene s;
  s.calib_i = vision_test::makeCalib(CameraModelType::kPinholeRadtan, 160, 0.75, 90, 0.5, 0.5, 1.0,
                                     {-0.2, 0.03, 5e-4, -5e-4});
  s.calib_j = vision_test::makeCalib(CameraModelType::kPinholeEquidistant, 128, 0.75, 100, 0.5, 0.5,
                                     1.0, {0.01, -0.005, 0.001, 0});
  s.T_w_ci = Eigen::Isometry3d::Identity();
  s.uv_i = Eigen::Vector2d(70, 55);
  const auto cam_i = makeCameraModel(s.calib_i);
  Eigen::Vector3d f_i;
  ASSERT_TRUE(cam_i->unproject(s.uv_i, &f_i));
  const Eigen::Vector3d X_w = 3.0 * f_i;
  s.tex.n_w = (Eigen::AngleAxisd(deg(30), Eigen::Vector3d::UnitX()) * -f_i).normalized();
  s.tex.d_w = s.tex.n_w.dot(X_w);
  s.tex.origin_w = X_w;
  s.tex.e1_w = s.tex.n_w.unitOrthogonal();
  s.tex.e2_w = s.tex.n_w.cross(s.tex.e1_w);
  const double lambda0 = 48.0 * 3.0 / s.calib_i.fx;  // 48 px per wavelength at level 0
  const Eigen::Vector3d view_w = Eigen::AngleAxisd(deg(-25), Eigen::Vector3d::UnitY()) * s.tex.n_w;
  s.T_w_cj = Eigen::Isometry3d::Identity();
  s.T_w_cj.linear() = lookAlong(-view_w, deg(60));
  s.T_w_cj.translation() = X_w + 3.0 / 1.4 * view_w;
  for (int level = 0; level < 2; ++level) {
    s.level_i = s.search_level = level;
    s.tex.omega = 2 * vision_test::kPi / (lambda0 * (1 << level));
    const WarpComparison good = compareWarp(s);
    ASSERT_TRUE(good.ok);
    EXPECT_LE(good.max_excess, 0.0) << "level " << level;
    EXPECT_LT(good.max_tol, 5.0) << "level " << level;
    const std::vector<WarpCorruption> corruptions = {
        [level](const Eigen::Matrix2d&) {
          return Eigen::Matrix2d(Eigen::Matrix2d::Identity() * (1 << level));
        },
        [](const Eigen::Matrix2d& A) { return Eigen::Matrix2d(A.transpose()); },
        [](const Eigen::Matrix2d& A) { return Eigen::Matrix2d(A * 2.0); }};
    for (size_t k = 0; k < corruptions.size(); ++k) {
      const WarpComparison wrong = compareWarp(s, corruptions[k]);
      ASSERT_TRUE(wrong.ok);
      EXPECT_GT(wrong.max_excess, 5.0) << "level " << level << " corruption " << k;
    }
  }
}

}  // namespace
}  // namespace omnilivo
