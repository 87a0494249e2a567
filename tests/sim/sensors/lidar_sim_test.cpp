#include "sim/sensors/lidar_sim.h"

#include <cstring>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "tests/sim/sensors/sensor_test_scenes.h"

namespace omnilivo {
namespace {

using sensor_test::roomBoundaryDistance;
using sensor_test::roomExitDistance;

std::shared_ptr<const RayCaster> Room() {
  static const std::shared_ptr<const RayCaster> caster = sensor_test::roomCaster(false);
  return caster;
}

std::shared_ptr<const ScanPattern> smallSpinning(int rings = 16, int columns = 256) {
  SpinningPatternConfig c;
  c.rings = rings;
  c.columns_per_rev = columns;
  c.elevation_min_deg = -60;
  c.elevation_max_deg = 60;
  return std::move(SpinningPattern::create(c)).value();
}

std::shared_ptr<const ScanPattern> mid360() { return std::move(Mid360Pattern::create({})).value(); }

std::unique_ptr<LidarSimulator> makeSim(std::shared_ptr<const ScanPattern> pattern,
                                        LidarSimConfig config) {
  auto sim = LidarSimulator::create(Room(), std::move(pattern), config);
  EXPECT_TRUE(sim.ok()) << (sim.ok() ? "" : sim.error());
  return std::move(sim).value();
}

Eigen::Isometry3d pose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = p;
  return T;
}

rc::Gen<Eigen::Isometry3d> genPoseInRoom() {
  return rc::gen::map(rc::gen::container<std::vector<int>>(7, rc::gen::inRange(-1000, 1001)),
                      [](const std::vector<int>& v) {
                        const Eigen::Vector3d p(3.5 * v[0] / 1000.0, 2.5 * v[1] / 1000.0,
                                                1.5 + 1.2 * v[2] / 1000.0);
                        Eigen::Quaterniond q(v[3] + 0.5, v[4], v[5], v[6]);
                        return pose(p, q);
                      });
}

RC_GTEST_PROP(LidarSim, RangesInBoxRoomMatchAnalyticDistance, ()) {
  const Eigen::Isometry3d T_w_l = *genPoseInRoom();
  const bool noisy = *rc::gen::arbitrary<bool>();
  LidarSimConfig cfg;
  cfg.range_noise_sigma_m = noisy ? 0.01 : 0.0;
  cfg.max_range_m = 100;
  cfg.seed = *rc::gen::inRange<uint64_t>(0, 1000);
  auto sim = makeSim(smallSpinning(), cfg);
  const LidarScan scan = sim->scan(0, 5'000'000'000, [&](int64_t) { return T_w_l; });
  RC_ASSERT(scan.points.size() == 16u * 256u);  // a closed room returns every ray
  double sum = 0;
  for (const auto& p : scan.points) {
    const Eigen::Vector3d d_w = T_w_l.linear() * p.p_l.cast<double>().normalized();
    const double expected = roomExitDistance(T_w_l.translation(), d_w);
    const double err = p.p_l.norm() - expected;
    sum += err;
    RC_ASSERT(std::abs(err) < (noisy ? 6 * 0.01 : 2e-4));
  }
  RC_ASSERT(std::abs(sum / scan.points.size()) < (noisy ? 1e-3 : 1e-4));
}

TEST(LidarSim, Mid360TimestampsInsideFrameAndMonotone) {
  LidarSimConfig cfg;
  auto sim = makeSim(mid360(), cfg);
  const Eigen::Isometry3d T = pose({0.3, -0.2, 1.4}, Eigen::Quaterniond::Identity());
  const LidarScan scan = sim->scan(4, 1'000'000'000, [&](int64_t) { return T; });
  EXPECT_EQ(scan.t_ns, 1'000'000'000);
  ASSERT_EQ(scan.points.size(), 20000u);
  for (size_t i = 0; i < scan.points.size(); ++i) {
    ASSERT_GE(scan.points[i].t_offset_ns, 0);
    ASSERT_LT(scan.points[i].t_offset_ns, sim->frame_period_ns());
    if (i > 0) {
      ASSERT_GT(scan.points[i].t_offset_ns, scan.points[i - 1].t_offset_ns);
    }
    ASSERT_LT(scan.points[i].ring, 4);
  }
  EXPECT_EQ(sim->last_stats().rays, 20000);
  EXPECT_EQ(sim->last_stats().returns, 20000);
}

// A trajectory with acceleration and angular acceleration (so interpolation is not exact).
Eigen::Isometry3d moving(int64_t t_ns) {
  const double t = 1e-9 * static_cast<double>(t_ns - 2'000'000'000);
  const Eigen::Vector3d p(-2.0 + 3.0 * t + 0.5 * 8.0 * t * t, 0.5 * std::sin(4 * t), 1.3);
  const double yaw = 2.0 * t + 0.5 * 10.0 * t * t, roll = 0.3 * std::sin(5 * t);
  return pose(p, Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX())));
}

TEST(LidarSim, MotionDistortionPointsLandOnSurfaceSeenFromTheirOwnPose) {
  LidarSimConfig cfg;
  cfg.range_noise_sigma_m = 0.0;
  cfg.pose_block_ns = 0;  // exact pose per ray
  auto sim = makeSim(mid360(), cfg);
  const int64_t t0 = 2'000'000'000;
  const LidarScan scan = sim->scan(0, t0, moving);
  ASSERT_GT(scan.points.size(), 19000u);
  double max_own = 0, mean_start = 0;
  const Eigen::Isometry3d T_start = moving(t0);
  for (const auto& p : scan.points) {
    const Eigen::Vector3d p_l = p.p_l.cast<double>();
    max_own = std::max(max_own, roomBoundaryDistance(moving(t0 + p.t_offset_ns) * p_l));
    mean_start += roomBoundaryDistance(T_start * p_l);
  }
  mean_start /= scan.points.size();
  EXPECT_LT(max_own, 2e-4);     // on the wall when seen from the pose at the point's time
  EXPECT_GT(mean_start, 0.05);  // ... and visibly distorted with the scan-start pose
}

TEST(LidarSim, BlockInterpolationStaysWithinTheDocumentedBound) {
  LidarSimConfig cfg;
  cfg.range_noise_sigma_m = 0.0;
  cfg.pose_block_ns = 1'000'000;
  auto sim = makeSim(mid360(), cfg);
  const int64_t t0 = 2'000'000'000;
  const LidarScan scan = sim->scan(0, t0, moving);
  EXPECT_LT(sim->last_stats().pose_evaluations, 300);  // ~2 per ms, not one per ray
  // Bound: h^2/8 (|p''| + r |w'|); here |p''| <= 8 + 8 (sin term), |w'| <= 10 + 7.5 (roll).
  const double h = 1e-3;
  for (const auto& p : scan.points) {
    const double r = p.p_l.norm();
    const double bound = h * h / 8 * (16.0 + r * 17.5) + 2e-4;
    ASSERT_LT(roomBoundaryDistance(moving(t0 + p.t_offset_ns) * p.p_l.cast<double>()), bound);
  }
}

TEST(LidarSim, RangeLimitsAndIntensity) {
  LidarSimConfig cfg;
  cfg.range_noise_sigma_m = 0.0;
  cfg.max_range_m = 3.5;
  cfg.min_range_m = 1.0;
  auto sim = makeSim(smallSpinning(32, 512), cfg);
  const Eigen::Isometry3d T = pose({1.0, 0.0, 1.5}, Eigen::Quaterniond::Identity());
  const LidarScan scan = sim->scan(0, 0, [&](int64_t) { return T; });
  ASSERT_FALSE(scan.points.empty());
  for (const auto& p : scan.points) {
    EXPECT_GE(p.p_l.norm(), 1.0 - 1e-5);
    EXPECT_LE(p.p_l.norm(), 3.5 + 1e-5);
  }
  // Straight ahead (+x) hits the bright wall (rgba 0.9) at normal incidence at 3 m.
  LidarSimConfig cfg2;
  cfg2.range_noise_sigma_m = 0.0;
  auto sim2 = makeSim(smallSpinning(1, 4), cfg2);  // ring at 0 deg, azimuth 0, 90, 180, 270
  const LidarScan s2 = sim2->scan(0, 0, [&](int64_t) { return T; });
  ASSERT_EQ(s2.points.size(), 4u);
  EXPECT_NEAR(s2.points[0].p_l.x(), 3.0, 1e-4);
  EXPECT_NEAR(s2.points[0].intensity, 255.0 * 0.9, 1e-3);
  EXPECT_NEAR(s2.points[2].p_l.x(), -5.0, 1e-4);  // dark wall (0.1)
  EXPECT_NEAR(s2.points[2].intensity, 255.0 * 0.1, 1e-3);
  // Incidence: yaw the sensor by 60 deg at x = 3 -> cos = 0.5 on the +x wall (2 m away).
  const Eigen::Isometry3d T60 = pose(
      {3.0, 0.0, 1.5}, Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 3, Eigen::Vector3d::UnitZ())));
  const LidarScan s3 = sim2->scan(0, 0, [&](int64_t) { return T60; });
  EXPECT_NEAR(s3.points[0].p_l.norm(), 2.0, 1e-4);
  EXPECT_NEAR(s3.points[0].intensity, 255.0 * 0.9 * 0.5, 1e-2);
}

TEST(LidarSim, SameSeedGivesBitIdenticalScans) {
  LidarSimConfig cfg;
  cfg.range_noise_sigma_m = 0.02;
  cfg.seed = 42;
  auto a = makeSim(mid360(), cfg);
  auto b = makeSim(mid360(), cfg);
  const LidarScan a3 = a->scan(3, 300'000'000, moving);
  (void)b->scan(0, 0, moving);  // history does not matter: noise is seeded per frame
  const LidarScan b3 = b->scan(3, 300'000'000, moving);
  EXPECT_TRUE(sensor_test::bitIdentical(a3, b3));
  cfg.seed = 43;
  auto c = makeSim(mid360(), cfg);
  EXPECT_FALSE(sensor_test::bitIdentical(a3, c->scan(3, 300'000'000, moving)));
  // Packet and single-ray queries agree exactly.
  cfg.seed = 42;
  cfg.query = RayQuery::kSingle;
  auto d = makeSim(mid360(), cfg);
  EXPECT_TRUE(sensor_test::bitIdentical(a3, d->scan(3, 300'000'000, moving)));
}

TEST(LidarSim, RejectsBadConfigAndSurvivesBadPoses) {
  LidarSimConfig cfg;
  cfg.min_range_m = 5;
  cfg.max_range_m = 1;
  EXPECT_FALSE(LidarSimulator::create(Room(), mid360(), cfg).ok());
  cfg = {};
  cfg.pose_block_ns = 5'000'000;
  EXPECT_FALSE(LidarSimulator::create(Room(), mid360(), cfg).ok());
  EXPECT_FALSE(LidarSimulator::create(nullptr, mid360(), {}).ok());
  auto sim = makeSim(smallSpinning(), {});
  const LidarScan scan = sim->scan(0, 0, [](int64_t t) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0, 0, t < 50'000'000 ? 1.0 : std::nan(""));
    return T;
  });
  EXPECT_GT(scan.points.size(), 0u);
  EXPECT_LT(scan.points.size(), 16u * 256u);
  for (const auto& p : scan.points) EXPECT_TRUE(p.p_l.allFinite());
}

}  // namespace
}  // namespace omnilivo
