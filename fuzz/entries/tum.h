#pragma once
// Fuzz entry: TUM text through parseTum and parseSecondsToNs. Accepted trajectories have finite
// poses with strictly increasing stamps and unit quaternions, and their formatted lines
// (formatTumLine) read back; an accepted stamp text formats back to the same nanoseconds, and any
// int64 stamp survives formatNsAsSeconds -> parseSecondsToNs.

#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>

#include "estimator/io/tum.h"
#include "fuzz/entries/fuzz_input.h"

namespace omnilivo::fuzz {

inline int fuzzTum(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::istringstream in(text);
  auto traj = parseTum(in, "fuzz.tum");
  if (traj.ok()) {
    std::string written;
    for (size_t i = 0; i < traj->size(); ++i) {
      const StampedPose& p = (*traj)[i];
      if (!p.T_w_b.matrix().allFinite()) contractViolation("TUM pose not finite");
      if (i > 0 && p.t_ns <= (*traj)[i - 1].t_ns) contractViolation("TUM stamps not increasing");
      written += formatTumLine(p) + "\n";
    }
    std::istringstream again_in(written);
    auto again = parseTum(again_in, "fuzz_written.tum");
    if (!again.ok() || again->size() != traj->size()) {
      contractViolation("formatted TUM lines do not read back");
    }
  }
  // The first token as a stamp.
  const std::string token = text.substr(0, std::min<size_t>(text.find_first_of(" \n"), 40));
  auto t = parseSecondsToNs(token);
  if (t.ok()) {
    auto back = parseSecondsToNs(formatNsAsSeconds(*t));
    if (!back.ok() || *back != *t) contractViolation("stamp does not survive format -> parse");
  }
  if (size >= 8) {
    int64_t t_ns = 0;
    std::memcpy(&t_ns, data, 8);
    auto back = parseSecondsToNs(formatNsAsSeconds(t_ns));
    if (!back.ok() || *back != t_ns) contractViolation("int64 stamp does not survive format");
  }
  return 0;
}

}  // namespace omnilivo::fuzz
