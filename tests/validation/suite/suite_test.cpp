// The suite machinery without the simulator: suite YAML, preset merging, cache keys, the
// evaluation of a run directory against ground truth, the tables, and child processes.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "estimator/io/csv.h"
#include "estimator/io/tum.h"
#include "tests/validation/test_support.h"
#include "validation/suite/subprocess.h"
#include "validation/suite/suite_run.h"
#include "validation/suite/suite_runner.h"
#include "validation/suite/suite_spec.h"
#include "validation/suite/suite_tables.h"

namespace omnilivo {
namespace {

using test::ScratchDir;
using test::writeText;

// A suite file with two scenarios (their YAML and scene files in the same directory).
std::string writeSuite(const ScratchDir& dir, const std::string& extra = "") {
  writeText(dir.file("a.yaml"), "name: alpha\nscene: scene_a.xml\nseed: 3\n");
  writeText(dir.file("b.yaml"), "name: beta\nscene: scene_b.xml\n");
  writeText(dir.file("scene_a.xml"), "<mujoco/>\n");
  writeText(dir.file("scene_b.xml"), "<mujoco model='b'/>\n");
  writeText(dir.file("preset.yaml"),
            "vision:\n  enabled: true\n  patch_size: 8\nmap:\n  voxel_size_m: 0.5\n");
  const std::string path = dir.file("suite.yaml");
  writeText(path,
            "name: smoke\nsize: ci\nseeds: [1, 2]\nconfig: preset.yaml\n"
            "variants:\n  - name: full\n  - name: lio\n    config: {vision: {enabled: false}}\n"
            "scenarios:\n  - scenario: a.yaml\n    ate_rmse_m: 0.05\n    max_failures: 1\n"
            "  - scenario: b.yaml\n    variants: [lio]\n" +
                extra);
  return path;
}

TEST(SuiteYaml, ReadsScenariosVariantsSeedsAndThresholds) {
  ScratchDir dir;
  auto spec = loadSuiteYaml(writeSuite(dir));
  ASSERT_TRUE(spec.ok()) << spec.error();
  EXPECT_EQ(spec->name, "smoke");
  EXPECT_EQ(spec->seeds, (std::vector<uint64_t>{1, 2}));
  ASSERT_EQ(spec->variants.size(), 2u);
  EXPECT_TRUE(spec->variants[0].config_overlay_yaml.empty());
  EXPECT_NE(spec->variants[1].config_overlay_yaml.find("enabled"), std::string::npos);
  ASSERT_EQ(spec->scenarios.size(), 2u);
  EXPECT_EQ(spec->scenarios[0].name, "alpha");
  EXPECT_EQ(spec->scenarios[0].variants, (std::vector<std::string>{"full", "lio"}));
  EXPECT_DOUBLE_EQ(spec->scenarios[0].thresholds.ate_rmse_m, 0.05);
  EXPECT_EQ(spec->scenarios[0].thresholds.max_failures, 1);
  EXPECT_EQ(spec->scenarios[1].variants, (std::vector<std::string>{"lio"}));
  EXPECT_TRUE(std::isinf(spec->scenarios[1].thresholds.ate_rmse_m));
  EXPECT_EQ(spec->base_config, dir.file("preset.yaml"));
}

void expectSuiteError(const std::string& text, const std::string& needle) {
  ScratchDir dir;
  writeText(dir.file("a.yaml"), "name: alpha\n");
  auto spec = parseSuiteYaml(text, "suite.yaml", dir.file(""));
  ASSERT_FALSE(spec.ok()) << text;
  EXPECT_NE(spec.error().find(needle), std::string::npos) << spec.error();
  EXPECT_NE(spec.error().find("suite.yaml"), std::string::npos) << spec.error();
}

TEST(SuiteYaml, BadValuesNameTheKey) {
  const std::string ok_tail = "variants:\n  - name: full\nscenarios:\n  - scenario: a.yaml\n";
  expectSuiteError("name: s\nsize: huge\n" + ok_tail, "size");
  expectSuiteError("name: s\nseeds: []\n" + ok_tail, "seeds");
  expectSuiteError("name: s\nseeds: [-1]\n" + ok_tail, "seeds");
  expectSuiteError("name: s\nbogus: 1\n" + ok_tail, "bogus");
  expectSuiteError(
      "name: s\nvariants:\n  - name: full\nscenarios:\n  - scenario: a.yaml\n"
      "    variants: [nope]\n",
      "nope");
  expectSuiteError(
      "name: s\nvariants:\n  - name: full\n  - name: full\nscenarios:\n"
      "  - scenario: a.yaml\n",
      "duplicate");
  expectSuiteError("name: s\nvariants:\n  - name: full\nscenarios:\n  - scenario: missing.yaml\n",
                   "missing.yaml");
  expectSuiteError(
      "name: s\nvariants:\n  - name: full\nscenarios:\n  - scenario: a.yaml\n"
      "    ate_rmse_m: -1\n",
      "ate_rmse_m");
  expectSuiteError("name: s\nvariants: {}\nscenarios:\n  - scenario: a.yaml\n", "variants");
  expectSuiteError("name: [unclosed\n", "suite.yaml");
}

TEST(SuiteYaml, PerVariantAteBoundsOverrideTheScenarios) {
  ScratchDir dir;
  writeText(dir.file("a.yaml"), "name: alpha\n");
  auto spec = parseSuiteYaml(
      "name: s\nvariants:\n  - name: full\n  - name: lio\nscenarios:\n"
      "  - scenario: a.yaml\n    ate_rmse_m: 0.1\n    max_failures: 2\n"
      "    ate_rmse_m_by_variant: {full: 0.0025}\n",
      "suite.yaml", dir.file(""));
  ASSERT_TRUE(spec.ok()) << spec.error();
  const SuiteScenario& sc = spec->scenarios[0];
  EXPECT_DOUBLE_EQ(sc.thresholdsFor("full").ate_rmse_m, 0.0025);
  EXPECT_DOUBLE_EQ(sc.thresholdsFor("lio").ate_rmse_m, 0.1);
  EXPECT_EQ(sc.thresholdsFor("full").max_failures, 2);
  const std::string head = "name: s\nvariants:\n  - name: full\n  - name: lio\nscenarios:\n";
  expectSuiteError(head + "  - scenario: a.yaml\n    ate_rmse_m_by_variant: {nope: 0.1}\n", "nope");
  expectSuiteError(head +
                       "  - scenario: a.yaml\n    variants: [lio]\n"
                       "    ate_rmse_m_by_variant: {full: 0.1}\n",
                   "not a variant run on this scenario");
  expectSuiteError(head + "  - scenario: a.yaml\n    ate_rmse_m_by_variant: {full: -1}\n",
                   "must be > 0");
  expectSuiteError(head + "  - scenario: a.yaml\n    ate_rmse_m_by_variant: [full]\n",
                   "ate_rmse_m_by_variant");
}

TEST(SuiteYaml, SimulateOverridesBecomeArgumentsAndChangeTheCacheKey) {
  ScratchDir dir;
  auto spec = loadSuiteYaml(
      writeSuite(dir, "simulate: {max_width: 160, lidar_points: 5000, duration_s: 4}\n"));
  ASSERT_TRUE(spec.ok()) << spec.error();
  EXPECT_EQ(spec->simulate_args, (std::vector<std::string>{"--max-width", "160", "--lidar-points",
                                                           "5000", "--duration", "4"}));
  const SuiteScenario& a = spec->scenarios[0];
  EXPECT_NE(*sequenceCacheName(a, "ci", 1), *sequenceCacheName(a, "ci", 1, spec->simulate_args));
  ScratchDir bad;
  EXPECT_FALSE(loadSuiteYaml(writeSuite(bad, "simulate: {max_width: 2}\n")).ok());
  auto unknown = loadSuiteYaml(writeSuite(bad, "simulate: {fps: 2}\n"));
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().find("fps"), std::string::npos) << unknown.error();
}

TEST(SuiteYaml, VariantOverlayMergesIntoThePreset) {
  ScratchDir dir;
  auto spec = loadSuiteYaml(writeSuite(dir));
  ASSERT_TRUE(spec.ok()) << spec.error();
  auto merged = mergeVariantConfig(spec->base_config, spec->variants[1].config_overlay_yaml);
  ASSERT_TRUE(merged.ok()) << merged.error();
  const YAML::Node node = YAML::Load(*merged);
  EXPECT_FALSE(node["vision"]["enabled"].as<bool>());
  EXPECT_EQ(node["vision"]["patch_size"].as<int>(), 8);  // kept from the preset
  EXPECT_DOUBLE_EQ(node["map"]["voxel_size_m"].as<double>(), 0.5);
  auto none = mergeVariantConfig("", "");
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(mergeVariantConfig(dir.file("absent.yaml"), "").ok());
}

TEST(SuiteCache, KeyChangesWithSeedSizeAndSceneContent) {
  ScratchDir dir;
  auto spec = loadSuiteYaml(writeSuite(dir));
  ASSERT_TRUE(spec.ok()) << spec.error();
  const SuiteScenario& a = spec->scenarios[0];
  auto k1 = sequenceCacheName(a, "ci", 1);
  ASSERT_TRUE(k1.ok()) << k1.error();
  EXPECT_EQ(*k1, *sequenceCacheName(a, "ci", 1));
  EXPECT_EQ(k1->rfind("alpha-ci-seed1-", 0), 0u) << *k1;
  EXPECT_NE(*k1, *sequenceCacheName(a, "ci", 2));
  EXPECT_NE(*k1, *sequenceCacheName(a, "full", 1));
  writeText(dir.file("scene_a.xml"), "<mujoco model='changed'/>\n");
  EXPECT_NE(*k1, *sequenceCacheName(a, "ci", 1));
}

// A run directory whose estimate is the ground truth moved rigidly and perturbed by `noise_m`.
void writeRun(const ScratchDir& dir, double noise_m, int failed_frames) {
  std::filesystem::create_directories(dir.file("seq"));
  std::filesystem::create_directories(dir.file("run"));
  const Trajectory gt = test::makeRandomTrajectory(7, 200);
  ASSERT_TRUE(writeTum(dir.file("seq/groundtruth.tum"), gt).ok());
  Eigen::Isometry3d S = Eigen::Isometry3d::Identity();
  S.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 0.1, 1.0).normalized()).matrix();
  S.translation() = Eigen::Vector3d(3.0, -1.0, 0.5);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n01(0.0, 1.0);
  Trajectory est;
  for (size_t i = 0; i < gt.size(); i += 2) {
    StampedPose p = gt[i];
    p.T_w_b = S * p.T_w_b;
    p.T_w_b.translation() += noise_m * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    est.push_back(p);
  }
  ASSERT_TRUE(writeTum(dir.file("run/trajectory.tum"), est).ok());
  auto csv = CsvWriter::open(dir.file("run/frames.csv"), {"frame", "t_ns", "outcome", "total_ms"});
  ASSERT_TRUE(csv.ok());
  for (int i = 0; i < 10; ++i) {
    const std::string outcome = i < failed_frames ? "update_failed"
                                : i == 9          ? "empty_scan"
                                                  : "updated";
    ASSERT_TRUE(
        csv->writeRow({CsvCell(static_cast<long long>(i)), CsvCell(static_cast<long long>(i * 100)),
                       CsvCell(outcome), CsvCell(1.0 + i)})
            .ok());
  }
  ASSERT_TRUE(csv->close().ok());
  writeText(dir.file("run/colored_map.pcd"), "# .PCD v0.7\nVERSION 0.7\nPOINTS 1234\nDATA ascii\n");
}

SuiteRunResult evaluateIn(const ScratchDir& dir, const SuiteThresholds& thresholds) {
  SuiteRunResult r;
  r.id = {"alpha", "full", 1};
  r.run_dir = dir.file("run");
  r.sequence_dir = dir.file("seq");
  evaluateSuiteRun(thresholds, &r);
  return r;
}

TEST(SuiteRun, EvaluatesAgainstGroundTruthAndJudgesThresholds) {
  ScratchDir dir;
  writeRun(dir, 0.01, 0);
  SuiteThresholds bound;
  bound.ate_rmse_m = 0.05;
  const SuiteRunResult r = evaluateIn(dir, bound);
  EXPECT_TRUE(r.error.empty()) << r.error;
  EXPECT_TRUE(r.passed) << r.verdict;
  EXPECT_EQ(r.matched_poses, 100u);
  // 3-D Gaussian noise of 1 cm per axis: RMSE about sqrt(3) cm, minus what the alignment absorbs.
  EXPECT_GT(r.ate_rmse_m, 0.012);
  EXPECT_LT(r.ate_rmse_m, 0.022);
  EXPECT_EQ(r.frames, 10);
  EXPECT_EQ(r.failed_frames, 0);
  EXPECT_NEAR(r.frame_ms_mean, 5.0, 1e-9);  // frames 0..8 have a pose: 1..9 ms
  EXPECT_EQ(r.colored_points, 1234);
  EXPECT_TRUE(std::filesystem::exists(dir.file("run/errors.csv")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("run/metrics.json")));
  auto aligned = readTum(dir.file("run/trajectory_aligned.tum"));
  ASSERT_TRUE(aligned.ok());
  EXPECT_EQ(aligned->size(), 100u);

  bound.ate_rmse_m = 0.005;
  const SuiteRunResult tight = evaluateIn(dir, bound);
  EXPECT_FALSE(tight.passed);
  EXPECT_NE(tight.verdict.find("ATE RMSE"), std::string::npos) << tight.verdict;
}

// A sequence with exposure.csv and a run with taus: the exposure ratios are evaluated
// (validation/metrics/exposure_ratio.h) and land in metrics.json; a broken exposure.csv is
// reported, not fatal to the run's verdict.
TEST(SuiteRun, EvaluatesExposureRatiosWhenTheSequenceHasThem) {
  ScratchDir dir;
  writeRun(dir, 0.01, 0);
  std::string frames = "frame,t_ns,outcome,total_ms,tau_per_cam,tau_ratio_log_std_per_cam\n";
  std::string exposure = "t_ns,cam_id,exposure_ratio\n";
  for (int i = 0; i < 10; ++i) {
    const std::string t = std::to_string(i * 100);
    // camera 1 at twice camera 0's exposure: tau_1 / tau_0 should be 0.5; estimated 0.51.
    frames += std::to_string(i) + "," + t + ",updated,1,\"2;1.02\",\"0;0.02\"\n";
    exposure += t + ",0,1\n" + t + ",1,2\n";
  }
  writeText(dir.file("run/frames.csv"), frames);
  writeText(dir.file("seq/exposure.csv"), exposure);
  SuiteThresholds bound;
  bound.ate_rmse_m = 0.05;
  const SuiteRunResult r = evaluateIn(dir, bound);
  EXPECT_TRUE(r.passed) << r.verdict;
  EXPECT_TRUE(r.exposure_error.empty()) << r.exposure_error;
  ASSERT_EQ(r.exposure_ratio.size(), 1u);
  EXPECT_EQ(r.exposure_ratio[0].cam_id, 1);
  EXPECT_EQ(r.exposure_ratio[0].checked, 10 - 5);
  EXPECT_NEAR(r.exposure_ratio[0].mean_abs, 0.02, 1e-9);
  std::ifstream in(dir.file("run/metrics.json"));
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_NEAR(j["exposure_ratio"]["cameras"][0]["mean_abs_error"].get<double>(), 0.02, 1e-9);

  writeText(dir.file("seq/exposure.csv"), "t_ns,cam_id,exposure_ratio\n0,0,zero\n");
  const SuiteRunResult broken = evaluateIn(dir, bound);
  EXPECT_TRUE(broken.passed) << broken.verdict;
  EXPECT_TRUE(broken.exposure_ratio.empty());
  EXPECT_NE(broken.exposure_error.find("exposure.csv"), std::string::npos) << broken.exposure_error;
}

// The exposure table: per scenario and variant each camera's mean over seeds and the pooled
// share within 5%; no section when no run has exposure figures (LIO suites).
TEST(SuiteTables, ExposureTablePoolsSeedsAndIsLeftOutWithoutFigures) {
  SuiteResult result;
  result.spec.name = "t";
  result.spec.seeds = {1, 2};
  result.spec.variants = {{"full", ""}, {"lio", ""}};
  SuiteScenario sc;
  sc.name = "illumination";
  sc.variants = {"full", "lio"};
  result.spec.scenarios = {sc};
  auto run = [](uint64_t seed, const char* variant, double mean, int checked, int within) {
    SuiteRunResult r;
    r.id = {"illumination", variant, seed};
    r.ate_rmse_m = 0.001;
    r.passed = true;
    if (checked > 0) {
      CameraRatioError e;
      e.cam_id = 1;
      e.checked = checked;
      e.within = within;
      e.mean_abs = mean;
      r.exposure_ratio.push_back(e);
    }
    return r;
  };
  result.runs = {run(1, "lio", 0, 0, 0), run(2, "lio", 0, 0, 0)};
  EXPECT_EQ(suiteMarkdown(result).find("Exposure ratios"), std::string::npos);
  // full: (0.01 + 0.03) / 2 = 2 %; within (10 + 5) / (10 + 10) = 75 %.
  result.runs.push_back(run(1, "full", 0.01, 10, 10));
  result.runs.push_back(run(2, "full", 0.03, 10, 5));
  const std::string md = suiteMarkdown(result);
  EXPECT_NE(md.find("Exposure ratios"), std::string::npos) << md;
  EXPECT_NE(md.find("| c1 2.00 % (75 %) | – |"), std::string::npos) << md;
  const nlohmann::json j = suiteJson(result);
  EXPECT_EQ(j["runs"][2]["exposure_ratio"][0]["checked"].get<int>(), 10);
}

TEST(SuiteRun, NeesAlignmentFollowsTheRunsTiltGauge) {
  ScratchDir dir;
  writeText(dir.file("initial.yaml"), "imu_init:\n  prior: {tilt_gauge: initial_frame}\n");
  writeText(dir.file("gravity.yaml"), "imu_init:\n  prior: {tilt_gauge: gravity}\n");
  writeText(dir.file("default.yaml"), "vision:\n  enabled: true\n");
  writeText(dir.file("bad.yaml"), "imu_init:\n  prior: {tilt_gauge: sideways}\n");
  auto a = neesAlignmentFor(dir.file("initial.yaml"));
  ASSERT_TRUE(a.ok()) << a.error();
  EXPECT_EQ(*a, NeesAlignment::kPose);
  EXPECT_EQ(*neesAlignmentFor(dir.file("gravity.yaml")), NeesAlignment::kYawPosition);
  // No gauge given: the built-in default, the initial frame.
  EXPECT_EQ(*neesAlignmentFor(dir.file("default.yaml")), NeesAlignment::kPose);
  auto bad = neesAlignmentFor(dir.file("bad.yaml"));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("tilt_gauge"), std::string::npos) << bad.error();
  EXPECT_NE(bad.error().find("bad.yaml"), std::string::npos) << bad.error();
}

TEST(SuiteRun, PerVariantBoundJudgesOnlyThatVariant) {
  ScratchDir dir;
  writeRun(dir, 0.01, 0);  // ATE ~1.7 cm
  SuiteScenario sc;
  sc.thresholds.ate_rmse_m = 0.05;
  sc.ate_rmse_m_by_variant["full"] = 0.005;
  const SuiteRunResult full = evaluateIn(dir, sc.thresholdsFor("full"));
  EXPECT_FALSE(full.passed);
  EXPECT_NE(full.verdict.find("0.005"), std::string::npos) << full.verdict;
  EXPECT_TRUE(evaluateIn(dir, sc.thresholdsFor("lio")).passed);
}

TEST(SuiteRun, CountsFailedFramesAndReportsMissingFiles) {
  ScratchDir dir;
  writeRun(dir, 0.001, 2);
  SuiteThresholds bound;
  bound.max_failures = 1;
  SuiteRunResult r = evaluateIn(dir, bound);
  EXPECT_EQ(r.failed_frames, 2);
  EXPECT_FALSE(r.passed);
  EXPECT_NE(r.verdict.find("failed frames"), std::string::npos) << r.verdict;
  bound.max_failures = 2;
  EXPECT_TRUE(evaluateIn(dir, bound).passed);

  std::filesystem::remove(dir.file("run/trajectory.tum"));
  r = evaluateIn(dir, bound);
  EXPECT_FALSE(r.passed);
  EXPECT_NE(r.error.find("trajectory.tum"), std::string::npos) << r.error;
  EXPECT_TRUE(std::isnan(r.ate_rmse_m));
}

TEST(SuiteTables, BestPerRowInBoldAndFailuresListed) {
  SuiteResult result;
  result.spec.name = "t";
  result.spec.seeds = {1};
  result.spec.variants = {{"full", ""}, {"lio", ""}};
  SuiteScenario sc;
  sc.name = "turning";
  sc.variants = {"full", "lio"};
  result.spec.scenarios = {sc};
  SuiteRunResult a, b;
  a.id = {"turning", "full", 1};
  a.ate_rmse_m = 0.0123;
  a.passed = true;
  a.frames = 5;
  a.frame_ms_mean = 4.0;
  b.id = {"turning", "lio", 1};
  b.ate_rmse_m = 0.0456;
  b.passed = false;
  b.verdict = "ATE RMSE 0.0456 m > bound 0.03 m";
  result.runs = {a, b};
  result.failed = {"turning/lio/seed1: " + b.verdict};
  const std::string md = suiteMarkdown(result);
  EXPECT_NE(md.find("**0.0123**"), std::string::npos) << md;
  EXPECT_EQ(md.find("**0.0456**"), std::string::npos) << md;
  EXPECT_NE(md.find("turning/lio/seed1"), std::string::npos) << md;
  EXPECT_NE(md.find("1 of 2 runs FAILED"), std::string::npos) << md;
  const nlohmann::json j = suiteJson(result);
  EXPECT_FALSE(j["passed"].get<bool>());
  EXPECT_EQ(j["runs"].size(), 2u);
  // One scenario: no mean-over-scenarios row (it would repeat the row).
  EXPECT_EQ(md.find("mean over scenarios"), std::string::npos) << md;
}

TEST(SuiteTables, MeanOverScenariosPerVariantOnlyWhereEveryScenarioHasAFigure) {
  SuiteResult result;
  result.spec.name = "t";
  result.spec.seeds = {1, 2};
  result.spec.variants = {{"full", ""}, {"lio", ""}};
  SuiteScenario turning, corridor;
  turning.name = "turning";
  corridor.name = "corridor";
  turning.variants = corridor.variants = {"full", "lio"};
  result.spec.scenarios = {turning, corridor};
  auto run = [](const char* scenario, const char* variant, uint64_t seed, double ate) {
    SuiteRunResult r;
    r.id = {scenario, variant, seed};
    r.ate_rmse_m = ate;
    r.passed = std::isfinite(ate);
    return r;
  };
  // full: turning (0.001 + 0.003) / 2, corridor 0.004 -> (0.002 + 0.004) / 2 = 0.003.
  // lio: corridor has no figure -> no mean.
  result.runs = {run("turning", "full", 1, 0.001), run("turning", "full", 2, 0.003),
                 run("corridor", "full", 1, 0.004), run("turning", "lio", 1, 0.010),
                 run("corridor", "lio", 1, NAN)};
  const std::string md = suiteMarkdown(result);
  EXPECT_NE(md.find("| mean over scenarios |  | 0.0030 | – |"), std::string::npos) << md;
  const nlohmann::json j = suiteJson(result);
  EXPECT_NEAR(j["ate_rmse_m_mean_over_scenarios"]["full"].get<double>(), 0.003, 1e-15);
  EXPECT_TRUE(j["ate_rmse_m_mean_over_scenarios"]["lio"].is_null());
}

TEST(Subprocess, ReportsExitCodesSignalsAndStartFailures) {
  ScratchDir dir;
  auto ok = runChild({"/bin/sh", "-c", "echo out; echo err >&2"}, dir.file("o"), dir.file("e"));
  ASSERT_TRUE(ok.ok()) << ok.error();
  EXPECT_TRUE(ok->ok());
  EXPECT_GT(ok->peak_rss_mb, 0.0);
  std::ifstream o(dir.file("o"));
  std::string line;
  std::getline(o, line);
  EXPECT_EQ(line, "out");
  auto three = runChild({"/bin/sh", "-c", "exit 3"}, "", "");
  ASSERT_TRUE(three.ok());
  EXPECT_EQ(three->exit_code, 3);
  EXPECT_EQ(three->describe(), "exit 3");
  auto killed = runChild({"/bin/sh", "-c", "kill -9 $$"}, "", "");
  ASSERT_TRUE(killed.ok());
  EXPECT_EQ(killed->term_signal, 9);
  EXPECT_FALSE(killed->ok());
  EXPECT_FALSE(runChild({"/nonexistent/program"}, "", "").ok());
  EXPECT_FALSE(runChild({}, "", "").ok());
  EXPECT_FALSE(runChild({"/bin/true"}, dir.file("no/such/dir/log"), "").ok());
  EXPECT_TRUE(selfExecutable().ok());
}

}  // namespace
}  // namespace omnilivo
