// Time association (validation/metrics/association.h): tolerance, offset, one-to-one, nearest
// match.

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <set>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "tests/validation/test_support.h"
#include "validation/metrics/association.h"

namespace omnilivo {
namespace {

Trajectory fromStamps(const std::vector<int64_t>& stamps_ns) {
  Trajectory t;
  for (int64_t s : stamps_ns) {
    StampedPose p;
    p.t_ns = s;
    t.push_back(p);
  }
  return t;
}

/// Increasing stamps with random gaps in [min_gap, max_gap] ns.
std::vector<int64_t> genStamps(size_t max_n, int64_t min_gap, int64_t max_gap) {
  const auto n = *rc::gen::inRange<size_t>(0, max_n + 1);
  std::vector<int64_t> stamps;
  int64_t t = *rc::gen::inRange<int64_t>(0, 50'000'000);
  for (size_t i = 0; i < n; ++i) {
    stamps.push_back(t);
    t += *rc::gen::inRange<int64_t>(min_gap, max_gap + 1);
  }
  return stamps;
}

size_t nearestIndex(const Trajectory& gt, int64_t t) {
  size_t best = 0;
  for (size_t g = 1; g < gt.size(); ++g) {
    if (std::llabs(gt[g].t_ns - t) < std::llabs(gt[best].t_ns - t)) {
      best = g;
    }
  }
  return best;
}

TEST(Associate, UnequalRatesWithTolerance) {
  // Ground truth at 100 Hz for 1 s; estimate at ~30 Hz, 3 ms late, plus one pose far outside.
  std::vector<int64_t> gt_stamps, est_stamps;
  for (int i = 0; i <= 100; ++i) {
    gt_stamps.push_back(i * 10'000'000);
  }
  for (int i = 0; i < 30; ++i) {
    est_stamps.push_back(i * 33'333'333 + 3'000'000);
  }
  est_stamps.push_back(5'000'000'000);
  const Trajectory gt = fromStamps(gt_stamps), est = fromStamps(est_stamps);

  const auto pairs = associate(gt, est);  // 10 ms default
  ASSERT_EQ(pairs.size(), 30u);
  for (const MatchedPair& p : pairs) {
    EXPECT_LE(std::llabs(p.dt_ns), 5'000'000) << "nearest of a 10 ms grid is within 5 ms";
    EXPECT_EQ(p.dt_ns, est[p.est_index].t_ns - gt[p.gt_index].t_ns);
  }
  EXPECT_EQ(pairs[1].gt_index, 4u);  // 36.3 ms -> 40 ms

  AssociationOptions tight;
  tight.max_dt_ns = 2'000'000;
  for (const MatchedPair& p : associate(gt, est, tight)) {
    EXPECT_LE(std::llabs(p.dt_ns), 2'000'000);
  }
  EXPECT_LT(associate(gt, est, tight).size(), 30u);
}

TEST(Associate, OffsetShiftsTheEstimate) {
  std::vector<int64_t> gt_stamps, est_stamps;
  for (int i = 0; i < 20; ++i) {
    gt_stamps.push_back(i * 50'000'000);
    est_stamps.push_back(i * 50'000'000 + 500'000'000);  // estimate clock 0.5 s ahead
  }
  const Trajectory gt = fromStamps(gt_stamps), est = fromStamps(est_stamps);
  EXPECT_EQ(associate(gt, est).size(), 10u);  // only the overlapping half, wrongly paired
  AssociationOptions opt;
  opt.offset_ns = -500'000'000;
  const auto pairs = associate(gt, est, opt);
  ASSERT_EQ(pairs.size(), 20u);
  for (const MatchedPair& p : pairs) {
    EXPECT_EQ(p.gt_index, p.est_index);
    EXPECT_EQ(p.dt_ns, 0);
  }
}

TEST(Associate, TwoEstimatesForOneGroundTruthKeepTheCloser) {
  const Trajectory gt = fromStamps({0, 100'000'000});
  const Trajectory est = fromStamps({-4'000'000, 2'000'000, 3'000'000});
  const auto pairs = associate(gt, est);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].est_index, 1u);
  EXPECT_EQ(pairs[0].gt_index, 0u);
  // Equal distance: the earlier ground-truth pose (evo's argmin), and the earlier estimate.
  const auto tie = associate(fromStamps({0, 10}), fromStamps({5}));
  ASSERT_EQ(tie.size(), 1u);
  EXPECT_EQ(tie[0].gt_index, 0u);
  const auto tie2 = associate(fromStamps({0}), fromStamps({-3, 3}));
  ASSERT_EQ(tie2.size(), 1u);
  EXPECT_EQ(tie2[0].est_index, 0u);
}

TEST(Associate, EmptyInputsGiveNoPairs) {
  EXPECT_TRUE(associate({}, fromStamps({1})).empty());
  EXPECT_TRUE(associate(fromStamps({1}), {}).empty());
}

RC_GTEST_PROP(Associate, PairsAreWithinToleranceOneToOneAndNearest, ()) {
  const Trajectory gt = fromStamps(genStamps(60, 1'000'000, 30'000'000));
  const Trajectory est = fromStamps(genStamps(60, 1'000'000, 40'000'000));
  AssociationOptions opt;
  opt.max_dt_ns = *rc::gen::inRange<int64_t>(0, 30'000'001);
  opt.offset_ns = *rc::gen::inRange<int64_t>(-20'000'000, 20'000'001);
  const auto pairs = associate(gt, est, opt);

  std::set<size_t> gt_used, est_used;
  for (size_t k = 0; k < pairs.size(); ++k) {
    const MatchedPair& p = pairs[k];
    RC_ASSERT(p.gt_index < gt.size());
    RC_ASSERT(p.est_index < est.size());
    const int64_t dt = est[p.est_index].t_ns + opt.offset_ns - gt[p.gt_index].t_ns;
    RC_ASSERT(p.dt_ns == dt);
    RC_ASSERT(std::llabs(dt) <= opt.max_dt_ns);
    RC_ASSERT(gt_used.insert(p.gt_index).second);
    RC_ASSERT(est_used.insert(p.est_index).second);
    // Each estimate is paired with its nearest ground truth (or one equally near).
    const size_t nearest = nearestIndex(gt, est[p.est_index].t_ns + opt.offset_ns);
    RC_ASSERT(std::llabs(dt) ==
              std::llabs(gt[nearest].t_ns - est[p.est_index].t_ns - opt.offset_ns));
    if (k > 0) {
      RC_ASSERT(p.est_index > pairs[k - 1].est_index);
      RC_ASSERT(p.gt_index > pairs[k - 1].gt_index);
    }
  }
  // Nothing matchable is dropped: an unmatched estimate has its nearest ground truth beyond the
  // tolerance or taken by an estimate at least as close.
  for (size_t e = 0; e < est.size() && !gt.empty(); ++e) {
    if (est_used.count(e)) {
      continue;
    }
    const int64_t t = est[e].t_ns + opt.offset_ns;
    const size_t g = nearestIndex(gt, t);
    const int64_t d = std::llabs(gt[g].t_ns - t);
    if (d > opt.max_dt_ns) {
      continue;
    }
    const auto owner = std::find_if(pairs.begin(), pairs.end(),
                                    [&](const MatchedPair& p) { return p.gt_index == g; });
    RC_ASSERT(owner != pairs.end());
    RC_ASSERT(std::llabs(owner->dt_ns) <= d);
  }
}

}  // namespace
}  // namespace omnilivo
