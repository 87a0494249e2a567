// Cross-sensor checks: the rendered depth and the LiDAR agree; the whole sensor chain is
// deterministic for a given seed.

#include <algorithm>
#include <cstring>
#include <fstream>

#include <gtest/gtest.h>

#include "sim/sensors/camera_render.h"
#include "sim/sensors/image_formation.h"
#include "sim/sensors/lidar_sim.h"
#include "tests/sim/sensors/sensor_test_scenes.h"

namespace omnilivo {
namespace {

PinholeIntrinsics k160() {
  PinholeIntrinsics K;
  K.width = 160;
  K.height = 120;
  K.fx = K.fy = 100.0;
  K.cx = 77.3;
  K.cy = 61.9;
  return K;
}

// Bilinear interpolation of inverse depth (exact on planes) at a sub-pixel position; false near
// depth discontinuities, creases (room corners) or background: there the interpolation error
// h^2/8 |w''| (w = 1/z, h = 1 px) would exceed 0.5 mm.
bool depthAt(const cv::Mat& depth, double u, double v, double* z) {
  const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
  if (u0 < 1 || v0 < 1 || u0 + 2 >= depth.cols || v0 + 2 >= depth.rows) return false;
  float lo = 1e9f, hi = 0.f;
  for (int dv = -1; dv <= 2; ++dv) {
    for (int du = -1; du <= 2; ++du) {
      const float d = depth.at<float>(v0 + dv, u0 + du);
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
  }
  if (lo <= 0.f || hi > 1.02f * lo) return false;  // discontinuity
  auto inv = [&](int dv, int du) { return 1.0 / depth.at<float>(v0 + dv, u0 + du); };
  double w2 = 0;  // largest second difference of w over the 4x4 block
  for (int i = -1; i <= 2; ++i) {
    for (int j = 0; j <= 1; ++j) {
      w2 = std::max(w2, std::abs(inv(i, j - 1) - 2 * inv(i, j) + inv(i, j + 1)));
      w2 = std::max(w2, std::abs(inv(j - 1, i) - 2 * inv(j, i) + inv(j + 1, i)));
    }
  }
  if (w2 / 8 * hi * hi > 5e-4) return false;  // dz = z^2 dw
  const double a = u - u0, b = v - v0;
  const double w = (1 - a) * (1 - b) * inv(0, 0) + a * (1 - b) * inv(0, 1) +
                   (1 - a) * b * inv(1, 0) + a * b * inv(1, 1);
  *z = 1.0 / w;
  return true;
}

TEST(SensorConsistency, LidarPointsHaveTheRenderedDepth) {
  auto world = sensor_test::loadRoom(true);
  ASSERT_NE(world, nullptr);
  auto mesh = buildSceneMesh(world->model(), world->data());
  ASSERT_TRUE(mesh.ok());
  std::shared_ptr<const RayCaster> caster = std::move(RayCaster::create(*mesh)).value();
  auto renderer = std::move(CameraRenderer::create(world.get())).value();
  LidarSimConfig cfg;
  cfg.range_noise_sigma_m = 0.0;
  auto sim =
      std::move(LidarSimulator::create(caster, std::move(Mid360Pattern::create({})).value(), cfg))
          .value();

  for (const double yaw : {0.0, 1.2, 2.9, -2.0}) {
    Eigen::Isometry3d T_w_l = Eigen::Isometry3d::Identity();
    T_w_l.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T_w_l.translation() = Eigen::Vector3d(0.4, 0.2, 1.3);
    const Eigen::Isometry3d T_l_c = sensor_test::T_l_c_forward();
    const Eigen::Isometry3d T_w_c = T_w_l * T_l_c;
    auto view = renderer->render(k160(), T_w_c);
    ASSERT_TRUE(view.ok()) << view.error();
    const LidarScan scan = sim->scan(0, 0, [&](int64_t) { return T_w_l; });
    const PinholeIntrinsics K = k160();
    int compared = 0;
    double max_err = 0;
    std::vector<double> errs;
    for (const auto& p : scan.points) {
      const Eigen::Vector3d p_c = T_l_c.inverse() * p.p_l.cast<double>();
      if (p_c.z() < 0.2) continue;
      const double u = K.fx * p_c.x() / p_c.z() + K.cx, v = K.fy * p_c.y() / p_c.z() + K.cy;
      double z;
      if (!depthAt(view->depth, u, v, &z)) continue;
      const double err = std::abs(z - p_c.z());
      errs.push_back(err);
      max_err = std::max(max_err, err);
      ++compared;
    }
    ASSERT_GT(compared, 500) << "yaw " << yaw;
    std::sort(errs.begin(), errs.end());
    EXPECT_LT(errs[errs.size() / 2], 5e-4) << "yaw " << yaw;
    EXPECT_LT(max_err, 3e-3) << "yaw " << yaw;
  }
}

// Every geom type, posed and rotated: a ray through each pixel centre, cast into the scene mesh
// with Embree, has the planar depth the renderer wrote into that pixel. Checks tessellation,
// geom poses, the hfield's row/column layout and the pinhole convention all at once.
TEST(SensorConsistency, PixelRaysMatchRenderedDepthForEveryGeomType) {
  const std::string dir = sensor_test::makeTempDir();
  {  // Height field, binary format: int32 nrow, int32 ncol, float data (row-major).
    const int32_t nrow = 5, ncol = 6;
    std::vector<float> data;
    for (int r = 0; r < nrow; ++r) {
      for (int c = 0; c < ncol; ++c) data.push_back(0.1f * c + 0.25f * r);  // planar quads
    }
    std::ofstream f(dir + "/hf.bin", std::ios::binary);
    f.write(reinterpret_cast<const char*>(&nrow), 4);
    f.write(reinterpret_cast<const char*>(&ncol), 4);
    f.write(reinterpret_cast<const char*>(data.data()), 4 * data.size());
  }
  const std::string xml = R"(<mujoco>
  <visual><global offwidth="160" offheight="120"/>
    <quality offsamples="0" numslices="64" numstacks="32"/></visual>
  <asset>
    <mesh name="tet" vertex="0 0 0  0.6 0 0  0 0.6 0  0 0 0.6"/>
    <hfield name="hf" file="hf.bin" size="0.8 0.6 0.4 0.05"/>
  </asset>
  <worldbody>
    <light pos="0 0 5" dir="0 0 -1"/>
    <geom type="plane" size="3 3 0.1" rgba="0.5 0.5 0.5 1"/>
    <geom type="box" size="0.3 0.2 0.25" pos="-1 -0.8 0.4" euler="10 20 30"/>
    <geom type="sphere" size="0.3" pos="0 -0.9 0.5"/>
    <geom type="capsule" size="0.15 0.3" pos="1 -0.8 0.4" euler="70 0 20"/>
    <geom type="cylinder" size="0.25 0.2" pos="-1 0.4 0.3" euler="0 30 0"/>
    <geom type="ellipsoid" size="0.35 0.2 0.15" pos="0.1 0.3 0.4" euler="0 0 40"/>
    <body pos="1.0 0.3 0.1" euler="0 0 -30"><geom type="mesh" mesh="tet"/></body>
    <geom type="hfield" hfield="hf" pos="0 1.3 0.05" euler="0 0 10"/>
  </worldbody>
</mujoco>)";
  auto world = MujocoWorld::load(sensor_test::writeFile(dir, "zoo.xml", xml));
  ASSERT_TRUE(world.ok()) << world.error();
  auto mesh = buildSceneMesh((*world)->model(), (*world)->data());
  ASSERT_TRUE(mesh.ok()) << mesh.error();
  EXPECT_TRUE(mesh->skipped_geoms.empty());
  auto caster = RayCaster::create(*mesh);
  ASSERT_TRUE(caster.ok()) << caster.error();
  auto renderer = CameraRenderer::create(world->get());
  ASSERT_TRUE(renderer.ok()) << renderer.error();

  PinholeIntrinsics K = k160();
  K.fx = K.fy = 70.0;
  // Looking down at the scene from above and behind, with some roll.
  Eigen::Isometry3d T_w_c = Eigen::Isometry3d::Identity();
  T_w_c.linear() = (Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(M_PI + 0.45, Eigen::Vector3d::UnitX()))
                       .toRotationMatrix();
  T_w_c.translation() = Eigen::Vector3d(0.1, -1.4, 3.6);
  auto view = (*renderer)->render(K, T_w_c);
  ASSERT_TRUE(view.ok()) << view.error();

  std::vector<double> errs;
  int mismatched = 0, both = 0;
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d d_c((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      WorldRay ray;
      ray.origin_w = T_w_c.translation().cast<float>();
      ray.dir_w = (T_w_c.linear() * d_c.normalized()).cast<float>();
      const RayHit hit = (*caster)->intersect(ray);
      const float z_render = view->depth.at<float>(v, u);
      if (!hit.hit || z_render <= 0.f) continue;
      const double z_ray = hit.distance / d_c.norm();
      const double err = std::abs(z_ray - z_render);
      ++both;
      if (err > 5e-3) ++mismatched;  // silhouettes: the two tessellations differ by a pixel
      errs.push_back(err);
    }
  }
  ASSERT_GT(both, K.width * K.height / 2);
  std::sort(errs.begin(), errs.end());
  EXPECT_LT(errs[errs.size() / 2], 1e-4);
  EXPECT_LT(errs[errs.size() * 95 / 100], 1e-3);
  EXPECT_LT(mismatched, both / 100) << mismatched << " of " << both;
}

TEST(SensorConsistency, SameSeedGivesBitIdenticalScansAndImages) {
  auto run = [](uint64_t seed, LidarScan* scan, CameraFrame* frame) {
    auto world = sensor_test::loadRoom(true);
    ASSERT_NE(world, nullptr);
    auto mesh = buildSceneMesh(world->model(), world->data());
    ASSERT_TRUE(mesh.ok());
    std::shared_ptr<const RayCaster> caster = std::move(RayCaster::create(*mesh)).value();
    LidarSimConfig lc;
    lc.seed = seed;
    auto sim =
        std::move(LidarSimulator::create(caster, std::move(Mid360Pattern::create({})).value(), lc))
            .value();
    Eigen::Isometry3d T_w_l = Eigen::Isometry3d::Identity();
    T_w_l.translation() = Eigen::Vector3d(0.1, 0.0, 1.2);
    *scan = sim->scan(2, 200'000'000, [&](int64_t t) {
      Eigen::Isometry3d T = T_w_l;
      T.translation().x() += 1e-9 * t;
      return T;
    });
    auto renderer = std::move(CameraRenderer::create(world.get())).value();
    auto view = renderer->render(k160(), T_w_l * sensor_test::T_l_c_forward(), false);
    ASSERT_TRUE(view.ok());
    CameraCalib calib;
    calib.width = 160;
    calib.height = 120;
    calib.fx = calib.fy = 100;
    calib.cx = 77.3;
    calib.cy = 61.9;
    calib.vignetting_beta = {0.2, 0.05, 0.0};
    ImageFormationConfig fc;
    fc.noise_sigma_dn = 1.5;
    fc.seed = seed + 1000;
    auto formation = ImageFormation::create(calib, fc);
    ASSERT_TRUE(formation.ok());
    auto f = formation->makeFrame(0, 200'000'000, view->rgb, 1.3, 2);
    ASSERT_TRUE(f.ok());
    *frame = *f;
  };
  LidarScan s1, s2, s3;
  CameraFrame f1, f2, f3;
  run(5, &s1, &f1);
  run(5, &s2, &f2);
  run(6, &s3, &f3);
  EXPECT_TRUE(sensor_test::bitIdentical(s1, s2));
  EXPECT_EQ(std::memcmp(f1.gray.data, f2.gray.data, f1.gray.total()), 0);
  EXPECT_EQ(std::memcmp(f1.rgb.data, f2.rgb.data, f1.rgb.total() * 3), 0);
  EXPECT_FALSE(sensor_test::bitIdentical(s1, s3));
  EXPECT_NE(std::memcmp(f1.gray.data, f3.gray.data, f1.gray.total()), 0);
}

}  // namespace
}  // namespace omnilivo
