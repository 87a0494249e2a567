#include "validation/cli/progress_bar.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace omnilivo::cli {
namespace {

std::string duration(double s) {
  char buf[32];
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 60) {
    std::snprintf(buf, sizeof(buf), "%.0f s", s);
  } else if (s < 3600) {
    std::snprintf(buf, sizeof(buf), "%d:%02d min", static_cast<int>(s) / 60,
                  static_cast<int>(s) % 60);
  } else {
    std::snprintf(buf, sizeof(buf), "%.1f h", s / 3600);
  }
  return buf;
}

}  // namespace

ProgressBar::ProgressBar(std::string label, bool enabled, std::FILE* out, int tty)
    : label_(std::move(label)),
      enabled_(enabled && out != nullptr),
      out_(out),
      tty_(tty < 0 ? (out != nullptr && isatty(fileno(out)) != 0) : tty > 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

std::string ProgressBar::format(const std::string& label, double done, double total,
                                double wall_seconds, int bar_width) {
  const double frac = total > 0 ? std::clamp(done / total, 0.0, 1.0) : 0.0;
  const int filled = static_cast<int>(std::lround(frac * bar_width));
  std::string bar(static_cast<size_t>(filled), '#');
  bar.append(static_cast<size_t>(bar_width - filled), '.');
  const double rate = wall_seconds > 0 ? done / wall_seconds : 0.0;
  const double eta = rate > 0 ? (total - done) / rate : -1.0;
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%s [%s] %3.0f%%  %.1f/%.1f s  %.2fx real time  ETA %s",
                label.c_str(), bar.c_str(), 100.0 * frac, done, total, rate,
                done >= total ? "0 s" : duration(eta).c_str());
  return buf;
}

void ProgressBar::draw(double done, double total, bool final_line) {
  const auto now = std::chrono::steady_clock::now();
  const double wall = std::chrono::duration<double>(now - start_).count();
  std::string line = format(label_, done, total, wall);
  if (!count_unit_.empty()) {
    char buf[96];
    std::snprintf(buf, sizeof(buf), "  %s %lld  %.1f/s", count_unit_.c_str(),
                  static_cast<long long>(count_),
                  wall > 0 ? static_cast<double>(count_) / wall : 0.0);
    line += buf;
  }
  if (tty_) {
    std::fprintf(out_, "\r%s   %s", line.c_str(), final_line ? "\n" : "");
    line_open_ = !final_line;
  } else {
    std::fprintf(out_, "%s\n", line.c_str());
  }
  std::fflush(out_);
  last_draw_ = now;
  drawn_ = true;
}

void ProgressBar::showCount(std::string unit) { count_unit_ = std::move(unit); }

void ProgressBar::update(double done, double total, int64_t count) {
  if (!enabled_ || finished_ || !(total > 0)) return;
  done_ = done;
  total_ = total;
  count_ = count;
  if (tty_) {
    const auto now = std::chrono::steady_clock::now();
    if (drawn_ && now - last_draw_ < std::chrono::milliseconds(200)) return;
    draw(done, total, false);
    return;
  }
  const int decile = static_cast<int>(std::floor(10.0 * std::clamp(done / total, 0.0, 1.0)));
  if (decile <= last_decile_ || decile >= 10) return;  // 100 % is finish()'s line
  last_decile_ = decile;
  draw(done, total, false);
}

void ProgressBar::endLine() {
  if (!line_open_) return;
  std::fprintf(out_, "\n");
  std::fflush(out_);
  line_open_ = false;
}

void ProgressBar::finish() {
  if (!enabled_ || finished_) return;
  finished_ = true;
  if (total_ > 0) draw(done_, total_, true);
}

}  // namespace omnilivo::cli
