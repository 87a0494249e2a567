// libFuzzer target decoders_fuzzer: the entry point and its contract are in
// fuzz/entries/decoders.h.
#include <cstddef>
#include <cstdint>

#include "fuzz/entries/decoders.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return omnilivo::fuzz::fuzzDecoders(data, size);
}
