#pragma once
// A validation suite as plain data: scenarios x estimator variants x seeds, each run being
// simulate (or reuse the cached sequence) -> `omnilivo run` -> evaluate against ground truth,
// with pass/fail thresholds declared per scenario. Filled from YAML by loadSuiteYaml.
//
// Suite file (paths relative to the suite file):
//   name: smoke
//   size: ci                      # ci | full: the scenarios' duration
//   seeds: [1, 2]                 # the scenario seed is replaced by each
//   config: ../../estimator/config/sim.yaml   # base estimator preset for every variant
//   variants:                     # in column order; `config` is merged over the base preset
//     - name: full
//     - name: lio
//       config: {vision: {enabled: false}}
//   scenarios:
//     - scenario: ../../scenes/scenarios/turning.yaml
//       variants: [full, lio]     # optional subset (default: all)
//       ate_rmse_m: 0.10          # a run fails above this SE3-aligned ATE RMSE
//       max_failures: 0           # and with more failed frames than this
//   nees: false                   # also compute NEES over time (Monte Carlo suites)
//   relations:                    # expected orderings of the ATE, reported
//     - {on: turning, order: [full, w/o cvtm]}   # on every `turning` row: full <= w/o cvtm
//     - {on: all, order: [full, 2-cam, 1-cam]}   # `all`: every row; a chain of <=
//     - {on: corridor, order: [full, lio], gate: true}   # gated: a row where it does not hold
//                                 # fails the suite like a missed bound (exit status 2)
//                                 # (`on` is a scenario's motion: its name without "_<scene>")
//   simulate:                     # optional `omnilivo simulate` overrides (part of the cache key)
//     max_width: 320              #   cameras scaled down to this width
//     image_scale: 0.5            #   or by this factor
//     lidar_points: 10000         #   LiDAR points per scan
//     duration_s: 10              #   shorter than the size's duration
//     msaa: 0                     #   render anti-aliasing samples (scene default otherwise)

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "estimator/core/status.h"

namespace omnilivo {

struct SuiteThresholds {
  double ate_rmse_m = std::numeric_limits<double>::infinity();
  int64_t max_failures = 0;  // frames that failed (see suite_run.h) allowed per run
};

struct SuiteScenario {
  std::string path;  // scenario YAML, absolute or relative to the working directory
  std::string name;  // the scenario's own name (from its YAML)
  // The stem of the scenario's scene file ("cupola"; "" when it has none).
  std::string scene;
  std::vector<std::string> variants;  // the variants run on it (names from SuiteSpec)
  SuiteThresholds thresholds;
  // ate_rmse_m_by_variant: a bound of its own for some variants (e.g. `full` tighter than the
  // scenario's, so that CI gates on what the cameras add); the others use thresholds.ate_rmse_m.
  std::map<std::string, double> ate_rmse_m_by_variant;

  /// The motion of the scenario: its name without the "_<scene>" suffix ("turning" of
  /// "turning_construction"), the first column of the suite's tables.
  std::string motion() const {
    const std::string suffix = "_" + scene;
    if (!scene.empty() && name.size() > suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      return name.substr(0, name.size() - suffix.size());
    }
    return name;
  }

  /// The thresholds of one variant's runs.
  SuiteThresholds thresholdsFor(const std::string& variant) const {
    SuiteThresholds t = thresholds;
    auto it = ate_rmse_m_by_variant.find(variant);
    if (it != ate_rmse_m_by_variant.end()) t.ate_rmse_m = it->second;
    return t;
  }
};

struct SuiteVariant {
  std::string name;
  std::string config_overlay_yaml;  // YAML map merged over the base preset ("" = none)
};

/// An ordering the paper expects of the ATE: on every row whose motion is `on` ("all": every
/// row), mean ATE over seeds of order[0] <= order[1] <= ... (validation/suite/suite_relations.h).
struct SuiteRelation {
  std::string on;
  std::vector<std::string> order;  // variant names, at least two
  // Reported only (false), or a gate: a row where the relation is evaluated and does not hold
  // fails the suite. A gated relation needs a row that runs every variant of its order.
  bool gate = false;
  /// "full <= w/o cvtm on turning"
  std::string label() const;
};

struct SuiteSpec {
  std::string source;  // the suite file
  std::string name;
  std::string size = "ci";  // "ci" | "full"
  std::vector<uint64_t> seeds{1};
  std::string base_config;  // estimator preset; "" = built-in defaults
  std::vector<SuiteVariant> variants;
  std::vector<SuiteScenario> scenarios;
  bool nees = false;
  std::vector<std::string> simulate_args;  // extra `omnilivo simulate` arguments, from `simulate`
  std::vector<SuiteRelation> relations;

  const SuiteVariant* variant(const std::string& name) const;
};

/// Reads a suite file. Errors name the file, the key and the value (unknown variant in a
/// scenario's list, empty seeds, duplicate names, a size other than ci/full, unknown keys).
Result<SuiteSpec> loadSuiteYaml(const std::string& path);
Result<SuiteSpec> parseSuiteYaml(const std::string& yaml_text, const std::string& source,
                                 const std::string& base_dir);

/// The base preset with the variant's overlay merged in (maps merged key by key, any other
/// value replaced), as YAML text ready to be written as the run's preset.
Result<std::string> mergeVariantConfig(const std::string& base_config_path,
                                       const std::string& overlay_yaml);

}  // namespace omnilivo
