// LIVO integration on simulated CI-size sequences: 8-s cuts of the `corridor`, `turning` and
// `illumination` scenarios, cameras on (320 px wide), are simulated once each (a process-wide
// cache) and run through the full estimator (estimator/config/livo_sim.yaml) in several variants:
// LIO only, the front camera alone, all three cameras. Asserted:
//   * corridor: 3-camera ATE (SE3-aligned RMSE) < LIO-only ATE (the corridor is degenerate
//     along its axis for the LiDAR, textured for the cameras);
//   * turning: 3-camera ATE <= 1.1 x 1-camera ATE + 2 mm;
//   * illumination (at the suites' CI size, 15 s and 640x480): tau_c / tau_0 matches t_0 / t_c
//     (simulator exposure ratios) within 5%: mean |error| <= 5% and >= 90% of the settled,
//     observable frames within 5%;
//   * turning: 3 cameras color at least twice as many map points as 1 camera.
// Every figure is printed so that it can be quoted.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "estimator/io/estimator_config_yaml.h"
#include "estimator/pipeline/estimator_runner.h"
#include "tests/integration/sim_livo_sequence.h"
#include "validation/metrics/evaluate.h"
#include "validation/metrics/exposure_ratio.h"

namespace omnilivo {
namespace {

using integration::SimLivoOptions;
using integration::SimLivoSequence;

// CI size: 8 s (1 s standing still for the IMU initialisation, then ~7 s of motion), 320x240.
constexpr double kDurationS = 8.0;
constexpr int kImageWidth = 320;

/// How much of a scenario is simulated.
struct SequenceSize {
  double duration_s = kDurationS;
  int max_image_width = kImageWidth;
  std::string key() const {
    return std::to_string(max_image_width) + "px/" + std::to_string(duration_s) + "s";
  }
};
// The suites' CI size (`omnilivo suite --size ci`: the scenario's duration_ci_s, here 15 s, and
// the scenario's 640x480 images).
constexpr double kSuiteCiDurationS = 15.0;
constexpr int kSuiteCiImageWidth = 640;
constexpr int kFrontCamera = 1;  // three_lrf layout: left, front, right

enum class Variant { kLioOnly, kFrontCamera, kThreeCameras };

const char* nameOf(Variant v) {
  switch (v) {
    case Variant::kLioOnly:
      return "LIO only";
    case Variant::kFrontCamera:
      return "1 camera (front)";
    case Variant::kThreeCameras:
      return "3 cameras";
  }
  return "?";
}

/// What one estimator run over a sequence gave.
struct VariantRun {
  bool ok = false;
  double ate_rmse_m = NAN, ate_max_m = NAN, rot_rmse_deg = NAN, path_m = NAN;
  size_t poses = 0;
  std::vector<FrameStats> frames;  // every frame with a pose
  int64_t colored_points = 0;      // the colored map after the last frame
  int64_t migrations = 0, cross_view_rows = 0, vision_frames = 0;
  double mean_points = 0.0;  // tracked inliers per vision frame
  double wall_s = 0.0;
};

EstimatorConfig configFor(Variant v) {
  // OMNILIVO_LIVO_CONFIG: another preset (ablations), default estimator/config/livo_sim.yaml.
  const char* path = std::getenv("OMNILIVO_LIVO_CONFIG");
  Result<EstimatorConfig> config = loadEstimatorConfig(
      path != nullptr ? std::string(path)
                      : std::string(OMNILIVO_SOURCE_DIR) + "/estimator/config/livo_sim.yaml");
  EXPECT_TRUE(config.ok()) << config.error();
  EstimatorConfig c = config.ok() ? *config : EstimatorConfig{};
  c.vision.enabled = v != Variant::kLioOnly;
  c.vision.camera_names.clear();
  c.vision.cameras.clear();
  if (v == Variant::kFrontCamera) c.vision.cameras = {kFrontCamera};
  return c;
}

VariantRun runVariant(const SimLivoSequence& seq, Variant v) {
  VariantRun run;
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<SensorMeasurement>& all = seq.measurements();
  size_t next = 0;
  MeasurementSource source = [&](SensorMeasurement& m) {
    if (next >= all.size()) return false;
    m = all[next++];
    return true;
  };
  std::shared_ptr<const ColoredMap> colored;
  FrameCallback on_frame = [&](const FrameResult& f) {
    if (f.hasPose()) run.frames.push_back(f.stats);
    if (f.colored_map) colored = f.colored_map;
    return true;
  };
  RunOptions options;
  options.keep_map_cloud = false;
  const RunSummary s = runEstimator(source, seq.rig(), configFor(v), on_frame, options);
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(s.config_warning.empty()) << s.config_warning;
  run.poses = s.trajectory.size();
  for (const FrameStats& f : run.frames) {
    if (!f.vision.ran) continue;
    ++run.vision_frames;
    run.migrations += f.vision.migrations;
    run.cross_view_rows += f.vision.cross_view;
    run.mean_points += f.vision.points;
  }
  if (run.vision_frames > 0) run.mean_points /= static_cast<double>(run.vision_frames);
  if (!run.frames.empty()) run.colored_points = run.frames.back().vision.colored_points;
  // The run log's count is the colored map's size (the map FrameResult hands out).
  if (colored) {
    EXPECT_EQ(static_cast<int64_t>(colored->size()), run.colored_points);
    EXPECT_EQ(colored->droppedAtCap(), 0);
  }
  if (s.trajectory.size() < 20) {
    ADD_FAILURE() << seq.name() << " / " << nameOf(v) << ": only " << s.trajectory.size()
                  << " poses\n"
                  << formatReport(s.estimator);
    return run;
  }
  Trajectory gt;
  for (const StampedPose& p : s.trajectory) gt.push_back(StampedPose{p.t_ns, seq.truthAt(p.t_ns)});
  Result<EvaluationResult> eval = evaluate(gt, s.trajectory);
  if (!eval.ok()) {
    ADD_FAILURE() << eval.error();
    return run;
  }
  run.ok = true;
  run.ate_rmse_m = eval->ate.translation_m.rmse;
  run.ate_max_m = eval->ate.translation_m.max;
  run.rot_rmse_deg = eval->ate.rotation_deg.rmse;
  run.path_m = eval->gt_path_length_m;
  std::printf(
      "[ %s / %s ] %zu poses over %.1f m: ATE (SE3) rmse %.4f m, max %.4f m, rot rmse %.3f deg; "
      "vision frames %lld, mean inlier points %.1f, migrations %lld, cross-view rows %lld, "
      "colored points %lld; run %.1f s wall\n",
      seq.name().c_str(), nameOf(v), run.poses, run.path_m, run.ate_rmse_m, run.ate_max_m,
      run.rot_rmse_deg, static_cast<long long>(run.vision_frames), run.mean_points,
      static_cast<long long>(run.migrations), static_cast<long long>(run.cross_view_rows),
      static_cast<long long>(run.colored_points), run.wall_s);
  std::fflush(stdout);
  return run;
}

/// Each scenario is simulated once per process and each variant run once on it.
class LivoCache {
 public:
  static LivoCache& get() {
    static LivoCache cache;
    return cache;
  }

  /// Null (and a failure) when the simulation failed.
  const SimLivoSequence* sequence(const std::string& name, const SequenceSize& size = {}) {
    const std::string key = name + "@" + size.key();
    auto it = sequences_.find(key);
    if (it == sequences_.end()) {
      SimLivoOptions options;
      options.duration_s = size.duration_s;
      options.max_image_width = size.max_image_width;
      auto seq = SimLivoSequence::create(name, options);
      std::unique_ptr<SimLivoSequence> p;
      if (seq.ok()) {
        p = std::move(*seq);
        std::printf(
            "[ %s ] simulated %.1f s at %d px (%zu measurements, %zu camera frames) in %.1f s\n",
            name.c_str(), p->duration_s(), size.max_image_width, p->measurements().size(),
            p->exposures().size(), p->simulation_seconds());
      } else {
        errors_[key] = seq.error();
      }
      it = sequences_.emplace(key, std::move(p)).first;
    }
    if (!it->second) ADD_FAILURE() << key << ": " << errors_[key];
    return it->second.get();
  }

  /// Null when the sequence could not be simulated.
  const VariantRun* run(const std::string& name, Variant v, const SequenceSize& size = {}) {
    const SimLivoSequence* seq = sequence(name, size);
    if (seq == nullptr) return nullptr;
    auto key = std::make_pair(name + "@" + size.key(), v);
    auto it = runs_.find(key);
    if (it == runs_.end()) it = runs_.emplace(key, runVariant(*seq, v)).first;
    return &it->second;
  }

 private:
  std::map<std::string, std::unique_ptr<SimLivoSequence>> sequences_;
  std::map<std::string, std::string> errors_;
  std::map<std::pair<std::string, Variant>, VariantRun> runs_;
};

TEST(VioIntegration, CorridorThreeCamerasBeatLioOnly) {
  const VariantRun* lio = LivoCache::get().run("corridor", Variant::kLioOnly);
  const VariantRun* livo = LivoCache::get().run("corridor", Variant::kThreeCameras);
  ASSERT_TRUE(lio && livo && lio->ok && livo->ok);
  std::printf("[ corridor ] ATE rmse: LIO only %.4f m, 3 cameras %.4f m (ratio %.3f)\n",
              lio->ate_rmse_m, livo->ate_rmse_m, livo->ate_rmse_m / lio->ate_rmse_m);
  EXPECT_LT(livo->ate_rmse_m, lio->ate_rmse_m);
}

// Tolerance: the claim is "not worse", not "better". On a 7-m cut both ATEs are at the
// millimetre level and mostly set by the LiDAR update, which both variants share; which cameras are
// used changes which image noise and which texture enter the update, a difference of the order of
// 10% of the error, and 2 mm absolute covers an alignment-level difference well below the 1-cm
// range noise of the simulated LiDAR. The runs are deterministic (seeded simulator, single-threaded
// estimator): no flakiness margin.
TEST(VioIntegration, TurningThreeCamerasNotWorseThanOne) {
  const VariantRun* one = LivoCache::get().run("turning", Variant::kFrontCamera);
  const VariantRun* three = LivoCache::get().run("turning", Variant::kThreeCameras);
  ASSERT_TRUE(one && three && one->ok && three->ok);
  std::printf("[ turning ] ATE rmse: 1 camera %.4f m, 3 cameras %.4f m (ratio %.3f)\n",
              one->ate_rmse_m, three->ate_rmse_m, three->ate_rmse_m / one->ate_rmse_m);
  EXPECT_LE(three->ate_rmse_m, 1.1 * one->ate_rmse_m + 0.002);
}

TEST(VioIntegration, TurningThreeCamerasColorTwiceAsManyPoints) {
  const VariantRun* one = LivoCache::get().run("turning", Variant::kFrontCamera);
  const VariantRun* three = LivoCache::get().run("turning", Variant::kThreeCameras);
  ASSERT_TRUE(one && three && one->ok && three->ok);
  std::printf("[ turning ] colored map points: 1 camera %lld, 3 cameras %lld (ratio %.2f)\n",
              static_cast<long long>(one->colored_points),
              static_cast<long long>(three->colored_points),
              static_cast<double>(three->colored_points) /
                  std::max<double>(1.0, static_cast<double>(one->colored_points)));
  EXPECT_GT(one->colored_points, 0);
  EXPECT_GE(three->colored_points, 2 * one->colored_points);
}

// tau_c / tau_0 should be t_0 / t_c (CameraTruth::exposure_ratio): a global illumination change
// scales every tau alike and cancels in the ratio. `illumination` at the suites' CI size (15 s,
// 640x480; the other tests here use 8-s cuts at 320x240): camera 1 steps 4 -> 8 -> 4 ms at 5 and
// 10 s, camera 2 runs auto-exposure (ratio 0.75 after 0.5 s, following the lights), the lights dim
// to a quarter between 3 and 5 s and come back between 9 and 11 s. Criterion ("within 5%"): on the
// checked frames, those whose true ratio has been steady (within 1%) for the previous 5 frames (the
// filter has had time to follow a step) and whose ratio the estimator can know (its std of
// log(tau_c / tau_0) at most 0.1: before Cross-View gains tie camera c to camera 0 the ratio is
// unobservable, std 0.7), the mean |error| per camera is at most 5% and at least 90% of them are
// within 5%.
//
// What the criterion relies on (livo_sim.yaml): the clip gate (max_patch_intensity 190: clipped
// samples break tau I' = radiance); the paper's exposure model (all tau estimated, stored
// tau_ref); a random walk of log tau (0.6 / sqrt(s); an absolute random walk lets tau_0 follow
// the dimming only part of the way); the map scales corrected at the VIO posterior, not the
// prior (the prior's tau_2 lags its auto-exposure, and the gains would read the lag as a map
// scale error and keep it). On the 8-s 320x240 cut it does not hold: camera 0 has only a few
// inlier patches during the dimming and tau_0 lags. The per-frame table is printed on stdout.
TEST(VioIntegration, IlluminationTauRatiosMatchExposureRatios) {
  const SequenceSize size{kSuiteCiDurationS, kSuiteCiImageWidth};
  const SimLivoSequence* seq = LivoCache::get().sequence("illumination", size);
  const VariantRun* run = LivoCache::get().run("illumination", Variant::kThreeCameras, size);
  ASSERT_TRUE(seq && run && run->ok);
  const int num_cams = static_cast<int>(seq->rig().cameras.size());
  ASSERT_EQ(num_cams, 3);
  ASSERT_FALSE(seq->exposures().empty());
  // The same evaluation as `omnilivo suite` (validation/metrics/exposure_ratio.h): settle 5 frames,
  // steady within 1%, observable when the std of log(tau_c / tau_0) is at most 0.1.
  std::vector<ExposureTruthSample> truth;
  for (const auto& e : seq->exposures()) truth.push_back({e.cam_id, e.t_ns, e.exposure_ratio});
  std::vector<ExposureFrame> frames;
  std::map<int64_t, const FrameStats*> stats_at;
  for (const FrameStats& f : run->frames) {
    if (!f.vision.ran || static_cast<int>(f.vision.tau_per_cam.size()) != num_cams) continue;
    frames.push_back({f.t_ns, f.vision.tau_per_cam, f.vision.tau_ratio_log_std_per_cam});
    stats_at[f.t_ns] = &f;
  }
  const ExposureRatioResult result = evaluateExposureRatios(frames, truth);
  const int64_t t0 = seq->exposures().front().t_ns;
  for (const RatioCheck& k : result.checks) {
    const FrameStats& f = *stats_at.at(k.t_ns);
    std::printf(
        "[ illumination ] t %5.2f s cam %d: inliers/cam %d %d %d, cross-view rows %3d, tau_0 "
        "%.3f, tau_%d %.3f; true %.4f est %.4f (%+.1f%%, std %.3f)%s\n",
        static_cast<double>(k.t_ns - t0) * 1e-9, k.cam_id, f.vision.points_per_cam[0],
        f.vision.points_per_cam[1], f.vision.points_per_cam[2], f.vision.cross_view,
        f.vision.tau_per_cam[0], k.cam_id, f.vision.tau_per_cam[static_cast<size_t>(k.cam_id)],
        k.expected, k.estimated, 100.0 * k.relative_error, k.log_std,
        k.checked ? "" : " [not checked]");
  }
  ASSERT_EQ(static_cast<int>(result.cameras.size()), num_cams - 1);
  for (const CameraRatioError& e : result.cameras) {
    std::printf(
        "[ illumination ] tau_%d / tau_0 vs t_0 / t_%d: %d checked frames, mean |error| %.2f%%, "
        "worst %.2f%%, within 5%%: %d\n",
        e.cam_id, e.cam_id, e.checked, 100.0 * e.mean_abs, 100.0 * e.worst, e.within);
    EXPECT_GT(e.checked, 20) << "camera " << e.cam_id;
    EXPECT_LE(e.mean_abs, 0.05) << "camera " << e.cam_id << ": mean |error|";
    EXPECT_GE(e.within, 0.9 * e.checked) << "camera " << e.cam_id << ": frames within 5%";
  }
}

}  // namespace
}  // namespace omnilivo
