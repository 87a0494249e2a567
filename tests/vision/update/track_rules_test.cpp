// The reference and row rules of track selection that the paper's preset (estimator/config/
// paper.yaml) switches: Cross-View rows only on Eq. (4)'s M = 1 (MigrationConfig::cross_view_rows),
// Eq. (4b)'s reference kept instead of the closest view (ReferenceSelectionConfig::rule), and the
// per-frame cap of tracked points (capTracks).

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "estimator/vision/map/migration.h"
#include "estimator/vision/update/track_selection.h"

namespace omnilivo {
namespace {

const Eigen::Vector3d kPointW(0.0, 0.0, 4.0);

/// An observation by camera cam at time t_ns from camera centre centre_w, with a flat level-0
/// patch of intensity value and an image (the warp source; its content is not looked at here).
VisualObservation ruleObservation(int cam, int64_t t_ns, const Eigen::Vector3d& centre_w,
                                  float value) {
  VisualObservation o;
  o.cam_id = cam;
  o.t_ns = t_ns;
  Eigen::Isometry3d T_w_c = Eigen::Isometry3d::Identity();
  T_w_c.translation() = centre_w;
  o.T_c_w = T_w_c.inverse();
  o.patch.levels = {std::vector<float>(64, value)};
  o.image = std::make_shared<ImagePyramid>();
  return o;
}

/// A point first observed by camera 0 from the origin (its reference), last tracked by camera 0
/// in frame 7.
VisualPoint ruleCamera0Point() {
  VisualPoint p(kPointW, Eigen::Vector3d(0.0, 0.0, -1.0));
  p.addObservation(ruleObservation(0, 100, Eigen::Vector3d::Zero(), 100.0f), {});
  p.markTracked(7, 0);
  return p;
}

TrackChoice choose(VisualPoint& p, int cam, int64_t frame, const Eigen::Vector3d& centre,
                   const MigrationConfig& mig, const ReferenceSelectionConfig& sel) {
  return chooseReference(p, cam, {false, true}, frame, centre, mig, sel);
}

// On M = 1 both row rules give the Cross-View row; a frame later (no M: condition 5 fails, the
// point was last seen by camera 0 two frames back) only kUnobserved still gives one.
TEST(TrackRules, CrossViewRowsOnlyWhenMigrationFires) {
  MigrationConfig unobserved, on_migration;
  on_migration.cross_view_rows = MigrationConfig::CrossViewRows::kOnMigration;
  const Eigen::Vector3d centre(0.5, 0.0, 0.0);
  for (const MigrationConfig* mig : {&unobserved, &on_migration}) {
    VisualPoint p = ruleCamera0Point();
    TrackChoice ch = choose(p, 1, 8, centre, *mig, {});
    EXPECT_TRUE(ch.decision.migrated);
    EXPECT_TRUE(ch.use);
    EXPECT_EQ(ch.kind, ResidualKind::kCrossView);
    ch = choose(p, 1, 9, centre, *mig, {});
    EXPECT_FALSE(ch.decision.migrated);
    EXPECT_EQ(ch.decision.reason, MigrationReason::kNotTemporallyMigrated);
    EXPECT_EQ(ch.use, mig == &unobserved);
    if (ch.use) EXPECT_EQ(ch.kind, ResidualKind::kCrossView);
  }
  // Once camera 1 observed the point its own observation is the reference under both rules.
  VisualPoint p = ruleCamera0Point();
  p.addObservation(ruleObservation(1, 200, centre, 100.0f), {});
  const TrackChoice ch = choose(p, 1, 12, centre, on_migration, {});
  EXPECT_TRUE(ch.use);
  EXPECT_EQ(ch.kind, ResidualKind::kIntraCamera);
}

// Camera 1 has two observations: an older one seen from near the current view and the most
// recent one from far off it. On M = 1 Eq. (4b) (prefer the current camera, most recent) picks
// the recent one; kClosestView then overrides it with the near one, kEq4b keeps Eq. (4b)'s.
TEST(TrackRules, Eq4bReferenceIsNotOverriddenByTheClosestView) {
  const Eigen::Vector3d centre(1.0, 0.0, 0.0);
  const Eigen::Vector3d near_centre(1.1, 0.0, 0.0);
  const Eigen::Vector3d far_centre(-3.0, 0.0, 0.0);
  ReferenceSelectionConfig closest, eq4b;
  eq4b.rule = ReferenceSelectionConfig::Rule::kEq4b;
  for (const ReferenceSelectionConfig* sel : {&closest, &eq4b}) {
    VisualPoint p = ruleCamera0Point();
    const int near = p.addObservation(ruleObservation(1, 200, near_centre, 100.0f), {});
    const int recent = p.addObservation(ruleObservation(1, 300, far_centre, 100.0f), {});
    ASSERT_TRUE(p.setReference(0));
    const TrackChoice ch = choose(p, 1, 8, centre, {}, *sel);
    ASSERT_TRUE(ch.decision.migrated);
    EXPECT_EQ(ch.reselected.index, recent);
    EXPECT_EQ(ch.reselected.rule, ReferenceChoice::Rule::kCurrentCamera);
    EXPECT_TRUE(ch.use);
    EXPECT_EQ(ch.kind, ResidualKind::kIntraCamera);
    EXPECT_EQ(ch.ref_index, sel == &eq4b ? recent : near);
  }
}

// Without a migration: kClosestView moves the reference to the current camera's closest view in
// every frame; kEq4b keeps a reference of the current camera, and moves one of another camera to
// selectReference's choice among the current camera's observations (here by Eq. 4b's error).
TEST(TrackRules, Eq4bKeepsTheReferenceOfTheCurrentCamera) {
  const Eigen::Vector3d centre(1.0, 0.0, 0.0);
  ReferenceSelectionConfig closest, eq4b;
  eq4b.rule = ReferenceSelectionConfig::Rule::kEq4b;
  eq4b.current_camera_rule = ReferenceSelectionConfig::CurrentCameraRule::kMinPhotometricError;
  VisualPoint p(kPointW, Eigen::Vector3d(0.0, 0.0, -1.0));
  p.addObservation(ruleObservation(1, 100, Eigen::Vector3d(-3.0, 0.0, 0.0), 100.0f), {});
  const int near = p.addObservation(ruleObservation(1, 200, centre, 100.0f), {});
  ASSERT_TRUE(p.setReference(0));
  const std::vector<bool> both = {true, true};  // no M: cam_ref = cam_cur (condition 3)
  TrackChoice ch = chooseReference(p, 1, both, 5, centre, {}, eq4b);
  EXPECT_EQ(ch.ref_index, 0);
  EXPECT_EQ(ch.kind, ResidualKind::kIntraCamera);
  ch = chooseReference(p, 1, both, 5, centre, {}, closest);
  EXPECT_EQ(ch.ref_index, near);

  // Camera 0's reference; camera 1 observed the point twice, once with an outlying patch.
  VisualPoint q(kPointW, Eigen::Vector3d(0.0, 0.0, -1.0));
  q.addObservation(ruleObservation(0, 100, Eigen::Vector3d::Zero(), 100.0f), {});
  const int agreeing = q.addObservation(ruleObservation(1, 200, centre, 101.0f), {});
  q.addObservation(ruleObservation(1, 300, centre, 160.0f), {});
  ASSERT_TRUE(q.setReference(0));
  ch = chooseReference(q, 1, both, 5, centre, {}, eq4b);
  EXPECT_FALSE(ch.decision.migrated);
  EXPECT_EQ(ch.ref_index, agreeing);
  EXPECT_EQ(q.referenceCamera(), 1);
}

TEST(TrackRules, CapKeepsEveryTrackUpToTheCapAndSpreadsTheRest) {
  EXPECT_EQ(capTracks(5, 0).size(), 5u);
  EXPECT_EQ(capTracks(5, 150).size(), 5u);
  const std::vector<size_t> kept = capTracks(450, 150);  // three cameras of 150 picks each
  ASSERT_EQ(kept.size(), 150u);
  EXPECT_EQ(std::count_if(kept.begin(), kept.end(), [](size_t k) { return k < 150; }), 50);
  EXPECT_EQ(std::count_if(kept.begin(), kept.end(), [](size_t k) { return k >= 300; }), 50);
}

// The cap keeps min(n, cap) distinct tracks in order, no two kept ones more than ceil(n / cap)
// apart, none skipped when n <= cap.
RC_GTEST_PROP(TrackRulesProperty, CapKeepsAnEvenSubset, ()) {
  const size_t n = *rc::gen::inRange<size_t>(0, 3000);
  const int cap = *rc::gen::inRange(0, 400);
  const std::vector<size_t> kept = capTracks(n, cap);
  const size_t want = cap == 0 ? n : std::min(n, static_cast<size_t>(cap));
  RC_ASSERT(kept.size() == want);
  const size_t stride = want == 0 ? 1 : (n + want - 1) / want;
  size_t prev = 0;
  for (size_t i = 0; i < kept.size(); ++i) {
    RC_ASSERT(kept[i] < n);
    if (i > 0) RC_ASSERT(kept[i] > prev);
    RC_ASSERT(kept[i] - (i > 0 ? prev : 0) <= stride);
    prev = kept[i];
  }
}

}  // namespace
}  // namespace omnilivo
