// Prints sensor throughput (rays/s, ms per rendered frame). Measures only; asserts no timing.

#include <chrono>
#include <cstdio>
#include <ctime>

#include <gtest/gtest.h>

#include "sim/sensors/camera_render.h"
#include "sim/sensors/lidar_sim.h"
#include "tests/sim/sensors/sensor_test_scenes.h"

namespace omnilivo {
namespace {

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// CPU time of this thread (Embree casts on the calling thread) or of the whole process
// (llvmpipe renders on worker threads): less disturbed by other jobs than wall time.
double cpuSeconds(clockid_t clock) {
  timespec ts;
  clock_gettime(clock, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

TEST(SensorThroughput, PrintRaysPerSecondAndMsPerFrame) {
  // Room plus a few dozen primitives so the BVH is not trivial.
  std::string extra;
  for (int i = 0; i < 40; ++i) {
    const double x = -3.5 + 0.18 * i, y = (i % 2 ? 1.5 : -1.5), z = 0.3 + 0.06 * i;
    extra += "    <geom type=\"" +
             std::string(i % 3 == 0   ? "sphere"
                         : i % 3 == 1 ? "capsule"
                                      : "box") +
             "\" size=\"0.2 0.15 0.1\" pos=\"" + std::to_string(x) + " " + std::to_string(y) + " " +
             std::to_string(z) + "\" rgba=\"0.4 0.5 0.6 1\"/>\n";
  }
  auto world = sensor_test::loadRoom(true, 640, 480, extra);
  ASSERT_NE(world, nullptr);
  auto mesh = buildSceneMesh(world->model(), world->data());
  ASSERT_TRUE(mesh.ok());
  const size_t n_tri = mesh->triangles.size();
  auto t_build = std::chrono::steady_clock::now();
  std::shared_ptr<const RayCaster> caster = std::move(RayCaster::create(*mesh)).value();
  const double build_s = seconds(t_build);

  std::shared_ptr<const ScanPattern> mid360 = std::move(Mid360Pattern::create({})).value();
  SpinningPatternConfig os;
  os.rings = 128;
  os.columns_per_rev = 1024;
  std::shared_ptr<const ScanPattern> os128 = std::move(SpinningPattern::create(os)).value();
  auto pose = [](int64_t t) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(-1.0 + 1e-9 * t, 0.2, 1.3);
    T.linear() = Eigen::AngleAxisd(0.5e-9 * t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return T;
  };
  std::printf("[sensors] scene: %zu triangles, BVH build %.1f ms\n", n_tri, 1e3 * build_s);
  for (const auto& [name, pattern] : {std::pair{"mid360", mid360}, std::pair{"os128", os128}}) {
    for (const RayQuery q : {RayQuery::kSingle, RayQuery::kPacket16}) {
      LidarSimConfig cfg;
      cfg.query = q;
      auto sim = std::move(LidarSimulator::create(caster, pattern, cfg)).value();
      double cast = 0, total = 0, total_cpu = 0, pattern_cpu = 0;
      int64_t rays = 0;
      const int frames = 3;
      for (int k = 0; k < frames; ++k) {
        const double c0 = cpuSeconds(CLOCK_THREAD_CPUTIME_ID);
        (void)pattern->frameRays(k);
        pattern_cpu += cpuSeconds(CLOCK_THREAD_CPUTIME_ID) - c0;
        const auto t0 = std::chrono::steady_clock::now();
        const double c1 = cpuSeconds(CLOCK_THREAD_CPUTIME_ID);
        const LidarScan scan = sim->scan(k, k * sim->frame_period_ns(), pose);
        total_cpu += cpuSeconds(CLOCK_THREAD_CPUTIME_ID) - c1;
        total += seconds(t0);
        cast += sim->last_stats().cast_cpu_seconds;
        rays += sim->last_stats().rays;
        EXPECT_GT(scan.points.size(), 0u);
      }
      std::printf(
          "[sensors] lidar %-6s %-8s %6.0f rays/frame: Embree %.2f Mrays/s, whole "
          "scan %.2f Mrays/s = %.1f ms/frame CPU (pattern %.1f ms); %.1f ms wall\n",
          name, q == RayQuery::kSingle ? "single" : "packet16", double(rays) / frames,
          1e-6 * rays / cast, 1e-6 * rays / total_cpu, 1e3 * total_cpu / frames,
          1e3 * pattern_cpu / frames, 1e3 * total / frames);
    }
  }

  auto renderer = std::move(CameraRenderer::create(world.get())).value();
  for (const auto& wh : {std::pair{160, 120}, std::pair{640, 480}}) {
    const PinholeIntrinsics K = pinholeFromFovy(wh.first, wh.second, 70.0);
    const int frames = 5;
    ASSERT_TRUE(renderer->render(K, pose(0) * sensor_test::T_l_c_forward()).ok());  // warm-up
    auto t0 = std::chrono::steady_clock::now();
    const double c0 = cpuSeconds(CLOCK_PROCESS_CPUTIME_ID);
    for (int k = 0; k < frames; ++k) {
      ASSERT_TRUE(renderer->render(K, pose(k * 10'000'000) * sensor_test::T_l_c_forward()).ok());
    }
    const double ms = 1e3 * seconds(t0) / frames;
    const double ms_cpu = 1e3 * (cpuSeconds(CLOCK_PROCESS_CPUTIME_ID) - c0) / frames;
    t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < frames; ++k) {
      ASSERT_TRUE(
          renderer->render(K, pose(k * 10'000'000) * sensor_test::T_l_c_forward(), false).ok());
    }
    const double ms_rgb = 1e3 * seconds(t0) / frames;
    std::printf(
        "[sensors] render %dx%d: %.1f ms/frame wall (%.1f ms CPU, all threads) with "
        "depth, %.1f ms wall rgb only (LP_NUM_THREADS=%s)\n",
        wh.first, wh.second, ms, ms_cpu, ms_rgb,
        std::getenv("LP_NUM_THREADS") ? std::getenv("LP_NUM_THREADS") : "unset");
  }
}

}  // namespace
}  // namespace omnilivo
