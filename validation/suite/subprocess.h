#pragma once
// Runs a child process (no shell) with stdout and stderr sent to files, waits for it, and
// reports its exit status, wall time and peak resident memory (wait4's rusage of that child).
// Used by the suite runner to run `omnilivo simulate` / `omnilivo run` in parallel.

#include <string>
#include <vector>

#include "estimator/core/status.h"

namespace omnilivo {

struct ChildResult {
  int exit_code = -1;   // the child's exit status; -1 when it was killed by a signal
  int term_signal = 0;  // the signal that ended it (0 when it exited)
  double wall_s = 0.0;
  double peak_rss_mb = 0.0;  // ru_maxrss of the child

  bool ok() const { return exit_code == 0; }
  /// "exit 1", "killed by signal 9 (Killed)", "ok".
  std::string describe() const;
};

/// Runs argv[0] (a path, not searched in PATH) with argv. stdout/stderr go to the given files
/// (truncated; "" keeps the parent's). Errors: empty argv, a log file that cannot be opened, a
/// program that cannot be started.
Result<ChildResult> runChild(const std::vector<std::string>& argv, const std::string& stdout_path,
                             const std::string& stderr_path);

/// The running program's own executable (/proc/self/exe), or an error.
Result<std::string> selfExecutable();

}  // namespace omnilivo
