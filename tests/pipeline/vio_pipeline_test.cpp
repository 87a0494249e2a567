// The estimator with the vision step on the synthetic multi-camera room (synthetic_livo.h):
// ATE no worse than LIO-only, colored map and per-frame vision figures, exposure ratio, the
// ablation switches, and the vision keys of the preset YAML.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "estimator/io/estimator_config_yaml.h"
#include "estimator/pipeline/estimator.h"
#include "estimator/pipeline/estimator_runner.h"
#include "estimator/pipeline/frame_log.h"
#include "tests/pipeline/synthetic_livo.h"
#include "validation/metrics/evaluate.h"

namespace omnilivo {
namespace {

using testing_lio::SyntheticLivo;
using testing_lio::SyntheticLivoOptions;

SyntheticLivoOptions shortSequence(int cams) {
  SyntheticLivoOptions o;
  o.lio.duration_s = 4.0;
  o.lio.range_noise_m = 0.01;
  o.lio.gyro_noise_std = 2e-3;
  o.lio.accel_noise_std = 2e-2;
  o.num_cameras = cams;
  o.pixel_noise = 1.0;
  return o;
}

EstimatorConfig config(bool vision) {
  EstimatorConfig c;
  c.imu_init.window_s = 0.5;
  c.imu_init.min_samples = 50;
  c.vision.enabled = vision;
  c.vision.grid_cell_px = 20;
  return c;
}

struct VisionTotals {
  int frames = 0, points = 0, cross_view = 0, migrations = 0, new_points = 0;
  double sigma_min = 1e9, sigma_max = 0;
  std::vector<double> tau;
  double vision_ms = 0;
  FrameCallback callback() {
    return [this](const FrameResult& f) {
      const VisionFrameStats& v = f.stats.vision;
      if (!v.ran) return true;
      ++frames;
      points += v.points;
      cross_view += v.cross_view;
      migrations += v.migrations;
      new_points += v.new_points;
      vision_ms += f.stats.timings.vision_ms;
      for (double s : v.sigma_per_cam) {
        if (s > 0) sigma_min = std::min(sigma_min, s), sigma_max = std::max(sigma_max, s);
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
  const SyntheticLivo seq(shortSequence(3));
  ASSERT_GT(seq.images(), 90);
  const RunSummary lio =
      runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), config(false));
  VisionTotals totals;
  std::shared_ptr<const ColoredMap> colored;
  FrameCallback cb = totals.callback();
  const RunSummary vis = runEstimator(
      testing_lio::sourceOf(seq.stream()), seq.rig(), config(true), [&](const FrameResult& f) {
        if (f.colored_map) colored = f.colored_map;
        EXPECT_EQ(frameLogRow(f, StateLayout(3)).size(), frameLogHeader().size());
        return cb(f);
      });
  ASSERT_TRUE(vis.config_warning.empty()) << vis.config_warning;
  const double ate_lio = ate(seq, lio), ate_vis = ate(seq, vis);
  std::printf(
      "[ vio pipeline ] ATE LIO %.4f m, LIVO %.4f m; vision frames %d, points/frame %.1f, "
      "cross-view %d, migrations %d, new points %d, vision %.2f ms/frame, "
      "sigma [%.0f, %.0f], colored %zu\n",
      ate_lio, ate_vis, totals.frames, totals.points / std::max(1.0, 1.0 * totals.frames),
      totals.cross_view, totals.migrations, totals.new_points,
      totals.vision_ms / std::max(1, totals.frames), totals.sigma_min, totals.sigma_max,
      colored ? colored->size() : 0u);
  EXPECT_EQ(vis.trajectory.size(), lio.trajectory.size());
  EXPECT_LE(ate_vis, ate_lio * 1.05 + 0.002);
  EXPECT_GT(totals.frames, 20);
  EXPECT_GT(totals.points, 10 * totals.frames);
  EXPECT_GT(totals.new_points, 50);
  EXPECT_GE(totals.sigma_min, 100.0);
  EXPECT_LE(totals.sigma_max, 1000.0);
  ASSERT_TRUE(colored != nullptr);
  EXPECT_GT(colored->size(), 1000u);
  ASSERT_EQ(totals.tau.size(), 3u);
  // The first frame's references fix the exposure scale (tau = 1 then); with no exposure
  // change in this sequence every tau stays near 1, estimated like the others.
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
  EXPECT_LE(ate(seq, vis_on), ate(seq, lio) * 1.05 + 0.002);
}

TEST(VioPipeline, ExposureRatioAndAblations) {
  SyntheticLivoOptions o = shortSequence(2);
  o.exposure = {1.0, 0.5};
  const SyntheticLivo seq(o);
  VisionTotals pinned, on, no_cross, no_ac, subset;
  // The default: the paper's exposure model (estimator_config.h, defaultEstimatorVioUpdate).
  runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), config(true), on.callback());
  // VioUpdateConfig's own defaults: tau_0 pinned, Eq. (9)'s and Eq. (10)'s reference tau from
  // the state.
  EstimatorConfig c = config(true);
  c.vision.update = VioUpdateConfig();
  c.vision.update.max_warp_scale = defaultEstimatorVioUpdate().max_warp_scale;
  c.propagation.noise.tau_random_walk = 0.0;
  runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), c, pinned.callback());
  c = config(true);
  c.vision.migration.enabled = false;
  runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), c, no_cross.callback());
  c = config(true);
  c.vision.covariance.enabled = false;
  c.vision.covariance.fixed_sigma = 250.0;
  runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), c, no_ac.callback());
  c = config(true);
  c.vision.camera_names = {"cam_left"};
  const RunSummary s =
      runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), c, subset.callback());
  ASSERT_EQ(on.tau.size(), 2u);
  std::printf(
      "[ vio pipeline ] tau_1 / tau_0 (true 2.0): %.3f (paper's model, default), "
      "%.3f (tau_0 pinned, reference tau from the state); cross-view rows on %d / off %d; "
      "fixed sigma [%.0f, %.0f]\n",
      on.tau[1] / on.tau[0], pinned.tau[1] / pinned.tau[0], on.cross_view, no_cross.cross_view,
      no_ac.sigma_min, no_ac.sigma_max);
  EXPECT_NEAR(on.tau[1] / on.tau[0], 2.0, 0.1);  // within 5 %
  EXPECT_NEAR(pinned.tau[1] / pinned.tau[0], 2.0, 0.1);
  ASSERT_EQ(pinned.tau.size(), 2u);
  EXPECT_EQ(pinned.tau[0], 1.0);  // the pinned gauge camera
  EXPECT_EQ(no_cross.cross_view, 0);
  EXPECT_EQ(no_cross.migrations, 0);
  EXPECT_DOUBLE_EQ(no_ac.sigma_min, 250.0);
  EXPECT_DOUBLE_EQ(no_ac.sigma_max, 250.0);
  // Only camera 1 in use: camera 0's tau is never touched; camera 1's exposure is constant, so
  // its tau stays near the first frame's 1.
  ASSERT_EQ(subset.tau.size(), 2u);
  EXPECT_EQ(subset.tau[0], 1.0);
  EXPECT_NEAR(subset.tau[1], 1.0, 0.05);
  EXPECT_GT(subset.points, 0);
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
