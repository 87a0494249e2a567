#pragma once
// Fuzz entry: scenario YAML text through ParseScenarioYaml; an accepted scenario written back
// with ScenarioToYaml must read back (the header's promise).

#include <cstdint>
#include <string>

#include "fuzz/entries/fuzz_input.h"
#include "sim/scenario/scenario_yaml.h"

namespace omnilivo::fuzz {

inline int FuzzScenarioYaml(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto scenario = ParseScenarioYaml(text, "fuzz_scenario.yaml", "/nonexistent");
  if (!scenario.ok()) {
    if (scenario.error().empty()) ContractViolation("scenario error without a message");
    return 0;
  }
  auto again = ParseScenarioYaml(ScenarioToYaml(*scenario), "fuzz_scenario_written.yaml");
  if (!again.ok()) ContractViolation("written scenario does not read back");
  return 0;
}

}  // namespace omnilivo::fuzz
