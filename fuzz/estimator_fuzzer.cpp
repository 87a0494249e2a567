// libFuzzer target estimator_fuzzer: the entry point and its contract are in
// fuzz/entries/estimator.h.
#include <cstddef>
#include <cstdint>

#include "fuzz/entries/estimator.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return omnilivo::fuzz::fuzzEstimator(data, size);
}
