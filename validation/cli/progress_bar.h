#pragma once
// A progress bar for long subcommands, on stderr (or any FILE*): the fraction of a total done
// (simulated seconds, frames...), the rate against wall time ("1.25x real time" when the unit is
// seconds of data) and the ETA. On a terminal it redraws one line with '\r' at most every
// 200 ms; otherwise (a log file, a pipe) it prints a line at every further 10 % of the total,
// so logs stay short. finish() ends the line (and prints the 100 % line if none was). With
// showCount the line also shows a count (frames...) and its rate against wall time.

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace omnilivo::cli {

class ProgressBar {
 public:
  /// `label` starts the line; `tty` < 0 detects a terminal with isatty(fileno(out)).
  explicit ProgressBar(std::string label, bool enabled = true, std::FILE* out = stderr,
                       int tty = -1);

  /// Appends "  <unit> <count>  <count per wall second>/s" to every line (count: update's).
  void showCount(std::string unit);
  /// `done` of `total` (same unit; total > 0); `count` for showCount. Cheap when nothing is drawn.
  void update(double done, double total, int64_t count = 0);
  /// Ends the terminal line now (before other output on the same stream); the next update draws
  /// on a new line. Nothing to do in a log.
  void endLine();
  /// Draws the final state and ends the line.
  void finish();

  /// The text of one progress line (no carriage return or newline).
  static std::string format(const std::string& label, double done, double total,
                            double wall_seconds, int bar_width = 24);

 private:
  void draw(double done, double total, bool final_line);

  std::string label_;
  bool enabled_;
  std::FILE* out_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  int last_decile_ = -1;
  bool drawn_ = false, finished_ = false, line_open_ = false;
  double done_ = 0.0, total_ = 0.0;
  std::string count_unit_;  // empty: no count shown
  int64_t count_ = 0;
};

}  // namespace omnilivo::cli
