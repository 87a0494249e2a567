#pragma once
// Runs a suite: every (scenario, seed) sequence is simulated once into a cache keyed by the
// scenario file, its scene file, the seed, the size and the simulator version (reused when
// present and complete), then every (scenario, variant, seed) run is `omnilivo run` on it with
// the variant's merged preset, then evaluated (validation/suite/suite_run.h). Simulations and
// runs are child processes of the `omnilivo` executable, `jobs` at a time.
//
// With evaluate_only nothing is simulated or run (see SuiteRunOptions).
//
// Layout of the output directory:
//   DIR/runs/<scenario>/<variant>/seed<k>/   preset.yaml (the variant's merged preset), config.yaml
//                                             (as the run resolved it), run.log, run.err,
//                                             trajectory.tum, frames.csv, maps, metrics.json,
//                                             errors.csv, ...
//   CACHE/<scenario>-<size>-seed<k>-<key>/     sequence.bag, calib.yaml, groundtruth.tum, ...

#include <functional>
#include <string>
#include <vector>

#include "estimator/core/status.h"
#include "validation/suite/suite_run.h"
#include "validation/suite/suite_spec.h"

namespace omnilivo {

/// Bumped whenever the simulator's output for the same scenario and seed changes, so that
/// cached sequences of an older simulator are not reused.
inline constexpr const char* kSimulatorVersion = "omnilivo-sim-1";

struct SuiteRunOptions {
  std::string out_dir;
  std::string cache_dir;     // "" = DIR/cache
  std::string omnilivo_exe;  // the program that simulates and runs (normally this one)
  int jobs = 0;              // 0 = one per hardware thread
  /// Simulate and run nothing: evaluate the runs already in DIR/runs (each needs the
  /// metrics.json of its earlier evaluation, whose run time and peak memory are kept) against
  /// the cached sequences, and tabulate them. To re-tabulate with newer table code, or to
  /// gather seeds run by several invocations into one table (results.md lists the builds).
  bool evaluate_only = false;
  /// One line per finished step: "[<done>/<count>] " and the step's line (simulated or cached
  /// sequence; a run's label, ok or its verdict, ATE, wall time, real-time factor).
  std::function<void(const std::string& line)> log;
};

struct SuiteResult {
  SuiteSpec spec;
  std::vector<SuiteRunResult> runs;  // in (scenario, variant, seed) order of the spec
  double wall_s = 0.0;
  int jobs = 1;
  bool evaluate_only = false;       // SuiteRunOptions::evaluate_only
  std::vector<std::string> failed;  // labels of runs that missed their thresholds or failed
  // Gated relations that do not hold (suite_relations.h failedGates), one line each.
  std::vector<std::string> failed_relations;

  bool passed() const { return failed.empty() && failed_relations.empty(); }
};

/// The cache directory name of a sequence (stable across runs; changes with the scenario file,
/// its scene file, its `base:` scenario file and that one's scene, the seed, the size, the
/// simulate arguments or kSimulatorVersion).
Result<std::string> sequenceCacheName(const SuiteScenario& scenario, const std::string& size,
                                      uint64_t seed, const std::vector<std::string>& sim_args = {});

/// A content hash of a file (the omnilivo executable: which build made a run), 12 hex digits;
/// "unknown" when unreadable.
std::string buildId(const std::string& path);

/// Runs the whole suite. Errors only for problems that stop everything (output directory not
/// writable, executable missing); a run that fails is a failed entry of the result.
Result<SuiteResult> runSuite(const SuiteSpec& spec, const SuiteRunOptions& options);

}  // namespace omnilivo
