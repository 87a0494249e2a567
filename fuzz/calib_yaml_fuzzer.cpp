// libFuzzer target calib_yaml_fuzzer: the entry point and its contract are in
// fuzz/entries/calib_yaml.h.
#include <cstddef>
#include <cstdint>

#include "fuzz/entries/calib_yaml.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return omnilivo::fuzz::fuzzCalibYaml(data, size);
}
