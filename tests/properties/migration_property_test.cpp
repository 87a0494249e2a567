// Cross-View temporal migration (Eq. 4) and the reference it leaves (Eq. 4b) in the full estimator
// over drawn turning scenarios, checked against the simulator's truth (drawn_view.h) through the
// estimator's record of every reference choice and of the points it saw (VisionFrameStats::tracks,
// ::seen; DrawnRunOptions::record_tracks):
//   * exactly when: M(p, i -> j) fires when and only when p's true visibility moved from its
//     reference camera i to j within migration_max_frame_gap frames: at the frame, p lies truly in
//     camera j's valid region Omega_j (in front, inside the image inset by the tracking border)
//     and in no other camera's, and the scene does not hide it in j; and in one of the gap frames
//     before (not before p was made) it lay in Omega_i, not hidden. Visibility in the other
//     cameras is Omega alone, as Eq. (4) defines exclusive_visible; "not hidden" is the ray-cast
//     occlusion test. p is the first surface along the ray through the pixel of its first
//     observation from the true camera pose: what its reference patch shows; a point whose patch
//     shows a surface far from its estimated position (a depth edge) is counted and left out.
//     Every disagreement is classified (near an Omega edge, occlusion, not among the points the
//     estimator saw in camera i in the gap frames, unexplained) and bounded;
//     OMNILIVO_MIGRATION_VERBOSE=1 prints each one with every camera's view by both sides.
//   * the reference: on M = 1 Eq. (4b)'s choice, recomputed from the recorded patches
//     (drawn_reference.h), preferring the current camera's observations, the most recent of them
//     (vision.reference_current_camera: most_recent) or the one of least Eq. (4b) error
//     (min_error); then with vision.reference_rule closest_view the current camera's observation
//     seen along the ray closest to the current one replaces it when there is one; with eq4b
//     Eq. (4b)'s choice is kept.
//   * the switch: on a turning rig whose views abut, with vision.cross_view on there are
//     migrations and Cross-View rows, with it off none (and every choice says Eq. 4 is off).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck.h>

#include "estimator/io/estimator_config_yaml.h"
#include "tests/drawn/drawn_check.h"
#include "tests/drawn/drawn_gen.h"
#include "tests/drawn/drawn_reference.h"
#include "tests/drawn/drawn_view.h"

namespace omnilivo::drawn::migration {  // a unity build shares one TU with the other properties
namespace {

// A surface within kOcclusionTolM of the point does not hide it (the mesh's tessellation and the
// float ray caster put the point's own surface a few millimetres off).
constexpr double kOcclusionTolM = 0.05;
// A point whose first patch shows a surface this far from its estimated position (aligned at the
// first pose, which leaves the drift of a few centimetres) sits on a depth edge: its patch is of
// a nearer or farther surface than the LiDAR point it was made from, and its true visibility is
// not defined. Such points are counted and left out.
constexpr double kSurfaceTolM = 0.3;
// The estimator decides at its LiDAR-updated prior with its own point position, the truth at the
// true pose: a point within kBorderPx of an Omega edge may fall on either side (a pose error of
// 0.5 deg moves a point 2 px at a focal length of 240 px).
constexpr double kBorderPx = 3.0;
// A migration (by the estimator or by the truth) the other side does not make, at most this
// fraction of all of them (plus kDisagreementSlack). Allowed: points within kBorderPx of an Omega
// edge; points the scene hides by the truth and the estimator's depth grid does not (its
// tolerance is occlusion_tol_abs_m + occlusion_tol_rel z, far coarser), or the reverse; points in
// camera i's Omega by the truth in the gap frames that the estimator did not see there, so that
// its history (condition 5) misses them: their voxel not hit by that frame's scan, or behind a
// scan return in the depth grid.
constexpr double kMaxDisagreement = 0.30;
// ... of which without any of those reasons, at most this fraction (plus kDisagreementSlack).
constexpr double kMaxUnexplained = 0.05;
// Disagreements allowed besides the fractions (a case with a handful of migrations).
constexpr int kDisagreementSlack = 3;

/// The drawn turning rigs: at least two cameras, turns of at least 45 deg/s.
DrawnParams turningParams() {
  DrawnParams p;
  p.bases = kTrackingBases;
  p.min_cameras = 2;
  p.max_cameras = 4;
  p.min_turn_rate_dps = 45;
  p.images = {ImageSize::k320x240};
  p.max_duration_ds = 30;
  p.exposures = {ExposureKind::kConstant};
  p.lighting = false;
  return p;
}

/// Turning rigs whose views abut or overlap all around (a ring of four cameras of at least 90 deg):
/// a turn carries points from one view into the next within the frame gap. Across a wider gap
/// between two views a point migrates only if the turn crosses it within the frame gap.
DrawnParams abuttingParams() {
  DrawnParams p;
  p.bases = kTrackingBases;
  p.min_cameras = 4;
  p.max_cameras = 4;
  p.spacings = {Spacing::kRing};
  p.min_fov_deg = 90;
  p.images = {ImageSize::k320x240};
  p.min_turn_rate_dps = 45;
  p.max_duration_ds = 30;
  p.exposures = {ExposureKind::kConstant};
  p.lighting = false;
  return p;
}

/// A visual point as the truth sees it.
struct PointTruth {
  bool ok = false;
  bool other_surface = false;  // its first patch shows a surface kSurfaceTolM or more away
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();  // the surface its first patch shows
  int64_t made_frame = -1;                        // the frame of its first observation
};

/// Why a migration decision and the truth differ (the first that applies).
enum class Why { kBorder, kOcclusion, kNotTracked, kOther };
const char* toString(Why w) {
  switch (w) {
    case Why::kBorder:
      return "near an Omega edge";
    case Why::kOcclusion:
      return "occlusion";
    case Why::kNotTracked:
      return "not among camera i's seen points in the gap";
    case Why::kOther:
      return "unexplained";
  }
  return "?";
}

struct Tally {
  int records = 0, no_surface = 0, other_surface = 0, events = 0, agree = 0, est_only = 0,
      truth_only = 0;
  int wrong_target = 0;
  int why[4] = {0, 0, 0, 0};
  int migrations = 0, cross_view_rows = 0, eq4b_checked = 0, eq4b_current = 0;
  int points = 0, points_other_surface = 0;
  int closest_view_replaced = 0;  // migrations whose Eq. (4b) choice the closest view replaced
  std::set<int> migrated_points;
  std::vector<double> point_error_m;  // |aligned estimate - truth| of the points
  std::string first_unexplained;
};

class MigrationTruth {
 public:
  MigrationTruth(const DrawnRun& run, const DrawnTruthScene& scene)
      : run_(run), scene_(scene), config_(run.config.vision) {
    border_ = config_.point.patch_size / 2 + 1.0 + config_.update.border_px;
    for (size_t k = 0; k < run.frames.size(); ++k) {
      index_of_frame_[run.frames[k].stats.frame] = k;
      seen_.emplace_back(run.frames[k].stats.vision.seen.begin(),
                         run.frames[k].stats.vision.seen.end());
      frame_of_stamp_[run.frames[k].stats.t_ns] = run.frames[k].stats.frame;
      if (!has_align_ && run.frames[k].has_pose) {
        const NavState& x = run.frames[k].state;
        Eigen::Isometry3d T_est = Eigen::Isometry3d::Identity();
        T_est.linear() = x.R_w_b;
        T_est.translation() = x.p_w;
        T_truth_est_ = run.frames[k].T_w_b_true * T_est.inverse();
        has_align_ = true;
      }
    }
  }

  void check(Tally* t) {
    for (const DrawnFrame& f : run_.frames) {
      int migrated = 0;
      for (const TrackRecord& r : f.stats.vision.tracks) {
        ++t->records;
        migrated += r.decision.migrated ? 1 : 0;
        if (r.decision.migrated) checkReference(f, r, t);
        const PointTruth& pt = truthOf(r, t);
        if (!pt.ok) {
          ++t->no_surface;
          continue;
        }
        if (pt.other_surface) {
          ++t->other_surface;
          continue;
        }
        compare(f, r, pt, t);
      }
      RC_ASSERT(migrated == f.stats.vision.migrations);
      t->migrations += f.stats.vision.migrations;
      t->cross_view_rows += f.stats.vision.cross_view;
    }
  }

 private:
  const PointTruth& truthOf(const TrackRecord& r, Tally* t) {
    auto it = points_.find(r.id);
    if (it != points_.end()) return it->second;
    PointTruth pt;
    const auto made = frame_of_stamp_.find(r.oldest.t_ns);
    const std::optional<Eigen::Vector3d> p =
        scene_.surfaceAt(r.oldest.cam_id, r.oldest.t_ns, r.oldest.uv);
    if (p && made != frame_of_stamp_.end()) {
      pt.ok = true;
      pt.p_w = *p;
      pt.made_frame = made->second;
      const double error = (T_truth_est_ * r.p_w - *p).norm();
      t->point_error_m.push_back(error);
      pt.other_surface = error > kSurfaceTolM;
      ++t->points;
      t->points_other_surface += pt.other_surface ? 1 : 0;
    }
    return points_.emplace(r.id, pt).first->second;
  }

  TrueView viewAt(int cam, int64_t frame, const Eigen::Vector3d& p) const {
    const DrawnFrame& f = run_.frames[index_of_frame_.at(frame)];
    return scene_.view(cam, f.T_w_b_true, p, border_, kOcclusionTolM);
  }

  void compare(const DrawnFrame& f, const TrackRecord& r, const PointTruth& pt, Tally* t) {
    const int i = r.decision.from_cam;
    const int64_t frame = f.stats.frame;
    const int n = scene_.numCameras();
    std::vector<TrueView> now;
    int in_region = 0, j_true = -1;
    double min_margin = std::numeric_limits<double>::infinity();
    for (int c = 0; c < n; ++c) {
      now.push_back(viewAt(c, frame, pt.p_w));
      if (now.back().in_front) min_margin = std::min(min_margin, std::abs(now.back().margin_px));
      if (now.back().in_region) {
        ++in_region;
        j_true = c;
      }
    }
    if (in_region != 1) j_true = -1;
    // Condition 5 by the truth: seen by i in one of the gap frames since p was made.
    bool seen_in_i = false, occluded_in_i = false, marked_in_i = false;
    for (int64_t g = std::max(frame - config_.migration.max_frame_gap, pt.made_frame);
         g < frame && i >= 0; ++g) {
      if (index_of_frame_.count(g) == 0) continue;
      const TrueView v = viewAt(i, g, pt.p_w);
      marked_in_i = marked_in_i || seen_[index_of_frame_.at(g)].count({r.id, i}) > 0;
      seen_in_i = seen_in_i || v.seen();
      occluded_in_i = occluded_in_i || (v.in_region && v.occluded);
      if (v.in_front) min_margin = std::min(min_margin, std::abs(v.margin_px));
    }
    const bool truth = i >= 0 && j_true >= 0 && j_true != i && now[j_true].seen() && seen_in_i;
    const bool est = r.decision.migrated;
    if (!truth && !est) return;
    ++t->events;
    if (truth && est && r.cam_cur == j_true) {
      ++t->agree;
      return;
    }
    if (truth && est) ++t->wrong_target;
    if (est && !truth) ++t->est_only;
    if (truth && !est) ++t->truth_only;
    Why why = Why::kOther;
    if (min_margin < kBorderPx) {
      why = Why::kBorder;
    } else if ((j_true >= 0 && now[j_true].occluded) || occluded_in_i) {
      why = Why::kOcclusion;
    } else if (truth && r.decision.reason == MigrationReason::kNotTemporallyMigrated &&
               !marked_in_i) {
      why = Why::kNotTracked;
    }
    ++t->why[static_cast<int>(why)];
    if (verbose_) {
      std::string cams;
      for (int c = 0; c < n; ++c) {
        char buf[160];
        std::snprintf(
            buf, sizeof(buf), " [c%d est %d truth %d margin %.1f occl %.2f]", c,
            c < static_cast<int>(r.visible.size()) && r.visible[static_cast<size_t>(c)] ? 1 : 0,
            now[static_cast<size_t>(c)].in_region ? 1 : 0, now[static_cast<size_t>(c)].margin_px,
            now[static_cast<size_t>(c)].occluder_m);
        cams += buf;
      }
      std::printf(
          "  %s: f%lld p%d M(%d->%d) est %d (%s) truth %d seen_i %d last c%d f%lld; err %.3f "
          "m;%s\n",
          toString(why), static_cast<long long>(frame), r.id, i, r.cam_cur, est ? 1 : 0,
          toString(r.decision.reason), truth ? 1 : 0, seen_in_i ? 1 : 0, r.last_cam,
          static_cast<long long>(r.last_frame),
          has_align_ ? (T_truth_est_ * r.p_w - pt.p_w).norm() : -1.0, cams.c_str());
    }
    if (why == Why::kOther && t->first_unexplained.empty()) {
      t->first_unexplained =
          "frame " + std::to_string(frame) + " point " + std::to_string(r.id) + ": estimator M(" +
          std::to_string(i) + " -> " + std::to_string(r.cam_cur) + ") = " + (est ? "1" : "0") +
          " (" + toString(r.decision.reason) + "), truth " + (truth ? "1" : "0") +
          " (only in camera " + std::to_string(j_true) + ", seen by i in the " +
          "gap: " + (seen_in_i ? "yes" : "no") + "; last tracked in camera " +
          std::to_string(r.last_cam) + " at frame " + std::to_string(r.last_frame) + ")";
    }
  }

  void checkReference(const DrawnFrame& f, const TrackRecord& r, Tally* t) {
    const Eq4bChoice eq4b = eq4bChoice(r.observations, r.cam_cur, config_.reference);
    const std::string where =
        "frame " + std::to_string(f.stats.frame) + " point " + std::to_string(r.id) + ": ";
    if (r.reselected.index != eq4b.index) {
      RC_FAIL(where + "Eq. (4b) re-selected observation " + std::to_string(r.reselected.index) +
              ", recomputed " + std::to_string(eq4b.index));
    }
    RC_ASSERT((r.reselected.rule == ReferenceChoice::Rule::kCurrentCamera) == eq4b.current_camera);
    if (eq4b.index >= 0) {
      const double e = eq4bError(r.observations, static_cast<size_t>(eq4b.index));
      RC_ASSERT(std::abs(r.reselected.error - e) <= 1e-9 * std::max(1.0, e));
    }
    ++t->eq4b_checked;
    t->eq4b_current += eq4b.current_camera ? 1 : 0;
    t->migrated_points.insert(r.id);
    // Step 4 (cross_view_max_angle_deg < 180) may replace a Cross-View reference afterwards.
    const bool cross_after =
        r.ref_after >= 0 && r.observations[static_cast<size_t>(r.ref_after)].cam_id != r.cam_cur;
    if (config_.migration.max_view_angle_deg < 180.0 && cross_after) return;
    const int expected = expectedReference(r, eq4b, config_.reference);
    t->closest_view_replaced += expected != eq4b.index ? 1 : 0;
    if (r.ref_after != expected) {
      RC_FAIL(where + "the reference after the choice is observation " +
              std::to_string(r.ref_after) + ", expected " + std::to_string(expected));
    }
  }

 private:
  const DrawnRun& run_;
  const DrawnTruthScene& scene_;
  const VisionConfig& config_;
  double border_ = 0.0;
  std::map<int64_t, size_t> index_of_frame_;   // stats.frame -> index into run.frames
  std::map<int64_t, int64_t> frame_of_stamp_;  // t_sync -> stats.frame
  std::map<int, PointTruth> points_;
  std::vector<std::set<std::pair<int, int>>> seen_;  // by index into run.frames
  bool has_align_ = false;
  bool verbose_ = std::getenv("OMNILIVO_MIGRATION_VERBOSE") != nullptr;
  Eigen::Isometry3d T_truth_est_ = Eigen::Isometry3d::Identity();
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

DRAWN_PROP(MigrationProperty, MigratesExactlyWhenTrueVisibilityMoves, kDefaultDrawnCases) {
  DrawnCase c = *genDrawnCase(turningParams());
  c.run.record_tracks = true;
  const DrawnRun run = runDrawn(c.scenario, c.run);
  RC_ASSERT(run.ok());
  RC_ASSERT(run.config.vision.migration.enabled);
  Result<std::unique_ptr<DrawnTruthScene>> scene = DrawnTruthScene::create(run);
  if (!scene.ok()) RC_FAIL(scene.error());
  MigrationTruth truth(run, **scene);
  Tally t;
  truth.check(&t);
  const int disagree = t.events - t.agree;
  std::printf(
      "[ migration ] %s\n  %d reference choices of %d points (%d choices of points without a "
      "surface behind their first pixel; %d choices of %d points whose first patch shows another "
      "surface, left out); estimated point vs truth (aligned at the first pose): median %.4f m, "
      "90 %% %.4f m\n  %d migrations by the estimator or the truth: %d agree, %d disagree (%d by "
      "the estimator only, %d by the truth only, %d into another camera; %s %d, %s %d, %s %d, "
      "%s %d)\n  %d migrations of %zu points, %d Cross-View rows; Eq. (4b) and the reference "
      "after it checked on %d migrations (%d from the current camera's observations, %d "
      "replaced by the closest view)\n",
      describe(c).c_str(), t.records, t.points, t.no_surface, t.other_surface,
      t.points_other_surface, quantile(t.point_error_m, 0.5), quantile(t.point_error_m, 0.9),
      t.events, t.agree, disagree, t.est_only, t.truth_only, t.wrong_target, toString(Why::kBorder),
      t.why[0], toString(Why::kOcclusion), t.why[1], toString(Why::kNotTracked), t.why[2],
      toString(Why::kOther), t.why[3], t.migrations, t.migrated_points.size(), t.cross_view_rows,
      t.eq4b_checked, t.eq4b_current, t.closest_view_replaced);
  if (!t.first_unexplained.empty())
    std::printf("  first unexplained: %s\n", t.first_unexplained.c_str());
  std::fflush(stdout);
  RC_ASSERT(disagree <= kDisagreementSlack + kMaxDisagreement * t.events);
  RC_ASSERT(t.why[static_cast<int>(Why::kOther)] <=
            kDisagreementSlack + kMaxUnexplained * t.events);
}

/// Per run: points tracked, Cross-View rows and migrations summed over the frames.
struct CrossViewCounts {
  int tracked = 0, cross_view = 0, migrations = 0;
};

CrossViewCounts crossViewCounts(const DrawnRun& run) {
  CrossViewCounts n;
  for (const DrawnFrame& f : run.frames) {
    n.tracked += f.stats.vision.tracked;
    n.cross_view += f.stats.vision.cross_view;
    n.migrations += f.stats.vision.migrations;
  }
  return n;
}

// The "w/o Cross-View" ablation on a turning rig whose views abut: with vision.cross_view on there
// are migrations and Cross-View rows, with it off (the same case) neither, while points are still
// tracked.
DRAWN_PROP(MigrationProperty, CrossViewSwitchTurnsMigrationsAndRowsOnAndOff, kDefaultDrawnCases) {
  DrawnCase c = *genDrawnCase(abuttingParams());
  const DrawnRun on = runDrawn(c.scenario, c.run);
  RC_ASSERT(on.ok());
  RC_ASSERT(on.config.vision.migration.enabled);
  Result<EstimatorConfig> preset = loadEstimatorConfig(presetPath(c.run));
  RC_ASSERT(preset.ok());
  EstimatorConfig config = std::move(preset).value();
  config.vision.migration.enabled = false;
  const std::string path = testing::TempDir() + "migration_property_no_cross_view.yaml";
  RC_ASSERT(writeEstimatorConfig(path, config).ok());
  DrawnRunOptions off_options = c.run;
  off_options.preset = path;
  off_options.record_tracks = true;
  const DrawnRun off = runDrawn(c.scenario, off_options);
  RC_ASSERT(off.ok());
  RC_ASSERT(!off.config.vision.migration.enabled);
  const CrossViewCounts n_on = crossViewCounts(on), n_off = crossViewCounts(off);
  // Off, every reference choice says so, and every point used is compared with its own camera.
  int records = 0;
  for (const DrawnFrame& f : off.frames) {
    for (const TrackRecord& r : f.stats.vision.tracks) {
      ++records;
      RC_ASSERT(r.decision.reason == MigrationReason::kDisabled);
      RC_ASSERT(!r.cross_view);
    }
  }
  std::printf(
      "[ migration ] %s\n  cross_view on: %d tracked, %d Cross-View rows, %d migrations; off "
      "(--config %s): %d tracked, %d Cross-View rows, %d migrations, %d reference choices all "
      "with Eq. (4) disabled and none Cross-View\n",
      describe(c).c_str(), n_on.tracked, n_on.cross_view, n_on.migrations, path.c_str(),
      n_off.tracked, n_off.cross_view, n_off.migrations, records);
  std::fflush(stdout);
  RC_ASSERT(n_on.migrations > 0);
  RC_ASSERT(n_on.cross_view > 0);
  RC_ASSERT(n_off.tracked > 0);
  RC_ASSERT(n_off.cross_view == 0);
  RC_ASSERT(n_off.migrations == 0);
}

// The observer changes nothing: a turning case run with and without the record of the choices
// gives the same poses, covariances and counts, bit for bit.
TEST(MigrationProperty, RecordingTheChoicesChangesNoResult) {
  DrawnParams params = abuttingParams();
  params.images = {ImageSize::k160x120};
  DrawnSpec spec = genDrawnSpec(params)(rc::Random(1), 100).value();
  spec.fov_deg = 100;
  spec.turn_rate_dps = 90;
  spec.duration_ds = 20;
  const DrawnCase c = makeDrawnCase(spec, params);
  DrawnRunOptions recorded = c.run;
  recorded.record_tracks = true;
  const DrawnRun a = runDrawn(c.scenario, c.run);
  const DrawnRun b = runDrawn(c.scenario, recorded);
  ASSERT_TRUE(a.ok()) << a.error;
  ASSERT_TRUE(b.ok()) << b.error;
  ASSERT_EQ(a.frames.size(), b.frames.size());
  size_t records = 0;
  int migrations = 0;
  for (size_t i = 0; i < a.frames.size(); ++i) {
    const DrawnFrame& x = a.frames[i];
    const DrawnFrame& y = b.frames[i];
    EXPECT_TRUE(x.stats.vision.tracks.empty() && x.stats.vision.seen.empty());
    records += y.stats.vision.tracks.size();
    migrations += y.stats.vision.migrations;
    ASSERT_EQ(x.has_pose, y.has_pose) << "frame " << i;
    EXPECT_EQ(x.stats.vision.tracked, y.stats.vision.tracked) << "frame " << i;
    EXPECT_EQ(x.stats.vision.migrations, y.stats.vision.migrations) << "frame " << i;
    EXPECT_EQ(x.stats.vision.cross_view, y.stats.vision.cross_view) << "frame " << i;
    if (!x.has_pose) continue;
    EXPECT_EQ(x.state.p_w, y.state.p_w) << "frame " << i;
    EXPECT_EQ(x.state.R_w_b, y.state.R_w_b) << "frame " << i;
    EXPECT_EQ(x.covariance, y.covariance) << "frame " << i;
  }
  std::printf("[ migration ] %s: %zu frames, %zu recorded choices, %d migrations, identical\n",
              describe(c).c_str(), a.frames.size(), records, migrations);
  EXPECT_GT(records, 0u);
  EXPECT_GT(migrations, 0);
}

}  // namespace
}  // namespace omnilivo::drawn::migration
