// `omnilivo suite` end to end on a tiny suite (one short handheld sequence, small images, LIO
// and full): the chain simulate -> run -> evaluate -> tables -> report, the sequence cache, and
// the exit status that CI gates on: missed bounds and gated relations that do not hold.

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

std::string tinySuite(const test::ScratchDir& dir, const std::string& bound,
                      const std::string& relations = "") {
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
                      bound + "\n    max_failures: 3\n" + relations);
  return path;
}

bool haveSimulator(const test::ScratchDir& dir) {
  runOmnilivo("simulate --help", dir.file("help.log"));
  const int code =
      runOmnilivo("simulate /nonexistent.yaml -o " + quote(dir.file("x")), dir.file("probe.log"));
  return code != 0 &&
         readAll(dir.file("probe.log")).find("without the simulator") == std::string::npos;
}

TEST(SuiteCli, RunsTheChainCachesSequencesAndGatesOnThresholdsAndRelations) {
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

  // 4. Gated relations on the runs of step 1 (evaluate only): the order that holds passes; its
  //    reverse fails with exit 2, named on stderr, in results.md and in results.json.
  const double ate_full = j["runs"][0]["ate_rmse_m"].get<double>();
  const double ate_lio = j["runs"][1]["ate_rmse_m"].get<double>();
  ASSERT_NE(ate_full, ate_lio);  // a tie would make both orders hold
  const std::string better = ate_full < ate_lio ? "full" : "lio";
  const std::string worse = ate_full < ate_lio ? "lio" : "full";
  auto gated = [&](const std::string& first, const std::string& second, const std::string& name) {
    const std::string relation =
        "relations:\n  - {on: handheld, order: [" + first + ", " + second + "], gate: true}\n";
    const std::string cmd =
        quote(test_cli::omnilivoBinary()) + " suite " + quote(tinySuite(dir, "0.2", relation)) +
        " -o " + quote(out) + " --cache " + quote(cache) + " --evaluate-only --no-report > " +
        quote(dir.file(name + ".log")) + " 2> " + quote(dir.file(name + ".err"));
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  ASSERT_EQ(gated(better, worse, "gate_ok"), 0) << readAll(dir.file("gate_ok.err"));
  const nlohmann::json held = nlohmann::json::parse(readAll(out + "/results.json"));
  EXPECT_TRUE(held["passed"].get<bool>());
  EXPECT_TRUE(held["failed_relations"].empty());
  EXPECT_TRUE(held["relations"][0]["gate"].get<bool>());
  EXPECT_EQ(held["relations"][0]["holding"].get<int>(), 1);
  EXPECT_EQ(gated(worse, better, "gate_fail"), 2) << readAll(dir.file("gate_fail.log"));
  const std::string label =
      worse + " <= " + better + " on handheld (gated): does not hold on handheld";
  const std::string err = readAll(dir.file("gate_fail.err"));
  EXPECT_NE(err.find("gated relation failed: " + label), std::string::npos) << err;
  const std::string gate_md = readAll(out + "/results.md");
  EXPECT_NE(gate_md.find("All 2 runs passed, 1 gated relation FAILED"), std::string::npos)
      << gate_md;
  EXPECT_NE(gate_md.find("## Failed gated relations\n\n- " + label), std::string::npos) << gate_md;
  const nlohmann::json broken = nlohmann::json::parse(readAll(out + "/results.json"));
  EXPECT_FALSE(broken["passed"].get<bool>());
  EXPECT_TRUE(broken["failed"].empty());
  ASSERT_EQ(broken["failed_relations"].size(), 1u);
  EXPECT_EQ(broken["failed_relations"][0].get<std::string>().rfind(label, 0), 0u)
      << broken["failed_relations"].dump();

  // 5. A broken suite file: exit 1 with the file and key.
  test::writeText(dir.file("bad.yaml"), "name: bad\nsize: enormous\n");
  EXPECT_EQ(runOmnilivo("suite " + quote(dir.file("bad.yaml")) + " -o " + quote(dir.file("o3")),
                        dir.file("bad.log")),
            1);
  EXPECT_NE(readAll(dir.file("bad.log")).find("size"), std::string::npos);
}

}  // namespace
}  // namespace omnilivo
