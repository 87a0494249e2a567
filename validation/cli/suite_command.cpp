// `omnilivo suite SUITE.yaml -o DIR [--jobs N] [--cache DIR] [--seeds 1,2] [--size ci|full]
// [--no-report]`: scenarios x variants x seeds (validation/suite/suite_runner.h), then the tables
// (DIR/results.md, DIR/results.json) and the HTML report (DIR/report.html, drawn by
// validation/report/make_report.py with Debian's matplotlib). Exit status 0 when every run met
// its thresholds and every gated relation held, 2 when not (they are named), 1 on errors.

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "validation/cli/command.h"
#include "validation/suite/subprocess.h"
#include "validation/suite/suite_runner.h"
#include "validation/suite/suite_spec.h"
#include "validation/suite/suite_tables.h"

#ifndef OMNILIVO_SOURCE_DIR
#define OMNILIVO_SOURCE_DIR ""
#endif

namespace omnilivo::cli {
namespace {

struct SuiteArgs {
  std::string suite_path;
  std::string out_dir;
  std::string cache_dir;
  std::string size;
  std::vector<uint64_t> seeds;
  int jobs = 0;
  bool no_report = false;
  bool evaluate_only = false;
  std::string python = "/usr/bin/python3";
  std::string report_script =
      std::string(OMNILIVO_SOURCE_DIR) + "/validation/report/make_report.py";
};

int runSuiteCommand(const SuiteArgs& args) {
  auto spec = loadSuiteYaml(args.suite_path);
  if (!spec) return reportFailure("suite", spec.error());
  if (!args.size.empty()) spec->size = args.size;
  if (!args.seeds.empty()) spec->seeds = args.seeds;
  auto self = selfExecutable();
  if (!self) return reportFailure("suite", self.error());

  SuiteRunOptions options;
  options.out_dir = args.out_dir;
  options.cache_dir = args.cache_dir;
  options.omnilivo_exe = *self;
  options.jobs = args.jobs;
  options.evaluate_only = args.evaluate_only;
  options.log = [](const std::string& line) {
    std::printf("  %s\n", line.c_str());
    std::fflush(stdout);
  };
  size_t runs = 0;
  for (const SuiteScenario& s : spec->scenarios) runs += s.variants.size() * spec->seeds.size();
  std::printf("omnilivo suite %s: %zu scenarios x variants x %zu seeds = %zu runs (%s size)%s\n",
              spec->name.c_str(), spec->scenarios.size(), spec->seeds.size(), runs,
              spec->size.c_str(), args.evaluate_only ? ", evaluate only" : "");
  std::fflush(stdout);

  auto result = runSuite(*spec, options);
  if (!result) return reportFailure("suite", result.error());
  const Status tables = writeSuiteTables(*result, args.out_dir);
  if (!tables.ok()) return reportFailure("suite", tables.error());
  std::printf("\n%s\n", suiteMarkdown(*result).c_str());

  std::string report_line = "  report       (skipped: --no-report)";
  if (!args.no_report) {
    const std::string report = args.out_dir + "/report.html";
    auto child =
        runChild({args.python, args.report_script, args.out_dir + "/results.json", "-o", report},
                 args.out_dir + "/report.log", args.out_dir + "/report.err");
    if (child && child->ok()) {
      report_line = "  report       " + report;
    } else {
      report_line =
          "  report       FAILED (" +
          (child ? child->describe() + ", see " + args.out_dir + "/report.err" : child.error()) +
          ")";
    }
  }
  std::printf("outputs\n  tables       %s/results.md, %s/results.json\n%s\n", args.out_dir.c_str(),
              args.out_dir.c_str(), report_line.c_str());
  if (!result->passed()) {
    if (!result->failed.empty()) {
      std::printf("\n%zu runs missed their thresholds:\n", result->failed.size());
    }
    for (const std::string& f : result->failed) std::printf("  %s\n", f.c_str());
    for (const std::string& f : result->failed_relations) {
      std::fprintf(stderr, "omnilivo suite: gated relation failed: %s\n", f.c_str());
    }
    return kExitThresholdsMissed;
  }
  std::printf("\nall %zu runs passed (%.1f s wall, %d jobs)\n", result->runs.size(), result->wall_s,
              result->jobs);
  return kExitOk;
}

}  // namespace

Command addSuiteCommand(CLI::App& parent) {
  auto args = std::make_shared<SuiteArgs>();
  CLI::App* app = parent.add_subcommand(
      "suite", "run a validation suite: scenarios x variants x seeds, tables, HTML report");
  app->add_option("suite", args->suite_path, "suite YAML (validation/suites/*.yaml)")->required();
  app->add_option("-o,--output", args->out_dir, "output directory (created if missing)")
      ->required();
  app->add_option("--cache", args->cache_dir, "sequence cache directory (default: DIR/cache)");
  app->add_option("--jobs", args->jobs, "parallel runs (default: one per hardware thread)")
      ->check(CLI::NonNegativeNumber);
  app->add_option("--size", args->size, "override the suite's size")
      ->check(CLI::IsMember({"ci", "full"}));
  app->add_option("--seeds", args->seeds, "override the suite's seeds")->delimiter(',');
  app->add_flag("--evaluate-only", args->evaluate_only,
                "simulate and run nothing: evaluate and tabulate the runs already in DIR/runs "
                "(after newer table code, or to gather seeds of several invocations)");
  app->add_flag("--no-report", args->no_report, "do not draw the HTML report");
  app->add_option("--python", args->python, "Python with matplotlib for the report")
      ->capture_default_str();
  app->add_option("--report-script", args->report_script, "the report program")
      ->capture_default_str();
  return Command{app, [args] { return runSuiteCommand(*args); }};
}

}  // namespace omnilivo::cli
