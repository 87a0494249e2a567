// Photometric model: Eq. (6) vignetting, Eq. (5) normalisation, inverse exposure, the vignetting
// map and bilinear interpolation with its gradient.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>

#include <opencv2/core.hpp>

#include "estimator/vision/image/interpolation.h"
#include "estimator/vision/image/photometric.h"
#include "tests/vision/vision_generators.h"

namespace omnilivo {
namespace {

using vision_test::genUniform;

rc::Gen<CameraCalib> genVignettedCalib() {
  return rc::gen::exec([] {
    CameraCalib c = *vision_test::genRealisticCalib(32, 400);
    c.vignetting_norm = *rc::gen::element<std::string>("half_diagonal", "focal");
    c.vignetting_beta = {*genUniform(-0.3, 0.8), *genUniform(-0.2, 0.4), *genUniform(-0.1, 0.2)};
    return c;
  });
}

VignettingModel makeVignettingOrFail(const CameraCalib& c) {
  Result<VignettingModel> m = VignettingModel::create(c);
  RC_ASSERT(m.ok());
  return *m;
}

double minOf(const cv::Mat& m) {
  double lo, hi;
  cv::minMaxLoc(m, &lo, &hi);
  return lo;
}

RC_GTEST_PROP(Photometric, VignettingIsOneAtTheCentre, ()) {
  const CameraCalib c = *genVignettedCalib();
  const VignettingModel v = makeVignettingOrFail(c);
  RC_ASSERT(vignettingPolynomial(c.vignetting_beta, 0.0) == 1.0);
  RC_ASSERT(v.radiusSquared(Eigen::Vector2d(c.cx, c.cy)) == 0.0);
  RC_ASSERT(v.value(Eigen::Vector2d(c.cx, c.cy)) == 1.0);
}

// Eq. (6) term by term at a random pixel, with r as the calibration's norm says.
RC_GTEST_PROP(Photometric, VignettingFollowsEq6, ()) {
  const CameraCalib c = *genVignettedCalib();
  const VignettingModel v = makeVignettingOrFail(c);
  const Eigen::Vector2d uv(*genUniform(0, c.width - 1), *genUniform(0, c.height - 1));
  const double du = uv.x() - c.cx, dv = uv.y() - c.cy;
  const double r2 = c.vignetting_norm == "focal"
                        ? (du / c.fx) * (du / c.fx) + (dv / c.fy) * (dv / c.fy)
                        : (du * du + dv * dv) / (0.25 * (c.width * c.width + c.height * c.height));
  RC_ASSERT(std::abs(v.radiusSquared(uv) - r2) <= 1e-12 * (1 + r2));
  const auto& b = c.vignetting_beta;
  const double expected = 1 + b[0] * r2 + b[1] * r2 * r2 + b[2] * r2 * r2 * r2;
  RC_ASSERT(std::abs(v.value(uv) - expected) <= 1e-12);
  const double raw = *genUniform(0, 255);
  RC_ASSERT(std::abs(v.normalise(raw, uv) - expected * raw) <= 1e-9);  // Eq. (5): I' = V I
}

// The precomputed map equals the scalar V at random pixels (to float precision).
RC_GTEST_PROP(Photometric, MapEqualsScalarVignetting, ()) {
  const CameraCalib c = *genVignettedCalib();
  const VignettingModel v = makeVignettingOrFail(c);
  const cv::Mat map = v.map();
  RC_ASSERT(map.type() == CV_32FC1);
  RC_ASSERT(map.cols == c.width && map.rows == c.height);
  for (int k = 0; k < 20; ++k) {
    const int u = *vision_test::genInt(0, c.width), row = *vision_test::genInt(0, c.height);
    const double expected = v.value(Eigen::Vector2d(u, row));
    RC_ASSERT(std::abs(map.at<float>(row, u) - expected) <= 1e-6 * std::abs(expected) + 1e-7);
  }
}

// Simulator formation I = round(clamp(t B / V)) then tau * V * I recovers B up to the rounding:
// |tau V I - B| = (V / t) |I - t B / V| <= 0.5 V / t, as a scalar and through the map.
RC_GTEST_PROP(Photometric, NormalisedIntensityTimesTauRecoversRadiance, ()) {
  const CameraCalib c = *genVignettedCalib();
  const VignettingModel v = makeVignettingOrFail(c);
  const cv::Mat map = v.map();
  RC_PRE(minOf(map) > 0.05);  // V > 0 over the image
  const int u = *vision_test::genInt(0, c.width), row = *vision_test::genInt(0, c.height);
  const Eigen::Vector2d uv(u, row);
  const double t = *genUniform(1e-4, 0.05);  // exposure time, s
  const double tau = inverseExposure(t);
  const double V = v.value(uv);
  const double unclipped = *genUniform(0.0, 254.4);  // t B / V, so nothing clips
  const double B = unclipped * V / t;
  const uint8_t raw = formPixel(B, t, V);
  const double bound = 0.5 * V / t * (1 + 1e-9);
  RC_ASSERT(std::abs(tau * v.normalise(raw, uv) - B) <= bound);
  RC_ASSERT(std::abs(tau * map.at<float>(row, u) * raw - B) <= bound + 1e-6 * B);
  // Without rounding the recovery is exact to double precision.
  const double raw_f = formIntensity(B, t, V);
  RC_ASSERT(std::abs(tau * v.normalise(raw_f, uv) - B) <= 1e-9 * (1 + B));
}

TEST(Photometric, FormationClipsAndNoiseAdds) {
  EXPECT_EQ(formPixel(1e6, 0.01, 1.0), 255);
  EXPECT_EQ(formPixel(-5.0, 0.01, 1.0), 0);
  EXPECT_EQ(formIntensity(1000.0, 0.01, 2.0, 3.0), 8.0);  // 0.01 * 1000 / 2 + 3
  EXPECT_EQ(formIntensity(std::nan(""), 0.01, 2.0), 0.0);
  EXPECT_DOUBLE_EQ(inverseExposure(0.004), 250.0);
}

TEST(Photometric, RadiusNormalisations) {
  CameraCalib c;
  c.width = 640, c.height = 480, c.fx = 400, c.fy = 420, c.cx = 320, c.cy = 240;
  c.vignetting_beta = {0.5, 0.1, 0.01};
  Result<VignettingModel> half = VignettingModel::create(c);
  ASSERT_TRUE(half.ok()) << half.error();
  EXPECT_NEAR(half->radiusSquared(Eigen::Vector2d(0, 0)), 1.0, 1e-15);  // a corner: r = 1
  EXPECT_NEAR(half->value(Eigen::Vector2d(0, 0)), 1.61, 1e-12);
  c.vignetting_norm = "focal";
  Result<VignettingModel> focal = VignettingModel::create(c);
  ASSERT_TRUE(focal.ok()) << focal.error();
  EXPECT_NEAR(focal->radiusSquared(Eigen::Vector2d(720, 240)), 1.0, 1e-15);
  EXPECT_NEAR(focal->radiusSquared(Eigen::Vector2d(320, 660)), 1.0, 1e-15);
  c.vignetting_norm = "diagonal";
  Result<VignettingModel> bad = VignettingModel::create(c);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("\"diagonal\""), std::string::npos) << bad.error();
}

// The analytic test image of basalt's patch tests: smooth, no file needed.
double analyticImage(double u, double v) { return 128.0 + 60.0 * std::sin(u / 7.0 + v / 11.0); }

cv::Mat renderAnalytic(int cols, int rows, int type) {
  cv::Mat img(rows, cols, type);
  for (int v = 0; v < rows; ++v) {
    for (int u = 0; u < cols; ++u) {
      const double value = analyticImage(u, v);
      if (type == CV_8UC1) {
        img.at<uint8_t>(v, u) = static_cast<uint8_t>(std::lround(value));
      } else {
        img.at<float>(v, u) = static_cast<float>(value);
      }
    }
  }
  return img;
}

// A point away from the cell edges (the interpolant's gradient jumps across them) and its
// central-difference gradient with step h, which is exact for a bilinear interpolant up to
// round-off.
Eigen::Vector2d genInteriorPoint(int cols, int rows) {
  const double u = *vision_test::genInt(1, cols - 2) + *genUniform(0.02, 0.98);
  const double v = *vision_test::genInt(1, rows - 2) + *genUniform(0.02, 0.98);
  return Eigen::Vector2d(u, v);
}

template <typename Sampler>
Eigen::RowVector2d centralGradient(const Sampler& sample, const Eigen::Vector2d& uv) {
  const double h = 1e-4;
  Eigen::RowVector2d g;
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d d = Eigen::Vector2d::Zero();
    d[k] = h;
    g(k) = (sample(uv + d) - sample(uv - d)) / (2 * h);
  }
  return g;
}

RC_GTEST_PROP(Interpolation, BilinearGradientMatchesCentralDifferences, ()) {
  const int type = *rc::gen::element(CV_8UC1, CV_32FC1);
  const cv::Mat img = renderAnalytic(128, 96, type);
  const Eigen::Vector2d uv = genInteriorPoint(img.cols, img.rows);
  double value;
  Eigen::RowVector2d grad;
  RC_ASSERT(interpolateBilinear(img, uv, &value, &grad));
  auto sample = [&img](const Eigen::Vector2d& p) {
    double out = 0;
    RC_ASSERT(interpolateBilinear(img, p, &out));
    return out;
  };
  RC_ASSERT((grad - centralGradient(sample, uv)).norm() <= 1e-7);
  // Against the smooth function: the interpolant stays within its O(h^2) error (<= (60/49 +
  // 60/121)/8 ~ 0.22 plus 0.5 for 8-bit rounding) and its gradient within 0.5 max|f''| + ~0.25
  // (plus 1 for rounding), far below |grad| ~ 60/7 when the pattern is steep.
  const double rounding = type == CV_8UC1 ? 1.0 : 0.0;
  RC_ASSERT(std::abs(value - analyticImage(uv.x(), uv.y())) <= 0.22 + 0.5 * rounding + 1e-4);
  const double c = 60.0 * std::cos(uv.x() / 7.0 + uv.y() / 11.0);
  const Eigen::RowVector2d exact(c / 7.0, c / 11.0);
  RC_ASSERT((grad - exact).lpNorm<Eigen::Infinity>() <= 0.5 * 60.0 / 49.0 + 0.25 + rounding);
}

RC_GTEST_PROP(Interpolation, ExactAtPixelCentres, ()) {
  const cv::Mat img = renderAnalytic(64, 48, CV_32FC1);
  const int u = *vision_test::genInt(0, img.cols), v = *vision_test::genInt(0, img.rows);
  double value;
  RC_ASSERT(interpolateBilinear(img, Eigen::Vector2d(u, v), &value));
  RC_ASSERT(value == img.at<float>(v, u));
}

// The stored warp windows are half precision (visual_point.h): sampling a CV_16FC1 copy, through
// the dispatch and the inlined path of the residual, gives the float image's value and gradient
// to within the half-precision step of the four pixels blended (relative 2^-11).
RC_GTEST_PROP(Interpolation, HalfPrecisionWindowMatchesTheFloatImage, ()) {
  const cv::Mat img = renderAnalytic(64, 48, CV_32FC1);
  cv::Mat half;
  img.convertTo(half, CV_16F);
  const Eigen::Vector2d uv = genInteriorPoint(img.cols, img.rows);
  double v32, v16, v16_inline;
  Eigen::RowVector2d g32, g16, g16_inline;
  RC_ASSERT(interpolateBilinear(img, uv, &v32, &g32));
  RC_ASSERT(interpolateBilinear(half, uv, &v16, &g16));
  RC_ASSERT(interpolateBilinear16f(half, uv, &v16_inline, &g16_inline));
  double max_abs = 0.0;
  cv::minMaxLoc(cv::abs(img), nullptr, &max_abs);
  const double step = max_abs * 0x1p-11;
  RC_ASSERT(std::abs(v16 - v32) <= step);
  RC_ASSERT((g16 - g32).lpNorm<Eigen::Infinity>() <= 2.0 * step);
  RC_ASSERT(v16_inline == v16);
  RC_ASSERT(g16_inline == g16);
}

TEST(Interpolation, OutsideIsRejected) {
  const cv::Mat img = renderAnalytic(16, 12, CV_8UC1);
  double value = -1;
  EXPECT_FALSE(interpolateBilinear(img, Eigen::Vector2d(-1e-9, 3), &value));
  EXPECT_FALSE(interpolateBilinear(img, Eigen::Vector2d(15.0001, 3), &value));
  EXPECT_FALSE(interpolateBilinear(img, Eigen::Vector2d(3, std::nan("")), &value));
  EXPECT_EQ(value, -1);
  EXPECT_TRUE(interpolateBilinear(img, Eigen::Vector2d(15, 11), &value));  // last pixel centre
  EXPECT_EQ(value, img.at<uint8_t>(11, 15));
  EXPECT_FALSE(
      interpolateBilinear(cv::Mat(8, 8, CV_16UC1, cv::Scalar(0)), Eigen::Vector2d(2, 2), &value));
  EXPECT_FALSE(interpolateBilinear(cv::Mat(), Eigen::Vector2d(0, 0), &value));
}

// The normalised sample V*I: equals sampling normaliseImage(), its gradient matches central
// differences, and at pixel centres it is map * raw.
RC_GTEST_PROP(Interpolation, NormalisedSampleAndGradient, ()) {
  CameraCalib c = *genVignettedCalib();
  c.width = 96, c.height = 72, c.cx = 47.5 + *genUniform(-3, 3), c.cy = 35.5 + *genUniform(-3, 3);
  const VignettingModel v = makeVignettingOrFail(c);
  const cv::Mat map = v.map();
  const cv::Mat raw = renderAnalytic(c.width, c.height, *rc::gen::element(CV_8UC1, CV_32FC1));
  const cv::Mat normalised = normaliseImage(raw, map);
  RC_ASSERT(normalised.type() == CV_32FC1);
  const Eigen::Vector2d uv = genInteriorPoint(c.width, c.height);
  double value, reference;
  Eigen::RowVector2d grad;
  RC_ASSERT(interpolateNormalised(raw, map, uv, &value, &grad));
  RC_ASSERT(interpolateBilinear(normalised, uv, &reference));
  RC_ASSERT(std::abs(value - reference) <= 1e-4 * (1 + std::abs(value)));  // float image
  auto sample = [&](const Eigen::Vector2d& p) {
    double out = 0;
    RC_ASSERT(interpolateNormalised(raw, map, p, &out));
    return out;
  };
  RC_ASSERT((grad - centralGradient(sample, uv)).norm() <= 1e-7 * (1 + grad.norm()));
  const int u0 = static_cast<int>(uv.x()), v0 = static_cast<int>(uv.y());
  RC_ASSERT(interpolateNormalised(raw, map, Eigen::Vector2d(u0, v0), &value));
  const double raw_value =
      raw.type() == CV_8UC1 ? raw.at<uint8_t>(v0, u0) : static_cast<double>(raw.at<float>(v0, u0));
  RC_ASSERT(std::abs(value - map.at<float>(v0, u0) * raw_value) <= 1e-9 * (1 + std::abs(value)));
}

TEST(Interpolation, NormalisedRejectsMismatch) {
  const cv::Mat raw = renderAnalytic(16, 12, CV_8UC1);
  double value;
  EXPECT_FALSE(interpolateNormalised(raw, cv::Mat(12, 15, CV_32FC1, cv::Scalar(1)),
                                     Eigen::Vector2d(2, 2), &value));
  EXPECT_FALSE(interpolateNormalised(raw, cv::Mat(12, 16, CV_64FC1, cv::Scalar(1)),
                                     Eigen::Vector2d(2, 2), &value));
  EXPECT_TRUE(normaliseImage(raw, cv::Mat(11, 16, CV_32FC1)).empty());
}

}  // namespace
}  // namespace omnilivo
