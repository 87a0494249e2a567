#pragma once
// Wall-clock time for timing reports (stage times, simulator throughput); never simulated time.

#include <chrono>

namespace omnilivo {

using WallClock = std::chrono::steady_clock;

inline double secondsSince(WallClock::time_point t0) {
  return std::chrono::duration<double>(WallClock::now() - t0).count();
}

inline double msSince(WallClock::time_point t0) {
  return std::chrono::duration<double, std::milli>(WallClock::now() - t0).count();
}

}  // namespace omnilivo
