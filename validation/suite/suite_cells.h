#pragma once
// One figure of a suite's runs gathered per (scenario, variant) over seeds: the cells of the
// tables (suite_tables.cpp) and the means the declared relations compare (suite_relations.cpp),
// one definition so that a relation and the table it is read from cannot disagree.

#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "validation/suite/suite_runner.h"

namespace omnilivo {

struct SuiteCell {
  std::vector<double> values;  // one per seed that produced a finite figure
  int runs = 0;
  int failed = 0;
  /// Mean of the finite figures; NaN when there are none.
  double mean() const {
    double s = 0.0;
    for (double v : values) s += v;
    return values.empty() ? std::numeric_limits<double>::quiet_NaN()
                          : s / static_cast<double>(values.size());
  }
  /// Population standard deviation over seeds (0 for fewer than two).
  double spread() const {
    if (values.size() < 2) return 0.0;
    const double m = mean();
    double s = 0.0;
    for (double v : values) s += (v - m) * (v - m);
    return std::sqrt(s / static_cast<double>(values.size()));
  }
};

using SuiteCells = std::map<std::string, std::map<std::string, SuiteCell>>;

/// cells[scenario][variant] of figure(run) over the runs (NaN figures are left out).
template <typename Fn>
SuiteCells collectSuiteCells(const SuiteResult& result, Fn figure) {
  SuiteCells cells;
  for (const SuiteRunResult& run : result.runs) {
    SuiteCell& c = cells[run.id.scenario][run.id.variant];
    ++c.runs;
    if (!run.passed) ++c.failed;
    const double v = figure(run);
    if (std::isfinite(v)) c.values.push_back(v);
  }
  return cells;
}

/// The mean of cells[scenario][variant]; NaN when that cell is missing or has no figure.
inline double cellMean(const SuiteCells& cells, const std::string& scenario,
                       const std::string& variant) {
  const auto row = cells.find(scenario);
  if (row == cells.end()) return std::numeric_limits<double>::quiet_NaN();
  const auto cell = row->second.find(variant);
  return cell == row->second.end() ? std::numeric_limits<double>::quiet_NaN() : cell->second.mean();
}

}  // namespace omnilivo
