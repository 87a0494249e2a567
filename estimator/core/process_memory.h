#pragma once
// The process's resident memory, for the run's memory report (never used by the estimate).

#include <cstdint>

namespace omnilivo {

/// Current resident set size in bytes (Linux /proc/self/statm); -1 where it cannot be read.
int64_t residentSetBytes();
/// Peak resident set size of the process so far in bytes (getrusage); -1 where unknown.
int64_t peakResidentSetBytes();

}  // namespace omnilivo
