// lidar/update/lidar_update.h: the iterated LiDAR update's re-association rule (re-search the
// planes only after the pose moved beyond LidarUpdateConfig::reassociate_*, else re-linearise the
// same matches) and relinearizePointToPlaneTerms, which that rule relies on.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "estimator/core/math_constants.h"
#include "estimator/core/so3.h"
#include "estimator/lidar/map/point_covariance.h"
#include "estimator/lidar/map/voxel_map.h"
#include "estimator/lidar/update/lidar_update.h"
#include "estimator/lidar/update/point_to_plane.h"
#include "tests/lidar/lidar_test_util.h"

namespace omnilivo {
namespace {

/// A room (floor and three walls: every pose direction observable), its map, and a scan of it
/// from the true pose (a subset of the map's points, in L).
struct Room {
  VoxelMap map;
  std::vector<ScanPoint> scan;
  Eigen::Isometry3d T_b_l = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d R_w_b = so3::exp(Eigen::Vector3d(0.02, -0.01, 0.4));
  Eigen::Vector3d p_w_b = Eigen::Vector3d(0.3, -0.2, 1.1);

  explicit Room(bool wall_on_a_voxel_face) {
    std::vector<PointWithCov> points;
    const auto add = [](const std::vector<PointWithCov>& plane, std::vector<PointWithCov>* to) {
      to->insert(to->end(), plane.begin(), plane.end());
    };
    // Planes off the 0.5 m voxel faces; floor (x, y), walls x = ±2.8 (y, z), y = 2.8 (z, x).
    add(test::axisPlane(2, 0.2, {-2.75, -2.75, 0}, {2.75, 2.75, 0}, 0.1, 0.01), &points);
    add(test::axisPlane(0, 2.8, {0, -2.75, 0.25}, {0, 2.75, 2.75}, 0.1, 0.01), &points);
    add(test::axisPlane(1, 2.8, {-2.75, 0, 0.25}, {2.75, 0, 2.75}, 0.1, 0.01), &points);
    add(test::axisPlane(0, -2.8, {0, -2.75, 0.25}, {0, 2.75, 2.75}, 0.1, 0.01), &points);
    // Optionally one wall on a voxel face (y = -2 m) with 1 cm noise across it: its points fall
    // on both sides, and each side's voxel fits its own plane (each biased towards its side by
    // the cut: the updates below would end off the truth, so they use the room without it).
    std::vector<PointWithCov> on_face;
    if (wall_on_a_voxel_face) {
      on_face = test::axisPlane(1, -2.0, {-2.75, 0, 0.25}, {2.75, 0, 2.75}, 0.1, 0.01);
    }
    std::mt19937_64 rng(11);
    std::normal_distribution<double> noise(0.0, 0.01);
    for (PointWithCov& p : on_face) p.p_w.y() += noise(rng);
    add(on_face, &points);
    map.insertScan(points);
    T_b_l.translation() = Eigen::Vector3d(0.05, 0.0, 0.1);
    Eigen::Isometry3d T_w_b = Eigen::Isometry3d::Identity();
    T_w_b.linear() = R_w_b;
    T_w_b.translation() = p_w_b;
    const Eigen::Isometry3d T_l_w = (T_w_b * T_b_l).inverse();
    for (size_t i = 0; i < points.size(); i += 5) {
      ScanPoint s;
      s.p_l = T_l_w * points[i].p_w;
      s.cov_l = lidarPointCovariance(s.p_l, PointNoiseConfig{});
      scan.push_back(s);
    }
  }
};

const Room& room() {
  static const Room r(false);  // built once: the map is read-only in these tests
  return r;
}

const Room& roomWithAWallOnAVoxelFace() {
  static const Room r(true);
  return r;
}

// Re-linearising at a new pose gives exactly the residual and Jacobians that pointToPlane
// computes against the same plane at that pose (Eq. 16), for any small move.
RC_GTEST_PROP(RelinearizePointToPlaneTerms, EqualsTheTermOfTheSamePlaneAtTheNewPose, ()) {
  const Room& r = room();
  std::vector<PointToPlaneTerm> terms =
      buildPointToPlaneTerms(r.map, r.scan, r.T_b_l, r.R_w_b, r.p_w_b, nullptr);
  RC_ASSERT(terms.size() > r.scan.size() / 2);
  const auto small = [](double scale) { return scale * (*rc::gen::inRange(-1000, 1001)) / 1000.0; };
  const Eigen::Matrix3d R_new =
      r.R_w_b * so3::exp(Eigen::Vector3d(small(0.01), small(0.01), small(0.01)));
  const Eigen::Vector3d p_new = r.p_w_b + Eigen::Vector3d(small(0.05), small(0.05), small(0.05));
  const std::vector<PointToPlaneTerm> at_assoc = terms;
  relinearizePointToPlaneTerms(r.scan, r.T_b_l, R_new, p_new, &terms);
  RC_ASSERT(terms.size() == at_assoc.size());
  for (size_t i = 0; i < terms.size(); ++i) {
    const PointToPlaneTerm& t = terms[i];
    const ScanPoint& s = r.scan[static_cast<size_t>(t.point_index)];
    const PointToPlaneTerm want =
        pointToPlane(*t.plane, s.p_l, r.T_b_l, R_new, p_new, Eigen::Matrix3d::Identity());
    RC_ASSERT(t.plane == at_assoc[i].plane);
    RC_ASSERT(std::abs(t.r - want.r) < 1e-12);
    RC_ASSERT((t.J_r_rot - want.J_r_rot).norm() < 1e-12);
    RC_ASSERT((t.J_r_pos - want.J_r_pos).norm() < 1e-12);
    RC_ASSERT((t.p_w - want.p_w).norm() < 1e-12);
    // The variances stay those of the association.
    RC_ASSERT(t.variance == at_assoc[i].variance);
  }
}

// Refreshing the terms after a small move gives the planes a search of the whole scan gives,
// for every point (the re-searched ones: none, contested, another voxel, out of the gate), and
// keeps the terms and the unmatched points in point order and disjoint.
RC_GTEST_PROP(RefreshPointToPlaneTerms, MatchesAFullSearchAfterASmallMove, ()) {
  const Room& r = roomWithAWallOnAVoxelFace();
  Eigen::Matrix<double, 6, 6> cov_pose = Eigen::Matrix<double, 6, 6>::Zero();
  cov_pose.diagonal() << 1e-6, 1e-6, 1e-6, 1e-4, 1e-4, 1e-4;
  std::vector<PointToPlaneTerm> terms;
  std::vector<int> unmatched;
  buildPointToPlaneTerms(r.map, r.scan, r.T_b_l, r.R_w_b, r.p_w_b, &cov_pose, &terms, &unmatched);
  RC_ASSERT(terms.size() + unmatched.size() == r.scan.size());
  const auto small = [](double scale) { return scale * (*rc::gen::inRange(-1000, 1001)) / 1000.0; };
  const Eigen::Matrix3d R_new =
      r.R_w_b * so3::exp(Eigen::Vector3d(small(0.002), small(0.002), small(0.002)));
  const Eigen::Vector3d p_new = r.p_w_b + Eigen::Vector3d(small(0.01), small(0.01), small(0.01));
  const int searched =
      refreshPointToPlaneTerms(r.map, r.scan, r.T_b_l, R_new, p_new, &cov_pose, &terms, &unmatched);
  RC_ASSERT(searched >= static_cast<int>(unmatched.size()));
  RC_ASSERT(searched < static_cast<int>(r.scan.size()));
  std::vector<PointToPlaneTerm> full;
  buildPointToPlaneTerms(r.map, r.scan, r.T_b_l, R_new, p_new, &cov_pose, &full);
  RC_ASSERT(terms.size() + unmatched.size() == r.scan.size());
  RC_ASSERT(std::is_sorted(unmatched.begin(), unmatched.end()));
  // A full search may keep or drop a few points whose second candidate entered the gate: at
  // most 1 % differ.
  size_t j = 0;
  int differ = 0;
  for (size_t i = 0; i < terms.size(); ++i) {
    const PointToPlaneTerm& t = terms[i];
    if (i > 0) RC_ASSERT(terms[i - 1].point_index < t.point_index);
    RC_ASSERT(std::abs(t.r - t.plane->signedDistance(t.p_w)) < 1e-12);
    while (j < full.size() && full[j].point_index < t.point_index) {
      ++differ;
      ++j;
    }
    if (j < full.size() && full[j].point_index == t.point_index) {
      if (full[j].plane != t.plane) ++differ;
      ++j;
    } else {
      ++differ;
    }
  }
  differ += static_cast<int>(full.size() - j);
  RC_ASSERT(differ <= static_cast<int>(r.scan.size() / 100));
}

// Without its re-searches (re-linearising every match) the points on the voxel-face wall that
// cross the face keep the other side's plane: the refresh above is not trivially true.
TEST(RefreshPointToPlaneTerms, FaceCrossingsWouldOtherwiseKeepTheWrongSidesPlane) {
  const Room& r = roomWithAWallOnAVoxelFace();
  std::vector<PointToPlaneTerm> terms =
      buildPointToPlaneTerms(r.map, r.scan, r.T_b_l, r.R_w_b, r.p_w_b, nullptr);
  const Eigen::Vector3d p_new = r.p_w_b + Eigen::Vector3d(0.0, 0.008, 0.0);
  relinearizePointToPlaneTerms(r.scan, r.T_b_l, r.R_w_b, p_new, &terms);
  const std::vector<PointToPlaneTerm> full =
      buildPointToPlaneTerms(r.map, r.scan, r.T_b_l, r.R_w_b, p_new, nullptr);
  int other_plane = 0;
  size_t j = 0;
  for (const PointToPlaneTerm& t : terms) {
    while (j < full.size() && full[j].point_index < t.point_index) ++j;
    if (j < full.size() && full[j].point_index == t.point_index && full[j].plane != t.plane) {
      ++other_plane;
    }
  }
  EXPECT_GT(other_plane, 5);
}

struct UpdateRun {
  LidarUpdateResult result;
  NavState x;
};

/// lidarUpdate from a prior ~3 cm and `rot_off_deg` off the true pose. The posterior stays
/// ~1 mm on the prior's side of the truth (the map's 1 cm point noise and its held-out error,
/// VoxelMapConfig::model_map_error), hence the 3 mm bounds below.
UpdateRun updateFromOffsetPrior(double reassociate_rot_deg, double reassociate_pos_m,
                                double rot_off_deg = 0.3) {
  const Room& r = room();
  const StateLayout layout(0);
  NavState x;
  x.R_w_b =
      r.R_w_b * so3::exp(Eigen::Vector3d(0.3, -0.2, 0.2).normalized() * rot_off_deg * kPi / 180.0);
  x.p_w = r.p_w_b + Eigen::Vector3d(0.02, -0.015, 0.015);
  Eigen::MatrixXd P = 1e-2 * Eigen::MatrixXd::Identity(layout.dim(), layout.dim());
  P.block(layout.rot().offset, layout.rot().offset, 3, 3) *= 0.1;  // 1.8 deg
  LidarUpdateConfig config;
  config.reassociate_rot_deg = reassociate_rot_deg;
  config.reassociate_pos_m = reassociate_pos_m;
  UpdateRun run;
  run.result = lidarUpdate(x, P, layout, r.map, r.scan, r.T_b_l, config);
  run.x = x;
  return run;
}

double positionError(const NavState& x) { return (x.p_w - room().p_w_b).norm(); }
double rotationErrorDeg(const NavState& x) {
  return so3::log(room().R_w_b.transpose() * x.R_w_b).norm() * 180.0 / kPi;
}

TEST(LidarUpdateReassociation, ZeroThresholdsSearchAtEveryIteration) {
  const UpdateRun run = updateFromOffsetPrior(0.0, 0.0);
  ASSERT_TRUE(run.result.esikf.updated);
  EXPECT_GE(run.result.esikf.iterations, 2);
  EXPECT_EQ(run.result.associations, run.result.esikf.iterations);
  EXPECT_LT(positionError(run.x), 3e-3);
  EXPECT_LT(rotationErrorDeg(run.x), 0.02);
}

TEST(LidarUpdateReassociation, HugeThresholdsKeepTheFirstMatchesAndStillConverge) {
  const UpdateRun run = updateFromOffsetPrior(180.0, 1e9);
  ASSERT_TRUE(run.result.esikf.updated);
  EXPECT_GE(run.result.esikf.iterations, 2);  // re-linearised, not associated again
  EXPECT_EQ(run.result.associations, 1);
  EXPECT_LT(positionError(run.x), 3e-3);
  EXPECT_LT(rotationErrorDeg(run.x), 0.02);
}

TEST(LidarUpdateReassociation, DefaultsSearchAgainOnlyAfterTheFirstLargeStep) {
  // 1.5 deg off: the first step moves the pose by ~3 cm (> 5 mm): one more search; the
  // later steps (the linearisation error, ~1 mm) are re-linearised. Same answer as searching
  // every time.
  const LidarUpdateConfig defaults;
  const UpdateRun run =
      updateFromOffsetPrior(defaults.reassociate_rot_deg, defaults.reassociate_pos_m, 1.5);
  const UpdateRun every = updateFromOffsetPrior(0.0, 0.0, 1.5);
  ASSERT_TRUE(run.result.esikf.updated);
  EXPECT_EQ(run.result.associations, 2);
  EXPECT_LT(run.result.associations, run.result.esikf.iterations);
  EXPECT_LT(positionError(run.x), 3e-3);
  EXPECT_LT((run.x.p_w - every.x.p_w).norm(), 5e-4);
  EXPECT_LT(so3::log(every.x.R_w_b.transpose() * run.x.R_w_b).norm() * 180.0 / kPi, 5e-3);
}

}  // namespace
}  // namespace omnilivo
