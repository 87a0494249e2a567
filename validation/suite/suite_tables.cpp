#include "validation/suite/suite_tables.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "validation/suite/suite_cells.h"
#include "validation/suite/suite_exposure.h"
#include "validation/suite/suite_format.h"
#include "validation/suite/suite_nees.h"
#include "validation/suite/suite_relations.h"

namespace omnilivo {
namespace {

// Mean over the suite's scenarios of a variant's per-scenario mean; NaN when a scenario has no
// figure for it (a column with a gap is not comparable to a full one).
double meanOverScenarios(const SuiteSpec& spec, const SuiteCells& cells,
                         const std::string& variant) {
  double sum = 0.0;
  for (const SuiteScenario& sc : spec.scenarios) {
    const double m = cellMean(cells, sc.name, variant);
    if (!std::isfinite(m)) return m;
    sum += m;
  }
  return spec.scenarios.empty() ? std::numeric_limits<double>::quiet_NaN()
                                : sum / static_cast<double>(spec.scenarios.size());
}

std::string markdownRow(const std::vector<std::string>& cells) {
  std::string s = "|";
  for (const std::string& c : cells) s += " " + c + " |";
  return s + "\n";
}

// The row label of a scenario: its motion ("turning" of "turning_construction") and its scene.
std::vector<std::string> scenarioCells(const SuiteScenario& sc) {
  return {sc.motion(), sc.scene.empty() ? "–" : sc.scene};
}

double meanOf(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? std::numeric_limits<double>::quiet_NaN() : s / v.size();
}

double maxOf(const std::vector<double>& v) {
  double m = std::numeric_limits<double>::quiet_NaN();
  for (double x : v) m = std::isnan(m) ? x : std::max(m, x);
  return m;
}

// A number, or a dash when there is none (NaN).
std::string formatOrDash(const char* fmt, double v) {
  return std::isfinite(v) ? formatNumber(fmt, v) : "–";
}

// The Markdown header separator: the first left_columns columns left-aligned, the rest right.
std::string separator(size_t n, size_t left_columns = 1) {
  std::string s = "|";
  for (size_t i = 0; i < n; ++i) s += i < left_columns ? ":---|" : "---:|";
  return s + "\n";
}

// Which omnilivo builds made the runs (buildId of the executable): one when a suite ran in one
// go; several when an evaluate-only pass gathered runs of different invocations.
std::string buildsLine(const SuiteResult& result) {
  std::map<std::string, int> builds;
  for (const SuiteRunResult& r : result.runs) ++builds[r.build];
  if (builds.empty()) return "";
  if (builds.size() == 1) {
    return builds.begin()->first == "unknown"
               ? "\nThe runs do not record which omnilivo build made them (made before builds "
                 "were recorded).\n"
               : "\nRuns made by omnilivo build " + builds.begin()->first + ".\n";
  }
  std::string s =
      "\n**Runs from " + std::to_string(builds.size()) + " different omnilivo builds**:";
  for (const auto& [id, n] : builds) s += " " + id + " (" + std::to_string(n) + " runs)";
  return s + "; compare their figures with care.\n";
}

// Real-time factor per variant: wall time / sequence duration (< 1: faster than real time).
std::string rtfMarkdown(const SuiteResult& result) {
  std::ostringstream md;
  md << "\n## Real-time factor (wall time / sequence duration; < 1 is faster than real time)\n\n"
     << "Chain = simulate + run + evaluate of one run (a cached sequence counts the simulation "
        "time recorded when it was made). Mean (max) over runs.\n\n";
  md << markdownRow({"variant", "sequence s", "simulate s", "run s", "evaluate s", "RTF run",
                     "RTF chain", "runs"})
     << separator(8);
  for (const SuiteVariant& v : result.spec.variants) {
    std::vector<double> dur, sim, run, eval, rtf_run, rtf_chain;
    for (const SuiteRunResult& r : result.runs) {
      if (r.id.variant != v.name || !std::isfinite(r.rtf_run)) continue;
      dur.push_back(r.duration_s);
      if (std::isfinite(r.simulate_wall_s)) sim.push_back(r.simulate_wall_s);
      run.push_back(r.wall_s);
      eval.push_back(r.evaluate_wall_s);
      rtf_run.push_back(r.rtf_run);
      if (std::isfinite(r.rtf_chain)) rtf_chain.push_back(r.rtf_chain);
    }
    if (run.empty()) continue;
    md << markdownRow(
        {v.name, formatNumber("%.1f", meanOf(dur)), formatOrDash("%.1f", meanOf(sim)),
         formatNumber("%.1f", meanOf(run)), formatNumber("%.2f", meanOf(eval)),
         formatNumber("%.2f", meanOf(rtf_run)) + " (" + formatNumber("%.2f", maxOf(rtf_run)) + ")",
         formatOrDash("%.2f", meanOf(rtf_chain)) +
             (rtf_chain.empty() ? "" : " (" + formatNumber("%.2f", maxOf(rtf_chain)) + ")"),
         std::to_string(run.size())});
  }
  return md.str();
}

}  // namespace

std::string suiteMarkdown(const SuiteResult& result) {
  const SuiteSpec& spec = result.spec;
  std::ostringstream md;
  md << "# Suite `" << spec.name << "` (" << spec.size << " size, seeds";
  for (uint64_t s : spec.seeds) md << " " << s;
  md << ")\n\n";
  md << (result.failed.empty() ? "All " + std::to_string(result.runs.size()) + " runs passed"
                               : std::to_string(result.failed.size()) + " of " +
                                     std::to_string(result.runs.size()) + " runs FAILED");
  if (!result.failed_relations.empty()) {
    md << ", " << result.failed_relations.size() << " gated relation"
       << (result.failed_relations.size() > 1 ? "s" : "") << " FAILED";
  }
  md << "; wall time " << formatNumber("%.1f", result.wall_s) << " s with " << result.jobs
     << " jobs"
     << (result.evaluate_only ? " (an evaluate-only pass: nothing was simulated or run)" : "")
     << ".\n";
  md << buildsLine(result) << "\n";

  std::vector<std::string> header{"scenario", "scene"};
  for (const SuiteVariant& v : spec.variants) header.push_back(v.name);

  md << "## ATE RMSE (m, SE3-aligned; mean ± std over seeds; best per row in bold)\n\n";
  md << markdownRow(header) << separator(header.size(), 2);
  const auto ate = collectSuiteCells(result, [](const SuiteRunResult& r) { return r.ate_rmse_m; });
  for (const SuiteScenario& sc : spec.scenarios) {
    const auto& row = ate.at(sc.name);
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [variant, cell] : row) {
      if (!cell.values.empty() && cell.failed == 0) best = std::min(best, cell.mean());
    }
    std::vector<std::string> cells = scenarioCells(sc);
    for (const SuiteVariant& v : spec.variants) {
      auto it = row.find(v.name);
      if (it == row.end()) {
        cells.push_back("–");
        continue;
      }
      const SuiteCell& c = it->second;
      std::string text = c.values.empty() ? "fail" : formatNumber("%.4f", c.mean());
      if (c.values.size() > 1) text += " ± " + formatNumber("%.4f", c.spread());
      if (c.failed > 0 && !c.values.empty()) text += " (" + std::to_string(c.failed) + " fail)";
      if (!c.values.empty() && c.failed == 0 && c.mean() == best) text = "**" + text + "**";
      cells.push_back(text);
    }
    md << markdownRow(cells);
  }
  if (spec.scenarios.size() > 1) {
    // One figure per variant to compare columns by (the mean of the row means above).
    std::vector<std::string> cells{"mean over scenarios", ""};
    for (const SuiteVariant& v : spec.variants) {
      const double m = meanOverScenarios(spec, ate, v.name);
      cells.push_back(formatOrDash("%.4f", m));
    }
    md << markdownRow(cells);
  }

  md << "\n## Time and memory per variant (frames with a pose)\n\n";
  md << markdownRow({"variant", "frame ms (mean)", "frame ms (p95)", "peak MB", "runs"})
     << separator(5);
  for (const SuiteVariant& v : spec.variants) {
    double mean = 0.0, p95 = 0.0;
    double peak = std::numeric_limits<double>::quiet_NaN();  // NaN: no run recorded it
    int n = 0;
    for (const SuiteRunResult& r : result.runs) {
      if (r.id.variant != v.name || r.frames == 0) continue;
      mean += r.frame_ms_mean;
      p95 = std::max(p95, r.frame_ms_p95);
      if (std::isfinite(r.peak_rss_mb))
        peak = std::isnan(peak) ? r.peak_rss_mb : std::max(peak, r.peak_rss_mb);
      ++n;
    }
    if (n == 0) continue;
    md << markdownRow({v.name, formatNumber("%.2f", mean / n), formatNumber("%.2f", p95),
                       formatOrDash("%.1f", peak), std::to_string(n)});
  }

  md << "\n## Colored map points (mean over seeds)\n\n";
  md << markdownRow(header) << separator(header.size(), 2);
  const auto colored = collectSuiteCells(
      result, [](const SuiteRunResult& r) { return static_cast<double>(r.colored_points); });
  for (const SuiteScenario& sc : spec.scenarios) {
    std::vector<std::string> cells = scenarioCells(sc);
    for (const SuiteVariant& v : spec.variants) {
      auto it = colored.at(sc.name).find(v.name);
      cells.push_back(it == colored.at(sc.name).end() || it->second.values.empty()
                          ? "–"
                          : formatNumber("%.0f", it->second.mean()));
    }
    md << markdownRow(cells);
  }

  md << exposureMarkdown(result);
  md << relationsMarkdown(checkRelations(result));
  md << rtfMarkdown(result);
  if (spec.nees) md << "\n" << suiteNeesMarkdown(suiteNees(result));

  if (!result.failed.empty()) {
    md << "\n## Failed runs\n\n";
    for (const std::string& f : result.failed) md << "- " << f << "\n";
  }
  if (!result.failed_relations.empty()) {
    md << "\n## Failed gated relations\n\n";
    for (const std::string& f : result.failed_relations) md << "- " << f << "\n";
  }
  return md.str();
}

nlohmann::json suiteJson(const SuiteResult& result) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  nlohmann::json j;
  j["suite"] = result.spec.name;
  j["source"] = result.spec.source;
  j["size"] = result.spec.size;
  j["seeds"] = result.spec.seeds;
  j["wall_s"] = result.wall_s;
  j["jobs"] = result.jobs;
  j["evaluate_only"] = result.evaluate_only;
  j["passed"] = result.passed();
  j["failed"] = result.failed;
  j["failed_relations"] = result.failed_relations;
  j["nees"] = result.spec.nees;
  for (const SuiteVariant& v : result.spec.variants) j["variants"].push_back(v.name);
  for (const SuiteScenario& s : result.spec.scenarios) {
    nlohmann::json by_variant = nlohmann::json::object();
    for (const auto& [variant, bound] : s.ate_rmse_m_by_variant) by_variant[variant] = num(bound);
    j["scenarios"].push_back({{"name", s.name},
                              {"scene", s.scene},
                              {"path", s.path},
                              {"ate_rmse_m_bound", num(s.thresholds.ate_rmse_m)},
                              {"ate_rmse_m_bound_by_variant", by_variant},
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
                         {"build", r.build},
                         {"colored_points", r.colored_points},
                         {"duration_s", num(r.duration_s)},
                         {"simulate_wall_s", num(r.simulate_wall_s)},
                         {"simulate_cached", r.simulate_cached},
                         {"evaluate_wall_s", r.evaluate_wall_s},
                         {"rtf_run", num(r.rtf_run)},
                         {"rtf_chain", num(r.rtf_chain)},
                         {"nees_steps", r.nees.size()},
                         {"nees_position_mean", num(r.nees_position_mean)},
                         {"nees_orientation_mean", num(r.nees_orientation_mean)},
                         {"nees_error", r.nees_error},
                         {"exposure_ratio", exposureRunJson(r)},
                         {"exposure_error", r.exposure_error}});
  }
  const SuiteCells ate =
      collectSuiteCells(result, [](const SuiteRunResult& r) { return r.ate_rmse_m; });
  j["ate_rmse_m_mean_over_scenarios"] = nlohmann::json::object();
  for (const SuiteVariant& v : result.spec.variants) {
    j["ate_rmse_m_mean_over_scenarios"][v.name] = num(meanOverScenarios(result.spec, ate, v.name));
  }
  j["relations"] = relationsJson(checkRelations(result));
  if (result.spec.nees) j["nees_montecarlo"] = suiteNeesJson(suiteNees(result));
  return j;
}

Status writeSuiteTables(const SuiteResult& result, const std::string& out_dir) {
  std::ofstream md(out_dir + "/results.md");
  md << suiteMarkdown(result);
  if (!md) return Error{out_dir + "/results.md: cannot write"};
  std::ofstream json(out_dir + "/results.json");
  json << suiteJson(result).dump(2) << "\n";
  if (!json) return Error{out_dir + "/results.json: cannot write"};
  return Status::success();
}

}  // namespace omnilivo
