// ATE, RPE and their statistics on perturbations with hand-computed values.

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/validation/test_support.h"
#include "validation/metrics/evaluate.h"
#include "validation/metrics/metrics_json.h"
#include "validation/metrics/statistics.h"

namespace omnilivo {
namespace {

using test::genReal;
using test::makeRandomTrajectory;

EvaluationOptions options(AlignmentMode mode, std::vector<RpeOptions> rpe = {}) {
  EvaluationOptions o;
  o.alignment = mode;
  o.rpe = std::move(rpe);
  return o;
}

/// Straight line along x, one pose every `step_m` (and 10 ms), identity orientation.
Trajectory straightLine(size_t n, double step_m) {
  Trajectory t;
  for (size_t i = 0; i < n; ++i) {
    StampedPose p;
    p.t_ns = static_cast<int64_t>(i) * 10'000'000;
    p.T_w_b.translation() = Eigen::Vector3d(step_m * static_cast<double>(i), 0, 0);
    t.push_back(p);
  }
  return t;
}

TEST(ErrorStats, MatchesNumpyDefinitions) {
  const ErrorStats s = computeErrorStats({3.0, 1.0, 4.0, 1.0, 5.0, 9.0});
  EXPECT_EQ(s.count, 6u);
  EXPECT_DOUBLE_EQ(s.mean, 23.0 / 6.0);
  EXPECT_DOUBLE_EQ(s.median, 3.5);  // mean of the two middle values
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 9.0);
  EXPECT_DOUBLE_EQ(s.sse, 133.0);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(133.0 / 6.0));
  const double mean = 23.0 / 6.0;
  EXPECT_NEAR(s.std, std::sqrt(133.0 / 6.0 - mean * mean), 1e-12);  // ddof = 0
  EXPECT_DOUBLE_EQ(computeErrorStats({2.0, 7.0, 1.0}).median, 2.0);
  const ErrorStats empty = computeErrorStats({});
  EXPECT_EQ(empty.count, 0u);
  EXPECT_TRUE(std::isnan(empty.rmse));
}

TEST(Ate, ConstantOffsetWithoutAlignmentIsItsLength) {
  const Trajectory gt = makeRandomTrajectory(42, 100);
  Trajectory est = gt;
  for (StampedPose& p : est) {
    p.T_w_b.translation() += Eigen::Vector3d(3.0, 4.0, 0.0);
  }
  auto r = evaluate(gt, est, options(AlignmentMode::kNone));
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->pairs.size(), 100u);
  EXPECT_NEAR(r->ate.translation_m.rmse, 5.0, 1e-12);
  EXPECT_NEAR(r->ate.translation_m.mean, 5.0, 1e-12);
  EXPECT_NEAR(r->ate.translation_m.median, 5.0, 1e-12);
  EXPECT_NEAR(r->ate.translation_m.min, 5.0, 1e-12);
  EXPECT_NEAR(r->ate.translation_m.max, 5.0, 1e-12);
  EXPECT_NEAR(r->ate.translation_m.std, 0.0, 1e-9);
  EXPECT_NEAR(r->ate.rotation_deg.max, 0.0, 1e-9);
  // SE3 alignment removes the offset entirely.
  auto aligned = evaluate(gt, est, options(AlignmentMode::kSe3));
  ASSERT_TRUE(aligned.ok()) << aligned.error();
  EXPECT_LT(aligned->ate.translation_m.max, 1e-9);
}

TEST(Ate, AlternatingOffsets) {
  // +d, -d, +d, ... along z: every error is d; rmse = mean = d, std = 0.
  const double d = 0.07;
  const Trajectory gt = makeRandomTrajectory(5, 101);
  Trajectory est = gt;
  for (size_t i = 0; i < est.size(); ++i) {
    est[i].T_w_b.translation().z() += (i % 2 == 0 ? d : -d);
  }
  auto r = evaluate(gt, est, options(AlignmentMode::kNone));
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_NEAR(r->ate.translation_m.rmse, d, 1e-12);
  EXPECT_NEAR(r->ate.translation_m.mean, d, 1e-12);
  EXPECT_NEAR(r->ate.translation_m.std, 0.0, 1e-9);
  // Half the poses +2d off, the other half exact: rmse = 2d / sqrt(2), mean = d, median = d
  // (even count), std = d.
  Trajectory half = gt;
  half.pop_back();
  Trajectory est2 = half;
  for (size_t i = 0; i < est2.size(); i += 2) {
    est2[i].T_w_b.translation().x() += 2 * d;
  }
  auto r2 = evaluate(half, est2, options(AlignmentMode::kNone));
  ASSERT_TRUE(r2.ok()) << r2.error();
  EXPECT_NEAR(r2->ate.translation_m.rmse, 2 * d / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(r2->ate.translation_m.mean, d, 1e-12);
  EXPECT_NEAR(r2->ate.translation_m.median, d, 1e-12);
  EXPECT_NEAR(r2->ate.translation_m.std, d, 1e-12);
}

TEST(Ate, RotationErrorInDegrees) {
  const Trajectory gt = makeRandomTrajectory(9, 50);
  Trajectory est = gt;
  const Eigen::Matrix3d R_b_b2 =
      Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d(1, 2, 3).normalized())
          .toRotationMatrix();
  for (StampedPose& p : est) {
    p.T_w_b.linear() = p.T_w_b.linear() * R_b_b2;  // body-frame tilt
  }
  auto r = evaluate(gt, est, options(AlignmentMode::kNone));
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_NEAR(r->ate.rotation_deg.min, 10.0, 1e-9);
  EXPECT_NEAR(r->ate.rotation_deg.max, 10.0, 1e-9);
  EXPECT_NEAR(r->ate.translation_m.max, 0.0, 1e-12);
  EXPECT_NEAR(
      rotationAngleDeg(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix()), 180.0,
      1e-9);
  EXPECT_NEAR(
      rotationAngleDeg(Eigen::AngleAxisd(1e-9, Eigen::Vector3d::UnitY()).toRotationMatrix()),
      1e-9 * 180.0 / M_PI, 1e-15);
}

TEST(Rpe, ScaleDriftPerMetre) {
  // 0.125 m steps: 8 steps are exactly 1 m of ground-truth path. The estimate travels 2% too far.
  const double drift = 0.02;
  const Trajectory gt = straightLine(81, 0.125);  // 10 m
  Trajectory est = gt;
  for (StampedPose& p : est) {
    p.T_w_b.translation() *= 1.0 + drift;
  }

  RpeOptions one_m, two_m, frames, all;
  two_m.delta = 2.0;
  frames.delta = 8;
  frames.unit = RpeUnit::kFrames;
  all.all_pairs = true;
  auto r = evaluate(gt, est, options(AlignmentMode::kNone, {one_m, two_m, frames, all}));
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(r->rpe.size(), 4u);
  EXPECT_EQ(r->rpe[0].segments.size(), 10u);
  EXPECT_NEAR(r->rpe[0].translation_m.rmse, drift * 1.0, 1e-12);
  EXPECT_NEAR(r->rpe[0].translation_m.std, 0.0, 1e-9);
  EXPECT_NEAR(r->rpe[0].rotation_deg.max, 0.0, 1e-12);
  EXPECT_EQ(r->rpe[1].segments.size(), 5u);
  EXPECT_NEAR(r->rpe[1].translation_m.mean, drift * 2.0, 1e-12);
  EXPECT_EQ(r->rpe[2].segments.size(), 10u);
  EXPECT_NEAR(r->rpe[2].translation_m.max, drift * 1.0, 1e-12);
  EXPECT_EQ(r->rpe[3].segments.size(), 73u);  // every start with 1 m of path after it
  EXPECT_NEAR(r->rpe[3].translation_m.min, drift * 1.0, 1e-12);
  EXPECT_NEAR(r->rpe[3].translation_m.max, drift * 1.0, 1e-12);
}

TEST(Rpe, ScaleDriftIsRemovedBySim3) {
  // An L-shaped path (a line would not determine the alignment): 5 m along x, then 5 m along y.
  Trajectory gt = straightLine(81, 0.125);
  for (size_t i = 41; i < gt.size(); ++i) {
    gt[i].T_w_b.translation() = Eigen::Vector3d(5.0, 0.125 * static_cast<double>(i - 40), 0.0);
  }
  Trajectory est = gt;
  for (StampedPose& p : est) {
    p.T_w_b.translation() *= 1.02;
  }
  auto se3 = evaluate(gt, est, options(AlignmentMode::kSe3, {RpeOptions{}}));
  auto sim3 = evaluate(gt, est, options(AlignmentMode::kSim3, {RpeOptions{}}));
  ASSERT_TRUE(se3.ok()) << se3.error();
  ASSERT_TRUE(sim3.ok()) << sim3.error();
  EXPECT_EQ(se3->rpe[0].segments.size(), 10u);
  EXPECT_NEAR(se3->rpe[0].translation_m.rmse, 0.02, 1e-12);  // SE3 keeps the scale error
  EXPECT_LT(sim3->rpe[0].translation_m.max, 1e-12);
  EXPECT_NEAR(sim3->S_gt_est.scale, 1.0 / 1.02, 1e-12);
}

TEST(Rpe, HeadingDriftPerMetre) {
  // The estimate turns `rate` degrees per metre while the ground truth goes straight; over each
  // 1 m segment the relative rotation error is exactly `rate`, whatever the alignment.
  const double rate_deg = 1.5;
  const Trajectory gt = straightLine(81, 0.125);
  Trajectory est = gt;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (size_t i = 0; i < est.size(); ++i) {
    est[i].T_w_b = T;
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    step.translation() = Eigen::Vector3d(0.125, 0, 0);
    step.linear() = Eigen::AngleAxisd(rate_deg * 0.125 * M_PI / 180.0, Eigen::Vector3d::UnitZ())
                        .toRotationMatrix();
    T = T * step;
  }
  for (AlignmentMode mode : {AlignmentMode::kNone, AlignmentMode::kFourDof}) {
    auto r = evaluate(gt, est, options(mode, {RpeOptions{}}));
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_EQ(r->rpe[0].segments.size(), 10u);
    EXPECT_NEAR(r->rpe[0].rotation_deg.min, rate_deg, 1e-9) << alignmentModeName(mode);
    EXPECT_NEAR(r->rpe[0].rotation_deg.max, rate_deg, 1e-9) << alignmentModeName(mode);
    EXPECT_GT(r->rpe[0].translation_m.min, 0.0);
  }
}

TEST(Rpe, ShortTrajectoryHasNoSegmentsAndBadDeltaIsAnError) {
  const Trajectory gt = straightLine(5, 0.1);  // 0.4 m
  auto r = evaluate(gt, gt, options(AlignmentMode::kNone, {RpeOptions{}}));
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->rpe[0].segments.size(), 0u);
  EXPECT_TRUE(std::isnan(r->rpe[0].translation_m.rmse));
  RpeOptions bad;
  bad.delta = 0.0;
  EXPECT_FALSE(evaluate(gt, gt, options(AlignmentMode::kNone, {bad})).ok());
  bad.delta = 1.5;
  bad.unit = RpeUnit::kFrames;
  EXPECT_FALSE(evaluate(gt, gt, options(AlignmentMode::kNone, {bad})).ok());
}

RC_GTEST_PROP(Rpe, RigidCopyHasZeroRpeWithoutAlignment, ()) {
  // RPE compares motions, so a copy in another world frame has no relative error at all.
  const Trajectory gt = makeRandomTrajectory(*rc::gen::arbitrary<uint64_t>(), 120);
  const Trajectory est =
      test::transformTrajectory(gt, test::genRotation(), test::genTranslation(30));
  RpeOptions opt;
  opt.delta = genReal(0.2, 3.0);
  opt.all_pairs = *rc::gen::arbitrary<bool>();
  auto r = evaluate(gt, est, options(AlignmentMode::kNone, {opt}));
  RC_ASSERT(r.ok());
  for (const auto& [i, j] : r->rpe[0].segments) {
    RC_ASSERT(i < j);
  }
  if (!r->rpe[0].segments.empty()) {
    RC_ASSERT(r->rpe[0].translation_m.max < 1e-9);
    RC_ASSERT(r->rpe[0].rotation_deg.max < 1e-6);
  }
}

TEST(Evaluate, ErrorsAreClear) {
  const Trajectory gt = straightLine(20, 0.1);
  Trajectory late = gt;
  for (StampedPose& p : late) {
    p.t_ns += 60'000'000'000;
  }
  auto r = evaluate(gt, late);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("no matching timestamps"), std::string::npos) << r.error();
  EXPECT_NE(r.error().find("60.000"), std::string::npos) << r.error();
  EXPECT_FALSE(evaluate({}, gt).ok());
  EXPECT_FALSE(evaluate(gt, {}).ok());
  // A straight line cannot fix a rotation about itself: SE3 alignment reports it.
  auto line = evaluate(gt, gt, options(AlignmentMode::kSe3));
  ASSERT_FALSE(line.ok());
  EXPECT_NE(line.error().find("degenerate"), std::string::npos) << line.error();
}

TEST(Evaluate, JsonHasTheFigures) {
  const Trajectory gt = makeRandomTrajectory(3, 150);
  Trajectory est = gt;
  for (StampedPose& p : est) {
    p.T_w_b.translation() += Eigen::Vector3d(0.0, 0.3, 0.4);
  }
  RpeOptions short_rpe;
  short_rpe.delta = 1e6;  // no segment: statistics are null
  auto r = evaluate(gt, est, options(AlignmentMode::kNone, {RpeOptions{}, short_rpe}));
  ASSERT_TRUE(r.ok()) << r.error();
  const nlohmann::json j = *r;
  EXPECT_EQ(j["association"]["matched_pairs"], 150);
  EXPECT_EQ(j["alignment"]["mode"], "none");
  EXPECT_NEAR(j["ate"]["translation_m"]["rmse"].get<double>(), 0.5, 1e-12);
  EXPECT_EQ(j["rpe"].size(), 2u);
  EXPECT_EQ(j["rpe"][0]["unit"], "m");
  EXPECT_TRUE(j["rpe"][1]["translation_m"]["rmse"].is_null());
  EXPECT_EQ(j["rpe"][1]["segments"], 0);
  // Round trip through text stays valid JSON.
  EXPECT_NO_THROW(nlohmann::json::parse(j.dump()));
}

}  // namespace
}  // namespace omnilivo
