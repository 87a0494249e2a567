// libFuzzer target tum_fuzzer: the entry point and its contract are in fuzz/entries/tum.h.
#include <cstddef>
#include <cstdint>

#include "fuzz/entries/tum.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return omnilivo::fuzz::fuzzTum(data, size);
}
