#pragma once
// The suite's results as the paper's tables: ATE RMSE (rows scenario / scene, columns variant, mean
// over seeds with the spread, best per row in bold), time and memory per variant, colored map
// points per scenario and variant, the real-time factors, and for NEES suites the Monte Carlo
// ANEES with its chi-square band (validation/suite/suite_nees.h); as Markdown and as JSON (every
// run's figures included).

#include <string>

#include <nlohmann/json.hpp>

#include "validation/suite/suite_runner.h"

namespace omnilivo {

std::string suiteMarkdown(const SuiteResult& result);
nlohmann::json suiteJson(const SuiteResult& result);

/// Writes DIR/results.md and DIR/results.json.
Status writeSuiteTables(const SuiteResult& result, const std::string& out_dir);

}  // namespace omnilivo
