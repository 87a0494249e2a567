// Eq. (9) and Eq. (10) residual Jacobians w.r.t. rot, pos and every camera's tau equal central
// differences of the residual re-sampled at x [+] delta, on analytic images (no files), for
// random cameras of a left/front/right rig, random states, pyramid levels 0-2 and both kinds.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>

#include "estimator/vision/map/visual_point.h"
#include "estimator/vision/update/patch_gram.h"
#include "estimator/vision/update/patch_noise.h"
#include "estimator/vision/update/photometric_residual.h"
#include "estimator/vision/update/photometric_residual_warp.h"
#include "tests/vision/photometric_test_util.h"

namespace omnilivo {
namespace {

using photometric_test::deg;
using photometric_test::genUniform;

constexpr int kNumCameras = 3;

struct JacobianCase {
  std::vector<CameraCalib> calibs;
  std::vector<Eigen::Isometry3d> T_b_c = photometric_test::leftFrontRightRig();
  NavState x;
  ResidualKind kind = ResidualKind::kIntraCamera;
  int cur_cam = 1, ref_cam = 1, level = 0;
  Eigen::Isometry3d T_ci_w = Eigen::Isometry3d::Identity();
  double ref_tau = 1.0;
  Eigen::Vector3d p_w, n_w;
  ResidualOptions options;
};

rc::Gen<JacobianCase> genCase() {
  return rc::gen::exec([] {
    JacobianCase c;
    for (int k = 0; k < kNumCameras; ++k) c.calibs.push_back(*photometric_test::genSmallCalib());
    const Eigen::Isometry3d T_w_b = *vision_test::genPose(3.0);
    c.x = photometric_test::makeState(
        T_w_b, {*genUniform(0.5, 2), *genUniform(0.5, 2), *genUniform(0.5, 2)});
    c.kind = *rc::gen::arbitrary<bool>() ? ResidualKind::kCrossView : ResidualKind::kIntraCamera;
    c.cur_cam = *vision_test::genInt(0, kNumCameras);
    c.ref_cam = c.kind == ResidualKind::kIntraCamera
                    ? c.cur_cam
                    : (c.cur_cam + 1 + *vision_test::genInt(0, kNumCameras - 1)) % kNumCameras;
    c.level = *vision_test::genInt(0, 3);
    const auto cam_j = vision_test::makeModelOrFail(c.calibs[c.cur_cam]);
    const Eigen::Vector2d uv_j(*genUniform(45, 115), *genUniform(40, 80));
    Eigen::Vector3d f_j;
    RC_ASSERT(cam_j->unproject(uv_j, &f_j));
    const Eigen::Isometry3d T_w_cj = T_w_b * c.T_b_c[c.cur_cam];
    c.p_w = T_w_cj * (f_j * *genUniform(1.5, 4.0));
    c.n_w = T_w_cj.linear() * (*vision_test::genRotation(0, deg(50)) * -f_j);
    // The reference camera once looked roughly where camera j looks now.
    const Eigen::Isometry3d T_w_ci =
        T_w_cj * photometric_test::smallMotion(*vision_test::genRotation(0, deg(10)),
                                               *vision_test::genVector(-0.3, 0.3));
    c.T_ci_w = T_w_ci.inverse();
    c.ref_tau = *genUniform(0.5, 2);
    c.options.level = c.level;
    const int tau_rule = *vision_test::genInt(0, 3);
    c.options.reference_tau = static_cast<ResidualOptions::ReferenceTau>(tau_rule);
    return c;
  });
}

struct Evaluator {
  const JacobianCase& c;
  std::vector<std::unique_ptr<CameraModel>> cams;
  std::vector<std::shared_ptr<ImagePyramid>> now;
  std::shared_ptr<ImagePyramid> past;

  explicit Evaluator(const JacobianCase& jc) : c(jc) {
    for (int k = 0; k < kNumCameras; ++k) {
      cams.push_back(makeCameraModel(c.calibs[k]));
      now.push_back(photometric_test::analyticPyramid(c.calibs[k], 1.0 / c.x.tau[k], 0.7 * k));
    }
    past = photometric_test::analyticPyramid(c.calibs[c.ref_cam], 1.0 / c.ref_tau, 2.1);
  }
  ReferenceView ref() const {
    ReferenceView r;
    r.cam_id = c.ref_cam;
    r.camera = cams[c.ref_cam].get();
    r.image = past.get();
    r.T_c_w = c.T_ci_w;
    r.tau = c.ref_tau;
    return r;
  }
  CurrentView cur() const {
    CurrentView v;
    v.cam_id = c.cur_cam;
    v.camera = cams[c.cur_cam].get();
    v.image = now[c.cur_cam].get();
    v.T_b_c = c.T_b_c[c.cur_cam];
    return v;
  }
  ResidualStatus operator()(const NavState& x, PhotometricRows* rows,
                            const ResidualOptions& options) const {
    return photometricResidual(c.kind, c.p_w, c.n_w, ref(), cur(), x, options, rows);
  }
};

// Distance of a sample position to the nearest bilinear cell boundary (where the interpolant's
// gradient jumps and a central difference straddling it is meaningless).
double distanceToCellEdge(const Eigen::Vector2d& uv) {
  const auto frac = [](double a) { return std::abs(a - std::round(a)); };
  return std::min(frac(uv.x()), frac(uv.y()));
}

struct JacobianCheck {
  bool ok = false;
  int rows_checked = 0, rows_skipped = 0;
  double max_excess = -1e300;  // max over entries of |numeric - analytic| - tolerance
  double max_abs_error = 0, max_entry = 0;
};

JacobianCheck checkJacobian(const Evaluator& eval, const ResidualOptions& options) {
  JacobianCheck out;
  const StateLayout layout(kNumCameras);
  PhotometricRows rows;
  if (eval(eval.c.x, &rows, options) != ResidualStatus::kOk) return out;
  const int n = rows.rows();
  const int width = 6 + kNumCameras;
  Eigen::MatrixXd H_num(n, width);
  const std::vector<StateBlock> blocks = photometricBlocks(layout);
  int col = 0;
  for (const StateBlock& b : blocks) {
    for (int e = 0; e < b.size; ++e, ++col) {
      const double h = 1e-6;
      Eigen::VectorXd dx = Eigen::VectorXd::Zero(layout.dim());
      dx(b.offset + e) = h;
      PhotometricRows plus, minus;
      if (eval(boxplus(eval.c.x, dx, layout), &plus, options) != ResidualStatus::kOk ||
          eval(boxplus(eval.c.x, -dx, layout), &minus, options) != ResidualStatus::kOk) {
        return out;
      }
      H_num.col(col) = (plus.r - minus.r) / (2 * h);
    }
  }
  for (int k = 0; k < n; ++k) {
    if (distanceToCellEdge(rows.current_uv[k]) < 2e-3 ||
        distanceToCellEdge(rows.reference_uv[k]) < 2e-3) {
      ++out.rows_skipped;
      continue;
    }
    ++out.rows_checked;
    const Eigen::RowVectorXd h_an = photometricRow(rows, k, kNumCameras);
    const double scale = 1.0 + h_an.cwiseAbs().maxCoeff();
    for (int j = 0; j < width; ++j) {
      const double err = std::abs(H_num(k, j) - h_an(j));
      out.max_abs_error = std::max(out.max_abs_error, err);
      out.max_entry = std::max(out.max_entry, std::abs(h_an(j)));
      out.max_excess = std::max(out.max_excess, err - 2e-6 * scale);
    }
  }
  out.ok = true;
  return out;
}

RC_GTEST_PROP(PhotometricJacobian, EqualsCentralDifferences, ()) {
  const JacobianCase c = *genCase();
  const Evaluator eval(c);
  const JacobianCheck check = checkJacobian(eval, c.options);
  RC_PRE(check.ok);  // the patch and its warp fit both images
  RC_CLASSIFY(c.kind == ResidualKind::kCrossView, "cross-view");
  RC_TAG("level " + std::to_string(c.level));
  RC_LOG() << "kind " << static_cast<int>(c.kind) << " cams " << c.ref_cam << "->" << c.cur_cam
           << " level " << c.level << " checked " << check.rows_checked << " skipped "
           << check.rows_skipped << " max error " << check.max_abs_error << " max entry "
           << check.max_entry << "\n";
  RC_PRE(check.rows_checked >= 48);  // not a degenerate case with samples on pixel edges
  RC_ASSERT(check.max_excess <= 0.0);
}

// The compact form the VIO update uses (patch_gram.h): the normal equations from the samples'
// feature Gram and the column maps equal those of the expanded rows (patch_noise.h on H =
// [J_rot J_pos J_tau], G = [J_shift, tau_cur I_cur], r), with or without the reference
// Jacobian, for any shift / gain sigma; and photometricSamples gives the rows' own samples.
RC_GTEST_PROP(PhotometricJacobian, FeatureGramGivesTheRowsNormalEquations, ()) {
  const JacobianCase c = *genCase();
  const Evaluator eval(c);
  ResidualOptions options = c.options;
  options.reference_jacobian = *rc::gen::arbitrary<bool>();
  PhotometricRows rows;
  RC_PRE(eval(c.x, &rows, options) == ResidualStatus::kOk);
  PatchSamples samples;
  RC_ASSERT(photometricSamples(c.kind, c.p_w, c.n_w, eval.ref(), eval.cur(), c.x, options,
                               &samples) == ResidualStatus::kOk);
  RC_ASSERT(samples.rows() == rows.rows());
  RC_ASSERT((samples.F.col(kFeatResidual) - rows.r).cwiseAbs().maxCoeff() == 0.0);

  const int n = rows.rows(), n_tau = static_cast<int>(rows.tau_cams.size());
  const double sigma_shift = *rc::gen::element(0.0, 0.1, 0.5);
  const double sigma_gain = *rc::gen::element(0.0, 0.02, 0.2);
  const double var = *genUniform(100, 1000);
  std::vector<double> sigmas;
  Eigen::MatrixXd H(n, 6 + n_tau), G(n, 0);
  H << rows.J_rot, rows.J_pos, rows.J_tau;
  ColumnMap K(kNumPatchFeatures, 6 + n_tau);
  K.leftCols<6>() = poseMap(samples);
  for (int col = 0; col < n_tau; ++col) K.col(6 + col) = tauMap(samples, col);
  if (sigma_shift > 0.0) {
    G.conservativeResize(n, G.cols() + 2);
    G.rightCols<2>() = rows.J_shift;
    K.conservativeResize(Eigen::NoChange, K.cols() + 2);
    K.rightCols<2>() = shiftMap(samples);
    sigmas.insert(sigmas.end(), {sigma_shift, sigma_shift});
  }
  if (sigma_gain > 0.0) {
    G.conservativeResize(n, G.cols() + 1);
    G.rightCols<1>() = rows.tau_cur * rows.current;
    K.conservativeResize(Eigen::NoChange, K.cols() + 1);
    K.rightCols<1>() = gainMap(samples);
    sigmas.push_back(sigma_gain);
  }
  K.conservativeResize(Eigen::NoChange, K.cols() + 1);
  K.rightCols<1>() = residualMap();
  const Eigen::VectorXd sig = Eigen::Map<const Eigen::VectorXd>(sigmas.data(), sigmas.size());

  Eigen::MatrixXd dense_A, compact_A;
  Eigen::VectorXd dense_b, compact_b;
  double dense_chi2 = 0.0, compact_chi2 = 0.0;
  RC_ASSERT(patchNormalEquations(H, rows.r, G, var, sig, &dense_A, &dense_b, &dense_chi2));
  const ColumnGram M = columnGram(featureGram(samples), K);
  RC_ASSERT(
      patchNormalEquationsFromGram(M, 6 + n_tau, sig, var, &compact_A, &compact_b, &compact_chi2));
  RC_ASSERT((compact_A - dense_A).norm() <= 1e-9 * (1.0 + dense_A.norm()));
  RC_ASSERT((compact_b - dense_b).norm() <= 1e-9 * (1.0 + dense_b.norm()) + 1e-9 * dense_A.norm());
  RC_ASSERT(std::abs(compact_chi2 - dense_chi2) <=
            1e-9 * (1.0 + dense_chi2) + 1e-9 * M(M.rows() - 1, M.rows() - 1) / var);
  // The sum of squared residuals is the Gram's last entry.
  RC_ASSERT(std::abs(M(M.rows() - 1, M.rows() - 1) - rows.r.squaredNorm()) <=
            1e-12 * (1.0 + rows.r.squaredNorm()));
}

// The warp's derivative alone: d B / d x from computeReferenceWarp equals central differences
// of the affine warp (homography.h's affineWarp) under x [+] delta.
RC_GTEST_PROP(PhotometricJacobian, WarpDerivativeEqualsCentralDifferences, ()) {
  const JacobianCase c = *genCase();
  const Evaluator eval(c);
  const ReferenceView ref = eval.ref();
  const CurrentView cur = eval.cur();
  const auto warpAt = [&](const NavState& x, ReferenceWarp* w) {
    return computeReferenceWarp(c.p_w, c.n_w, ref, *cur.camera,
                                currentCameraPose(x, cur.T_b_c, c.p_w), c.level, true, w);
  };
  ReferenceWarp warp;
  RC_PRE(warpAt(c.x, &warp) == ResidualStatus::kOk);
  const StateLayout layout(kNumCameras);
  const double h = 1e-6;
  for (int m = 0; m < 6; ++m) {
    Eigen::VectorXd dx = Eigen::VectorXd::Zero(layout.dim());
    dx((m < 3 ? layout.rot().offset : layout.pos().offset) + m % 3) = h;
    ReferenceWarp plus, minus;
    RC_ASSERT(warpAt(boxplus(c.x, dx, layout), &plus) == ResidualStatus::kOk);
    RC_ASSERT(warpAt(boxplus(c.x, -dx, layout), &minus) == ResidualStatus::kOk);
    const Eigen::Matrix2d numeric = (plus.B - minus.B) / (2 * h);
    RC_ASSERT((numeric - warp.dB_dx[m]).cwiseAbs().maxCoeff() <=
              1e-5 * (1.0 + warp.dB_dx[m].cwiseAbs().maxCoeff()));
  }
}

// The reference stored as an observation's windows (visual_point.h cropPyramid, any margin)
// gives the same rows as the whole reference frame, or kReferenceOutside exactly when a warped
// sample's bilinear cell leaves the window.
RC_GTEST_PROP(PhotometricJacobian, WindowedReferenceEqualsWholeFrame, ()) {
  const JacobianCase c = *genCase();
  const Evaluator eval(c);
  PhotometricRows full, windowed;
  RC_PRE(eval(c.x, &full, c.options) == ResidualStatus::kOk);
  Eigen::Vector2d uv_i;
  RC_ASSERT(eval.cams[c.ref_cam]->project(c.T_ci_w * c.p_w, &uv_i) == ProjectionStatus::kOk);
  const int margin = *vision_test::genInt(0, 12);
  ImagePyramid window;
  std::vector<Eigen::Vector2i> origin;
  RC_ASSERT(cropPyramid(*eval.past, uv_i, c.options.patch_size, margin, 3, &window, &origin));
  ReferenceView ref = eval.ref();
  ref.image = &window;
  ref.origin = origin.data();
  const ResidualStatus s =
      photometricResidual(c.kind, c.p_w, c.n_w, ref, eval.cur(), c.x, c.options, &windowed);
  const cv::Mat& level = window.levels[c.level];
  const Eigen::Vector2d o = origin[c.level].cast<double>();
  bool inside = true;
  for (const Eigen::Vector2d& q : full.reference_uv) {
    const Eigen::Vector2d w = q - o;
    inside =
        inside && w.x() >= 0 && w.y() >= 0 && w.x() <= level.cols - 1 && w.y() <= level.rows - 1;
  }
  RC_CLASSIFY(inside, "inside the window");
  if (!inside) {
    RC_ASSERT(s == ResidualStatus::kReferenceOutside);
    RC_ASSERT(windowed.rows() == 0);
    return;
  }
  RC_ASSERT(s == ResidualStatus::kOk);
  RC_ASSERT(windowed.rows() == full.rows());
  RC_ASSERT((windowed.r - full.r).cwiseAbs().maxCoeff() <=
            1e-9 * (1.0 + full.r.cwiseAbs().maxCoeff()));
  const double J_scale = 1.0 + full.J_rot.cwiseAbs().maxCoeff() + full.J_pos.cwiseAbs().maxCoeff();
  RC_ASSERT((windowed.J_rot - full.J_rot).cwiseAbs().maxCoeff() <= 1e-9 * J_scale);
  RC_ASSERT((windowed.J_pos - full.J_pos).cwiseAbs().maxCoeff() <= 1e-9 * J_scale);
}

// A Cross-View case where the warp turns a lot with the current pose (camera j rolled 25 deg
// against the reference): the Jacobian without J^i (reference_jacobian = false, the reference
// treated as constant) fails the same check, so the check can tell a missing J^i.
TEST(PhotometricJacobian, MissingReferenceJacobianIsDetected) {
  JacobianCase c;
  c.calibs = {photometric_test::smallCalib(CameraModelType::kPinholeRadtan, 90, {-0.1, 0.01, 0, 0}),
              photometric_test::smallCalib(CameraModelType::kPinholeEquidistant, 95),
              photometric_test::smallCalib(CameraModelType::kPinholeRadtan, 85)};
  c.x = photometric_test::makeState(Eigen::Isometry3d::Identity(), {1.2, 0.9, 1.0});
  c.kind = ResidualKind::kCrossView;
  c.cur_cam = 1;
  c.ref_cam = 0;
  const auto cam_j = makeCameraModel(c.calibs[1]);
  Eigen::Vector3d f_j;
  ASSERT_TRUE(cam_j->unproject(Eigen::Vector2d(70.37, 52.61), &f_j));
  const Eigen::Isometry3d T_w_cj = c.T_b_c[1];
  c.p_w = T_w_cj * (2.0 * f_j);
  c.n_w = T_w_cj.linear() * (Eigen::AngleAxisd(deg(20), Eigen::Vector3d::UnitX()) * -f_j);
  c.T_ci_w =
      (T_w_cj * photometric_test::smallMotion(Eigen::AngleAxisd(deg(25), f_j).toRotationMatrix(),
                                              Eigen::Vector3d(0.1, -0.05, 0.1)))
          .inverse();
  c.ref_tau = 1.1;
  const Evaluator eval(c);
  const JacobianCheck good = checkJacobian(eval, c.options);
  ASSERT_TRUE(good.ok);
  EXPECT_GE(good.rows_checked, 48);
  EXPECT_LE(good.max_excess, 0.0);
  ResidualOptions without = c.options;
  without.reference_jacobian = false;
  const JacobianCheck bad = checkJacobian(eval, without);
  ASSERT_TRUE(bad.ok);
  EXPECT_GT(bad.max_excess, 1.0);
}

}  // namespace
}  // namespace omnilivo
