// Alignment (validation/metrics/alignment.h) through the ATE it leaves
// (validation/metrics/evaluate.h): SE3 removes a rigid transform, Sim3 also a scale, 4-DoF only yaw
// + translation.

#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "tests/validation/test_support.h"
#include "validation/metrics/alignment.h"
#include "validation/metrics/evaluate.h"

namespace omnilivo {
namespace {

using test::genReal;
using test::genRotation;
using test::genTranslation;
using test::makeRandomTrajectory;
using test::transformTrajectory;

EvaluationOptions withAlignment(AlignmentMode mode) {
  EvaluationOptions o;
  o.alignment = mode;
  return o;
}

/// RMS distance of the positions from their centroid.
double rmsRadius(const Trajectory& t) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : t) {
    mean += p.T_w_b.translation();
  }
  mean /= static_cast<double>(t.size());
  double s = 0.0;
  for (const auto& p : t) {
    s += (p.T_w_b.translation() - mean).squaredNorm();
  }
  return std::sqrt(s / static_cast<double>(t.size()));
}

Eigen::Matrix3d rotZ(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}
Eigen::Matrix3d rotX(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
}

RC_GTEST_PROP(Alignment, RigidCopyHasZeroAteAfterSe3, ()) {
  const auto n = *rc::gen::inRange<size_t>(10, 200);
  const Trajectory gt = makeRandomTrajectory(*rc::gen::arbitrary<uint64_t>(), n);
  const Eigen::Matrix3d R = genRotation();
  const Eigen::Vector3d t = genTranslation(100.0);
  const Trajectory est = transformTrajectory(gt, R, t);

  auto r = evaluate(gt, est, withAlignment(AlignmentMode::kSe3));
  RC_ASSERT(r.ok());
  RC_ASSERT(r->pairs.size() == n);
  RC_ASSERT(r->ate.translation_m.max < 1e-9);
  RC_ASSERT(r->ate.rotation_deg.max < 1e-6);
  // The alignment found is the inverse of the transform applied.
  RC_ASSERT((r->S_gt_est.R - R.transpose()).norm() < 1e-9);
  RC_ASSERT(std::abs(r->S_gt_est.scale - 1.0) == 0.0);
  // Without alignment the same copy is off by the transform (unless it is ~identity).
  auto none = evaluate(gt, est, withAlignment(AlignmentMode::kNone));
  RC_ASSERT(none.ok());
  if (t.norm() > 1.0) {
    RC_ASSERT(none->ate.translation_m.rmse > 1e-3);
  }
}

RC_GTEST_PROP(Alignment, ScaleIsCaughtBySe3AndRemovedBySim3, ()) {
  const auto n = *rc::gen::inRange<size_t>(10, 200);
  const Trajectory gt = makeRandomTrajectory(*rc::gen::arbitrary<uint64_t>(), n);
  const double scale = *rc::gen::element(0.5, 0.8, 0.95, 1.05, 1.3, 2.0);
  const Trajectory est = transformTrajectory(gt, genRotation(), genTranslation(20.0), scale);

  auto se3 = evaluate(gt, est, withAlignment(AlignmentMode::kSe3));
  auto sim3 = evaluate(gt, est, withAlignment(AlignmentMode::kSim3));
  RC_ASSERT(se3.ok());
  RC_ASSERT(sim3.ok());
  // About the centroid |x - s R x| >= |1 - s| |x| per point, whatever R: no rigid fit does better.
  RC_ASSERT(se3->ate.translation_m.rmse >= 0.999 * std::abs(1.0 - scale) * rmsRadius(gt));
  RC_ASSERT(sim3->ate.translation_m.max < 1e-9 * std::max(1.0, scale));
  RC_ASSERT(std::abs(sim3->S_gt_est.scale * scale - 1.0) < 1e-9);
}

RC_GTEST_PROP(Alignment, FourDofRemovesYawAndTranslationButNotRoll, ()) {
  const auto n = *rc::gen::inRange<size_t>(10, 200);
  const Trajectory gt = makeRandomTrajectory(*rc::gen::arbitrary<uint64_t>(), n);
  const double yaw = genReal(-M_PI, M_PI);
  const Trajectory yawed = transformTrajectory(gt, rotZ(yaw), genTranslation(50.0));
  auto r = evaluate(gt, yawed, withAlignment(AlignmentMode::kFourDof));
  RC_ASSERT(r.ok());
  RC_ASSERT(r->ate.translation_m.max < 1e-9);
  RC_ASSERT(r->ate.rotation_deg.max < 1e-6);

  // A roll is not a yaw: the angle of rotZ(psi) rotX(roll) is >= roll for every psi, so every pose
  // keeps at least `roll` of rotation error; SE3 removes it.
  const double roll = genReal(0.01, 0.5);
  const Trajectory rolled = transformTrajectory(gt, rotZ(yaw) * rotX(roll), genTranslation(5.0));
  auto four = evaluate(gt, rolled, withAlignment(AlignmentMode::kFourDof));
  auto se3 = evaluate(gt, rolled, withAlignment(AlignmentMode::kSe3));
  RC_ASSERT(four.ok());
  RC_ASSERT(se3.ok());
  RC_ASSERT(four->ate.rotation_deg.min >= roll * 180.0 / M_PI - 1e-6);
  RC_ASSERT(four->ate.translation_m.rmse > 1e-4);
  RC_ASSERT(se3->ate.translation_m.max < 1e-9);
  RC_ASSERT(se3->ate.rotation_deg.max < 1e-6);
  // The 4-DoF rotation is a pure rotation about z.
  RC_ASSERT((four->S_gt_est.R.col(2) - Eigen::Vector3d::UnitZ()).norm() < 1e-12);
}

TEST(Alignment, DegeneratePointSetsAreErrors) {
  std::vector<Eigen::Vector3d> line, two;
  for (int i = 0; i < 10; ++i) {
    line.emplace_back(i, 2.0 * i, -i);
  }
  two = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0)};
  EXPECT_FALSE(alignUmeyama(line, line, false).ok());
  EXPECT_FALSE(alignUmeyama(line, line, true).ok());
  EXPECT_FALSE(alignUmeyama(two, two, false).ok());
  const std::vector<Eigen::Vector3d> one(1, Eigen::Vector3d::Zero());
  EXPECT_FALSE(alignFourDof(one, one).ok());
  // A vertical line gives no yaw.
  std::vector<Eigen::Vector3d> vertical;
  for (int i = 0; i < 5; ++i) {
    vertical.emplace_back(1.0, 2.0, i);
  }
  EXPECT_FALSE(alignFourDof(vertical, vertical).ok());
  // A horizontal line is enough for 4-DoF (and planar points for SE3).
  EXPECT_TRUE(alignFourDof(two, two).ok());
  std::vector<Eigen::Vector3d> plane = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  auto r = alignUmeyama(plane, plane, false);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_LT((r->R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  // Mismatched sizes.
  EXPECT_FALSE(alignUmeyama(plane, line, false).ok());
}

TEST(Alignment, ModeNames) {
  for (AlignmentMode m :
       {AlignmentMode::kNone, AlignmentMode::kSe3, AlignmentMode::kSim3, AlignmentMode::kFourDof}) {
    EXPECT_EQ(parseAlignmentMode(alignmentModeName(m)), m);
  }
  EXPECT_FALSE(parseAlignmentMode("SE3").has_value());
}

}  // namespace
}  // namespace omnilivo
