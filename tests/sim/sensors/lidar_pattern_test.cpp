#include "sim/sensors/lidar_pattern.h"
#include "estimator/core/math_constants.h"

#include <cmath>
#include <set>

#include <gtest/gtest.h>

namespace omnilivo {
namespace {

double elevation(const Eigen::Vector3f& d) { return std::asin(std::clamp(d.z(), -1.f, 1.f)); }
double azimuth(const Eigen::Vector3f& d) {
  const double a = std::atan2(d.y(), d.x());
  return a < 0 ? a + 2 * M_PI : a;
}

TEST(Mid360Pattern, TimesInsideFrameAndMonotone) {
  auto p = Mid360Pattern::create({});
  ASSERT_TRUE(p.ok()) << p.error();
  EXPECT_EQ((*p)->frame_period_ns(), 100'000'000);
  for (int64_t k : {0, 1, 7, 123456}) {
    const auto rays = (*p)->frameRays(k);
    EXPECT_EQ(rays.size(), 20000u);  // 200k points/s at 10 Hz
    for (size_t i = 0; i < rays.size(); ++i) {
      ASSERT_GE(rays[i].t_offset_ns, 0);
      ASSERT_LT(rays[i].t_offset_ns, (*p)->frame_period_ns());
      if (i > 0) {
        ASSERT_GE(rays[i].t_offset_ns, rays[i - 1].t_offset_ns);
      }
      ASSERT_NEAR(rays[i].dir_l.norm(), 1.0, 1e-6);
    }
  }
}

TEST(Mid360Pattern, CoversTheFieldOfView) {
  auto p = Mid360Pattern::create({});
  ASSERT_TRUE(p.ok());
  const auto rays = (*p)->frameRays(3);
  // Azimuth 36 x 10 deg, elevation 10 bins over [-7, 52] deg: one frame fills every cell.
  constexpr int kAz = 36, kEl = 10;
  std::vector<int> hist(kAz * kEl, 0), el_hist(kEl, 0), az_hist(kAz, 0);
  for (const auto& r : rays) {
    const double el = elevation(r.dir_l) * kRadToDeg;
    ASSERT_GE(el, -7.0 - 1e-4);
    ASSERT_LE(el, 52.0 + 1e-4);
    const int a = std::min(kAz - 1, static_cast<int>(azimuth(r.dir_l) * kRadToDeg / 10.0));
    const int e = std::min(kEl - 1, static_cast<int>((el + 7.0) / 5.9));
    ++hist[a * kEl + e];
    ++el_hist[e];
    ++az_hist[a];
  }
  for (int c = 0; c < kAz * kEl; ++c) EXPECT_GT(hist[c], 0) << "empty cell " << c;
  // Elevations are uniform (triangle wave) and azimuths nearly so (1.73 revolutions per frame).
  const double el_mean = double(rays.size()) / kEl;
  for (int e = 0; e < kEl; ++e) EXPECT_NEAR(el_hist[e], el_mean, 0.1 * el_mean) << e;
  const double az_mean = double(rays.size()) / kAz;
  for (int a = 0; a < kAz; ++a) {
    EXPECT_GT(az_hist[a], 0.5 * az_mean);
    EXPECT_LT(az_hist[a], 1.5 * az_mean);
  }
}

std::set<int64_t> cells(const std::vector<LidarRay>& rays, double cell_deg) {
  std::set<int64_t> cells;
  for (const auto& r : rays) {
    const int64_t a = static_cast<int64_t>(azimuth(r.dir_l) * kRadToDeg / cell_deg);
    const int64_t e = static_cast<int64_t>((elevation(r.dir_l) * kRadToDeg + 90) / cell_deg);
    cells.insert(a * 100000 + e);
  }
  return cells;
}

TEST(Mid360Pattern, ConsecutiveFramesDifferAndCoverageAccumulates) {
  auto p = Mid360Pattern::create({});
  ASSERT_TRUE(p.ok());
  const auto f0 = (*p)->frameRays(10), f1 = (*p)->frameRays(11);
  ASSERT_EQ(f0.size(), f1.size());
  int same = 0;
  for (size_t i = 0; i < f0.size(); ++i) same += (f0[i].dir_l - f1[i].dir_l).norm() < 1e-3;
  EXPECT_LT(same, static_cast<int>(f0.size() / 100));
  // Non-repetitive: the union of 10 frames occupies far more 0.5 deg cells than one frame.
  std::set<int64_t> one = cells(f0, 0.5), many;
  for (int k = 0; k < 10; ++k) {
    const auto c = cells((*p)->frameRays(k), 0.5);
    many.insert(c.begin(), c.end());
  }
  EXPECT_GT(many.size(), 3 * one.size()) << one.size() << " vs " << many.size();
}

TEST(Mid360Pattern, RejectsBadConfig) {
  Mid360PatternConfig c;
  c.points_per_second = 0;
  EXPECT_FALSE(Mid360Pattern::create(c).ok());
  c = {};
  c.elevation_min_deg = 60;
  EXPECT_FALSE(Mid360Pattern::create(c).ok());
  c = {};
  c.lines = 0;
  EXPECT_FALSE(Mid360Pattern::create(c).ok());
}

TEST(SpinningPattern, RingsColumnsAndTimes) {
  for (int rings : {32, 64, 128}) {
    SpinningPatternConfig c;
    c.rings = rings;
    c.elevation_min_deg = -16.6;
    c.elevation_max_deg = 16.6;
    c.columns_per_rev = 512;
    c.ring_stagger_ns = 1000;
    auto p = SpinningPattern::create(c);
    ASSERT_TRUE(p.ok()) << p.error();
    const auto rays = (*p)->frameRays(5);
    ASSERT_EQ(rays.size(), static_cast<size_t>(rings) * 512);
    double el_min = 1e9, el_max = -1e9;
    for (size_t i = 0; i < rays.size(); ++i) {
      const int col = static_cast<int>(i) / rings, ring = static_cast<int>(i) % rings;
      EXPECT_EQ(rays[i].ring, ring);
      EXPECT_EQ(rays[i].t_offset_ns, 100'000'000LL * col / 512 + ring * 1000);
      if (i > 0) {
        ASSERT_GE(rays[i].t_offset_ns, rays[i - 1].t_offset_ns);
      }
      ASSERT_LT(rays[i].t_offset_ns, (*p)->frame_period_ns());
      EXPECT_NEAR(azimuth(rays[i].dir_l), 2 * M_PI * col / 512, 1e-5);
      el_min = std::min(el_min, elevation(rays[i].dir_l) * kRadToDeg);
      el_max = std::max(el_max, elevation(rays[i].dir_l) * kRadToDeg);
    }
    EXPECT_NEAR(el_min, -16.6, 1e-4);
    EXPECT_NEAR(el_max, 16.6, 1e-4);
  }
  SpinningPatternConfig bad;
  bad.ring_stagger_ns = 10'000'000;  // would break time order
  EXPECT_FALSE(SpinningPattern::create(bad).ok());
  bad = {};
  bad.ring_elevations_deg = {1.0, 2.0};  // 2 != 32 rings
  EXPECT_FALSE(SpinningPattern::create(bad).ok());
}

}  // namespace
}  // namespace omnilivo
