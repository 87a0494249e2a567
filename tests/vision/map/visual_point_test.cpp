// Visual map points (Eq. 18): the rule for adding observations, the bound on their number, the
// drop rules and the bookkeeping of the reference observation.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>

#include "estimator/vision/map/visual_map.h"
#include "estimator/vision/map/visual_point.h"
#include "tests/vision/photometric_test_util.h"

namespace omnilivo {
namespace {

using photometric_test::deg;
using photometric_test::genUniform;

// A camera at centre c_w looking at the origin (world -> camera).
Eigen::Isometry3d lookingAtOrigin(const Eigen::Vector3d& c_w, double roll = 0.0) {
  Eigen::Isometry3d T_w_c = Eigen::Isometry3d::Identity();
  T_w_c.linear() = photometric_test::lookAlong(-c_w, roll);
  T_w_c.translation() = c_w;
  return T_w_c.inverse();
}

VisualObservation observation(int cam, int64_t t_ns, const Eigen::Isometry3d& T_c_w) {
  VisualObservation o;
  o.cam_id = cam;
  o.t_ns = t_ns;
  o.T_c_w = T_c_w;
  return o;
}

Eigen::Vector3d onCircle(double angle_deg, double radius = 3.0) {
  return radius * Eigen::Vector3d(std::cos(deg(angle_deg)), std::sin(deg(angle_deg)), 0.0);
}

TEST(VisualPoint, ConfigValidation) {
  EXPECT_TRUE(validate(VisualPointConfig{}).ok());
  VisualPointConfig c;
  c.max_observations = 1;
  const Status s = validate(c);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().find("max_observations"), std::string::npos);
  EXPECT_NE(s.error().find("got 1"), std::string::npos);
  c = {};
  c.min_view_angle_deg = std::nan("");
  EXPECT_FALSE(validate(c).ok());
  c = {};
  c.pyramid_levels = 0;
  EXPECT_FALSE(validate(c).ok());
  c = {};
  c.warp_margin_px = -1;
  EXPECT_NE(validate(c).error().find("warp_margin_px"), std::string::npos);
}

TEST(VisualPoint, FirstObservationBecomesTheReference) {
  VisualPoint p(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 2));
  EXPECT_EQ(p.normal_w(), Eigen::Vector3d::UnitZ());
  EXPECT_EQ(p.referenceIndex(), -1);
  EXPECT_EQ(p.referenceCamera(), -1);
  EXPECT_EQ(p.reference(), nullptr);
  EXPECT_EQ(p.latestIndex(), -1);
  const VisualPointConfig config;
  EXPECT_EQ(shouldAddObservation(p, 1, lookingAtOrigin(onCircle(0)), config),
            ObservationNeed::kFirst);
  EXPECT_EQ(p.addObservation(observation(1, 100, lookingAtOrigin(onCircle(0))), config), 0);
  EXPECT_EQ(p.referenceIndex(), 0);
  EXPECT_EQ(p.referenceCamera(), 1);
  EXPECT_EQ(p.addObservation(observation(2, 200, lookingAtOrigin(onCircle(30))), config), 1);
  EXPECT_EQ(p.referenceIndex(), 0);  // unchanged
  EXPECT_TRUE(p.setReference(1));
  EXPECT_EQ(p.referenceCamera(), 2);
  EXPECT_FALSE(p.setReference(2));
  EXPECT_FALSE(p.setReference(-1));
  EXPECT_EQ(p.referenceIndex(), 1);
  p.markTracked(7, 2);
  EXPECT_EQ(p.lastFrame(), 7);
  EXPECT_EQ(p.lastCamera(), 2);
}

TEST(VisualPoint, AddRuleThresholds) {
  VisualPointConfig config;
  config.min_translation_m = 0.5;
  config.min_rotation_deg = 10;
  config.min_view_angle_deg = 5;
  VisualPoint p(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX());
  const Eigen::Isometry3d T0 = lookingAtOrigin(onCircle(0));
  p.addObservation(observation(0, 0, T0), config);
  EXPECT_EQ(shouldAddObservation(p, 0, T0, config), ObservationNeed::kNotNeeded);
  EXPECT_EQ(shouldAddObservation(p, 1, T0, config), ObservationNeed::kNewCamera);
  // 0.6 m along the viewing ray: a translation but no view-angle change.
  EXPECT_EQ(shouldAddObservation(p, 0, lookingAtOrigin(onCircle(0, 3.6)), config),
            ObservationNeed::kTranslation);
  EXPECT_EQ(shouldAddObservation(p, 0, lookingAtOrigin(onCircle(0, 3.4)), config),
            ObservationNeed::kNotNeeded);
  // Rolled by 12 deg about the viewing ray.
  EXPECT_EQ(shouldAddObservation(p, 0, lookingAtOrigin(onCircle(0), deg(12)), config),
            ObservationNeed::kRotation);
  EXPECT_EQ(shouldAddObservation(p, 0, lookingAtOrigin(onCircle(0), deg(8)), config),
            ObservationNeed::kNotNeeded);
  // 6 deg around the point at 3 m: 0.31 m and 6 deg of rotation, but 6 deg of view angle.
  EXPECT_EQ(shouldAddObservation(p, 0, lookingAtOrigin(onCircle(6)), config),
            ObservationNeed::kViewAngle);
  EXPECT_EQ(shouldAddObservation(p, 0, lookingAtOrigin(onCircle(4)), config),
            ObservationNeed::kNotNeeded);
  Eigen::Isometry3d bad = T0;
  bad.translation().x() = std::nan("");
  EXPECT_EQ(shouldAddObservation(p, 0, bad, config), ObservationNeed::kInvalid);
  // Compared with the most recent observation, not the first.
  p.addObservation(observation(0, 10, lookingAtOrigin(onCircle(20))), config);
  EXPECT_EQ(shouldAddObservation(p, 0, lookingAtOrigin(onCircle(22)), config),
            ObservationNeed::kNotNeeded);
}

// Adding observations one by one never exceeds the bound, never drops the reference or the new
// observation, and keeps the reference index pointing at the same observation.
RC_GTEST_PROP(VisualPoint, BoundedAndReferenceKept, ()) {
  VisualPointConfig config;
  config.max_observations = *vision_test::genInt(2, 8);
  config.drop_rule = *rc::gen::arbitrary<bool>() ? VisualPointConfig::DropRule::kOldest
                                                 : VisualPointConfig::DropRule::kMostSimilarView;
  VisualPoint p(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  const int n_add = *vision_test::genInt(1, 30);
  for (int k = 0; k < n_add; ++k) {
    const int64_t t = 1000 * k;
    const int idx = p.addObservation(
        observation(k % 3, t, lookingAtOrigin(onCircle(*genUniform(-80, 80)))), config);
    RC_ASSERT(p.numObservations() <= config.max_observations);
    RC_ASSERT(idx >= 0 && idx < p.numObservations());
    RC_ASSERT(p.observations()[idx].t_ns == t);  // the new one is kept
    RC_ASSERT(p.referenceIndex() >= 0);
    if (*rc::gen::weightedElement<bool>({{1, true}, {4, false}})) {
      RC_ASSERT(p.setReference(*vision_test::genInt(0, p.numObservations())));
    }
    const int64_t ref_t = p.reference()->t_ns;
    p.addObservation(observation(0, t + 500, lookingAtOrigin(onCircle(*genUniform(-80, 80)))),
                     config);
    RC_ASSERT(p.reference()->t_ns == ref_t);
  }
}

TEST(VisualPoint, OldestRuleDropsTheOldestNonReference) {
  VisualPointConfig config;
  config.max_observations = 3;
  config.drop_rule = VisualPointConfig::DropRule::kOldest;
  VisualPoint p(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  for (int k = 0; k < 3; ++k) {
    p.addObservation(observation(0, 10 * k, lookingAtOrigin(onCircle(20 * k))), config);
  }
  // The reference (t = 0) is kept; t = 10 is the oldest other one.
  p.addObservation(observation(0, 30, lookingAtOrigin(onCircle(60))), config);
  std::vector<int64_t> times;
  for (const auto& o : p.observations()) times.push_back(o.t_ns);
  EXPECT_EQ(times, (std::vector<int64_t>{0, 20, 30}));
  EXPECT_EQ(p.reference()->t_ns, 0);
}

TEST(VisualPoint, MostSimilarViewRuleDropsTheRedundantView) {
  VisualPointConfig config;
  config.max_observations = 4;
  config.drop_rule = VisualPointConfig::DropRule::kMostSimilarView;
  VisualPoint p(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  // Views at 0, 40, 42 and 80 deg around the point: 40 and 42 are the redundant pair; the older
  // one (40) goes when a fifth view (-40) arrives.
  const double angles[] = {0, 40, 42, 80};
  for (int k = 0; k < 4; ++k) {
    p.addObservation(observation(0, 10 * k, lookingAtOrigin(onCircle(angles[k]))), config);
  }
  p.addObservation(observation(0, 40, lookingAtOrigin(onCircle(-40))), config);
  std::vector<int64_t> times;
  for (const auto& o : p.observations()) times.push_back(o.t_ns);
  EXPECT_EQ(times, (std::vector<int64_t>{0, 20, 30, 40}));
  EXPECT_NEAR(viewAngle(Eigen::Vector3d::Zero(), onCircle(0), onCircle(90)), deg(90), 1e-12);
  EXPECT_EQ(viewAngle(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), onCircle(90)), 0.0);
}

// The point's byte count follows its observations: the struct, the patch levels and its own half
// precision windows, added on addObservation and taken off on the drop.
TEST(VisualPoint, MemoryCountFollowsTheObservationsKept) {
  const CameraCalib calib = photometric_test::smallCalib(CameraModelType::kPinholeRadtan, 90);
  const auto cam = makeCameraModel(calib);
  std::shared_ptr<const ImagePyramid> image = photometric_test::analyticPyramid(calib, 1.0, 0.0);
  VisualPointConfig config;
  config.max_observations = 3;
  const Eigen::Vector3d p_w(0, 0.1, 0.05);
  VisualPoint pt(p_w, Eigen::Vector3d::UnitX());
  const size_t empty = pt.approxMemoryBytes();
  size_t one = 0;
  for (int k = 0; k < 5; ++k) {
    auto obs =
        makeObservation(p_w, *cam, 0, k, lookingAtOrigin(onCircle(2.0 * k)), 1.0, image, config);
    ASSERT_TRUE(obs.has_value());
    const size_t bytes = observationBytes(*obs);
    // At least the windows' pixels in half precision and the patch levels in float.
    size_t pixels = 0;
    for (const cv::Mat& level : obs->image->levels) pixels += level.total();
    EXPECT_GE(bytes, 2 * pixels + 3 * 64 * sizeof(float));
    if (k == 0) one = bytes;
    pt.addObservation(std::move(*obs), config);
  }
  EXPECT_EQ(pt.numObservations(), 3);
  size_t expected = empty;
  for (const VisualObservation& o : pt.observations()) expected += observationBytes(o);
  EXPECT_EQ(pt.approxMemoryBytes(), expected);
  EXPECT_GT(pt.approxMemoryBytes(), empty + 2 * one);
  VisualMap map(10);
  map.add(pt);
  map.add(pt);
  EXPECT_EQ(map.numObservations(), 6);
  EXPECT_GE(map.approxMemoryBytes(), 2 * pt.approxMemoryBytes());
}

// The update's verdicts on a point: rejections in a row are counted, an inlier resets the count
// (the pipeline retires a point at VisionConfig::retire_after_rejections).
TEST(VisualPoint, RejectionsCountInARowAndAnInlierResetsThem) {
  VisualPoint pt(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX());
  EXPECT_EQ(pt.rejections(), 0);
  pt.recordUpdate(false);
  pt.recordUpdate(false);
  EXPECT_EQ(pt.rejections(), 2);
  pt.recordUpdate(true);
  EXPECT_EQ(pt.rejections(), 0);
  pt.recordUpdate(false);
  EXPECT_EQ(pt.rejections(), 1);
}

// makeObservation projects the point, stores the patch pyramid and its own windows of the frame's
// levels (the warp's margin around the patch), not the frame.
TEST(VisualPoint, MakeObservationExtractsThePatchPyramid) {
  const CameraCalib calib = photometric_test::smallCalib(CameraModelType::kPinholeRadtan, 90);
  const auto cam = makeCameraModel(calib);
  std::shared_ptr<const ImagePyramid> image = photometric_test::analyticPyramid(calib, 1.0, 0.0);
  const Eigen::Isometry3d T_c_w = lookingAtOrigin(onCircle(0));
  VisualPointConfig config;
  const auto obs =
      makeObservation(Eigen::Vector3d(0, 0.1, 0.05), *cam, 2, 1234, T_c_w, 0.8, image, config);
  ASSERT_TRUE(obs.has_value());
  EXPECT_EQ(obs->cam_id, 2);
  EXPECT_EQ(obs->t_ns, 1234);
  EXPECT_EQ(obs->tau, 0.8);
  ASSERT_EQ(obs->patch.numLevels(), 3);
  Eigen::Vector2d uv;
  ASSERT_EQ(cam->project(T_c_w * Eigen::Vector3d(0, 0.1, 0.05), &uv), ProjectionStatus::kOk);
  EXPECT_NEAR((obs->uv - uv).norm(), 0.0, 1e-12);
  // The windows: their own copy, patch + 1 + 2 margin a side around floor(uv / 2^l), clipped.
  ASSERT_NE(obs->image, nullptr);
  EXPECT_NE(obs->image.get(), image.get());
  ASSERT_EQ(obs->image->numLevels(), 3);
  ASSERT_EQ(obs->image_origin.size(), 3u);
  const int side = config.patch_size + 1 + 2 * config.warp_margin_px;
  for (int l = 0; l < 3; ++l) {
    const cv::Mat& w = obs->image->levels[l];
    const cv::Mat& frame = image->levels[l];
    const Eigen::Vector2i o = obs->image_origin[l];
    const int u_lo = static_cast<int>(std::floor(uv.x() / (1 << l))) - 4 - config.warp_margin_px;
    const int v_lo = static_cast<int>(std::floor(uv.y() / (1 << l))) - 4 - config.warp_margin_px;
    EXPECT_EQ(o.x(), std::max(0, u_lo)) << l;
    EXPECT_EQ(o.y(), std::max(0, v_lo)) << l;
    EXPECT_EQ(w.cols, std::min(frame.cols, u_lo + side) - o.x()) << l;
    EXPECT_EQ(w.rows, std::min(frame.rows, v_lo + side) - o.y()) << l;
    EXPECT_NE(w.data, frame.data);
    ASSERT_EQ(w.type(), CV_16FC1) << l;  // half precision: relative step 2^-11
    for (int v = 0; v < w.rows; ++v) {
      for (int u = 0; u < w.cols; ++u) {
        const float f = frame.at<float>(o.y() + v, o.x() + u);
        ASSERT_NEAR(static_cast<float>(w.at<cv::float16_t>(v, u)), f, std::abs(f) * 0x1p-11f) << l;
      }
    }
  }
  PatchPyramid expected;
  ASSERT_TRUE(extractPatchPyramid(*image, uv, 8, 3, &expected));
  EXPECT_EQ(obs->patch.levels, expected.levels);
  // Behind the camera, near the edge (level-2 patch outside) or without an image: nothing.
  EXPECT_FALSE(makeObservation(Eigen::Vector3d(6, 0, 0), *cam, 2, 0, T_c_w, 1, image, config));
  Eigen::Vector3d f;
  ASSERT_TRUE(cam->unproject(Eigen::Vector2d(6.5, 60), &f));
  const Eigen::Vector3d near_edge = T_c_w.inverse() * (2.0 * f);
  EXPECT_FALSE(makeObservation(near_edge, *cam, 2, 0, T_c_w, 1, image, config));
  config.pyramid_levels = 1;
  EXPECT_TRUE(makeObservation(near_edge, *cam, 2, 0, T_c_w, 1, image, config));
  EXPECT_FALSE(makeObservation(near_edge, *cam, 2, 0, T_c_w, 1, nullptr, config));
  // The frame is not kept: only the caller holds it.
  EXPECT_EQ(image.use_count(), 1);
}

TEST(VisualPoint, CropPyramidRejectsBadInput) {
  const CameraCalib calib = photometric_test::smallCalib(CameraModelType::kPinholeRadtan, 90);
  const auto frame = photometric_test::analyticPyramid(calib, 1.0, 0.0);
  ImagePyramid window;
  std::vector<Eigen::Vector2i> origin;
  EXPECT_FALSE(cropPyramid(*frame, Eigen::Vector2d(50, 50), 8, 8, 4, &window, &origin));
  EXPECT_FALSE(cropPyramid(*frame, Eigen::Vector2d(std::nan(""), 50), 8, 8, 3, &window, &origin));
  EXPECT_FALSE(cropPyramid(*frame, Eigen::Vector2d(1e6, 50), 8, 8, 3, &window, &origin));
  EXPECT_TRUE(window.levels.empty());
  EXPECT_TRUE(origin.empty());
  ASSERT_TRUE(cropPyramid(*frame, Eigen::Vector2d(0, 0), 8, 0, 3, &window, &origin));
  EXPECT_EQ(window.levels[0].cols, 5);  // clipped: pixels 0..4 of 0 - 4 .. 0 + 4
  EXPECT_EQ(origin[0], Eigen::Vector2i(0, 0));
}

}  // namespace
}  // namespace omnilivo
