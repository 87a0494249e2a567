#pragma once
// Wall-clock seconds for the simulator's timing reports (never used for simulated time).

#include <chrono>

namespace omnilivo::sim_clock {

inline double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace omnilivo::sim_clock
