// Row bookkeeping of the photometric residuals: points behind or outside a camera, reference
// samples outside the reference image, degenerate warps and malformed input give no rows and a
// status; the dense row layout over photometricBlocks; residual values from their samples.

#include <gtest/gtest.h>

#include <cmath>

#include "estimator/vision/image/patch_warp.h"
#include "estimator/vision/update/photometric_residual.h"
#include "estimator/vision/update/photometric_residual_warp.h"
#include "tests/vision/photometric_test_util.h"

namespace omnilivo {
namespace {

using photometric_test::deg;

class PhotometricStatus : public ::testing::Test {
 protected:
  void SetUp() override {
    for (int c = 0; c < 3; ++c) {
      calibs_.push_back(photometric_test::smallCalib(
          c == 1 ? CameraModelType::kPinholeEquidistant : CameraModelType::kPinholeRadtan, 90,
          {0.0, 0.0, 0.0, 0.0}, {0.1, 0, 0}));
      cams_.push_back(makeCameraModel(calibs_.back()));
      images_.push_back(photometric_test::analyticPyramid(calibs_.back(), 1.0, 0.5 * c));
    }
    x_ = photometric_test::makeState(Eigen::Isometry3d::Identity(), {1.0, 1.25, 0.8});
    // A point 2 m in front of the front camera (1), 0.4 px off a pixel centre.
    Eigen::Vector3d f;
    ASSERT_TRUE(cams_[1]->unproject(Eigen::Vector2d(80.4, 60.3), &f));
    p_w_ = rig_[1] * (2.0 * f);
    n_w_ = rig_[1].linear() * -f;
  }

  ReferenceView ref(int cam, const Eigen::Isometry3d& T_w_c) const {
    ReferenceView r;
    r.cam_id = cam;
    r.camera = cams_[cam].get();
    r.image = images_[cam].get();
    r.T_c_w = T_w_c.inverse();
    r.tau = 0.9;
    return r;
  }
  CurrentView cur(int cam) const {
    CurrentView v;
    v.cam_id = cam;
    v.camera = cams_[cam].get();
    v.image = images_[cam].get();
    v.T_b_c = rig_[cam];
    return v;
  }
  // The reference: camera `cam` placed so it looked where the front camera looks now, 10 cm off.
  ReferenceView nearbyRef(int cam) const {
    return ref(cam,
               rig_[1] * photometric_test::smallMotion(
                             Eigen::AngleAxisd(deg(3), Eigen::Vector3d::UnitY()).toRotationMatrix(),
                             Eigen::Vector3d(0.1, 0.0, 0.0)));
  }

  std::vector<Eigen::Isometry3d> rig_ = photometric_test::leftFrontRightRig();
  std::vector<CameraCalib> calibs_;
  std::vector<std::unique_ptr<CameraModel>> cams_;
  std::vector<std::shared_ptr<ImagePyramid>> images_;
  NavState x_;
  Eigen::Vector3d p_w_, n_w_;
};

TEST_F(PhotometricStatus, ValidRowsAndTheirLayout) {
  PhotometricRows rows;
  ASSERT_EQ(intraCameraResidual(p_w_, n_w_, nearbyRef(1), cur(1), x_, {}, &rows),
            ResidualStatus::kOk);
  ASSERT_EQ(rows.rows(), 64);
  EXPECT_EQ(rows.tau_cams, std::vector<int>{1});  // Eq. (9): the stored tau_ref has no column
  for (int k = 0; k < 64; ++k) {
    EXPECT_NEAR(rows.r(k), 1.25 * rows.current(k) - 0.9 * rows.reference(k), 1e-9);
    const Eigen::RowVectorXd h = photometricRow(rows, k, 3);
    ASSERT_EQ(h.size(), 9);
    EXPECT_EQ(h.segment<3>(0), rows.J_rot.row(k));
    EXPECT_EQ(h.segment<3>(3), rows.J_pos.row(k));
    EXPECT_EQ(h(6), 0.0);
    EXPECT_DOUBLE_EQ(h(7), rows.current(k));
    EXPECT_EQ(h(8), 0.0);
  }
  // Eq. (10): tau_i (state) and tau_j columns, d r / d tau_i = W, d r / d tau_j = -I_j.
  ASSERT_EQ(crossViewResidual(p_w_, n_w_, nearbyRef(2), cur(1), x_, {}, &rows),
            ResidualStatus::kOk);
  EXPECT_EQ(rows.tau_cams, (std::vector<int>{1, 2}));
  for (int k = 0; k < 64; ++k) {
    EXPECT_NEAR(rows.r(k), 0.8 * rows.reference(k) - 1.25 * rows.current(k), 1e-9);
    const Eigen::RowVectorXd h = photometricRow(rows, k, 3);
    EXPECT_EQ(h(6), 0.0);
    EXPECT_DOUBLE_EQ(h(7), -rows.current(k));
    EXPECT_DOUBLE_EQ(h(8), rows.reference(k));
  }
  // Blocks in column order.
  const StateLayout layout(3);
  const auto blocks = photometricBlocks(layout);
  ASSERT_EQ(blocks.size(), 5u);
  EXPECT_EQ(blocks[0].offset, layout.rot().offset);
  EXPECT_EQ(blocks[1].offset, layout.pos().offset);
  EXPECT_EQ(blocks[4].offset, layout.tau(2).offset);
}

// The reference samples are exactly those of patch_warp.h's warpPatchAffine with affineWarp's A.
TEST_F(PhotometricStatus, ReferenceSamplesMatchPatchWarp) {
  for (int level = 0; level < 3; ++level) {
    ResidualOptions options;
    options.level = level;
    const ReferenceView r = nearbyRef(2);
    PhotometricRows rows;
    ASSERT_EQ(crossViewResidual(p_w_, n_w_, r, cur(1), x_, options, &rows), ResidualStatus::kOk);
    ReferenceWarp warp;
    ASSERT_EQ(computeReferenceWarp(p_w_, n_w_, r, *cams_[1], currentCameraPose(x_, rig_[1], p_w_),
                                   level, false, &warp),
              ResidualStatus::kOk);
    std::vector<float> patch;
    ASSERT_TRUE(
        warpPatchAffine(warp.A_j_i, r.image->levels[level], warp.uv_i, level, level, &patch));
    for (int k = 0; k < 64; ++k) EXPECT_NEAR(rows.reference(k), patch[k], 1e-3) << level;
    std::vector<float> direct;
    ASSERT_TRUE(samplePatch(images_[1]->levels[level], (rows.current_uv[36]) * (1 << level), level,
                            &direct));
    for (int k = 0; k < 64; ++k) EXPECT_NEAR(rows.current(k), direct[k], 1e-3) << level;
  }
}

TEST_F(PhotometricStatus, BehindOrOutsideGivesNoRows) {
  PhotometricRows rows;
  // Behind the front camera.
  const Eigen::Vector3d behind = rig_[1] * Eigen::Vector3d(0.1, 0.0, -2.0);
  EXPECT_EQ(intraCameraResidual(behind, n_w_, nearbyRef(1), cur(1), x_, {}, &rows),
            ResidualStatus::kBehindCurrent);
  EXPECT_EQ(rows.rows(), 0);
  EXPECT_EQ(rows.J_rot.rows(), 0);
  // In front but outside the image (60 deg off axis in a 90 deg camera).
  const Eigen::Vector3d outside = rig_[1] * Eigen::Vector3d(2.0 * std::tan(deg(60)), 0.0, 2.0);
  EXPECT_EQ(intraCameraResidual(outside, n_w_, nearbyRef(1), cur(1), x_, {}, &rows),
            ResidualStatus::kOutsideCurrent);
  EXPECT_EQ(rows.rows(), 0);
  // Inside at level 0 but its level-2 patch (16 px half width) crosses the edge.
  Eigen::Vector3d f;
  ASSERT_TRUE(cams_[1]->unproject(Eigen::Vector2d(12.5, 60.2), &f));
  const Eigen::Vector3d near_edge = rig_[1] * (2.0 * f);
  const ReferenceView same_pose = ref(1, rig_[1]);
  ResidualOptions level2;
  level2.level = 2;
  EXPECT_EQ(intraCameraResidual(near_edge, n_w_, same_pose, cur(1), x_, {}, &rows),
            ResidualStatus::kOk);
  EXPECT_EQ(intraCameraResidual(near_edge, n_w_, same_pose, cur(1), x_, level2, &rows),
            ResidualStatus::kOutsideCurrent);
  EXPECT_EQ(rows.rows(), 0);
  // The border option shrinks the valid region (the patch starts at u = 8.5).
  ResidualOptions border;
  border.border = 8;
  EXPECT_EQ(intraCameraResidual(near_edge, n_w_, same_pose, cur(1), x_, border, &rows),
            ResidualStatus::kOk);
  border.border = 9;
  EXPECT_EQ(intraCameraResidual(near_edge, n_w_, same_pose, cur(1), x_, border, &rows),
            ResidualStatus::kOutsideCurrent);
}

TEST_F(PhotometricStatus, ReferenceProblemsGiveNoRows) {
  PhotometricRows rows;
  // The reference camera looked the other way: p is behind it.
  const ReferenceView away =
      ref(2, rig_[1] * photometric_test::smallMotion(
                           Eigen::AngleAxisd(deg(180), Eigen::Vector3d::UnitY()).toRotationMatrix(),
                           Eigen::Vector3d::Zero()));
  EXPECT_EQ(crossViewResidual(p_w_, n_w_, away, cur(1), x_, {}, &rows),
            ResidualStatus::kReferenceInvalid);
  EXPECT_EQ(rows.rows(), 0);
  // The reference camera 4x closer to p, turned by 40 deg so that p sits 67 px off its centre:
  // the warped patch (scaled up 4x, half width 16 px) leaves the reference image.
  Eigen::Vector3d f;
  ASSERT_TRUE(cams_[1]->unproject(Eigen::Vector2d(80.4, 60.3), &f));
  Eigen::Isometry3d T_w_ci = rig_[1];
  T_w_ci.translation() += 1.5 * (rig_[1].linear() * f);
  T_w_ci.linear() = rig_[1].linear() * Eigen::AngleAxisd(deg(40), Eigen::Vector3d::UnitY());
  EXPECT_EQ(crossViewResidual(p_w_, n_w_, ref(0, T_w_ci), cur(1), x_, {}, &rows),
            ResidualStatus::kReferenceOutside);
  EXPECT_EQ(rows.rows(), 0);
  // The plane passes through the current camera's centre: no homography.
  const Eigen::Vector3d c_j = rig_[1].translation();
  const Eigen::Vector3d n_edge = (p_w_ - c_j).cross(Eigen::Vector3d::UnitZ()).normalized();
  EXPECT_EQ(crossViewResidual(p_w_, n_edge, nearbyRef(2), cur(1), x_, {}, &rows),
            ResidualStatus::kDegenerateWarp);
}

TEST_F(PhotometricStatus, MalformedInputGivesNoRows) {
  PhotometricRows rows;
  // Kind and camera ids disagree.
  EXPECT_EQ(intraCameraResidual(p_w_, n_w_, nearbyRef(2), cur(1), x_, {}, &rows),
            ResidualStatus::kInvalidInput);
  EXPECT_EQ(crossViewResidual(p_w_, n_w_, nearbyRef(1), cur(1), x_, {}, &rows),
            ResidualStatus::kInvalidInput);
  // No image, level beyond the pyramid, tau outside the state, NaN, zero normal.
  ReferenceView no_image = nearbyRef(1);
  no_image.image = nullptr;
  EXPECT_EQ(intraCameraResidual(p_w_, n_w_, no_image, cur(1), x_, {}, &rows),
            ResidualStatus::kInvalidInput);
  ResidualOptions deep;
  deep.level = 3;
  EXPECT_EQ(intraCameraResidual(p_w_, n_w_, nearbyRef(1), cur(1), x_, deep, &rows),
            ResidualStatus::kInvalidInput);
  NavState short_tau = x_;
  short_tau.tau.resize(2);
  EXPECT_EQ(crossViewResidual(p_w_, n_w_, nearbyRef(2), cur(1), short_tau, {}, &rows),
            ResidualStatus::kInvalidInput);
  EXPECT_EQ(intraCameraResidual(Eigen::Vector3d::Constant(std::nan("")), n_w_, nearbyRef(1), cur(1),
                                x_, {}, &rows),
            ResidualStatus::kInvalidInput);
  EXPECT_EQ(intraCameraResidual(p_w_, Eigen::Vector3d::Zero(), nearbyRef(1), cur(1), x_, {}, &rows),
            ResidualStatus::kInvalidInput);
  EXPECT_EQ(rows.rows(), 0);
  // makeReferenceView keeps the observation's data.
  VisualObservation obs;
  obs.cam_id = 2;
  obs.tau = 0.7;
  obs.image = images_[2];
  const ReferenceView from_obs = makeReferenceView(obs, *cams_[2]);
  EXPECT_EQ(from_obs.image, images_[2].get());
  EXPECT_EQ(from_obs.tau, 0.7);
  EXPECT_EQ(from_obs.cam_id, 2);
}

}  // namespace
}  // namespace omnilivo
