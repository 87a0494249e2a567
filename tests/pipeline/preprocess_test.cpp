// lidar/update/scan_preprocess.h and the bounded map cloud: one point per voxel (the first), input
// order kept, caps respected; invalid points never pass.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <tuple>

#include "estimator/lidar/map/map_cloud.h"
#include "estimator/lidar/update/scan_preprocess.h"
#include "estimator/pipeline/frame_log.h"

namespace omnilivo {
namespace {

TimedPoint at(float x, float y, float z) {
  TimedPoint p;
  p.point.p_l = Eigen::Vector3f(x, y, z);
  return p;
}

TEST(LioPreprocess, SelectValidPointsDropsNonFiniteAndOutOfRange) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<TimedPoint> pts = {at(1, 0, 0),   at(nan, 0, 0), at(0.1f, 0, 0), at(0, 50, 0),
                                       at(0, inf, 0), at(0, 0, 3),   at(200, 0, 0)};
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

/// The one-pass selection equals the range gate followed by the raw-point downsampling, on
/// scans with non-finite points, points outside the gate, strides, caps, cell sizes (0: no
/// grid) and, sometimes, a point beyond the packed keys' range (the two-step fallback).
RC_GTEST_PROP(LioPreprocess, OnePassSelectionEqualsGateThenDownsample, ()) {
  std::mt19937_64 rng(*rc::gen::arbitrary<uint64_t>());
  std::normal_distribution<float> g(0.0f, 8.0f);
  std::uniform_int_distribution<int> kind(0, 19);
  const int n = *rc::gen::inRange(0, 3000);
  const double voxel_m = *rc::gen::element(0.0, 0.05, 0.5, 2.0);
  const int stride = *rc::gen::inRange(1, 4);
  const int max_points = *rc::gen::element(0, 50, 400);
  const bool far = *rc::gen::arbitrary<bool>();
  std::vector<TimedPoint> pts;
  for (int i = 0; i < n; ++i) {
    TimedPoint p = at(g(rng), g(rng), 0.3f * g(rng));
    const int k = kind(rng);
    if (k == 0) p.point.p_l.x() = std::numeric_limits<float>::quiet_NaN();
    if (k == 1) p.point.p_l *= 0.01f;  // inside the minimum range
    if (far && k == 2 && voxel_m > 0.0) {
      p.point.p_l = Eigen::Vector3f(static_cast<float>(voxel_m * 3e6), 0.f, 0.f);
    }
    pts.push_back(p);
  }
  Eigen::Isometry3d T_b_l = Eigen::Isometry3d::Identity();
  T_b_l.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 0.5, 1.0).normalized()).matrix();
  T_b_l.translation() = Eigen::Vector3d(0.1, -0.05, 0.2);
  const double min_range = 0.5, max_range = voxel_m > 0.0 ? voxel_m * 1e7 : 1e6;
  const std::vector<int> valid = selectValidPoints(pts, min_range, max_range, stride);
  const std::vector<int> kept = downsampleRawPoints(pts, valid, T_b_l, voxel_m, max_points);
  const RawSelection one_pass =
      selectAndDownsample(pts, min_range, max_range, stride, T_b_l, voxel_m, max_points);
  RC_ASSERT(one_pass.valid == static_cast<int>(valid.size()));
  RC_ASSERT(one_pass.kept == kept);
  RC_TAG(far ? "with a far point" : "packed");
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
  const std::vector<std::string>& header = frameLogHeader();
  auto column = [&](const std::string& name) {
    return static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  ASSERT_LT(column("pos_std_m"), header.size());
  ASSERT_LT(column("rot_std_deg"), header.size());
  EXPECT_DOUBLE_EQ(std::get<double>(row[column("pos_std_m")]), 2.0);
  f.stats.outcome = FrameOutcome::kImuGap;
  EXPECT_TRUE(std::isnan(std::get<double>(frameLogRow(f, layout)[column("rot_std_deg")])));
}

}  // namespace
}  // namespace omnilivo
