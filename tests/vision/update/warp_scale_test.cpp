// The warp-scale gate of the photometric residual (ResidualOptions::max_warp_scale): a point
// gives no rows exactly when a singular value of the reference warp B (current -> reference
// patch offsets) is outside [1 / s, s], and otherwise the same rows as without the gate; the
// closed-form 2x2 singular values equal Eigen's SVD.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>

#include <Eigen/SVD>

#include "estimator/vision/update/photometric_residual.h"
#include "estimator/vision/update/photometric_residual_warp.h"
#include "estimator/vision/update/vio_update.h"
#include "tests/vision/photometric_test_util.h"

namespace omnilivo {
namespace {

using photometric_test::deg;

RC_GTEST_PROP(WarpScale, ClosedFormSingularValuesEqualTheSvd, ()) {
  Eigen::Matrix2d M;
  for (int k = 0; k < 4; ++k) M(k / 2, k % 2) = *rc::gen::inRange(-3000, 3000) / 1000.0;
  const Eigen::Vector2d sv = singularValues2x2(M);
  const Eigen::Vector2d expected = Eigen::JacobiSVD<Eigen::Matrix2d>(M).singularValues();
  RC_ASSERT(std::abs(sv(0) - expected(0)) <= 1e-9 * (1.0 + expected(0)));
  // The smaller one through sqrt(f - root) loses digits when M is near singular: compare the
  // product with |det M| instead of the value itself there.
  RC_ASSERT(std::abs(sv(0) * sv(1) - std::abs(M.determinant())) <= 1e-9 * (1.0 + M.squaredNorm()));
  RC_ASSERT(sv(0) >= sv(1));
}

// The front camera of the 3-camera rig sees a textured plane; the reference is the same camera
// moved along its viewing ray (scale) and turned about the point (foreshortening), so B ranges
// from near identity to strongly stretched.
RC_GTEST_PROP(WarpScale, NoRowsExactlyWhenASingularValueLeavesTheRange, ()) {
  const std::vector<Eigen::Isometry3d> rig = photometric_test::leftFrontRightRig();
  const CameraCalib calib = photometric_test::smallCalib(CameraModelType::kPinholeRadtan, 90,
                                                         {0.0, 0.0, 0.0, 0.0}, {0.1, 0, 0});
  const auto cam = makeCameraModel(calib);
  const auto image = photometric_test::analyticPyramid(calib, 1.0, 0.0);
  const NavState x = photometric_test::makeState(Eigen::Isometry3d::Identity(), {1.0, 1.0, 1.0});
  Eigen::Vector3d f;
  RC_ASSERT(cam->unproject(Eigen::Vector2d(80.4, 60.3), &f));
  const Eigen::Vector3d p_w = rig[1] * (2.0 * f);
  const Eigen::Vector3d n_w = rig[1].linear() * -f;

  const double distance = *rc::gen::inRange(40, 600) / 100.0;  // reference 0.4 .. 6 m away
  const double turn = deg(*rc::gen::inRange(-60, 61));         // about the point, vertical axis
  const Eigen::Matrix3d R_turn =
      Eigen::AngleAxisd(turn, rig[1].linear() * Eigen::Vector3d::UnitY()).toRotationMatrix();
  Eigen::Isometry3d T_w_ref = rig[1];
  T_w_ref.linear() = R_turn * rig[1].linear();
  T_w_ref.translation() = p_w - R_turn * (rig[1].linear() * (distance * f));
  ReferenceView ref;
  ref.cam_id = 1;
  ref.camera = cam.get();
  ref.image = image.get();
  ref.T_c_w = T_w_ref.inverse();
  ref.tau = 1.0;
  CurrentView cur;
  cur.cam_id = 1;
  cur.camera = cam.get();
  cur.image = image.get();
  cur.T_b_c = rig[1];

  ResidualOptions off;
  off.level = *rc::gen::inRange(0, 2);
  PhotometricRows rows_off, rows_on;
  const ResidualStatus status_off = intraCameraResidual(p_w, n_w, ref, cur, x, off, &rows_off);
  RC_PRE(status_off == ResidualStatus::kOk);
  ReferenceWarp warp;
  RC_ASSERT(computeReferenceWarp(p_w, n_w, ref, *cam, currentCameraPose(x, cur.T_b_c, p_w),
                                 off.level, false, &warp) == ResidualStatus::kOk);
  const Eigen::Vector2d sv = singularValues2x2(warp.B);

  ResidualOptions on = off;
  on.max_warp_scale = *rc::gen::inRange(110, 300) / 100.0;
  const ResidualStatus status_on = intraCameraResidual(p_w, n_w, ref, cur, x, on, &rows_on);
  const bool inside = sv(0) <= on.max_warp_scale && sv(1) >= 1.0 / on.max_warp_scale;
  RC_TAG(inside ? "inside" : "outside");
  if (inside) {
    RC_ASSERT(status_on == ResidualStatus::kOk);
    RC_ASSERT(rows_on.rows() == rows_off.rows());
    RC_ASSERT((rows_on.r - rows_off.r).cwiseAbs().maxCoeff() == 0.0);
    // The gate computes B first and the warp Jacobian after: the same Jacobian rows.
    RC_ASSERT((rows_on.J_rot - rows_off.J_rot).cwiseAbs().maxCoeff() == 0.0);
    RC_ASSERT((rows_on.J_pos - rows_off.J_pos).cwiseAbs().maxCoeff() == 0.0);
  } else {
    RC_ASSERT(status_on == ResidualStatus::kWarpScale);
    RC_ASSERT(rows_on.rows() == 0);
  }
}

// One rule for the configured bound (validMaxWarpScale), used by validate() and the YAML reader:
// 0 (off) or a finite value above 1; a bound <= 1 would drop every patch.
RC_GTEST_PROP(WarpScale, ConfigAcceptsOffOrAFiniteBoundAboveOne, ()) {
  const double specials[] = {0.0, 1.0, -0.0, std::nan(""), INFINITY, -INFINITY, 1.0 + 1e-12};
  const int pick = *rc::gen::inRange(0, 10);
  const double s = pick < 7 ? specials[pick] : *rc::gen::inRange(-3000, 3000) / 1000.0;
  VioUpdateConfig c;
  c.max_warp_scale = s;
  const bool expected = s == 0.0 || (s > 1.0 && std::isfinite(s));
  RC_ASSERT(validate(c).ok() == expected);
}

}  // namespace
}  // namespace omnilivo
