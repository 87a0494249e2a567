// libFuzzer target scenario_yaml_fuzzer: the entry point and its contract are in
// fuzz/entries/scenario_yaml.h.
#include <cstddef>
#include <cstdint>

#include "fuzz/entries/scenario_yaml.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return omnilivo::fuzz::fuzzScenarioYaml(data, size);
}
