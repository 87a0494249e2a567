#pragma once
// The suite's exposure table: per scenario and variant, each camera's mean |error| of
// tau_c / tau_0 against the simulator's t_0 / t_c over the checked frames
// (validation/metrics/exposure_ratio.h), with the share of those frames within 5%; over seeds, the
// mean of the runs' means and the pooled share. Empty when no run has exposure figures.

#include <string>

#include <nlohmann/json.hpp>

#include "validation/suite/suite_runner.h"

namespace omnilivo {

std::string exposureMarkdown(const SuiteResult& result);

/// One run's exposure figures (results.json, the runs' "exposure_ratio").
nlohmann::json exposureRunJson(const SuiteRunResult& run);

}  // namespace omnilivo
