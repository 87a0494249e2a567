#pragma once
// Fuzz entry: scenario YAML text through parseScenarioYaml; an accepted scenario written back
// with scenarioToYaml must read back (the header's promise).

#include <cstdint>
#include <string>

#include "fuzz/entries/fuzz_input.h"
#include "sim/scenario/scenario_yaml.h"

namespace omnilivo::fuzz {

inline int fuzzScenarioYaml(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto scenario = parseScenarioYaml(text, "fuzz_scenario.yaml", "/nonexistent");
  if (!scenario.ok()) {
    if (scenario.error().empty()) contractViolation("scenario error without a message");
    return 0;
  }
  auto again = parseScenarioYaml(scenarioToYaml(*scenario), "fuzz_scenario_written.yaml");
  if (!again.ok()) contractViolation("written scenario does not read back");
  return 0;
}

}  // namespace omnilivo::fuzz
