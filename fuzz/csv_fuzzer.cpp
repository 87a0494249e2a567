// libFuzzer target csv_fuzzer: the entry point and its contract are in fuzz/entries/csv.h.
#include <cstddef>
#include <cstdint>

#include "fuzz/entries/csv.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return omnilivo::fuzz::fuzzCsv(data, size);
}
