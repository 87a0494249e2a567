#include "validation/suite/suite_run.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "estimator/io/csv.h"
#include "estimator/io/estimator_config_yaml.h"
#include "estimator/io/tum.h"
#include "estimator/pipeline/estimator_runner.h"
#include "validation/metrics/covariance_csv.h"
#include "validation/metrics/evaluate.h"
#include "validation/metrics/metrics_json.h"
#include "validation/suite/suite_exposure.h"

namespace omnilivo {

std::string SuiteRunId::label() const {
  return scenario + "/" + variant + "/seed" + std::to_string(seed);
}

Result<NeesAlignment> neesAlignmentFor(const std::string& config_yaml_path) {
  auto config = loadEstimatorConfig(config_yaml_path);
  if (!config) return Error{config.error()};
  return config->imu_init.prior.tilt_gauge == TiltGauge::kInitialFrame
             ? NeesAlignment::kPose
             : NeesAlignment::kYawPosition;
}

bool isFailedOutcome(const std::string& outcome) {
  return outcome == "too_few_residuals" || outcome == "update_failed" ||
         outcome == "propagation_failed" || outcome == "imu_init_failed";
}

namespace {

// "POINTS n" of a PCD header; 0 when the file is missing or has no such line.
int64_t pcdPointCount(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  for (int i = 0; i < 16 && std::getline(in, line); ++i) {
    if (line.rfind("POINTS ", 0) == 0) return std::stoll(line.substr(7));
  }
  return 0;
}

Status readFrames(const std::string& path, SuiteRunResult* r) {
  auto table = readCsv(path);
  if (!table) return Error{table.error()};
  auto outcome = table->strings("outcome");
  if (!outcome) return Error{outcome.error()};
  auto total = table->doubles("total_ms");
  if (!total) return Error{total.error()};
  std::vector<double> with_pose;
  r->frames = static_cast<int64_t>(outcome->size());
  for (size_t i = 0; i < outcome->size(); ++i) {
    if (isFailedOutcome((*outcome)[i])) ++r->failed_frames;
    if ((*outcome)[i] == "updated" || (*outcome)[i] == "map_initialized") {
      with_pose.push_back((*total)[i]);
    }
  }
  r->frame_ms_mean = RunSummary::mean(with_pose);
  r->frame_ms_p95 = RunSummary::percentile(with_pose, 0.95);
  return Status::success();
}

Status writeEvaluationFiles(const std::string& dir, const Trajectory& gt, const Trajectory& est,
                            const EvaluationResult& ev) {
  Trajectory aligned;
  for (const StampedPose& p : est) {
    aligned.push_back({p.t_ns, ev.S_gt_est.applyToPose(p.T_w_b)});
  }
  Status s = writeTum(dir + "/trajectory_aligned.tum", aligned);
  if (!s.ok()) return s;
  auto csv = CsvWriter::open(dir + "/errors.csv", {"t_s", "translation_m", "rotation_deg"});
  if (!csv) return Error{csv.error()};
  for (size_t k = 0; k < ev.pairs.size() && k < ev.ate.translation_errors_m.size(); ++k) {
    const double t_s = static_cast<double>(gt[ev.pairs[k].gt_index].t_ns) * 1e-9;
    s = csv->writeRow({CsvCell(t_s), CsvCell(ev.ate.translation_errors_m[k]),
                       CsvCell(ev.ate.rotation_errors_deg[k])});
    if (!s.ok()) return s;
  }
  return csv->close();
}

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

// tau_c / tau_0 against the simulator's exposure ratios, when both files have them.
void evaluateExposure(SuiteRunResult* r) {
  r->exposure_ratio.clear();
  r->exposure_error.clear();
  const std::string truth_path = r->sequence_dir + "/exposure.csv";
  if (!std::filesystem::exists(truth_path)) return;  // not a simulated sequence with cameras
  auto truth = readExposureTruth(truth_path);
  if (!truth) {
    r->exposure_error = truth.error();
    return;
  }
  auto frames = readExposureFrames(r->run_dir + "/frames.csv");
  if (!frames) {
    r->exposure_error = frames.error();
    return;
  }
  if (frames->empty()) return;  // vision off
  r->exposure_ratio = evaluateExposureRatios(*frames, *truth).cameras;
}

// NEES over time against the truth from the run's covariance.csv (nees.csv written beside it).
void evaluateNees(const Trajectory& gt, const Trajectory& est, SuiteRunResult* r) {
  const std::string path = r->run_dir + "/covariance.csv";
  if (!std::filesystem::exists(path)) {
    r->nees_error = path + ": missing (no NEES)";
    return;
  }
  auto cov = readCovarianceCsv(path);
  if (!cov) {
    r->nees_error = cov.error();
    return;
  }
  NeesOptions options;
  // The configuration the run resolved, or the preset it was given when it stopped before that.
  std::string config_path = r->run_dir + "/config.yaml";
  if (!std::filesystem::exists(config_path)) config_path = r->run_dir + "/preset.yaml";
  if (std::filesystem::exists(config_path)) {
    auto alignment = neesAlignmentFor(config_path);
    if (!alignment) {
      r->nees_error = alignment.error();
      return;
    }
    options.alignment = *alignment;
  }
  r->nees_alignment = options.alignment;
  auto series = computeNeesSeries(gt, est, *cov, options);
  if (!series) {
    r->nees_error = path + ": " + series.error();
    return;
  }
  r->nees = series->samples;
  std::vector<double> pos, ori;
  for (const NeesSample& n : r->nees) {
    if (std::isfinite(n.position)) pos.push_back(n.position);
    if (std::isfinite(n.orientation)) ori.push_back(n.orientation);
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r->nees_position_mean = pos.empty() ? nan : RunSummary::mean(pos);
  r->nees_orientation_mean = ori.empty() ? nan : RunSummary::mean(ori);
  const Status written = writeNeesCsv(r->run_dir + "/nees.csv", r->nees);
  if (!written.ok()) r->nees_error = written.error();
}

Status writeMetricsJson(const std::string& dir, const EvaluationResult& ev,
                        const SuiteRunResult& r) {
  nlohmann::json j = ev;
  j["nees"] = {{"steps", r.nees.size()},
               {"alignment", describe(r.nees_alignment)},
               {"position_mean", number(r.nees_position_mean)},
               {"orientation_mean", number(r.nees_orientation_mean)},
               {"error", r.nees_error}};
  j["exposure_ratio"] = {{"cameras", exposureRunJson(r)}, {"error", r.exposure_error}};
  j["timing"] = {{"duration_s", number(r.duration_s)},
                 {"simulate_wall_s", number(r.simulate_wall_s)},
                 {"simulate_cached", r.simulate_cached},
                 {"run_wall_s", r.wall_s},
                 {"peak_rss_mb", number(r.peak_rss_mb)},
                 {"evaluate_wall_s", r.evaluate_wall_s},
                 {"rtf_run", number(r.rtf_run)},
                 {"rtf_chain", number(r.rtf_chain)},
                 {"rtf_definition", "wall time / sequence duration (< 1: faster than real time)"}};
  j["build"] = r.build;
  std::ofstream json(dir + "/metrics.json");
  json << j.dump(2) << "\n";
  if (!json) return Error{dir + "/metrics.json: cannot write"};
  return Status::success();
}

}  // namespace

Status readRecordedRun(SuiteRunResult* r) {
  const std::string path = r->run_dir + "/metrics.json";
  std::ifstream in(path);
  if (!in)
    return Error{path + ": no metrics.json of an earlier run (--evaluate-only runs nothing)"};
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    const nlohmann::json& t = j.at("timing");
    r->wall_s = t.at("run_wall_s").get<double>();
    r->peak_rss_mb = t.contains("peak_rss_mb") && t["peak_rss_mb"].is_number()
                         ? t["peak_rss_mb"].get<double>()
                         : std::numeric_limits<double>::quiet_NaN();
    r->build =
        j.contains("build") && j["build"].is_string() ? j["build"].get<std::string>() : "unknown";
  } catch (const nlohmann::json::exception& e) {
    return Error{path + ": " + e.what()};
  }
  return Status::success();
}

void evaluateSuiteRun(const SuiteThresholds& thresholds, SuiteRunResult* r) {
  const auto start = std::chrono::steady_clock::now();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r->ate_rmse_m = r->ate_max_m = r->rot_rmse_deg = nan;
  r->nees_position_mean = r->nees_orientation_mean = nan;
  r->duration_s = r->rtf_run = r->rtf_chain = nan;
  r->nees.clear();
  r->nees_error.clear();
  r->passed = false;
  auto fail = [&](const std::string& why) {
    if (r->error.empty()) r->error = why;
    r->verdict = r->error;
  };
  if (!r->error.empty()) return fail(r->error);

  const Status frames = readFrames(r->run_dir + "/frames.csv", r);
  if (!frames.ok()) return fail(frames.error());
  r->colored_points = pcdPointCount(r->run_dir + "/colored_map.pcd");

  auto gt = readTum(r->sequence_dir + "/groundtruth.tum");
  if (!gt) return fail(gt.error());
  auto est = readTum(r->run_dir + "/trajectory.tum");
  if (!est) return fail(est.error());
  auto ev = evaluate(*gt, *est);
  if (!ev) return fail(r->run_dir + "/trajectory.tum: " + ev.error());
  r->matched_poses = ev->pairs.size();
  r->ate_rmse_m = ev->ate.translation_m.rmse;
  r->ate_max_m = ev->ate.translation_m.max;
  r->rot_rmse_deg = ev->ate.rotation_deg.rmse;
  const Status written = writeEvaluationFiles(r->run_dir, *gt, *est, *ev);
  if (!written.ok()) return fail(written.error());
  evaluateNees(*gt, *est, r);
  evaluateExposure(r);
  r->duration_s = ev->gt_duration_s;

  std::ostringstream why;
  if (!(r->ate_rmse_m <= thresholds.ate_rmse_m)) {
    why << "ATE RMSE " << r->ate_rmse_m << " m > bound " << thresholds.ate_rmse_m << " m";
  }
  if (r->failed_frames > thresholds.max_failures) {
    if (!why.str().empty()) why << "; ";
    why << r->failed_frames << " failed frames > allowed " << thresholds.max_failures;
  }
  r->verdict = why.str().empty() ? "ok" : why.str();
  r->passed = why.str().empty();

  r->evaluate_wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (r->duration_s > 0.0) {
    r->rtf_run = r->wall_s / r->duration_s;
    r->rtf_chain = (r->simulate_wall_s + r->wall_s + r->evaluate_wall_s) / r->duration_s;
  }
  const Status metrics = writeMetricsJson(r->run_dir, *ev, *r);
  if (!metrics.ok()) {
    fail(metrics.error());
    r->passed = false;
  }
}

}  // namespace omnilivo
