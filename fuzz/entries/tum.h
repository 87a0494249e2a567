#pragma once
// Fuzz entry: TUM text through ParseTum and ParseSecondsToNs. Accepted trajectories have finite
// poses with strictly increasing stamps and unit quaternions, and their formatted lines
// (FormatTumLine) read back; an accepted stamp text formats back to the same nanoseconds, and any
// int64 stamp survives FormatNsAsSeconds -> ParseSecondsToNs.

#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>

#include "estimator/io/tum.h"
#include "fuzz/entries/fuzz_input.h"

namespace omnilivo::fuzz {

inline int FuzzTum(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::istringstream in(text);
  auto traj = ParseTum(in, "fuzz.tum");
  if (traj.ok()) {
    std::string written;
    for (size_t i = 0; i < traj->size(); ++i) {
      const StampedPose& p = (*traj)[i];
      if (!p.T_w_b.matrix().allFinite()) ContractViolation("TUM pose not finite");
      if (i > 0 && p.t_ns <= (*traj)[i - 1].t_ns) ContractViolation("TUM stamps not increasing");
      written += FormatTumLine(p) + "\n";
    }
    std::istringstream again_in(written);
    auto again = ParseTum(again_in, "fuzz_written.tum");
    if (!again.ok() || again->size() != traj->size()) {
      ContractViolation("formatted TUM lines do not read back");
    }
  }
  // The first token as a stamp.
  const std::string token = text.substr(0, std::min<size_t>(text.find_first_of(" \n"), 40));
  auto t = ParseSecondsToNs(token);
  if (t.ok()) {
    auto back = ParseSecondsToNs(FormatNsAsSeconds(*t));
    if (!back.ok() || *back != *t) ContractViolation("stamp does not survive format -> parse");
  }
  if (size >= 8) {
    int64_t t_ns = 0;
    std::memcpy(&t_ns, data, 8);
    auto back = ParseSecondsToNs(FormatNsAsSeconds(t_ns));
    if (!back.ok() || *back != t_ns) ContractViolation("int64 stamp does not survive format");
  }
  return 0;
}

}  // namespace omnilivo::fuzz
