// Normalised pyramids (Eq. 5 + pyrDown) and multi-level patch extraction with border checks.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <opencv2/imgproc.hpp>

#include "estimator/vision/image/photometric.h"
#include "estimator/vision/image/reference_patch.h"
#include "tests/vision/photometric_test_util.h"

namespace omnilivo {
namespace {

using photometric_test::genUniform;
using vision_test::linearImage;

TEST(ReferencePatch, PyramidSizesAndNormalisation) {
  const CameraCalib calib = photometric_test::smallCalib(CameraModelType::kPinholeRadtan, 90,
                                                         {0, 0, 0, 0}, {0.3, 0.05, 0.0});
  const auto vig = VignettingModel::create(calib);
  ASSERT_TRUE(vig.ok());
  cv::Mat raw(calib.height, calib.width, CV_8UC1, cv::Scalar(100));
  const auto pyramid = buildNormalisedPyramid(raw, vig->map(), 3);
  ASSERT_TRUE(pyramid.ok()) << pyramid.error();
  ASSERT_EQ(pyramid->numLevels(), 3);
  EXPECT_EQ(pyramid->levels[0].size(), cv::Size(160, 120));
  EXPECT_EQ(pyramid->levels[1].size(), cv::Size(80, 60));
  EXPECT_EQ(pyramid->levels[2].size(), cv::Size(40, 30));
  for (const cv::Mat& level : pyramid->levels) EXPECT_EQ(level.type(), CV_32FC1);
  // Level 0 is V * I (Eq. 5).
  const Eigen::Vector2d corner(0, 0);
  EXPECT_NEAR(pyramid->levels[0].at<float>(0, 0), 100.0 * vig->value(corner), 1e-3);
  EXPECT_GT(pyramid->levels[0].at<float>(0, 0), pyramid->levels[0].at<float>(60, 80));
  // Level 1 is pyrDown of level 0.
  cv::Mat expected;
  cv::pyrDown(pyramid->levels[0], expected);
  EXPECT_EQ(cv::norm(expected, pyramid->levels[1], cv::NORM_INF), 0.0);
}

// The in-place builder (VioModule's per-camera pool) reuses the previous frame's buffers and
// gives the same levels as a fresh build; a level someone else still holds is not overwritten;
// a failure leaves no levels.
TEST(ReferencePatch, InPlacePyramidReusesUnsharedBuffersOnly) {
  const CameraCalib calib = photometric_test::smallCalib(CameraModelType::kPinholeRadtan, 90,
                                                         {0, 0, 0, 0}, {0.3, 0.05, 0.0});
  const auto vig = VignettingModel::create(calib);
  ASSERT_TRUE(vig.ok());
  cv::Mat raw1(calib.height, calib.width, CV_8UC1), raw2(calib.height, calib.width, CV_8UC1);
  cv::randu(raw1, 0, 255);
  cv::randu(raw2, 0, 255);
  ImagePyramid pool;
  ASSERT_TRUE(buildNormalisedPyramid(raw1, vig->map(), 3, &pool).ok());
  const float* level0_data = pool.levels[0].ptr<float>(0);
  const float* level2_data = pool.levels[2].ptr<float>(0);
  const cv::Mat held = pool.levels[1];  // a header kept past the frame
  const cv::Mat held_copy = held.clone();
  ASSERT_TRUE(buildNormalisedPyramid(raw2, vig->map(), 3, &pool).ok());
  EXPECT_EQ(pool.levels[0].ptr<float>(0), level0_data);  // reused
  EXPECT_EQ(pool.levels[2].ptr<float>(0), level2_data);
  EXPECT_NE(pool.levels[1].ptr<float>(0), held.ptr<float>(0));  // shared: a new buffer
  EXPECT_EQ(cv::norm(held, held_copy, cv::NORM_INF), 0.0);
  const auto fresh = buildNormalisedPyramid(raw2, vig->map(), 3);
  ASSERT_TRUE(fresh.ok());
  for (int l = 0; l < 3; ++l) {
    EXPECT_EQ(cv::norm(pool.levels[l], fresh->levels[l], cv::NORM_INF), 0.0) << l;
  }
  const cv::Mat wrong(10, 10, CV_8UC1, cv::Scalar(1));
  const Status bad = buildNormalisedPyramid(wrong, vig->map(), 3, &pool);
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("does not match the vignetting map"), std::string::npos)
      << bad.error();
  EXPECT_EQ(pool.numLevels(), 0);
}

TEST(ReferencePatch, BadInputIsAnError) {
  const cv::Mat map(120, 160, CV_32FC1, cv::Scalar(1));
  EXPECT_FALSE(buildNormalisedPyramid(cv::Mat(100, 160, CV_8UC1), map, 3).ok());
  EXPECT_FALSE(buildNormalisedPyramid(cv::Mat(120, 160, CV_16UC1), map, 3).ok());
  EXPECT_FALSE(buildNormalisedPyramid(cv::Mat(120, 160, CV_8UC1), map, 0).ok());
  const auto too_deep = buildPyramid(cv::Mat(8, 8, CV_32FC1, cv::Scalar(0)), 5);
  ASSERT_FALSE(too_deep.ok());
  EXPECT_NE(too_deep.error().find("too small"), std::string::npos);
  EXPECT_FALSE(buildPyramid(cv::Mat(), 1).ok());
}

// On a linear image (which pyrDown keeps linear away from the border) every level's patch is
// the linear function at level-0 position (uv / 2^l + o) 2^l.
RC_GTEST_PROP(ReferencePatch, PatchPyramidSamplesEveryLevel, ()) {
  const double a = *genUniform(-1, 1), b = *genUniform(-1, 1);
  const auto pyramid = buildPyramid(linearImage(160, 120, a, b, 200.0), 3);
  RC_ASSERT(pyramid.ok());
  const Eigen::Vector2d uv(*genUniform(32, 128), *genUniform(32, 88));
  PatchPyramid patch;
  RC_ASSERT(extractPatchPyramid(*pyramid, uv, 8, 3, &patch));
  RC_ASSERT(patch.numLevels() == 3);
  RC_ASSERT(patch.patch_size == 8);
  for (int l = 0; l < 3; ++l) {
    RC_ASSERT(patch.levels[l].size() == 64u);
    for (int y = 0; y < 8; ++y) {
      for (int x = 0; x < 8; ++x) {
        const Eigen::Vector2d p0 = (uv / (1 << l) + Eigen::Vector2d(x - 4, y - 4)) * (1 << l);
        RC_ASSERT(std::abs(patch.levels[l][y * 8 + x] - (a * p0.x() + b * p0.y() + 200.0)) <= 1e-3);
      }
    }
  }
}

// patchFits is exactly "every sample of every level inside [border, size - 1 - border]".
RC_GTEST_PROP(ReferencePatch, FitsExactlyWhenAllSamplesAreInside, ()) {
  static const auto pyramid = buildPyramid(linearImage(160, 120, 0.5, 0.25, 10.0), 3);
  const Eigen::Vector2d uv(*genUniform(-10, 170), *genUniform(-10, 130));
  const int levels = *vision_test::genInt(1, 4);
  const int size = *rc::gen::element(4, 6, 8);
  const double border = *rc::gen::element(0.0, 1.0, 2.5);
  bool inside = true;
  for (int l = 0; l < levels; ++l) {
    const cv::Mat& img = pyramid->levels[l];
    for (int y = 0; y < size; ++y) {
      for (int x = 0; x < size; ++x) {
        const Eigen::Vector2d p = uv / (1 << l) + Eigen::Vector2d(x - size / 2, y - size / 2);
        inside = inside && p.x() >= border && p.y() >= border && p.x() <= img.cols - 1 - border &&
                 p.y() <= img.rows - 1 - border;
      }
    }
  }
  RC_ASSERT(patchFits(*pyramid, uv, size, levels, border) == inside);
  PatchPyramid patch;
  RC_ASSERT(extractPatchPyramid(*pyramid, uv, size, levels, &patch, border) == inside);
  RC_ASSERT(patch.numLevels() == (inside ? levels : 0));
}

TEST(ReferencePatch, RejectsImpossibleRequests) {
  const auto pyramid = buildPyramid(linearImage(160, 120, 1, 1, 0), 2);
  ASSERT_TRUE(pyramid.ok());
  PatchPyramid patch;
  EXPECT_FALSE(extractPatchPyramid(*pyramid, Eigen::Vector2d(80, 60), 8, 3, &patch));  // 2 levels
  EXPECT_FALSE(extractPatchPyramid(*pyramid, Eigen::Vector2d(80, 60), 0, 1, &patch));
  EXPECT_FALSE(extractPatchPyramid(*pyramid, Eigen::Vector2d(std::nan(""), 60), 8, 1, &patch));
  EXPECT_TRUE(patch.levels.empty());
  EXPECT_TRUE(extractPatchPyramid(*pyramid, Eigen::Vector2d(80, 60), 8, 2, &patch));
}

}  // namespace
}  // namespace omnilivo
