// estimator/lio_preprocess and the bounded map cloud: one point per voxel (the first), input
// order kept, caps respected; invalid points never pass.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <tuple>

#include "estimator/frame_log.h"
#include "estimator/lio_map_cloud.h"
#include "estimator/lio_preprocess.h"

namespace omnilivo {
namespace {

TimedPoint At(float x, float y, float z) {
  TimedPoint p;
  p.point.p_l = Eigen::Vector3f(x, y, z);
  return p;
}

TEST(LioPreprocess, SelectValidPointsDropsNonFiniteAndOutOfRange) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<TimedPoint> pts = {At(1, 0, 0),   At(nan, 0, 0), At(0.1f, 0, 0), At(0, 50, 0),
                                       At(0, inf, 0), At(0, 0, 3),   At(200, 0, 0)};
  EXPECT_EQ(selectValidPoints(pts, 0.5, 100.0, 1), (std::vector<int>{0, 3, 5}));
  EXPECT_EQ(selectValidPoints(pts, 0.5, 100.0, 3), (std::vector<int>{0, 3}));
  EXPECT_TRUE(selectValidPoints({}, 0.5, 100.0, 1).empty());
}

TEST(LioPreprocess, VoxelDownsampleKeepsTheFirstPointOfEachVoxel) {
  std::vector<Eigen::Vector3d> p = {
      {0.05, 0.05, 0.05}, {0.5, 0.5, 0.5}, {0.09, 0.01, 0.02}, {-0.05, 0, 0}, {0.55, 0.52, 0.58}};
  EXPECT_EQ(voxelDownsample(p, 0.1, 0), (std::vector<int>{0, 1, 3}));
  EXPECT_EQ(voxelDownsample(p, 0.0, 0), (std::vector<int>{0, 1, 2, 3, 4}));
  p.push_back(Eigen::Vector3d(std::nan(""), 0, 0));
  EXPECT_EQ(voxelDownsample(p, 0.1, 0), (std::vector<int>{0, 1, 3}));
}

TEST(LioPreprocess, DownsampleResultIsOneSampleOfEveryOccupiedVoxelUnderTheCap) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::vector<Eigen::Vector3d> p(20000);
  for (auto& q : p) q = Eigen::Vector3d(u(rng), u(rng), u(rng));
  const std::vector<int> all = voxelDownsample(p, 0.5, 0);
  // Every kept point is in its own voxel; indices increase (input order).
  std::set<std::tuple<int64_t, int64_t, int64_t>> cells;
  for (size_t i = 0; i < all.size(); ++i) {
    if (i > 0) {
      EXPECT_LT(all[i - 1], all[i]);
    }
    const Eigen::Vector3d c = (p[static_cast<size_t>(all[i])] / 0.5).array().floor();
    EXPECT_TRUE(cells.emplace(int64_t(c.x()), int64_t(c.y()), int64_t(c.z())).second);
  }
  EXPECT_GT(all.size(), 7000u);  // ~8000 cells, almost all occupied
  const std::vector<int> capped = voxelDownsample(p, 0.5, 1000);
  EXPECT_LE(capped.size(), 1000u);
  EXPECT_GE(capped.size(), 900u);
}

TEST(LioPreprocess, FarPointsTakeTheGenericTableWithTheSameResult) {
  // Cells beyond 2^20 edges from the origin do not pack into 64 bits: a scan with one such point
  // takes the generic table; the cells near the origin must come out the same either way,
  // including on the edges of the packed range and across cells that differ in one axis only.
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> cell(-3, 3);
  std::vector<Eigen::Vector3d> p;
  const double edge = 0.5, half = edge * static_cast<double>(int64_t{1} << 20);
  for (int i = 0; i < 3000; ++i) {
    p.emplace_back(edge * (cell(rng) + 0.5), edge * (cell(rng) + 0.5), edge * (cell(rng) + 0.5));
  }
  p.emplace_back(half - 0.1, -half + 0.1, 0.2);   // last and first packable cells
  p.emplace_back(half - 0.2, -half + 0.2, 0.3);   // same cell again
  p.emplace_back(-half + 0.1, half - 0.1, -0.2);  // the mirrored cell: a different key
  const std::vector<int> packed = voxelDownsample(p, edge, 0);
  EXPECT_EQ(packed.size(), 7u * 7u * 7u + 2u);
  std::vector<Eigen::Vector3d> with_far = p;
  with_far.emplace_back(2.0 * half, 0.0, 0.0);  // beyond the packed range
  std::vector<int> generic = voxelDownsample(with_far, edge, 0);
  ASSERT_EQ(generic.back(), static_cast<int>(p.size()));
  generic.pop_back();
  EXPECT_EQ(generic, packed);
}

TEST(LioMapCloud, OnePointPerCellAndCapped) {
  MapCloudConfig c;
  c.voxel_m = 1.0;
  c.max_points = 3;
  LioMapCloud cloud(c);
  EXPECT_EQ(cloud.add({{0.1f, 0.1f, 0.1f}, {0.2f, 0.2f, 0.2f}, {1.5f, 0, 0}}, {1.f, 2.f, 3.f}), 2);
  EXPECT_EQ(cloud.add({{2.5f, 0, 0}, {3.5f, 0, 0}, {0.3f, 0.3f, 0.3f}}, {}), 1);
  EXPECT_EQ(cloud.size(), 3u);
  EXPECT_EQ(cloud.droppedAtCap(), 1);
  EXPECT_EQ(cloud.intensities(), (std::vector<float>{1.f, 3.f, 0.f}));
}

TEST(FrameLog, RowMatchesHeader) {
  FrameResult f;
  f.stats.outcome = FrameOutcome::kUpdated;
  const StateLayout layout(2);
  f.covariance = Eigen::MatrixXd::Identity(layout.dim(), layout.dim()) * 4.0;
  const auto row = frameLogRow(f, layout);
  ASSERT_EQ(row.size(), frameLogHeader().size());
  EXPECT_EQ(std::get<std::string>(row[2]), "updated");
  EXPECT_DOUBLE_EQ(std::get<double>(row[row.size() - 2]), 2.0);
  f.stats.outcome = FrameOutcome::kImuGap;
  EXPECT_TRUE(std::isnan(std::get<double>(frameLogRow(f, layout).back())));
}

}  // namespace
}  // namespace omnilivo
