#pragma once
// The Monte Carlo consistency part of a suite's results: per (scenario, variant) the ANEES over
// time across the seeds' runs (validation/metrics/nees_series.h aggregateNees) with its chi-square
// band, as a Markdown table and as JSON (the per-step series, for the report's plot).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "validation/metrics/nees_series.h"
#include "validation/suite/suite_runner.h"

namespace omnilivo {

struct SuiteNeesCell {
  std::string scenario;
  std::string variant;
  int runs_total = 0;                 // runs of the cell
  std::vector<std::string> left_out;  // "label: why" of runs without NEES
  MonteCarloNees mc;                  // over the runs with NEES
  // The runs' alignment (suite_run.h, from each run's tilt gauge; one variant shares a config).
  NeesAlignment alignment = NeesAlignment::kYawPosition;
};

/// One cell per (scenario, variant) in the spec's order.
std::vector<SuiteNeesCell> suiteNees(const SuiteResult& result);

std::string suiteNeesMarkdown(const std::vector<SuiteNeesCell>& cells);
nlohmann::json suiteNeesJson(const std::vector<SuiteNeesCell>& cells);

}  // namespace omnilivo
