// The LiDAR of a moving rig: per-point stamps increase through each scan and span it, and the
// motion distortion is real: every point lies on the scene when placed with the sensor pose at
// its own time, while the scan-start pose misplaces many of them.

#include <gtest/gtest.h>

#include "sim/sensors/lidar_raycaster.h"
#include "sim/world/mujoco_world.h"
#include "sim/world/scene_mesh.h"
#include "tests/sim/sequence/sequence_test_support.h"

namespace omnilivo {
namespace {

using sequence_test::loadScenario;
using sequence_test::tinyOptions;

TEST(SequenceLidar, PointTimesIncreaseAndDistortionIsReal) {
  Scenario scenario = loadScenario("turning");  // static for 1 s, then walking and turning
  scenario.lidar.range_noise_m = 0.0;
  const SequenceOptions options = tinyOptions(4.0, /*cameras=*/false);
  auto seq = simulateSequence(scenario, options);
  ASSERT_TRUE(seq.ok()) << seq.error();
  auto trajectory = buildTrajectory(seq->scenario);
  ASSERT_TRUE(trajectory.ok());
  auto world = MujocoWorld::load(seq->scenario.scene);
  ASSERT_TRUE(world.ok()) << world.error();
  auto mesh = buildSceneMesh((*world)->model(), (*world)->data());
  ASSERT_TRUE(mesh.ok());
  auto caster = RayCaster::create(std::move(mesh).value());
  ASSERT_TRUE(caster.ok());

  const int64_t period_ns = 100'000'000;
  auto T_w_l = [&](int64_t t_ns) {
    const PoseDerivatives s = trajectory->State(static_cast<double>(t_ns - options.t0_ns) * 1e-9);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = s.R_w_b;
    T.translation() = s.p_w;
    return T * seq->scenario.lidar.T_b_l;
  };
  // Distance along the ray through p_l from the pose at time t, minus the point's range.
  auto Residual = [&](const LidarPoint& p, const Eigen::Isometry3d& T) {
    WorldRay ray;
    ray.origin_w = T.translation().cast<float>();
    ray.dir_w = (T.linear() * p.p_l.cast<double>()).normalized().cast<float>();
    const RayHit hit = (*caster)->intersect(ray);
    return hit.hit ? std::abs(hit.distance - p.p_l.norm()) : 1e9f;
  };

  int scans = 0, moving_scans = 0;
  for (const SensorMeasurement& m : seq->measurements) {
    const auto* scan = std::get_if<LidarScan>(&m);
    if (scan == nullptr) continue;
    EXPECT_EQ(scan->t_ns, options.t0_ns + scans * period_ns);
    ++scans;
    ASSERT_GT(scan->points.size(), 1000u);
    for (size_t i = 1; i < scan->points.size(); ++i) {
      ASSERT_LE(scan->points[i - 1].t_offset_ns, scan->points[i].t_offset_ns) << i;
    }
    EXPECT_GE(scan->points.front().t_offset_ns, 0);
    EXPECT_LT(scan->points.front().t_offset_ns, 5'000'000);
    EXPECT_GT(scan->points.back().t_offset_ns, 95'000'000);
    EXPECT_LT(scan->points.back().t_offset_ns, period_ns);
    if (scan->t_ns - options.t0_ns < 2'500'000'000) continue;  // rig still (nearly) at rest
    ++moving_scans;
    const Eigen::Isometry3d T_start = T_w_l(scan->t_ns);
    int own_bad = 0, start_bad = 0, n = 0;
    for (size_t i = 0; i < scan->points.size(); i += 10, ++n) {
      const LidarPoint& p = scan->points[i];
      own_bad += Residual(p, T_w_l(scan->t_ns + p.t_offset_ns)) > 2e-3f;
      start_bad += Residual(p, T_start) > 1e-2f;
    }
    EXPECT_LE(own_bad, n / 100) << "scan at " << scan->t_ns;  // grazing rays aside
    EXPECT_GT(start_bad, n / 5) << "scan at " << scan->t_ns;
  }
  EXPECT_EQ(scans, 40);
  EXPECT_GE(moving_scans, 10);
}

}  // namespace
}  // namespace omnilivo
