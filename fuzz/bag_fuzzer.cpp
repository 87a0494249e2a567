// libFuzzer target bag_fuzzer: the entry point and its contract are in fuzz/entries/bag.h.
#include <cstddef>
#include <cstdint>

#include "fuzz/entries/bag.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return omnilivo::fuzz::fuzzBag(data, size);
}
