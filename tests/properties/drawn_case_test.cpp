// The drawn-scenario library itself (tests/drawn), without simulating: the printed YAML is what
// the case runs (a fixed point of scenarioToYaml / parseScenarioYaml), the draw respects a
// property's restrictions, shrinking ends at the simple scenario, and the printout carries the
// commands that rerun a case. One short simulated case checks that a drawn run is deterministic.

#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include "sim/scenario/scenario_yaml.h"
#include "tests/drawn/drawn_gen.h"
#include "tests/drawn/drawn_run.h"

namespace omnilivo::drawn {
namespace {

/// Follows the first shrink of every step: where RapidCheck ends when every smaller case fails.
template <typename T>
T shrunkToTheEnd(rc::Shrinkable<T> s) {
  for (;;) {
    rc::Maybe<rc::Shrinkable<T>> next = s.shrinks().next();
    if (!next) return s.value();
    s = *next;
  }
}

RC_GTEST_PROP(DrawnCase, PrintedYamlIsWhatTheCaseRuns, ()) {
  const DrawnCase c = *genDrawnCase(DrawnParams{});
  const Result<Scenario> read = parseScenarioYaml(c.yaml, "drawn case");
  RC_ASSERT(read.ok());
  RC_ASSERT(read->rig.cameras.size() == c.scenario.rig.cameras.size());
  RC_ASSERT(static_cast<int>(read->rig.cameras.size()) == c.spec.cameras);
  for (size_t i = 0; i < read->rig.cameras.size(); ++i) {
    RC_ASSERT(read->rig.cameras[i].T_b_c.matrix() == c.scenario.rig.cameras[i].T_b_c.matrix());
  }
  RC_ASSERT(scenarioToYaml(*read) == scenarioToYaml(c.scenario));
}

RC_GTEST_PROP(DrawnCase, DrawRespectsTheRestrictions, ()) {
  DrawnParams p;
  p.min_cameras = 2;
  p.max_cameras = 4;
  p.exposures = {ExposureKind::kSteps};
  p.images = {ImageSize::k320x240};
  p.min_turn_rate_dps = 90;
  p.lighting = false;
  p.noise = false;
  p.min_lidar_points = 10000;
  p.bases = {"corridor"};
  p.degrade_one_camera = true;
  p.spacings = {Spacing::kRing};
  p.min_fov_deg = 90;
  const DrawnCase c = *genDrawnCase(p);
  const Scenario& s = c.scenario;
  RC_ASSERT(c.spec.spacing == Spacing::kRing);
  RC_ASSERT(c.spec.fov_deg >= 90 && c.spec.fov_deg <= 120);
  RC_ASSERT(s.rig.cameras.size() >= 2u && s.rig.cameras.size() <= 4u);
  for (const ScenarioCamera& cam : s.rig.cameras) {
    RC_ASSERT(cam.width == 320 && cam.height == 240);
    RC_ASSERT(cam.exposure_us_schedule.step);
    RC_ASSERT(cam.exposure_us_schedule.keys.size() == 3u);
    RC_ASSERT(!cam.auto_exposure);
  }
  RC_ASSERT(c.spec.turn_rate_dps >= 90);
  RC_ASSERT(s.lighting.empty());
  RC_ASSERT(s.lidar.points_per_scan >= 10000);
  RC_ASSERT(s.name == std::string("drawn_corridor"));
  RC_ASSERT(c.run.image_noise_sigma_dn == kImageNoiseDn[0]);
  RC_ASSERT(s.faults.size() == 1u);
  const ScenarioFault& f = s.faults[0];
  RC_ASSERT(f.type == FaultType::kCameraNoise);
  RC_ASSERT(f.camera < static_cast<int>(s.rig.cameras.size()));
  RC_ASSERT(f.start_s >= s.trajectory.walk.static_start_s);
  RC_ASSERT(f.start_s + f.duration_s + 1.5 <= s.duration_s() + 1e-9);  // time to recover
}

TEST(DrawnCase, ShrinkingEndsAtTheSimpleScenario) {
  DrawnParams p;
  p.min_cameras = 2;
  p.min_turn_rate_dps = 90;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const DrawnSpec s = shrunkToTheEnd(genDrawnSpec(p)(rc::Random(seed), 100));
    EXPECT_EQ(s.base, 0);
    EXPECT_EQ(s.cameras, 2);  // the restriction's low end
    EXPECT_EQ(s.spacing, Spacing::kRing);
    EXPECT_EQ(s.image, ImageSize::k160x120);
    EXPECT_FALSE(s.pitch);
    for (const CameraDraw& d : s.camera) EXPECT_EQ(d.exposure, ExposureKind::kConstant);
    EXPECT_EQ(s.speed_cmps, 1);
    EXPECT_EQ(s.turn_rate_dps, 90);
    EXPECT_EQ(s.shake_level, 0);
    EXPECT_FALSE(s.dim_lights);
    EXPECT_EQ(s.imu_noise + s.lidar_noise + s.image_noise + s.lidar_points, 0);
    EXPECT_EQ(s.duration_ds, 20);
    EXPECT_EQ(s.seed, 1u);
    EXPECT_FALSE(s.degradation.enabled);
  }
}

TEST(DrawnCase, PrintoutNamesTheYamlFileAndTheCommands) {
  const DrawnSpec spec = shrunkToTheEnd(genDrawnSpec(DrawnParams{})(rc::Random(7), 100));
  const DrawnCase c = makeDrawnCase(spec, DrawnParams{});
  std::ostringstream os;
  showValue(c, os);
  const std::string text = os.str();
  const std::string path = writeCaseYaml(c);
  ASSERT_FALSE(path.empty());
  EXPECT_NE(text.find(path), std::string::npos) << text;
  EXPECT_NE(text.find("omnilivo simulate " + path), std::string::npos) << text;
  EXPECT_NE(text.find("--image-noise 1"), std::string::npos) << text;
  EXPECT_NE(text.find("--config " + presetPath(c.run) + " --vision on"), std::string::npos) << text;
  EXPECT_NE(text.find(c.yaml), std::string::npos);
  // The file holds the YAML that loadScenarioYaml reads back as the case's scenario.
  const Result<Scenario> loaded = loadScenarioYaml(path);
  ASSERT_TRUE(loaded.ok()) << loaded.error();
  EXPECT_EQ(scenarioToYaml(*loaded), scenarioToYaml(c.scenario));
  for (size_t i = 0; i < loaded->rig.cameras.size(); ++i) {
    EXPECT_EQ(loaded->rig.cameras[i].T_b_c.matrix(), c.scenario.rig.cameras[i].T_b_c.matrix());
  }
}

TEST(DrawnRun, SameCaseGivesTheSameRun) {
  const DrawnSpec spec = shrunkToTheEnd(genDrawnSpec(DrawnParams{})(rc::Random(3), 100));
  const DrawnCase c = makeDrawnCase(spec, DrawnParams{});
  const DrawnRun a = runDrawnUncached(c.scenario, c.run);
  const DrawnRun b = runDrawnUncached(c.scenario, c.run);
  ASSERT_TRUE(a.ok()) << a.error;
  ASSERT_TRUE(b.ok()) << b.error;
  ASSERT_EQ(a.frames.size(), b.frames.size());
  ASSERT_GT(a.estimate().size(), 10u);
  for (size_t i = 0; i < a.frames.size(); ++i) {
    const DrawnFrame& x = a.frames[i];
    const DrawnFrame& y = b.frames[i];
    ASSERT_EQ(x.stats.t_ns, y.stats.t_ns);
    ASSERT_EQ(x.has_pose, y.has_pose);
    if (!x.has_pose) continue;
    EXPECT_EQ(x.state.p_w, y.state.p_w) << "frame " << i;
    EXPECT_EQ(x.state.R_w_b, y.state.R_w_b) << "frame " << i;
    EXPECT_EQ(x.covariance, y.covariance) << "frame " << i;
    EXPECT_EQ(x.stats.vision.sigma_per_cam, y.stats.vision.sigma_per_cam) << "frame " << i;
    EXPECT_EQ(x.stats.vision.tau_per_cam, y.stats.vision.tau_per_cam) << "frame " << i;
  }
  ASSERT_EQ(a.camera_truth.size(), b.camera_truth.size());
  EXPECT_GT(a.camera_truth.size(), 0u);
  std::printf("[ drawn ] %s: %zu frames, %zu poses, twice identical (%.1f s, %.1f s)\n",
              describe(c).c_str(), a.frames.size(), a.estimate().size(), a.wall_s, b.wall_s);
}

}  // namespace
}  // namespace omnilivo::drawn
