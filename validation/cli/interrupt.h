#pragma once
// SIGINT / SIGTERM for long-running subcommands. While an InterruptGuard lives, the first SIGINT
// or SIGTERM only records the signal; the command polls interrupted() between measurements,
// stops reading, and flushes and closes what it has written. A second signal terminates the
// process as usual (the handler resets itself). After an interrupted run the command exits with
// interruptExitCode(signal) = 128 + signal (130 for SIGINT, 143 for SIGTERM, as shells report).

namespace omnilivo::cli {

class InterruptGuard {
 public:
  /// Installs the handlers (and clears a signal recorded by an earlier guard).
  InterruptGuard();
  /// Restores the handlers that were installed before.
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  bool interrupted() const { return signal() != 0; }
  /// The signal received (SIGINT or SIGTERM), 0 if none.
  int signal() const;
};

/// "SIGINT", "SIGTERM" (else "a signal").
const char* signalName(int signal);
inline int interruptExitCode(int signal) { return 128 + signal; }

}  // namespace omnilivo::cli
