// `omnilivo evaluate GT.tum EST.tum`: ATE/RPE of an estimated trajectory against ground truth,
// printed as a compact table and optionally written as JSON (validation/metrics/metrics_json.h).

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "estimator/io/tum.h"
#include "validation/cli/command.h"
#include "validation/metrics/evaluate.h"
#include "validation/metrics/metrics_json.h"

namespace omnilivo::cli {
namespace {

struct EvaluateArgs {
  std::string gt_path;
  std::string est_path;
  std::string align = "se3";
  double max_dt_s = 0.01;
  double offset_s = 0.0;
  std::vector<double> rpe_deltas = {1.0};
  std::string rpe_unit = "m";
  bool rpe_all_pairs = false;
  std::string json_path;
};

int64_t secondsToNs(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }

std::string fixed(double v, int decimals = 6) {
  if (!std::isfinite(v)) {
    return "n/a";
  }
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

void printStatsRow(const char* label, const ErrorStats& s) {
  std::printf("  %-22s %10s %10s %10s %10s %10s %10s\n", label, fixed(s.rmse).c_str(),
              fixed(s.mean).c_str(), fixed(s.median).c_str(), fixed(s.std).c_str(),
              fixed(s.min).c_str(), fixed(s.max).c_str());
}

void printTable(const EvaluateArgs& args, const EvaluationResult& r) {
  std::printf("omnilivo evaluate\n");
  std::printf("  ground truth   %s  (%zu poses, %.3f s)\n", args.gt_path.c_str(), r.gt_poses,
              r.gt_duration_s);
  std::printf("  estimate       %s  (%zu poses)\n", args.est_path.c_str(), r.est_poses);
  std::printf("  matched pairs  %zu  (|dt| <= %.6f s, offset %.6f s)\n", r.pairs.size(),
              args.max_dt_s, args.offset_s);
  std::printf("  gt path        %.3f m over the matched poses\n", r.gt_path_length_m);
  std::printf("  alignment      %s  (scale %.6f)\n", alignmentModeName(r.options.alignment),
              r.S_gt_est.scale);
  std::printf("\n  %-22s %10s %10s %10s %10s %10s %10s\n", "", "rmse", "mean", "median", "std",
              "min", "max");
  printStatsRow("ATE trans [m]", r.ate.translation_m);
  printStatsRow("ATE rot [deg]", r.ate.rotation_deg);
  for (const RpeResult& rpe : r.rpe) {
    char label[64];
    std::snprintf(label, sizeof(label), "RPE %g %s (n=%zu)", rpe.options.delta,
                  rpeUnitName(rpe.options.unit), rpe.segments.size());
    std::printf("  %s%s\n", label, rpe.options.all_pairs ? ", all pairs" : "");
    printStatsRow("  trans [m]", rpe.translation_m);
    printStatsRow("  rot [deg]", rpe.rotation_deg);
  }
}

int runEvaluate(const EvaluateArgs& args) {
  EvaluationOptions options;
  const auto mode = parseAlignmentMode(args.align);
  if (!mode) {
    return reportFailure("evaluate",
                         "--align must be se3, sim3, 4dof or none, got '" + args.align + "'");
  }
  options.alignment = *mode;
  options.association.max_dt_ns = secondsToNs(args.max_dt_s);
  options.association.offset_ns = secondsToNs(args.offset_s);
  options.rpe.clear();
  for (double delta : args.rpe_deltas) {
    RpeOptions rpe;
    rpe.delta = delta;
    rpe.unit = args.rpe_unit == "frames" ? RpeUnit::kFrames : RpeUnit::kMeters;
    rpe.all_pairs = args.rpe_all_pairs;
    options.rpe.push_back(rpe);
  }

  auto gt = readTum(args.gt_path);
  if (!gt) {
    return reportFailure("evaluate", gt.error());
  }
  if (gt->empty()) {
    return reportFailure("evaluate", args.gt_path + ": no poses in file");
  }
  auto est = readTum(args.est_path);
  if (!est) {
    return reportFailure("evaluate", est.error());
  }
  if (est->empty()) {
    return reportFailure("evaluate", args.est_path + ": no poses in file");
  }

  auto result = evaluate(*gt, *est, options);
  if (!result) {
    return reportFailure("evaluate", args.est_path + " vs " + args.gt_path + ": " + result.error());
  }
  printTable(args, *result);

  if (!args.json_path.empty()) {
    nlohmann::json j = *result;
    j["gt_file"] = args.gt_path;
    j["est_file"] = args.est_path;
    std::ofstream out(args.json_path);
    if (!out) {
      return reportFailure("evaluate", args.json_path + ": cannot open for writing");
    }
    out << j.dump(2) << "\n";
    out.close();
    if (!out) {
      return reportFailure("evaluate", args.json_path + ": write failed");
    }
    std::printf("\n  json           %s\n", args.json_path.c_str());
  }
  return kExitOk;
}

}  // namespace

Command addEvaluateCommand(CLI::App& parent) {
  auto args = std::make_shared<EvaluateArgs>();
  CLI::App* app = parent.add_subcommand(
      "evaluate", "ATE and RPE of an estimated TUM trajectory against ground truth (as evo)");
  app->add_option("gt", args->gt_path, "ground-truth trajectory (TUM: t tx ty tz qx qy qz qw)")
      ->required();
  app->add_option("est", args->est_path, "estimated trajectory (TUM)")->required();
  app->add_option("--align", args->align, "alignment before ATE")
      ->check(CLI::IsMember({"se3", "sim3", "4dof", "none"}))
      ->capture_default_str();
  app->add_option("--max-dt", args->max_dt_s, "max |t_est + offset - t_gt| for a match [s]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app->add_option("--offset", args->offset_s, "time offset added to the estimate's stamps [s]")
      ->capture_default_str();
  app->add_option("--rpe-delta", args->rpe_deltas,
                  "RPE segment length(s), comma separated (e.g. 1,2,5)")
      ->delimiter(',')
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app->add_option("--rpe-unit", args->rpe_unit,
                  "unit of --rpe-delta: m (ground-truth path) or frames")
      ->check(CLI::IsMember({"m", "frames"}))
      ->capture_default_str();
  app->add_flag("--rpe-all-pairs", args->rpe_all_pairs,
                "RPE from every pose instead of consecutive segments");
  app->add_option("--json", args->json_path, "write the results as JSON to this file");
  return Command{app, [args] { return runEvaluate(*args); }};
}

}  // namespace omnilivo::cli
