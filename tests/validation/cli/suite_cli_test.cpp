// `omnilivo suite` end to end on a tiny suite (one short handheld sequence, small images, LIO
// and full): the chain simulate -> run -> evaluate -> tables -> report, the sequence cache, and
// the exit status that CI gates on.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/omnilivo_cli.h"
#include "tests/validation/test_support.h"

namespace omnilivo {
namespace {

const std::string kSource = OMNILIVO_SOURCE_DIR;

using test_cli::quote;
using test_cli::readAll;
using test_cli::runOmnilivo;

std::string tinySuite(const test::ScratchDir& dir, const std::string& bound) {
  const std::string path = dir.file("tiny.yaml");
  test::writeText(path,
                  "name: tiny\nsize: ci\nseeds: [5]\n"
                  "simulate: {max_width: 160, lidar_points: 8000, duration_s: 4}\n"
                  "config: " +
                      kSource +
                      "/estimator/config/default.yaml\n"
                      "variants:\n  - name: full\n    config: {vision: {enabled: true}}\n"
                      "  - name: lio\n    config: {vision: {enabled: false}}\n"
                      "scenarios:\n  - scenario: " +
                      kSource +
                      "/scenes/scenarios/handheld.yaml\n"
                      "    ate_rmse_m: " +
                      bound + "\n    max_failures: 3\n");
  return path;
}

bool haveSimulator(const test::ScratchDir& dir) {
  runOmnilivo("simulate --help", dir.file("help.log"));
  const int code =
      runOmnilivo("simulate /nonexistent.yaml -o " + quote(dir.file("x")), dir.file("probe.log"));
  return code != 0 &&
         readAll(dir.file("probe.log")).find("without the simulator") == std::string::npos;
}

TEST(SuiteCli, RunsTheChainCachesSequencesAndGatesOnThresholds) {
  const test::ScratchDir dir;
  if (!haveSimulator(dir)) GTEST_SKIP() << "omnilivo was built without the simulator";
  const std::string cache = dir.file("cache");
  // `omnilivo suite` on the tiny suite with this ATE bound, output directory and flags.
  auto suite = [&](const std::string& bound, const std::string& out_dir, const std::string& flags,
                   const std::string& log_path) {
    return runOmnilivo("suite " + quote(tinySuite(dir, bound)) + " -o " + quote(out_dir) +
                           " --cache " + quote(cache) + " " + flags,
                       log_path);
  };

  // 1. Generous bound: every run passes, tables and report are written.
  const std::string out = dir.file("out");
  const std::string log = dir.file("suite.log");
  ASSERT_EQ(suite("0.2", out, "--jobs 2", log), 0) << readAll(log);
  const nlohmann::json j = nlohmann::json::parse(readAll(out + "/results.json"));
  ASSERT_EQ(j["runs"].size(), 2u);
  for (const auto& run : j["runs"]) {
    EXPECT_TRUE(run["passed"].get<bool>()) << run.dump();
    EXPECT_LT(run["ate_rmse_m"].get<double>(), 0.2);
    EXPECT_GT(run["matched_poses"].get<int>(), 10);
    EXPECT_TRUE(std::filesystem::exists(run["run_dir"].get<std::string>() + "/errors.csv"));
  }
  EXPECT_EQ(j["runs"][0]["variant"], "full");
  EXPECT_GT(j["runs"][0]["colored_points"].get<int>(), 0);  // vision on colors the map
  EXPECT_EQ(j["runs"][1]["colored_points"].get<int>(), 0);
  const std::string md = readAll(out + "/results.md");
  EXPECT_NE(md.find("| handheld |"), std::string::npos) << md;
  EXPECT_NE(md.find("All 2 runs passed"), std::string::npos) << md;
  const std::string html = readAll(out + "/report.html");
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos) << readAll(out + "/report.err");
  EXPECT_NE(readAll(log).find("simulate handheld seed 5  "), std::string::npos) << readAll(log);

  // 2. The same sequence again from the cache, with a bound no run can meet: exit 2, named.
  const std::string out2 = dir.file("out2");
  const std::string log2 = dir.file("suite2.log");
  EXPECT_EQ(suite("1e-9", out2, "--no-report", log2), 2) << readAll(log2);
  const std::string text = readAll(log2);
  EXPECT_NE(text.find("cached"), std::string::npos) << text;
  EXPECT_NE(text.find("handheld/full/seed5: ATE RMSE"), std::string::npos) << text;
  EXPECT_NE(text.find("handheld/lio/seed5: ATE RMSE"), std::string::npos) << text;
  EXPECT_FALSE(std::filesystem::exists(out2 + "/report.html"));

  // 3. Evaluate only: the runs of step 1 tabulated again without running anything; their ATE,
  //    run time and build are kept. Where no run was made, each run fails and says why.
  const std::string log_eval = dir.file("suite_eval.log");
  ASSERT_EQ(suite("0.2", out, "--evaluate-only --no-report", log_eval), 0) << readAll(log_eval);
  const nlohmann::json again = nlohmann::json::parse(readAll(out + "/results.json"));
  ASSERT_EQ(again["runs"].size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(again["runs"][i]["ate_rmse_m"].get<double>(),
              j["runs"][i]["ate_rmse_m"].get<double>());
    EXPECT_EQ(again["runs"][i]["wall_s"].get<double>(), j["runs"][i]["wall_s"].get<double>());
    EXPECT_EQ(again["runs"][i]["peak_rss_mb"], j["runs"][i]["peak_rss_mb"]);
    EXPECT_EQ(again["runs"][i]["build"], j["runs"][i]["build"]);
    EXPECT_EQ(again["runs"][i]["build"].get<std::string>().size(), 12u);
  }
  EXPECT_NE(readAll(out + "/results.md").find("Runs made by omnilivo build "), std::string::npos);
  const std::string log_none = dir.file("suite_none.log");
  EXPECT_EQ(suite("0.2", dir.file("empty"), "--evaluate-only --no-report", log_none), 2)
      << readAll(log_none);
  EXPECT_NE(readAll(log_none).find("no metrics.json of an earlier run"), std::string::npos)
      << readAll(log_none);
  EXPECT_FALSE(std::filesystem::exists(dir.file("empty/runs/handheld/full/seed5/trajectory.tum")));

  // 4. A broken suite file: exit 1 with the file and key.
  test::writeText(dir.file("bad.yaml"), "name: bad\nsize: enormous\n");
  EXPECT_EQ(runOmnilivo("suite " + quote(dir.file("bad.yaml")) + " -o " + quote(dir.file("o3")),
                        dir.file("bad.log")),
            1);
  EXPECT_NE(readAll(dir.file("bad.log")).find("size"), std::string::npos);
}

}  // namespace
}  // namespace omnilivo
