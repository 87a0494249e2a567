// The estimator with the vision step on the synthetic multi-camera room (synthetic_livo.h):
// ATE no worse than LIO-only, colored map and per-frame vision figures, exposure ratio, the
// ablation switches, and the vision keys of the preset YAML.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "estimator/io/estimator_config_yaml.h"
#include "estimator/pipeline/estimator.h"
#include "estimator/pipeline/estimator_runner.h"
#include "estimator/pipeline/frame_log.h"
#include "tests/pipeline/room_livo_setup.h"
#include "tests/pipeline/synthetic_livo.h"
#include "validation/metrics/evaluate.h"

namespace omnilivo {
namespace {

using testing_lio::SyntheticLivo;
using testing_lio::SyntheticLivoOptions;

SyntheticLivoOptions shortSequence(int cams) { return testing_lio::noisyRoom(cams); }

EstimatorConfig config(bool vision) { return testing_lio::roomConfig(vision); }

/// Per camera, Eq. (20)'s sigma~ over the frames where vision ran: its first value, its range,
/// and on how many of those frames it was reported (> 0).
struct SigmaTrack {
  double first = 0.0;  // 0: never reported
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  int reported = 0;
};

struct VisionTotals {
  int frames = 0, points = 0, cross_view = 0, migrations = 0, new_points = 0;
  int images = 0;                 // usable images over the frames where vision ran
  int sigma_reported = 0;         // sigma~ > 0 entries over those frames
  int sigma_size_wrong = 0;       // frames whose sigma_per_cam is not one entry per rig camera
  std::vector<SigmaTrack> sigma;  // by cam_id
  std::vector<int> points_per_cam;
  std::vector<double> tau;
  double vision_ms = 0;
  double sigmaMin() const {
    double m = std::numeric_limits<double>::infinity();
    for (const SigmaTrack& s : sigma) m = std::min(m, s.min);
    return m;
  }
  double sigmaMax() const {
    double m = -std::numeric_limits<double>::infinity();
    for (const SigmaTrack& s : sigma) m = std::max(m, s.max);
    return m;
  }
  FrameCallback callback(int num_cameras) {
    sigma.assign(static_cast<size_t>(num_cameras), SigmaTrack{});
    points_per_cam.assign(static_cast<size_t>(num_cameras), 0);
    return [this, num_cameras](const FrameResult& f) {
      const VisionFrameStats& v = f.stats.vision;
      if (!v.ran) return true;
      ++frames;
      points += v.points;
      cross_view += v.cross_view;
      migrations += v.migrations;
      new_points += v.new_points;
      images += v.images;
      vision_ms += f.stats.timings.vision_ms;
      if (static_cast<int>(v.sigma_per_cam.size()) != num_cameras) ++sigma_size_wrong;
      for (size_t c = 0; c < v.sigma_per_cam.size() && c < sigma.size(); ++c) {
        const double s = v.sigma_per_cam[c];
        if (!(s > 0.0)) continue;
        SigmaTrack& t = sigma[c];
        if (t.reported++ == 0) t.first = s;
        t.min = std::min(t.min, s);
        t.max = std::max(t.max, s);
        ++sigma_reported;
      }
      for (size_t c = 0; c < v.points_per_cam.size() && c < points_per_cam.size(); ++c) {
        points_per_cam[c] += v.points_per_cam[c];
      }
      tau = v.tau_per_cam;
      return true;
    };
  }
};

double ate(const SyntheticLivo& seq, const RunSummary& s) {
  auto ev = evaluate(seq.lio().truthAt(s.trajectory), s.trajectory);
  return ev.ok() ? ev->ate.translation_m.rmse : 1e9;
}

TEST(VioPipeline, VisionOnIsNotWorseThanLioOnly) {
  constexpr int kCams = 3;
  const SyntheticLivo seq(shortSequence(kCams));
  ASSERT_GT(seq.images(), 90);
  const RunSummary lio =
      runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), config(false));
  const EstimatorConfig vis_config = config(true);
  const AdaptiveCovarianceConfig& ac = vis_config.vision.covariance;
  VisionTotals totals;
  std::shared_ptr<const ColoredMap> colored;
  FrameCallback cb = totals.callback(kCams);
  const RunSummary vis = runEstimator(
      testing_lio::sourceOf(seq.stream()), seq.rig(), vis_config, [&](const FrameResult& f) {
        if (f.colored_map) colored = f.colored_map;
        EXPECT_EQ(frameLogRow(f, StateLayout(kCams)).size(), frameLogHeader().size());
        return cb(f);
      });
  ASSERT_TRUE(vis.config_warning.empty()) << vis.config_warning;
  const double ate_lio = ate(seq, lio), ate_vis = ate(seq, vis);
  std::printf(
      "[ vio pipeline ] ATE LIO %.4f m, LIVO %.4f m (ratio %.3f); vision frames %d, images %d, "
      "points/frame %.1f, cross-view %d, migrations %d, new points %d, vision %.2f ms/frame, "
      "colored %zu\n",
      ate_lio, ate_vis, ate_vis / ate_lio, totals.frames, totals.images,
      totals.points / std::max(1.0, 1.0 * totals.frames), totals.cross_view, totals.migrations,
      totals.new_points, totals.vision_ms / std::max(1, totals.frames),
      colored ? colored->size() : 0u);
  for (int c = 0; c < kCams; ++c) {
    const SigmaTrack& t = totals.sigma[static_cast<size_t>(c)];
    std::printf(
        "[ vio pipeline ] cam %d: sigma~ first %.1f, range [%.1f, %.1f] over %d frames "
        "(config [%.0f, %.0f]); tau %.4f\n",
        c, t.first, t.min, t.max, t.reported, ac.sigma_min, ac.sigma_max,
        c < static_cast<int>(totals.tau.size()) ? totals.tau[static_cast<size_t>(c)] : NAN);
  }
  EXPECT_EQ(vis.trajectory.size(), lio.trajectory.size());
  EXPECT_LE(ate_vis, ate_lio);  // about 1.3x the measured ratio of the two
  EXPECT_GT(totals.frames, 20);
  EXPECT_GT(totals.points, 10 * totals.frames);
  EXPECT_GT(totals.new_points, 50);
  // Every camera's image is usable on every vision frame, and each gets its sigma~ (Eq. 20).
  EXPECT_EQ(totals.images, kCams * totals.frames);
  EXPECT_EQ(totals.sigma_size_wrong, 0);
  EXPECT_EQ(totals.sigma_reported, totals.images);
  for (int c = 0; c < kCams; ++c) {
    const SigmaTrack& t = totals.sigma[static_cast<size_t>(c)];
    EXPECT_EQ(t.reported, totals.frames) << "camera " << c;
    // The first frame has no previous error: sigma~ starts at sigma_min (Initial::kSigmaMin).
    EXPECT_EQ(t.first, ac.sigma_min) << "camera " << c;
    // Then the photometric error moves it (Eq. 19-20): the bound is a third of the smallest
    // measured departure from sigma_min over the cameras ...
    EXPECT_GT(t.max - t.first, 5.0) << "camera " << c;
    // ... inside the config's clamp.
    EXPECT_GE(t.min, ac.sigma_min) << "camera " << c;
    EXPECT_LE(t.max, ac.sigma_max) << "camera " << c;
  }
  ASSERT_TRUE(colored != nullptr);
  EXPECT_GT(colored->size(), 1000u);
  ASSERT_EQ(totals.tau.size(), 3u);
  // The first frame's references fix the exposure scale (tau = 1 then); with no exposure
  // change in this sequence every tau stays near 1, estimated like the others (the tolerance is
  // about 3x the worst camera's measured error).
  for (double tau : totals.tau) EXPECT_NEAR(tau, 1.0, 0.05);
}

/// Mean over the frames with a pose of sqrt(trace) of the position covariance.
struct PositionStd {
  double sum = 0.0;
  int frames = 0;
  double mean() const { return frames > 0 ? sum / frames : 0.0; }
  FrameCallback callback(const StateLayout& layout) {
    return [this, layout](const FrameResult& f) {
      if (!f.hasPose() || f.covariance.rows() != layout.dim()) return true;
      const StateBlock pos = layout.pos();
      sum += std::sqrt(f.covariance.block(pos.offset, pos.offset, 3, 3).trace());
      ++frames;
      return true;
    };
  }
};

// VisionConfig::model_map_error: the VIO update refines the pose relative to the map and keeps
// the LiDAR update's map error Σ_m, so with it the pose covariance stays near the LiDAR one;
// without it the photometric rows shrink the whole of it.
TEST(VioPipeline, MapErrorIsKeptThroughTheVisionUpdate) {
  const SyntheticLivo seq(shortSequence(2));
  const StateLayout layout(2);
  PositionStd lio_std, on_std, off_std;
  const RunSummary lio = runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), config(false),
                                      lio_std.callback(layout));
  EstimatorConfig on = config(true), off = config(true);
  off.vision.model_map_error = false;
  const RunSummary vis_on =
      runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), on, on_std.callback(layout));
  const RunSummary vis_off =
      runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), off, off_std.callback(layout));
  std::printf(
      "[ vio map error ] mean position std: LIO %.3f mm, vision with map error %.3f mm, "
      "without %.3f mm; ATE %.4f / %.4f / %.4f m\n",
      1e3 * lio_std.mean(), 1e3 * on_std.mean(), 1e3 * off_std.mean(), ate(seq, lio),
      ate(seq, vis_on), ate(seq, vis_off));
  ASSERT_GT(on_std.frames, 20);
  ASSERT_EQ(on_std.frames, off_std.frames);
  EXPECT_LE(on_std.mean(), 1.05 * lio_std.mean());  // the vision update never adds uncertainty
  EXPECT_LT(off_std.mean(), 0.9 * on_std.mean());   // and without Σ_m it shrinks below the map's
  EXPECT_LE(ate(seq, vis_on), ate(seq, lio));       // about 1.2x the measured ratio
}

TEST(VioPipeline, ExposureRatioAndAblations) {
  constexpr int kCams = 2;
  SyntheticLivoOptions o = shortSequence(kCams);
  o.exposure = {1.0, 0.5};
  const SyntheticLivo seq(o);
  VisionTotals pinned, on, cross_on, cross_off, no_ac, subset;
  // The default: the paper's exposure model (estimator_config.h, defaultEstimatorVioUpdate).
  runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), config(true), on.callback(kCams));
  // VioUpdateConfig's own defaults: tau_0 pinned, Eq. (9)'s and Eq. (10)'s reference tau from
  // the state.
  EstimatorConfig c = config(true);
  c.vision.update = VioUpdateConfig();
  c.vision.update.max_warp_scale = defaultEstimatorVioUpdate().max_warp_scale;
  c.propagation.noise.tau_random_walk = 0.0;
  runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), c, pinned.callback(kCams));
  // Cross-View on and off with livo_sim.yaml's frame gap: with the default gap of 1 no point
  // crosses the band between the two abutting FoVs in one frame, so Eq. (4) never fires here.
  c = config(true);
  c.vision.migration.max_frame_gap = 5;
  runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), c, cross_on.callback(kCams));
  c.vision.migration.enabled = false;
  runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), c, cross_off.callback(kCams));
  c = config(true);
  c.vision.covariance.enabled = false;
  c.vision.covariance.fixed_sigma = 250.0;
  runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), c, no_ac.callback(kCams));
  c = config(true);
  c.vision.camera_names = {"cam_left"};
  const RunSummary s =
      runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), c, subset.callback(kCams));
  ASSERT_EQ(on.tau.size(), 2u);
  ASSERT_EQ(pinned.tau.size(), 2u);
  ASSERT_EQ(subset.tau.size(), 2u);
  std::printf(
      "[ vio pipeline ] tau_1 / tau_0 (true 2.0): %.4f (paper's model, default), %.4f (tau_0 "
      "pinned, reference tau from the state); Cross-View rows / migrations: default %d / %d, "
      "gap 5 %d / %d, off %d / %d; fixed sigma [%.0f, %.0f] on %d of %d images; cam_left only: "
      "points per camera %d / %d, sigma~ reported %d / %d, tau %.4f / %.4f\n",
      on.tau[1] / on.tau[0], pinned.tau[1] / pinned.tau[0], on.cross_view, on.migrations,
      cross_on.cross_view, cross_on.migrations, cross_off.cross_view, cross_off.migrations,
      no_ac.sigmaMin(), no_ac.sigmaMax(), no_ac.sigma_reported, no_ac.images,
      subset.points_per_cam[0], subset.points_per_cam[1], subset.sigma[0].reported,
      subset.sigma[1].reported, subset.tau[0], subset.tau[1]);
  // The ratio's error against the truth, a few times its measured value (about 3x for the
  // default model, 3.5x pinned).
  EXPECT_NEAR(on.tau[1] / on.tau[0], 2.0, 0.035);
  EXPECT_NEAR(pinned.tau[1] / pinned.tau[0], 2.0, 0.015);
  EXPECT_EQ(pinned.tau[0], 1.0);  // the pinned gauge camera
  // Migration on: Cross-View rows and Eq. (4) migrations (a third of the measured count);
  // off: none of either.
  EXPECT_GT(on.cross_view, 0);
  EXPECT_GT(cross_on.cross_view, 0);
  EXPECT_GE(cross_on.migrations, 13);
  EXPECT_EQ(cross_off.cross_view, 0);
  EXPECT_EQ(cross_off.migrations, 0);
  EXPECT_EQ(cross_off.frames, cross_on.frames);
  // "w/o ac": every image of every vision frame gets the fixed sigma.
  EXPECT_GT(no_ac.frames, 20);
  EXPECT_EQ(no_ac.images, kCams * no_ac.frames);
  EXPECT_EQ(no_ac.sigma_reported, no_ac.images);
  EXPECT_EQ(no_ac.sigmaMin(), 250.0);
  EXPECT_EQ(no_ac.sigmaMax(), 250.0);
  // Only camera 1 (cam_left) in use: camera 0 gets no rows and no sigma~, and its tau is never
  // touched; camera 1's exposure is constant, so its tau stays near the first frame's 1 (the
  // tolerance is many times the measured error: the assertion is that tau is not rescaled).
  EXPECT_EQ(subset.points_per_cam[0], 0);
  EXPECT_EQ(subset.sigma[0].reported, 0);
  EXPECT_GT(subset.points_per_cam[1], 3 * subset.frames);  // a third of the measured rate
  EXPECT_EQ(subset.sigma[1].reported, subset.frames);
  EXPECT_EQ(subset.tau[0], 1.0);
  EXPECT_NEAR(subset.tau[1], 1.0, 0.05);
  EXPECT_TRUE(s.config_warning.empty()) << s.config_warning;
}

TEST(VioConfigYaml, VisionKeysParseAndErrorsNameTheKey) {
  const auto c = parseEstimatorConfig(
      "vision:\n  enabled: true\n  cameras: [0, cam_left]\n  patch_size: 6\n"
      "  pyramid_levels: 2\n  grid_cell_px: 24\n  adaptive_covariance: false\n"
      "  fixed_sigma: 300\n  cross_view: false\n  outlier_mean_sq: 500\n"
      "  colored_map: {voxel_m: 0.05}\n  model_map_error: false\n"
      "  patch_shift_sigma_px: 0.5\n  max_warp_scale: 2.5\n",
      "v.yaml");
  ASSERT_TRUE(c.ok()) << c.error();
  EXPECT_TRUE(c->vision.enabled);
  EXPECT_EQ(c->vision.cameras, std::vector<int>{0});
  EXPECT_EQ(c->vision.camera_names, std::vector<std::string>{"cam_left"});
  EXPECT_EQ(c->vision.point.patch_size, 6);
  EXPECT_EQ(c->vision.update.levels, 2);
  EXPECT_EQ(c->vision.grid_cell_px, 24);
  EXPECT_FALSE(c->vision.covariance.enabled);
  EXPECT_DOUBLE_EQ(c->vision.covariance.fixed_sigma, 300.0);
  EXPECT_FALSE(c->vision.migration.enabled);
  EXPECT_DOUBLE_EQ(c->vision.update.outlier_mean_sq, 500.0);
  EXPECT_DOUBLE_EQ(c->vision.colored_map.voxel_m, 0.05);
  EXPECT_FALSE(c->vision.model_map_error);
  EXPECT_DOUBLE_EQ(c->vision.update.patch_shift_sigma_px, 0.5);
  EXPECT_DOUBLE_EQ(c->vision.update.max_warp_scale, 2.5);
  for (const char* bad :
       {"vision: {patch_size: 1}\n", "vision: {cameras: 3}\n",
        "vision: {sigma_min: 500, sigma_max: 200}\n", "vision: {lambda: 0}\n",
        "vision: {colored_map: {voxel: 1}}\n", "vision: {patch_shift_sigma_px: -1}\n",
        "vision: {max_warp_scale: 0.5}\n", "vision: {max_warp_scale: -2}\n"}) {
    const auto r = parseEstimatorConfig(bad, "bad.yaml");
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.error().find("bad.yaml"), std::string::npos) << r.error();
    EXPECT_NE(r.error().find("vision."), std::string::npos) << r.error();
  }
  for (const char* preset : {"default.yaml", "lio_mid360.yaml", "livo_sim.yaml"}) {
    const auto p =
        loadEstimatorConfig(std::string(OMNILIVO_SOURCE_DIR) + "/estimator/config/" + preset);
    ASSERT_TRUE(p.ok()) << p.error();
  }
}

}  // namespace
}  // namespace omnilivo
