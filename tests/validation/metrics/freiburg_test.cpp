// The real TUM RGB-D fr1/xyz pair shipped with evo's test data (../shared/testdata): RGBD-SLAM's
// estimate against motion-capture ground truth, associated with evo's default 10 ms tolerance.
//
// Expected figures: evo itself cannot be installed here, so they come from a numpy transcription
// of evo's own algorithms (evo/core/sync.py matching_time_indices, evo/core/geometry.py
// umeyama_alignment, metrics.APE translation_part / rotation_angle_deg) run on the same files:
// 785 pairs; APE translation RMSE 0.013470 m (SE3), 0.013389 m (Sim3, scale 1.008001).

#include <gtest/gtest.h>

#include "estimator/io/tum.h"
#include "tests/validation/test_support.h"
#include "validation/metrics/evaluate.h"

namespace omnilivo {
namespace {

constexpr const char* kGroundTruth = "freiburg1_xyz-groundtruth.txt";
constexpr const char* kEstimate = "freiburg1_xyz-rgbdslam.txt";

class Freiburg1Xyz : public testing::Test {
 protected:
  void SetUp() override {
    for (const char* name : {kGroundTruth, kEstimate}) {
      if (!test_shared::present(name)) GTEST_SKIP() << test_shared::skipMessage(name);
    }
    auto gt = readTum(test::sharedFile(kGroundTruth));
    auto est = readTum(test::sharedFile(kEstimate));
    ASSERT_TRUE(gt.ok()) << gt.error();
    ASSERT_TRUE(est.ok()) << est.error();
    gt_ = std::move(*gt);
    est_ = std::move(*est);
  }

  Result<EvaluationResult> run(AlignmentMode mode) {
    EvaluationOptions o;
    o.alignment = mode;
    return evaluate(gt_, est_, o);
  }

  Trajectory gt_, est_;
};

TEST_F(Freiburg1Xyz, AssociationMatchesEvo) {
  const auto pairs = associate(gt_, est_);
  EXPECT_EQ(pairs.size(), 785u);
  for (const MatchedPair& p : pairs) {
    EXPECT_LE(std::llabs(p.dt_ns), 10'000'000);
  }
}

TEST_F(Freiburg1Xyz, AteSe3MatchesEvo) {
  auto r = run(AlignmentMode::kSe3);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->pairs.size(), 785u);
  EXPECT_NEAR(r->ate.translation_m.rmse, 0.013470088849733696, 1e-9);
  EXPECT_NEAR(r->ate.translation_m.mean, 0.012024498709110251, 1e-9);
  EXPECT_NEAR(r->ate.translation_m.median, 0.011183186775060978, 1e-9);
  EXPECT_NEAR(r->ate.translation_m.max, 0.03475954589500911, 1e-9);
  EXPECT_NEAR(r->ate.rotation_deg.rmse, 2.0576996020154485, 1e-7);
  EXPECT_EQ(r->S_gt_est.scale, 1.0);
  // RPE over 1 m of ground-truth path (7 consecutive segments on 8.0 m), cross-checked with the
  // same numpy transcription.
  ASSERT_EQ(r->rpe.size(), 1u);
  EXPECT_EQ(r->rpe[0].segments.size(), 7u);
  EXPECT_NEAR(r->rpe[0].translation_m.rmse, 0.02501557729143477, 1e-9);
  EXPECT_NEAR(r->rpe[0].rotation_deg.rmse, 1.4501948067965682, 1e-7);
}

TEST_F(Freiburg1Xyz, AteSim3MatchesEvo) {
  auto r = run(AlignmentMode::kSim3);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_NEAR(r->ate.translation_m.rmse, 0.013389384904168217, 1e-9);
  EXPECT_NEAR(r->S_gt_est.scale, 1.0080013899313383, 1e-9);
}

TEST_F(Freiburg1Xyz, UnalignedAndFourDof) {
  auto none = run(AlignmentMode::kNone);
  ASSERT_TRUE(none.ok()) << none.error();
  EXPECT_NEAR(none->ate.translation_m.rmse, 0.020079418378506592, 1e-9);
  auto four = run(AlignmentMode::kFourDof);
  ASSERT_TRUE(four.ok()) << four.error();
  // 4-DoF has fewer degrees of freedom than SE3 and more than none.
  EXPECT_GE(four->ate.translation_m.rmse, 0.013470088849733696 - 1e-12);
  EXPECT_LE(four->ate.translation_m.rmse, none->ate.translation_m.rmse + 1e-12);
}

}  // namespace
}  // namespace omnilivo
