#include "validation/suite/suite_runner.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "validation/suite/subprocess.h"
#include "validation/suite/suite_format.h"
#include "validation/suite/suite_relations.h"

namespace omnilivo {
namespace fs = std::filesystem;

namespace {

constexpr const char* kCompleteMarker = ".complete";
constexpr const char* kSimulateTimeFile = "simulate_wall_s.txt";  // for the real-time factor

Result<std::string> readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot read"};
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// FNV-1a, 64 bit: a stable content hash (std::hash is not stable across builds).
uint64_t fnv1a(const std::string& data, uint64_t h = 1469598103934665603ull) {
  for (unsigned char c : data) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

// The file a scenario's `key` (scene, base) names, resolved against the scenario's directory.
std::string referencedPath(const std::string& scenario_path, const std::string& scenario_text,
                           const char* key) {
  try {
    const YAML::Node root = YAML::Load(scenario_text);
    if (!root.IsMap() || !root[key] || !root[key].IsScalar()) return "";
    const fs::path path = root[key].as<std::string>();
    return path.is_absolute() ? path.string()
                              : (fs::path(scenario_path).parent_path() / path).string();
  } catch (const YAML::Exception&) {
    return "";
  }
}

// Hashes a scenario file and its scene file into h.
uint64_t hashScenarioFile(const std::string& path, const std::string& text, uint64_t h) {
  h = fnv1a(text, h);
  const std::string scene = referencedPath(path, text, "scene");
  if (!scene.empty()) {
    auto scene_text = readText(scene);
    if (scene_text) h = fnv1a(*scene_text, h);
  }
  return h;
}

// Work items run by a pool of `jobs` threads; each item returns its log line.
void runPool(size_t count, int jobs, const std::function<std::string(size_t)>& item,
             const std::function<void(const std::string&)>& log) {
  std::atomic<size_t> next{0};
  std::atomic<size_t> done{0};
  std::mutex log_mutex;
  auto worker = [&] {
    for (size_t i = next++; i < count; i = next++) {
      const std::string line = item(i);
      std::lock_guard<std::mutex> lock(log_mutex);
      char prefix[32];
      std::snprintf(prefix, sizeof(prefix), "[%zu/%zu] ", ++done, count);
      if (log) log(prefix + line);
    }
  };
  std::vector<std::thread> threads;
  const int n = std::max(1, std::min<int>(jobs, static_cast<int>(count)));
  for (int t = 0; t < n; ++t) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
}

struct SequenceJob {
  const SuiteScenario* scenario = nullptr;
  uint64_t seed = 0;
  std::string dir;
  std::string error;  // simulation failed
  // The simulation's wall time (the recorded one when the sequence was cached).
  double wall_s = std::numeric_limits<double>::quiet_NaN();
  bool cached = false;
};

// The cache of simulated sequences: options.cache_dir, else DIR/cache.
std::string cacheDirOf(const SuiteRunOptions& options) {
  return options.cache_dir.empty() ? options.out_dir + "/cache" : options.cache_dir;
}

// DIR/runs and the cache directory exist (created when missing).
Status createSuiteDirs(const SuiteRunOptions& options, const std::string& cache_dir) {
  std::error_code ec;
  fs::create_directories(options.out_dir + "/runs", ec);
  fs::create_directories(cache_dir, ec);
  if (!fs::is_directory(options.out_dir + "/runs") || !fs::is_directory(cache_dir)) {
    return Error{options.out_dir + ": cannot create the output directories"};
  }
  return Status::success();
}

// One sequence per (scenario, seed) in the spec's order, with the index of each.
struct SequencePlan {
  std::vector<SequenceJob> jobs;
  std::map<std::pair<std::string, uint64_t>, size_t> index_of;  // (scenario name, seed)
};

Result<SequencePlan> planSequences(const SuiteSpec& spec, const std::string& cache_dir) {
  SequencePlan plan;
  for (const SuiteScenario& scenario : spec.scenarios) {
    for (uint64_t seed : spec.seeds) {
      auto name = sequenceCacheName(scenario, spec.size, seed, spec.simulate_args);
      if (!name) return Error{name.error()};
      plan.index_of[{scenario.name, seed}] = plan.jobs.size();
      plan.jobs.push_back({&scenario, seed, cache_dir + "/" + *name, ""});
    }
  }
  return plan;
}

// Reuses a complete cached sequence (its recorded simulation time), else `omnilivo simulate`
// into the cache; evaluate_only never simulates. Returns the log line.
std::string simulateIntoCache(const SuiteSpec& spec, const SuiteRunOptions& options,
                              SequenceJob* job) {
  const std::string label =
      "simulate " + job->scenario->name + " seed " + std::to_string(job->seed);
  if (fs::exists(job->dir + "/" + kCompleteMarker)) {
    job->cached = true;
    std::ifstream(job->dir + "/" + kSimulateTimeFile) >> job->wall_s;
    return label + "  cached  " + job->dir;
  }
  if (options.evaluate_only) {
    job->error = job->dir + ": not in the cache (--evaluate-only simulates nothing)";
    return label + "  MISSING  " + job->error;
  }
  std::error_code ec;
  fs::remove_all(job->dir, ec);
  fs::create_directories(job->dir, ec);
  std::vector<std::string> argv{options.omnilivo_exe,
                                "simulate",
                                job->scenario->path,
                                "-o",
                                job->dir,
                                "--size",
                                spec.size,
                                "--seed",
                                std::to_string(job->seed),
                                "--quiet"};
  argv.insert(argv.end(), spec.simulate_args.begin(), spec.simulate_args.end());
  auto child = runChild(argv, job->dir + "/simulate.log", job->dir + "/simulate.err");
  if (!child || !child->ok()) {
    job->error =
        "simulation failed (" +
        (child ? child->describe() + ", see " + job->dir + "/simulate.err" : child.error()) + ")";
    return label + "  FAILED  " + job->error;
  }
  job->wall_s = child->wall_s;
  // The marker last: a sequence without it is incomplete and simulated again.
  std::ofstream(job->dir + "/" + kSimulateTimeFile) << child->wall_s << "\n";
  std::ofstream(job->dir + "/" + kCompleteMarker) << kSimulatorVersion << "\n";
  return label + "  " + formatNumber("%.1f s", child->wall_s) + "  " + job->dir;
}

// One run per (scenario, variant, seed) in the spec's order, on its sequence (whose simulation
// error, if any, is the run's).
std::vector<SuiteRunResult> planRuns(const SuiteSpec& spec, const std::string& out_dir,
                                     const SequencePlan& sequences) {
  std::vector<SuiteRunResult> runs;
  for (const SuiteScenario& scenario : spec.scenarios) {
    for (const std::string& variant : scenario.variants) {
      for (uint64_t seed : spec.seeds) {
        SuiteRunResult r;
        r.id = {scenario.name, variant, seed};
        r.run_dir =
            out_dir + "/runs/" + scenario.name + "/" + variant + "/seed" + std::to_string(seed);
        const SequenceJob& seq = sequences.jobs[sequences.index_of.at({scenario.name, seed})];
        r.sequence_dir = seq.dir;
        r.error = seq.error;
        r.simulate_wall_s = seq.wall_s;
        r.simulate_cached = seq.cached;
        runs.push_back(r);
      }
    }
  }
  return runs;
}

// The variant's merged preset into RUN/preset.yaml, then `omnilivo run` with it on the sequence
// (which writes the resolved configuration to RUN/config.yaml).
void runVariant(const SuiteSpec& spec, const SuiteRunOptions& options, SuiteRunResult* r) {
  auto config =
      mergeVariantConfig(spec.base_config, spec.variant(r->id.variant)->config_overlay_yaml);
  if (!config) {
    r->error = config.error();
    return;
  }
  std::ofstream(r->run_dir + "/preset.yaml") << *config << "\n";
  auto child = runChild({options.omnilivo_exe, "run", r->sequence_dir + "/sequence.bag", "--calib",
                         r->sequence_dir + "/calib.yaml", "--config", r->run_dir + "/preset.yaml",
                         "-o", r->run_dir, "--quiet"},
                        r->run_dir + "/run.log", r->run_dir + "/run.err");
  if (!child) {
    r->error = child.error();
    return;
  }
  r->wall_s = child->wall_s;
  r->peak_rss_mb = child->peak_rss_mb;
  if (!child->ok()) {
    r->error = "omnilivo run: " + child->describe() + " (see " + r->run_dir + "/run.err)";
  }
}

// evaluate_only: the run recorded in its directory; else a fresh directory and the run itself
// (skipped when its sequence failed).
void makeRun(const SuiteSpec& spec, const SuiteRunOptions& options, const std::string& build,
             SuiteRunResult* r) {
  if (options.evaluate_only) {
    if (r->error.empty()) {
      const Status recorded = readRecordedRun(r);
      if (!recorded.ok()) r->error = recorded.error();
    }
    return;
  }
  std::error_code ec;
  fs::remove_all(r->run_dir, ec);
  fs::create_directories(r->run_dir, ec);
  r->build = build;
  if (r->error.empty()) runVariant(spec, options, r);
}

const SuiteScenario* scenarioNamed(const SuiteSpec& spec, const std::string& name) {
  const SuiteScenario* scenario = nullptr;
  for (const SuiteScenario& s : spec.scenarios) {
    if (s.name == name) scenario = &s;
  }
  return scenario;
}

// "<label>  ok|FAILED: <verdict>  [ATE <rmse> m]  <wall> s  [RTF run <factor>]"
std::string runLogLine(const SuiteRunResult& r) {
  std::string line = r.id.label() + "  " + (r.passed ? "ok" : "FAILED: " + r.verdict);
  if (!std::isnan(r.ate_rmse_m)) line += "  ATE " + formatNumber("%.4f m", r.ate_rmse_m);
  line += "  " + formatNumber("%.1f s", r.wall_s);
  if (std::isfinite(r.rtf_run)) line += "  RTF run " + formatNumber("%.2f", r.rtf_run);
  return line;
}

// Makes one run, evaluates it against its scenario's thresholds and returns the log line.
std::string makeAndEvaluateRun(const SuiteSpec& spec, const SuiteRunOptions& options,
                               const std::string& build, SuiteRunResult* r) {
  makeRun(spec, options, build, r);
  evaluateSuiteRun(scenarioNamed(spec, r->id.scenario)->thresholdsFor(r->id.variant), r);
  return runLogLine(*r);
}

std::vector<std::string> failedRuns(const std::vector<SuiteRunResult>& runs) {
  std::vector<std::string> failed;
  for (const SuiteRunResult& r : runs) {
    if (!r.passed) failed.push_back(r.id.label() + ": " + r.verdict);
  }
  return failed;
}

}  // namespace

Result<std::string> sequenceCacheName(const SuiteScenario& scenario, const std::string& size,
                                      uint64_t seed, const std::vector<std::string>& sim_args) {
  auto text = readText(scenario.path);
  if (!text) return Error{text.error()};
  uint64_t h = hashScenarioFile(scenario.path, *text, 1469598103934665603ull);
  // A `base:` scenario (and its scene) is part of the scenario too.
  const std::string base = referencedPath(scenario.path, *text, "base");
  if (!base.empty()) {
    auto base_text = readText(base);
    if (!base_text) return Error{scenario.path + ": key 'base': " + base_text.error()};
    h = hashScenarioFile(base, *base_text, h);
  }
  h = fnv1a(size + "/" + std::to_string(seed) + "/" + kSimulatorVersion, h);
  for (const std::string& a : sim_args) h = fnv1a("/" + a, h);
  char key[32];
  std::snprintf(key, sizeof(key), "%016" PRIx64, h);
  return scenario.name + "-" + size + "-seed" + std::to_string(seed) + "-" +
         std::string(key).substr(0, 12);
}

std::string buildId(const std::string& path) {
  auto bytes = readText(path);
  if (!bytes) return "unknown";
  char key[32];
  std::snprintf(key, sizeof(key), "%016" PRIx64, fnv1a(*bytes));
  return std::string(key).substr(0, 12);
}

Result<SuiteResult> runSuite(const SuiteSpec& spec, const SuiteRunOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (!options.evaluate_only && !fs::exists(options.omnilivo_exe)) {
    return Error{options.omnilivo_exe + ": the omnilivo executable does not exist"};
  }
  const std::string build = options.evaluate_only ? "" : buildId(options.omnilivo_exe);
  const std::string cache_dir = cacheDirOf(options);
  const Status dirs = createSuiteDirs(options, cache_dir);
  if (!dirs.ok()) return Error{dirs.error()};
  SuiteResult result;
  result.spec = spec;
  result.evaluate_only = options.evaluate_only;
  result.jobs = options.jobs > 0 ? options.jobs : std::max(1u, std::thread::hardware_concurrency());

  auto sequences = planSequences(spec, cache_dir);
  if (!sequences) return Error{sequences.error()};
  runPool(
      sequences->jobs.size(), result.jobs,
      [&](size_t i) { return simulateIntoCache(spec, options, &sequences->jobs[i]); }, options.log);

  result.runs = planRuns(spec, options.out_dir, *sequences);
  runPool(
      result.runs.size(), result.jobs,
      [&](size_t i) { return makeAndEvaluateRun(spec, options, build, &result.runs[i]); },
      options.log);

  result.failed = failedRuns(result.runs);
  result.failed_relations = failedGates(checkRelations(result));
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace omnilivo
