// The adaptive voxel map (voxel_map.h): subdivision of non-planar voxels, association by the
// most likely plane with gates, bounded memory under prune(), repeated insertion, bad input.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>

#include "estimator/core/so3.h"
#include "estimator/lidar/map/voxel_map.h"
#include "estimator/lidar/update/point_to_plane.h"
#include "tests/lidar/lidar_test_util.h"

namespace omnilivo {
namespace {

using test::axisPlane;

constexpr double kSigma = 0.01;  // point noise of the synthetic clouds [m]

void append(std::vector<PointWithCov>* a, const std::vector<PointWithCov>& b) {
  a->insert(a->end(), b.begin(), b.end());
}

const Eigen::Matrix3d kQueryCov = kSigma * kSigma * Eigen::Matrix3d::Identity();

TEST(VoxelMap, KeysFloorNegativeCoordinates) {
  VoxelMap map;
  const VoxelKey k = map.keyOf(Eigen::Vector3d(-0.01, 0.49, 0.5));
  EXPECT_EQ(k.x, -1);
  EXPECT_EQ(k.y, 0);
  EXPECT_EQ(k.z, 1);
  EXPECT_TRUE(map.centerOf(k).isApprox(Eigen::Vector3d(-0.25, 0.25, 0.75)));
}

TEST(VoxelMap, PlanarVoxelDoesNotSubdivide) {
  VoxelMap map;
  map.insertScan(axisPlane(2, 0.2, Eigen::Vector3d(0.02, 0.02, 0), Eigen::Vector3d(0.48, 0.48, 0),
                           0.1, kSigma));
  const RootVoxel* v = map.find(Eigen::Vector3d(0.25, 0.25, 0.25));
  ASSERT_NE(v, nullptr);
  EXPECT_TRUE(v->octree.hasPlane());
  EXPECT_FALSE(v->octree.isSplit());
  EXPECT_NEAR(std::abs(v->octree.plane().n_w.z()), 1.0, 1e-9);
  EXPECT_EQ(map.numPlanes(), 1);
}

// A corner fails Eq. (15) in the root voxel, which splits; the children holding one wall each
// find that wall's plane. No plane above the last level mixes the two walls.
TEST(VoxelMap, CornerSubdivides) {
  // Walls x = 0.23 (y >= 0.23) and y = 0.23 (x >= 0.23) meet at a vertical edge next to the
  // centre: each wall falls into its own children, the edge into collinear slivers. The corner's
  // legs are L = 0.26 m long, so λ_min = L^2 / 24 = 0.0028 m^2: a threshold of 0.001 rejects it
  // (the default 0.0025 is too close to call).
  VoxelMapConfig config;
  config.planarity_threshold = 0.001;
  VoxelMap map(config);
  std::vector<PointWithCov> pts;
  append(&pts, axisPlane(0, 0.23, Eigen::Vector3d(0, 0.23, 0.01), Eigen::Vector3d(0, 0.49, 0.49),
                         0.04, kSigma));
  append(&pts, axisPlane(1, 0.23, Eigen::Vector3d(0.23, 0, 0.01), Eigen::Vector3d(0.49, 0, 0.49),
                         0.04, kSigma));
  map.insertScan(pts);
  const RootVoxel* v = map.find(Eigen::Vector3d(0.25, 0.25, 0.25));
  ASSERT_NE(v, nullptr);
  EXPECT_FALSE(v->octree.hasPlane());
  ASSERT_TRUE(v->octree.isSplit());
  EXPECT_EQ(v->octree.numStoredPoints(), 0);
  // Child index = 4 [x > c] + 2 [y > c] + [z > c], c = 0.25.
  const OctreeNode* only_x_wall = v->octree.child(2);  // x < 0.25, y > 0.25, z < 0.25
  const OctreeNode* only_y_wall = v->octree.child(4);  // x > 0.25, y < 0.25, z < 0.25
  ASSERT_NE(only_x_wall, nullptr);
  ASSERT_NE(only_y_wall, nullptr);
  ASSERT_TRUE(only_x_wall->hasPlane());
  ASSERT_TRUE(only_y_wall->hasPlane());
  EXPECT_NEAR(std::abs(only_x_wall->plane().n_w.x()), 1.0, 1e-6);
  EXPECT_NEAR(std::abs(only_y_wall->plane().n_w.y()), 1.0, 1e-6);
  int planes = 0;
  v->octree.forEachPlane([&](const OctreeNode& node) {
    ++planes;
    if (node.level() + 1 < map.config().max_levels) {
      const Eigen::Vector3d n = node.plane().n_w.cwiseAbs();
      EXPECT_GT(std::max(n.x(), n.y()), 1.0 - 1e-6) << "level " << node.level();
    }
  });
  EXPECT_GE(planes, 4);  // two children per wall at least (z below and above 0.25)
}

// Two parallel planes 0.3 m apart in one root voxel: the voxel splits and each point finds its
// own plane; a point half-way is more than 3 sigma from both and is rejected.
TEST(VoxelMap, AssociatesNearestOfTwoParallelPlanes) {
  VoxelMap map;
  std::vector<PointWithCov> pts;
  append(&pts, axisPlane(2, 0.1, Eigen::Vector3d(0.01, 0.01, 0), Eigen::Vector3d(0.49, 0.49, 0),
                         0.04, kSigma));
  append(&pts, axisPlane(2, 0.4, Eigen::Vector3d(0.01, 0.01, 0), Eigen::Vector3d(0.49, 0.49, 0),
                         0.04, kSigma));
  map.insertScan(pts);
  const auto low = map.associate(Eigen::Vector3d(0.2, 0.3, 0.11), kQueryCov);
  ASSERT_TRUE(low.has_value());
  EXPECT_NEAR(low->plane->q_w.z(), 0.1, 1e-9);
  EXPECT_NEAR(std::abs(low->distance), 0.01, 1e-9);
  EXPECT_EQ(low->level, 1);
  const auto high = map.associate(Eigen::Vector3d(0.3, 0.2, 0.392), kQueryCov);
  ASSERT_TRUE(high.has_value());
  EXPECT_NEAR(high->plane->q_w.z(), 0.4, 1e-9);
  EXPECT_FALSE(map.associate(Eigen::Vector3d(0.25, 0.25, 0.25), kQueryCov).has_value());
}

// A floor and a wall meeting in neighbouring root voxels: points pick the plane they lie on, a
// point near a voxel face finds the plane of the neighbour, a far outlier finds nothing.
TEST(VoxelMap, AssociatesOrthogonalPlanesAndRejectsOutliers) {
  VoxelMap map;
  std::vector<PointWithCov> pts;
  // Floor z = 0.1 only in root voxels x in [0.5, 1.5); wall x = 1.2 for z in [0.15, 0.95].
  append(&pts, axisPlane(2, 0.1, Eigen::Vector3d(0.51, 0.01, 0), Eigen::Vector3d(1.49, 0.49, 0),
                         0.04, kSigma));
  append(&pts, axisPlane(0, 1.2, Eigen::Vector3d(0, 0.01, 0.15), Eigen::Vector3d(0, 0.49, 0.95),
                         0.04, kSigma));
  map.insertScan(pts);

  const auto on_floor = map.associate(Eigen::Vector3d(0.8, 0.2, 0.105), kQueryCov);
  ASSERT_TRUE(on_floor.has_value());
  EXPECT_NEAR(std::abs(on_floor->plane->n_w.z()), 1.0, 1e-6);

  const auto on_wall = map.associate(Eigen::Vector3d(1.195, 0.3, 0.7), kQueryCov);
  ASSERT_TRUE(on_wall.has_value());
  EXPECT_NEAR(std::abs(on_wall->plane->n_w.x()), 1.0, 1e-6);

  // Near the wall and the floor at once, in the voxel holding both: the closer (more likely) wins.
  const auto near_corner = map.associate(Eigen::Vector3d(1.19, 0.3, 0.23), kQueryCov);
  ASSERT_TRUE(near_corner.has_value());
  EXPECT_NEAR(std::abs(near_corner->plane->n_w.x()), 1.0, 1e-6);

  // Root voxel x in [0, 0.5) is empty: a point at x = 0.45 (outer quarter) uses the neighbour.
  const auto across_face = map.associate(Eigen::Vector3d(0.45, 0.25, 0.102), kQueryCov);
  ASSERT_TRUE(across_face.has_value());
  EXPECT_NEAR(std::abs(across_face->plane->n_w.z()), 1.0, 1e-6);
  // ... but not from the inner half of the empty voxel.
  EXPECT_FALSE(map.associate(Eigen::Vector3d(0.3, 0.25, 0.102), kQueryCov).has_value());

  // Outliers: 20 sigma above the floor; beyond the floor's extent; outside the map.
  EXPECT_FALSE(map.associate(Eigen::Vector3d(0.8, 0.2, 0.3), kQueryCov).has_value());
  EXPECT_FALSE(map.associate(Eigen::Vector3d(50.0, 0.2, 0.1), kQueryCov).has_value());
  // A larger query covariance widens the gate: the 0.2 m outlier passes with sigma_p = 0.1 m.
  EXPECT_TRUE(map.associate(Eigen::Vector3d(0.8, 0.2, 0.3), 0.01 * Eigen::Matrix3d::Identity())
                  .has_value());
}

// Along a 600 m straight walk in a corridor (floor + two walls), inserting each local scan and
// pruning at a 15 m radius keeps the voxel count and memory bounded; without pruning it grows.
TEST(VoxelMap, PruneBoundsMemoryAlongLongWalk) {
  VoxelMapConfig config;
  config.prune_radius_m = 15.0;
  VoxelMap map(config);
  VoxelMap unpruned(config);
  size_t max_voxels = 0;
  size_t memory_at_100 = 0;
  size_t max_memory_after_100 = 0;
  for (int step = 0; step < 600; ++step) {
    const double x = step * 1.0;
    std::vector<PointWithCov> scan;
    append(&scan, axisPlane(2, 0.05, Eigen::Vector3d(x - 5, -2.9, 0),
                            Eigen::Vector3d(x + 5, 2.9, 0), 0.25, kSigma));
    append(&scan, axisPlane(1, -3.0, Eigen::Vector3d(x - 5, 0, 0.1), Eigen::Vector3d(x + 5, 0, 2.4),
                            0.25, kSigma));
    append(&scan, axisPlane(1, 3.0, Eigen::Vector3d(x - 5, 0, 0.1), Eigen::Vector3d(x + 5, 0, 2.4),
                            0.25, kSigma));
    map.insertScan(scan);
    map.prune(Eigen::Vector3d(x, 0, 1));
    if (step < 200) unpruned.insertScan(scan);
    max_voxels = std::max(max_voxels, map.numVoxels());
    if (step == 100) memory_at_100 = map.approxMemoryBytes();
    if (step > 100) max_memory_after_100 = std::max(max_memory_after_100, map.approxMemoryBytes());
  }
  // Corridor cross-section 6 m x 2.5 m -> at most 14 x 7 root voxels per 0.5 m slice, and the
  // pruned map spans at most 2 x 15 m (+ one voxel) of corridor.
  const size_t bound = static_cast<size_t>((2 * 15.0 / 0.5 + 2) * 14 * 7);
  EXPECT_LE(max_voxels, bound);
  EXPECT_LE(max_memory_after_100, memory_at_100 * 11 / 10);
  EXPECT_GT(unpruned.numVoxels(), 5 * map.numVoxels());
  std::printf(
      "[prune] voxels %zu (bound %zu), memory %.2f MB at 100 m, max %.2f MB after; "
      "unpruned after 200 m: %zu voxels, %.2f MB\n",
      map.numVoxels(), bound, memory_at_100 / 1e6, max_memory_after_100 / 1e6, unpruned.numVoxels(),
      unpruned.approxMemoryBytes() / 1e6);
}

TEST(VoxelMap, PruneReturnsVisualPointIdsOfDroppedVoxels) {
  VoxelMapConfig config;
  config.prune_radius_m = 5.0;
  VoxelMap map(config);
  map.findOrCreate(Eigen::Vector3d(0.1, 0.1, 0.1))->visual_point_ids = {1, 2};
  map.findOrCreate(Eigen::Vector3d(10.1, 0.1, 0.1))->visual_point_ids = {3};
  const PruneResult r = map.prune(Eigen::Vector3d::Zero());
  EXPECT_EQ(r.dropped_voxels, 1);
  EXPECT_EQ(r.dropped_visual_point_ids, std::vector<int>{3});
  ASSERT_NE(map.find(Eigen::Vector3d(0.2, 0.2, 0.2)), nullptr);
  EXPECT_EQ(map.find(Eigen::Vector3d(0.2, 0.2, 0.2))->visual_point_ids.size(), 2u);
}

// Anchor shares (map_epochs.h): every point a scan stores counts for its epoch in its voxel;
// the per-epoch voxel counts follow insertion, the fold beyond kMaxAnchorShares, pruning and
// relabelling, and the association hands out the matched voxel's shares.
std::vector<AnchorShare> sharesAt(const VoxelMap& map, const Eigen::Vector3d& p) {
  const RootVoxel* v = map.find(p);
  return v == nullptr ? std::vector<AnchorShare>{} : v->anchor_shares;
}

TEST(VoxelMap, AnchorSharesFollowInsertFoldPruneAndRelabel) {
  VoxelMapConfig config;
  config.prune_radius_m = 5.0;
  config.max_points_per_node = 1000;  // nothing freezes: every point is stored
  VoxelMap map(config);
  const auto plane = [](double x0) {
    return axisPlane(2, 0.2, Eigen::Vector3d(x0 + 0.02, 0.02, 0),
                     Eigen::Vector3d(x0 + 0.47, 0.47, 0), 0.05,
                     kSigma);  // 10 x 10 points, one voxel
  };
  const Eigen::Vector3d near(0.25, 0.25, 0.2), far(10.25, 0.25, 0.2);
  map.insertScan(plane(0.0), nullptr, 3);
  ASSERT_EQ(sharesAt(map, near).size(), 1u);
  EXPECT_EQ(sharesAt(map, near)[0].epoch, 3);
  EXPECT_EQ(sharesAt(map, near)[0].points, 100);
  std::vector<PointWithCov> both = plane(0.0);
  append(&both, plane(10.0));
  map.insertScan(both, nullptr, 5);
  ASSERT_EQ(sharesAt(map, near).size(), 2u);
  EXPECT_EQ(sharesAt(map, near)[1].epoch, 5);
  EXPECT_EQ(sharesAt(map, near)[1].points, 100);
  EXPECT_EQ(map.anchorEpochVoxels().at(3), 1);
  EXPECT_EQ(map.anchorEpochVoxels().at(5), 2);
  const std::optional<PlaneMatch> m = map.associate(near, kQueryCov);
  ASSERT_TRUE(m.has_value());
  ASSERT_NE(m->anchor_shares, nullptr);
  EXPECT_EQ(m->anchor_shares->size(), 2u);
  // Three more epochs in the near voxel: beyond four shares the two oldest are folded.
  for (int e : {6, 7, 8}) map.insertScan(plane(0.0), nullptr, e);
  const std::vector<AnchorShare> folded = sharesAt(map, near);
  ASSERT_EQ(folded.size(), kMaxAnchorShares);
  EXPECT_EQ(folded[0].epoch, 5);
  EXPECT_EQ(folded[0].points, 200);
  EXPECT_EQ(map.anchorEpochVoxels().count(3), 0u);
  // Relabel 5 -> 7: merged into the existing share in the near voxel, renamed in the far one.
  map.relabelAnchorEpoch(5, 7);
  EXPECT_EQ(map.anchorEpochVoxels().count(5), 0u);
  EXPECT_EQ(map.anchorEpochVoxels().at(7), 2);
  ASSERT_EQ(sharesAt(map, near).size(), 3u);
  EXPECT_EQ(sharesAt(map, near)[0].epoch, 6);
  EXPECT_EQ(sharesAt(map, near)[1].epoch, 7);
  EXPECT_EQ(sharesAt(map, near)[1].points, 300);
  ASSERT_EQ(sharesAt(map, far).size(), 1u);
  EXPECT_EQ(sharesAt(map, far)[0].epoch, 7);
  map.prune(Eigen::Vector3d::Zero());  // drops the far voxel
  EXPECT_EQ(map.anchorEpochVoxels().at(7), 1);
  map.prune(Eigen::Vector3d(100.0, 0.0, 0.0));
  EXPECT_TRUE(map.anchorEpochVoxels().empty());
}

// Re-inserting the same points: n and q stay (a duplicated cluster has the same centroid and
// C); Σ_nq halves, because the map counts every insertion as an independent measurement (as
// Yuan et al. / FAST-LIVO2 do). A frozen plane ignores them entirely.
TEST(VoxelMap, RepeatedInsertionKeepsPlaneEstimate) {
  std::mt19937_64 rng(3);
  std::vector<PointWithCov> pts = test::gridOnPlane(
      Eigen::Vector3d(0.25, 0.25, 0.25), Eigen::Vector3d(0.2, -0.1, 1.0), 0.2, 4, kSigma);
  for (PointWithCov& p : pts) p.p_w += test::sampleGaussian(p.cov_w, rng);  // 16 noisy points
  VoxelMap map;
  map.insertScan(pts);
  const RootVoxel* v = map.find(Eigen::Vector3d(0.25, 0.25, 0.25));
  ASSERT_NE(v, nullptr);
  ASSERT_TRUE(v->octree.hasPlane());
  const Plane first = v->octree.plane();
  map.insertScan(pts);
  const Plane second = v->octree.plane();
  EXPECT_EQ(second.num_points, 32);
  EXPECT_NEAR(std::abs(first.n_w.dot(second.n_w)), 1.0, 1e-12);
  EXPECT_LT((first.q_w - second.q_w).norm(), 1e-12);
  EXPECT_LT((second.cov_nq - 0.5 * first.cov_nq).norm(), 1e-9 * first.cov_nq.norm());

  // Past max_points_per_node the plane is frozen: a re-insertion changes nothing.
  map.insertScan(pts);
  map.insertScan(pts);  // 64 >= 50 points: final fit on all 64, then frozen
  ASSERT_TRUE(v->octree.isFrozen());
  EXPECT_EQ(v->octree.plane().num_points, 64);
  const Plane frozen = v->octree.plane();
  map.insertScan(pts);
  EXPECT_EQ(v->octree.plane().num_points, frozen.num_points);
  EXPECT_EQ(v->octree.plane().cov_nq, frozen.cov_nq);
  EXPECT_EQ(v->octree.plane().q_w, frozen.q_w);
  EXPECT_EQ(v->octree.numStoredPoints(), 0);
}

TEST(VoxelMap, BadInputIsSkippedNotFatal) {
  VoxelMap map;
  std::vector<PointWithCov> pts(4);
  pts[0].p_w = Eigen::Vector3d(std::nan(""), 0, 0);
  pts[1].p_w = Eigen::Vector3d(1e300, 0, 0);
  pts[2].p_w = Eigen::Vector3d(0.1, 0.1, 0.1);
  pts[2].cov_w(0, 0) = INFINITY;
  pts[3].p_w = Eigen::Vector3d(0.1, 0.1, 0.1);
  EXPECT_EQ(map.insertScan(pts), 3);
  EXPECT_EQ(map.insertScan({}), 0);
  EXPECT_EQ(map.numVoxels(), 1u);
  EXPECT_FALSE(map.associate(Eigen::Vector3d(NAN, 0, 0), kQueryCov).has_value());
  EXPECT_FALSE(map.associate(Eigen::Vector3d(0.1, 0.1, 0.1), kQueryCov).has_value());
  EXPECT_EQ(map.prune(Eigen::Vector3d(INFINITY, 0, 0)).dropped_voxels, 0);
}

TEST(VoxelMap, InvalidConfigFallsBackToDefaultsWithMessage) {
  VoxelMapConfig bad;
  bad.voxel_size_m = -1.0;
  VoxelMap map(bad);
  ASSERT_TRUE(map.configError().has_value());
  EXPECT_NE(map.configError()->find("voxel_size_m"), std::string::npos);
  EXPECT_EQ(map.config().voxel_size_m, VoxelMapConfig{}.voxel_size_m);
  bad = VoxelMapConfig{};
  bad.max_points_per_node = 2;
  ASSERT_TRUE(validate(bad).has_value());
  EXPECT_NE(validate(bad)->find("max_points_per_node"), std::string::npos);
}

// Map points are matched back to their own planes: on random planar clouds every (noise-free)
// inserted point associates with a plane whose distance is within the gate and whose normal is
// the cloud's.
RC_GTEST_PROP(VoxelMap, InsertedPlanePointsAssociateWithTheirPlane, ()) {
  const uint64_t seed = *rc::gen::arbitrary<uint64_t>();
  std::mt19937_64 rng(seed);
  const Eigen::Vector3d n = test::randomUnit(rng);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  const Eigen::Vector3d c(u(rng), u(rng), u(rng));
  const std::vector<PointWithCov> pts = test::gridOnPlane(c, n, 1.0, 41, kSigma);
  VoxelMap map;
  map.insertScan(pts);
  int matched = 0;
  for (size_t i = 0; i < pts.size(); i += 7) {
    const auto m = map.associate(pts[i].p_w, kQueryCov);
    if (!m) continue;
    ++matched;
    RC_ASSERT(std::abs(m->plane->n_w.dot(n)) > 0.999);
    RC_ASSERT(std::abs(m->distance) < 1e-6);
  }
  RC_ASSERT(matched >= static_cast<int>(0.9 * ((pts.size() + 6) / 7)));
}

// The scan-level helper: at the true pose every point of a scan of a known room matches and
// the residuals vanish; the variances are positive.
TEST(PointToPlaneTerms, VanishAtTruePose) {
  VoxelMap map;
  std::vector<PointWithCov> room;
  append(&room,
         axisPlane(2, 0.0, Eigen::Vector3d(-4, -4, 0), Eigen::Vector3d(4, 4, 0), 0.1, kSigma));
  append(&room,
         axisPlane(0, 4.0, Eigen::Vector3d(0, -4, 0.1), Eigen::Vector3d(0, 4, 3), 0.1, kSigma));
  map.insertScan(room);
  Eigen::Isometry3d T_b_l = Eigen::Isometry3d::Identity();
  T_b_l.translation() = Eigen::Vector3d(0.1, 0.0, 0.2);
  const Eigen::Matrix3d R_w_b = so3::exp(Eigen::Vector3d(0.0, 0.0, 0.3));
  const Eigen::Vector3d p_w_b(0.5, 0.2, 1.0);
  std::vector<ScanPoint> scan;
  Eigen::Isometry3d T_w_b = Eigen::Isometry3d::Identity();
  T_w_b.linear() = R_w_b;
  T_w_b.translation() = p_w_b;
  const Eigen::Isometry3d T_l_w = (T_w_b * T_b_l).inverse();
  for (const PointWithCov& p : room) {
    if (std::fmod(std::abs(p.p_w.x() * 7 + p.p_w.y() * 3), 1.0) > 0.1) continue;  // a subset
    ScanPoint s;
    s.p_l = T_l_w * p.p_w;
    s.cov_l = lidarPointCovariance(s.p_l, PointNoiseConfig{});
    scan.push_back(s);
  }
  ScanPoint nan_point;
  nan_point.p_l = Eigen::Vector3d(NAN, 0, 0);
  scan.push_back(nan_point);
  const auto terms = buildPointToPlaneTerms(map, scan, T_b_l, R_w_b, p_w_b, nullptr);
  EXPECT_GE(terms.size(), (scan.size() - 1) * 95 / 100);
  for (const PointToPlaneTerm& t : terms) {
    EXPECT_LT(std::abs(t.r), 1e-9);
    EXPECT_GT(t.variance, 0.0);
    EXPECT_LT(t.point_index, static_cast<int>(scan.size()) - 1);
  }
  const auto world = scanToWorld(scan, T_b_l, R_w_b, p_w_b, nullptr);
  EXPECT_EQ(world.size(), scan.size() - 1);
}

}  // namespace
}  // namespace omnilivo
