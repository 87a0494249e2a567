#include "sim/sensors/camera_render.h"

#include <cstring>

#include <gtest/gtest.h>

#include "tests/sim/sensors/sensor_test_scenes.h"

namespace omnilivo {
namespace {

using sensor_test::kMarkerCentre;
using sensor_test::kMarkerRadius;

PinholeIntrinsics smallK(double cx = 79.5, double cy = 59.5) {
  PinholeIntrinsics K;
  K.width = 160;
  K.height = 120;
  K.fx = K.fy = 140.0;
  K.cx = cx;
  K.cy = cy;
  return K;
}

Eigen::Isometry3d cameraAt(const Eigen::Vector3d& p, double yaw = 0.0, double pitch = 0.0) {
  Eigen::Isometry3d T_w_l = Eigen::Isometry3d::Identity();
  T_w_l.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
                       .toRotationMatrix();
  T_w_l.translation() = p;
  return T_w_l * sensor_test::T_l_c_forward();
}

std::unique_ptr<CameraRenderer> makeRenderer(MujocoWorld* world, CameraRendererConfig c = {}) {
  auto r = CameraRenderer::create(world, c);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error());
  return r.ok() ? std::move(r).value() : nullptr;
}

// Pixels (OpenCV convention) whose centre ray hits the marker sphere, analytically.
cv::Mat analyticMarkerMask(const PinholeIntrinsics& K, const Eigen::Isometry3d& T_w_c) {
  cv::Mat mask(K.height, K.width, CV_8UC1, cv::Scalar(0));
  const Eigen::Vector3d c_c = T_w_c.inverse() * kMarkerCentre;
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d d =
          Eigen::Vector3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1).normalized();
      const double b = d.dot(c_c);
      const double disc = b * b - (c_c.squaredNorm() - kMarkerRadius * kMarkerRadius);
      mask.at<unsigned char>(v, u) = disc > 0 && b > 0 ? 1 : 0;
    }
  }
  return mask;
}

Eigen::Vector2d centroid(const cv::Mat& mask, int* count) {
  Eigen::Vector2d s = Eigen::Vector2d::Zero();
  *count = 0;
  for (int v = 0; v < mask.rows; ++v) {
    for (int u = 0; u < mask.cols; ++u) {
      if (mask.at<unsigned char>(v, u)) {
        s += Eigen::Vector2d(u, v);
        ++*count;
      }
    }
  }
  return *count > 0 ? Eigen::Vector2d(s / *count) : s;
}

TEST(CameraRender, KnownPointProjectsWhereThePinholeModelSays) {
  auto world = sensor_test::loadRoom(true);
  ASSERT_NE(world, nullptr);
  auto renderer = makeRenderer(world.get());
  ASSERT_NE(renderer, nullptr);
  // Off-centre principal points and a marker off the optical axis in both directions.
  for (const auto& cxy : {Eigen::Vector2d(79.5, 59.5), Eigen::Vector2d(70.25, 66.75)}) {
    const PinholeIntrinsics K = smallK(cxy.x(), cxy.y());
    const Eigen::Isometry3d T_w_c = cameraAt({0.2, 0.1, 1.2}, -0.05, 0.03);
    auto view = renderer->render(K, T_w_c);
    ASSERT_TRUE(view.ok()) << view.error();
    const cv::Mat expected = analyticMarkerMask(K, T_w_c);
    int n_r = 0, n_e = 0;
    const Eigen::Vector2d c_e = centroid(expected, &n_e);
    // Rendered silhouette: marker depth (~2.8 m; walls are farther) near the expected place.
    cv::Mat rendered(K.height, K.width, CV_8UC1, cv::Scalar(0));
    for (int v = 0; v < K.height; ++v) {
      for (int u = 0; u < K.width; ++u) {
        const float z = view->depth.at<float>(v, u);
        const bool near = (Eigen::Vector2d(u, v) - c_e).norm() < 20.0;
        rendered.at<unsigned char>(v, u) = near && z > 0 && z < 3.3f ? 1 : 0;
      }
    }
    const Eigen::Vector2d c_r = centroid(rendered, &n_r);
    ASSERT_GT(n_e, 100);
    EXPECT_NEAR(n_r, n_e, 0.05 * n_e);
    EXPECT_LT((c_r - c_e).norm(), 0.1)
        << "rendered " << c_r.transpose() << " expected " << c_e.transpose();
    // The projected centre is near the silhouette centroid (sanity for the test itself).
    const Eigen::Vector3d p_c = T_w_c.inverse() * kMarkerCentre;
    const Eigen::Vector2d uv(K.fx * p_c.x() / p_c.z() + K.cx, K.fy * p_c.y() / p_c.z() + K.cy);
    EXPECT_LT((uv - c_e).norm(), 0.3);
    EXPECT_GT(std::abs(uv.x() - K.cx), 10.0);  // really off-axis in u and v
    EXPECT_GT(std::abs(uv.y() - K.cy), 10.0);
    // The marker is red in RGB where it is in depth.
    const cv::Vec3b px = view->rgb.at<cv::Vec3b>(static_cast<int>(std::lround(c_r.y())),
                                                 static_cast<int>(std::lround(c_r.x())));
    EXPECT_GT(px[0], 2 * px[1]);
  }
}

TEST(CameraRender, DepthOfAWallMatchesGeometry) {
  auto world = sensor_test::loadRoom(false);
  ASSERT_NE(world, nullptr);
  auto renderer = makeRenderer(world.get());
  ASSERT_NE(renderer, nullptr);
  const PinholeIntrinsics K = smallK();
  // Looking straight at the +x wall from x = 1: planar depth is 3 m everywhere on it.
  auto view = renderer->render(K, cameraAt({1.0, 0.0, 1.5}));
  ASSERT_TRUE(view.ok()) << view.error();
  for (int v = 0; v < K.height; v += 7) {
    for (int u = 0; u < K.width; u += 7) {
      ASSERT_NEAR(view->depth.at<float>(v, u), 3.0f, 1e-3) << u << "," << v;
    }
  }
}

TEST(CameraRender, SkyHasNoDepth) {
  const std::string xml = R"(<mujoco><visual><global offwidth="160" offheight="120"/></visual>
  <asset><texture type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0"
                  width="64" height="64"/></asset>
  <worldbody><light pos="0 0 3"/><geom type="sphere" size="0.5" pos="0 0 3"/></worldbody>
</mujoco>)";
  auto world =
      MujocoWorld::load(sensor_test::writeFile(sensor_test::makeTempDir(), "sky.xml", xml));
  ASSERT_TRUE(world.ok()) << world.error();
  auto renderer = makeRenderer(world->get());
  ASSERT_NE(renderer, nullptr);
  const PinholeIntrinsics K = smallK();
  auto view = renderer->render(K, Eigen::Isometry3d::Identity());  // looking up (+z_w)
  ASSERT_TRUE(view.ok());
  EXPECT_NEAR(view->depth.at<float>(60, 80), 2.5f, 2e-3);  // the sphere's underside
  EXPECT_EQ(view->depth.at<float>(0, 0), 0.f);             // skybox
  EXPECT_GT(view->rgb.at<cv::Vec3b>(0, 0)[2], 0);          // ... which is drawn in RGB
}

TEST(CameraRender, RejectsWhatMujocoCannotRender) {
  auto world = sensor_test::loadRoom(false, 160, 120);
  ASSERT_NE(world, nullptr);
  auto renderer = makeRenderer(world.get());
  ASSERT_NE(renderer, nullptr);
  PinholeIntrinsics big = smallK();
  big.width = 320;
  auto too_big = renderer->render(big, cameraAt({0, 0, 1}));
  ASSERT_FALSE(too_big.ok());
  EXPECT_NE(too_big.error().find("offwidth"), std::string::npos) << too_big.error();
  PinholeIntrinsics aniso = smallK();
  aniso.fy = 141;
  auto r2 = renderer->render(aniso, cameraAt({0, 0, 1}));
  ASSERT_FALSE(r2.ok());
  EXPECT_NE(r2.error().find("fx"), std::string::npos);
  Eigen::Isometry3d bad = cameraAt({0, 0, 1});
  bad.translation().x() = std::nan("");
  EXPECT_FALSE(renderer->render(smallK(), bad).ok());
  EXPECT_TRUE(renderer->render(smallK(), cameraAt({0, 0, 1})).ok());
}

TEST(CameraRender, OffscreenBufferCanBeGrownByConfig) {
  auto world = sensor_test::loadRoom(false, 160, 120);
  ASSERT_NE(world, nullptr);
  CameraRendererConfig c;
  c.min_offscreen_width = 320;
  c.min_offscreen_height = 240;
  auto renderer = makeRenderer(world.get(), c);
  ASSERT_NE(renderer, nullptr);
  EXPECT_GE(renderer->offscreen_width(), 320);
  PinholeIntrinsics K = smallK();
  K.width = 320;
  K.height = 240;
  EXPECT_TRUE(renderer->render(K, cameraAt({0, 0, 1})).ok());
}

double meanGray(const cv::Mat& rgb) {
  double s = 0;
  for (int v = 0; v < rgb.rows; ++v) {
    for (int u = 0; u < rgb.cols; ++u) {
      const cv::Vec3b p = rgb.at<cv::Vec3b>(v, u);
      s += 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2];
    }
  }
  return s / (rgb.rows * rgb.cols);
}

TEST(CameraRender, DimmingALightDimsTheImageLinearly) {
  auto world = sensor_test::loadRoom(false);
  ASSERT_NE(world, nullptr);
  auto renderer = makeRenderer(world.get());
  ASSERT_NE(renderer, nullptr);
  const Eigen::Isometry3d T = cameraAt({0.0, 0.0, 1.5}, 0.3, 0.2);
  auto full = renderer->render(smallK(), T, false);
  ASSERT_TRUE(world->scaleLight("ceiling", 0.5).ok());
  auto half = renderer->render(smallK(), T, false);
  // Note: MuJoCo 2.2 shades a scene with *no active light* with a fallback, not black; dimming
  // to zero is the way to turn a light off.
  ASSERT_TRUE(world->scaleLight("ceiling", 0.0).ok());
  auto off = renderer->render(smallK(), T, false);
  ASSERT_TRUE(full.ok() && half.ok() && off.ok());
  const double m_full = meanGray(full->rgb), m_half = meanGray(half->rgb);
  EXPECT_GT(m_full, 20.0);
  EXPECT_NEAR(m_half / m_full, 0.5, 0.03);
  EXPECT_LT(meanGray(off->rgb), 1.0);  // no headlight in the test scene
}

TEST(CameraRender, RenderingIsDeterministicAcrossRenderers) {
  auto world = sensor_test::loadRoom(true);
  ASSERT_NE(world, nullptr);
  auto a = makeRenderer(world.get());
  auto b = makeRenderer(world.get());
  ASSERT_TRUE(a && b);
  const Eigen::Isometry3d T = cameraAt({0.5, 0.3, 1.4}, 0.1, 0.0);
  auto va = a->render(smallK(), T);
  auto vb = b->render(smallK(), T);
  auto va2 = a->render(smallK(), T);
  ASSERT_TRUE(va.ok() && vb.ok() && va2.ok());
  const size_t nb = va->rgb.total() * va->rgb.elemSize();
  EXPECT_EQ(std::memcmp(va->rgb.data, vb->rgb.data, nb), 0);
  EXPECT_EQ(std::memcmp(va->rgb.data, va2->rgb.data, nb), 0);
  EXPECT_EQ(std::memcmp(va->depth.data, vb->depth.data, va->depth.total() * sizeof(float)), 0);
}

}  // namespace
}  // namespace omnilivo
