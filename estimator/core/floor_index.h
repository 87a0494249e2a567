#pragma once
// floor(x) as an integer cell index, for the per-point voxel keys of the hot loops: std::floor is
// a libm call on baseline x86-64 (no SSE4.1 roundsd), three per point; this is a truncation and
// a compare. Exact for finite |x| < 2^62 (the callers bound their coordinates far below).

#include <cstdint>

namespace omnilivo {

inline int64_t floorIndex(double x) {
  const int64_t i = static_cast<int64_t>(x);  // truncates towards zero
  return i - (static_cast<double>(i) > x ? 1 : 0);
}

}  // namespace omnilivo
