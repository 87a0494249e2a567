#include "sim/sensors/image_formation.h"

#include <cstring>
#include <random>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "estimator/vision/image/photometric.h"

namespace omnilivo {
namespace {

CameraCalib makeCalib(std::array<double, 3> beta = {0, 0, 0}) {
  CameraCalib c;
  c.name = "cam_test";
  c.width = 160;
  c.height = 120;
  c.fx = c.fy = 140;
  c.cx = 80;
  c.cy = 60;
  c.vignetting_beta = beta;
  return c;
}

double vignetting(const CameraCalib& calib, double u, double v) {
  return VignettingModel::create(calib)->value(Eigen::Vector2d(u, v));
}

ImageFormationConfig noiseFree() {
  ImageFormationConfig f;
  f.noise_sigma_dn = 0.0;
  return f;
}

cv::Mat randomRadiance(int w, int h, uint64_t seed, int max_value) {
  cv::Mat img(h, w, CV_8UC3);
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> d(0, max_value);
  for (size_t i = 0; i < img.total() * 3; ++i) img.data[i] = static_cast<unsigned char>(d(rng));
  return img;
}

RC_GTEST_PROP(ImageFormation, DoublingExposureDoublesUnclippedIntensity, ()) {
  const double b1 = *rc::gen::inRange(0, 100) / 100.0;
  auto f = ImageFormation::create(makeCalib({b1, 0.0, 0.0}), noiseFree());
  RC_ASSERT(f.ok());
  const double t = *rc::gen::inRange(10, 120) / 100.0;  // t and 2t keep 2 t * 127 < 255
  const cv::Mat B = randomRadiance(160, 120, *rc::gen::inRange<uint64_t>(0, 1u << 30), 100);
  auto i1 = f->form(B, t, 0);
  auto i2 = f->form(B, 2 * t, 0);
  RC_ASSERT(i1.ok() && i2.ok());
  for (int v = 0; v < 120; ++v) {
    for (int u = 0; u < 160; ++u) {
      const float a = i1->gray_f32.at<float>(v, u), b = i2->gray_f32.at<float>(v, u);
      RC_ASSERT(std::abs(b - 2 * a) <= 1e-4f * (1 + b));
      RC_ASSERT(std::abs(int(i2->gray.at<unsigned char>(v, u)) -
                         2 * int(i1->gray.at<unsigned char>(v, u))) <= 1);
    }
  }
}

TEST(ImageFormation, VignettingDarkensCornersByExactlyOneOverV) {
  const CameraCalib calib = makeCalib({0.3, 0.1, 0.05});
  auto f = ImageFormation::create(calib, noiseFree());
  ASSERT_TRUE(f.ok()) << f.error();
  const cv::Mat B(120, 160, CV_8UC3, cv::Scalar(200, 200, 200));
  auto img = f->form(B, 1.0, 0);
  ASSERT_TRUE(img.ok());
  EXPECT_FLOAT_EQ(img->gray_f32.at<float>(60, 80), 200.0f);  // centre: r = 0, V = 1
  for (const auto& uv : {cv::Point(0, 0), cv::Point(159, 0), cv::Point(0, 119), cv::Point(159, 119),
                         cv::Point(30, 90)}) {
    const double V = vignetting(calib, uv.x, uv.y);
    EXPECT_GT(V, 1.0);
    EXPECT_NEAR(img->gray_f32.at<float>(uv), 200.0 / V, 1e-3);
    EXPECT_NEAR(img->rgb.at<cv::Vec3b>(uv)[1], 200.0 / V, 0.5 + 1e-6);
  }
  // Corner (0, 0): r^2 = (80^2 + 60^2) / (0.25 (160^2 + 120^2)) = 1 -> V = 1.45.
  EXPECT_NEAR(f->vignetting().at<float>(0, 0), 1.45, 1e-6);
  EXPECT_NEAR(vignetting(calib, 0, 0), 1.45, 1e-12);
  // Eq. (5) normalisation I' = V I recovers t_c B.
  EXPECT_NEAR(vignetting(calib, 0, 0) * img->gray_f32.at<float>(0, 0), 200.0, 1e-3);
}

TEST(ImageFormation, GrayIsRec601AndClipsAt255) {
  auto f = ImageFormation::create(makeCalib(), noiseFree());
  ASSERT_TRUE(f.ok());
  const cv::Mat B(120, 160, CV_8UC3, cv::Scalar(100, 50, 20));  // R, G, B
  auto img = f->form(B, 1.0, 0);
  ASSERT_TRUE(img.ok());
  EXPECT_NEAR(img->gray_f32.at<float>(5, 5), 0.299 * 100 + 0.587 * 50 + 0.114 * 20, 1e-4);
  auto bright = f->form(B, 10.0, 0);
  ASSERT_TRUE(bright.ok());
  EXPECT_EQ(bright->gray.at<unsigned char>(5, 5), 255);
  EXPECT_EQ(bright->rgb.at<cv::Vec3b>(5, 5), cv::Vec3b(255, 255, 200));
}

TEST(ImageFormation, NoiseIsSeededPerCameraAndFrame) {
  ImageFormationConfig cfg;
  cfg.noise_sigma_dn = 2.0;
  cfg.seed = 7;
  auto a = ImageFormation::create(makeCalib({0.2, 0, 0}), cfg);
  auto b = ImageFormation::create(makeCalib({0.2, 0, 0}), cfg);
  cfg.seed = 8;
  auto c = ImageFormation::create(makeCalib({0.2, 0, 0}), cfg);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  const cv::Mat B = randomRadiance(160, 120, 3, 200);
  auto ia = a->form(B, 1.0, 5), ib = b->form(B, 1.0, 5), ic = c->form(B, 1.0, 5);
  auto ia6 = a->form(B, 1.0, 6);
  ASSERT_TRUE(ia.ok() && ib.ok() && ic.ok() && ia6.ok());
  EXPECT_EQ(std::memcmp(ia->gray.data, ib->gray.data, ia->gray.total()), 0);
  EXPECT_EQ(std::memcmp(ia->rgb.data, ib->rgb.data, ia->rgb.total() * 3), 0);
  EXPECT_NE(std::memcmp(ia->gray.data, ic->gray.data, ia->gray.total()), 0);
  EXPECT_NE(std::memcmp(ia->gray.data, ia6->gray.data, ia->gray.total()), 0);
  // The noise has the configured spread.
  auto clean = ImageFormation::create(makeCalib({0.2, 0, 0}), noiseFree());
  auto ref = clean->form(B, 1.0, 5);
  double s2 = 0;
  int n = 0;
  for (int v = 0; v < 120; ++v) {
    for (int u = 0; u < 160; ++u) {
      const double d = ia->gray_f32.at<float>(v, u) - ref->gray_f32.at<float>(v, u);
      if (ref->gray_f32.at<float>(v, u) > 10 && ref->gray_f32.at<float>(v, u) < 245) {
        s2 += d * d;
        ++n;
      }
    }
  }
  EXPECT_NEAR(std::sqrt(s2 / n), 2.0, 0.1);
}

TEST(ImageFormation, FrameCarriesExposureAndRejectsBadInput) {
  ImageFormationConfig cfg = noiseFree();
  cfg.nominal_exposure_us = 5000;
  auto f = ImageFormation::create(makeCalib(), cfg);
  ASSERT_TRUE(f.ok());
  auto frame = f->makeFrame(2, 123, cv::Mat(120, 160, CV_8UC3, cv::Scalar(10, 10, 10)), 1.5, 0);
  ASSERT_TRUE(frame.ok());
  EXPECT_EQ(frame->cam_id, 2);
  EXPECT_EQ(frame->t_ns, 123);
  ASSERT_TRUE(frame->exposure_us.has_value());
  EXPECT_DOUBLE_EQ(*frame->exposure_us, 7500.0);
  EXPECT_EQ(frame->gray.type(), CV_8UC1);
  EXPECT_EQ(frame->rgb.type(), CV_8UC3);
  EXPECT_FALSE(f->form(cv::Mat(10, 10, CV_8UC3), 1.0, 0).ok());
  EXPECT_FALSE(f->form(cv::Mat(120, 160, CV_8UC3), 0.0, 0).ok());
  EXPECT_FALSE(ImageFormation::create(makeCalib({-2.0, 0, 0}), cfg).ok());  // V <= 0 at corners
  CameraCalib bad_norm = makeCalib();
  bad_norm.vignetting_norm = "diagonal";
  EXPECT_FALSE(ImageFormation::create(bad_norm, cfg).ok());
}

TEST(ImageFormation, FocalNormUsesNormalisedCoordinates) {
  CameraCalib c = makeCalib({0.5, 0, 0});
  c.vignetting_norm = "focal";
  EXPECT_NEAR(vignetting(c, 80 + 140, 60), 1.5, 1e-12);  // x/z = 1
}

TEST(AutoExposure, FirstOrderConvergenceOnALinearSensor) {
  AutoExposureConfig cfg;
  cfg.target_mean = 100;
  cfg.gain = 0.4;
  AutoExposure ae(cfg, 0.2);
  const double k = 80.0;  // mean = k * t (unclipped)
  double prev_err = std::abs(std::log(cfg.target_mean / (k * ae.ratio())));
  for (int i = 0; i < 30; ++i) {
    ae.update(k * ae.ratio());
    const double err = std::abs(std::log(cfg.target_mean / (k * ae.ratio())));
    EXPECT_NEAR(err, (1 - cfg.gain) * prev_err, 1e-9);
    prev_err = err;
  }
  EXPECT_NEAR(k * ae.ratio(), 100.0, 1e-3);
  AutoExposure dark(cfg, 1.0);
  for (int i = 0; i < 100; ++i) dark.update(0.0);  // black scene: clamps at max_ratio
  EXPECT_DOUBLE_EQ(dark.ratio(), cfg.max_ratio);
}

}  // namespace
}  // namespace omnilivo
