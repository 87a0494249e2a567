#include "validation/suite_tables.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

namespace omnilivo {
namespace {

struct Cell {
  std::vector<double> values;  // one per seed that produced a figure
  int runs = 0;
  int failed = 0;
  double mean() const {
    double s = 0.0;
    for (double v : values) s += v;
    return values.empty() ? std::numeric_limits<double>::quiet_NaN() : s / values.size();
  }
  double spread() const {  // population std over seeds
    if (values.size() < 2) return 0.0;
    const double m = mean();
    double s = 0.0;
    for (double v : values) s += (v - m) * (v - m);
    return std::sqrt(s / values.size());
  }
};

std::string Fmt(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), fmt, v);
  return buf;
}

// cells[scenario][variant] of one figure of the runs (NaN figures are left out).
template <typename Fn>
std::map<std::string, std::map<std::string, Cell>> Collect(const SuiteResult& r, Fn figure) {
  std::map<std::string, std::map<std::string, Cell>> cells;
  for (const SuiteRunResult& run : r.runs) {
    Cell& c = cells[run.id.scenario][run.id.variant];
    ++c.runs;
    if (!run.passed) ++c.failed;
    const double v = figure(run);
    if (std::isfinite(v)) c.values.push_back(v);
  }
  return cells;
}

std::string MarkdownRow(const std::vector<std::string>& cells) {
  std::string s = "|";
  for (const std::string& c : cells) s += " " + c + " |";
  return s + "\n";
}

std::string Separator(size_t n) {
  std::string s = "|";
  for (size_t i = 0; i < n; ++i) s += i == 0 ? ":---|" : "---:|";
  return s + "\n";
}

}  // namespace

std::string SuiteMarkdown(const SuiteResult& result) {
  const SuiteSpec& spec = result.spec;
  std::ostringstream md;
  md << "# Suite `" << spec.name << "` (" << spec.size << " size, seeds";
  for (uint64_t s : spec.seeds) md << " " << s;
  md << ")\n\n";
  md << (result.passed() ? "All " + std::to_string(result.runs.size()) + " runs passed"
                         : std::to_string(result.failed.size()) + " of " +
                               std::to_string(result.runs.size()) + " runs FAILED")
     << "; wall time " << Fmt("%.1f", result.wall_s) << " s with " << result.jobs << " jobs.\n\n";

  std::vector<std::string> header{"scenario"};
  for (const SuiteVariant& v : spec.variants) header.push_back(v.name);

  md << "## ATE RMSE (m, SE3-aligned; mean ± std over seeds; best per row in bold)\n\n";
  md << MarkdownRow(header) << Separator(header.size());
  const auto ate = Collect(result, [](const SuiteRunResult& r) { return r.ate_rmse_m; });
  for (const SuiteScenario& sc : spec.scenarios) {
    const auto& row = ate.at(sc.name);
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [variant, cell] : row) {
      if (!cell.values.empty() && cell.failed == 0) best = std::min(best, cell.mean());
    }
    std::vector<std::string> cells{sc.name};
    for (const SuiteVariant& v : spec.variants) {
      auto it = row.find(v.name);
      if (it == row.end()) {
        cells.push_back("–");
        continue;
      }
      const Cell& c = it->second;
      std::string text = c.values.empty() ? "fail" : Fmt("%.4f", c.mean());
      if (c.values.size() > 1) text += " ± " + Fmt("%.4f", c.spread());
      if (c.failed > 0 && !c.values.empty()) text += " (" + std::to_string(c.failed) + " fail)";
      if (!c.values.empty() && c.failed == 0 && c.mean() == best) text = "**" + text + "**";
      cells.push_back(text);
    }
    md << MarkdownRow(cells);
  }

  md << "\n## Time and memory per variant (frames with a pose)\n\n";
  md << MarkdownRow({"variant", "frame ms (mean)", "frame ms (p95)", "peak MB", "runs"})
     << Separator(5);
  for (const SuiteVariant& v : spec.variants) {
    double mean = 0.0, p95 = 0.0, peak = 0.0;
    int n = 0;
    for (const SuiteRunResult& r : result.runs) {
      if (r.id.variant != v.name || r.frames == 0) continue;
      mean += r.frame_ms_mean;
      p95 = std::max(p95, r.frame_ms_p95);
      peak = std::max(peak, r.peak_rss_mb);
      ++n;
    }
    if (n == 0) continue;
    md << MarkdownRow(
        {v.name, Fmt("%.2f", mean / n), Fmt("%.2f", p95), Fmt("%.1f", peak), std::to_string(n)});
  }

  md << "\n## Colored map points (mean over seeds)\n\n";
  md << MarkdownRow(header) << Separator(header.size());
  const auto colored = Collect(
      result, [](const SuiteRunResult& r) { return static_cast<double>(r.colored_points); });
  for (const SuiteScenario& sc : spec.scenarios) {
    std::vector<std::string> cells{sc.name};
    for (const SuiteVariant& v : spec.variants) {
      auto it = colored.at(sc.name).find(v.name);
      cells.push_back(it == colored.at(sc.name).end() || it->second.values.empty()
                          ? "–"
                          : Fmt("%.0f", it->second.mean()));
    }
    md << MarkdownRow(cells);
  }

  if (!result.failed.empty()) {
    md << "\n## Failed runs\n\n";
    for (const std::string& f : result.failed) md << "- " << f << "\n";
  }
  return md.str();
}

nlohmann::json SuiteJson(const SuiteResult& result) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  nlohmann::json j;
  j["suite"] = result.spec.name;
  j["source"] = result.spec.source;
  j["size"] = result.spec.size;
  j["seeds"] = result.spec.seeds;
  j["wall_s"] = result.wall_s;
  j["jobs"] = result.jobs;
  j["passed"] = result.passed();
  j["failed"] = result.failed;
  j["nees"] = result.spec.nees;
  for (const SuiteVariant& v : result.spec.variants) j["variants"].push_back(v.name);
  for (const SuiteScenario& s : result.spec.scenarios) {
    j["scenarios"].push_back({{"name", s.name},
                              {"path", s.path},
                              {"ate_rmse_m_bound", num(s.thresholds.ate_rmse_m)},
                              {"max_failures", s.thresholds.max_failures}});
  }
  j["runs"] = nlohmann::json::array();
  for (const SuiteRunResult& r : result.runs) {
    j["runs"].push_back({{"label", r.id.label()},
                         {"scenario", r.id.scenario},
                         {"variant", r.id.variant},
                         {"seed", r.id.seed},
                         {"run_dir", r.run_dir},
                         {"sequence_dir", r.sequence_dir},
                         {"passed", r.passed},
                         {"verdict", r.verdict},
                         {"error", r.error},
                         {"ate_rmse_m", num(r.ate_rmse_m)},
                         {"ate_max_m", num(r.ate_max_m)},
                         {"rot_rmse_deg", num(r.rot_rmse_deg)},
                         {"matched_poses", r.matched_poses},
                         {"frames", r.frames},
                         {"failed_frames", r.failed_frames},
                         {"frame_ms_mean", num(r.frame_ms_mean)},
                         {"frame_ms_p95", num(r.frame_ms_p95)},
                         {"peak_rss_mb", num(r.peak_rss_mb)},
                         {"wall_s", r.wall_s},
                         {"colored_points", r.colored_points}});
  }
  return j;
}

Status WriteSuiteTables(const SuiteResult& result, const std::string& out_dir) {
  std::ofstream md(out_dir + "/results.md");
  md << SuiteMarkdown(result);
  if (!md) return Error{out_dir + "/results.md: cannot write"};
  std::ofstream json(out_dir + "/results.json");
  json << SuiteJson(result).dump(2) << "\n";
  if (!json) return Error{out_dir + "/results.json: cannot write"};
  return Status::Ok();
}

}  // namespace omnilivo
