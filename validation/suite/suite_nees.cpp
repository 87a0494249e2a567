#include "validation/suite/suite_nees.h"

#include <cmath>
#include <sstream>

#include "validation/suite/suite_format.h"

namespace omnilivo {
namespace {

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

nlohmann::json summaryJson(const NeesSummary& s, const std::vector<double>& t_s) {
  nlohmann::json anees = nlohmann::json::array();
  for (double a : s.average_by_step) anees.push_back(number(a));
  return {{"dof", s.dof},
          {"steps", s.steps},
          {"mean", number(s.mean)},
          {"median", number(s.median)},
          {"band", {number(s.step_band.lo), number(s.step_band.hi)}},
          {"fraction_in_band", s.fraction_in_band},
          {"mean_band_independent",
           {number(s.mean_band_independent.lo), number(s.mean_band_independent.hi)}},
          {"t_s", t_s},
          {"anees", anees}};
}

std::string neesRow(const std::string& quantity, const NeesSummary& s) {
  if (s.steps == 0) return "| " + quantity + " | – | – | – | – |\n";
  return "| " + quantity + " | " + formatNumber("%.3f", s.mean) + " | " +
         formatNumber("%.3f", s.median) + " | [" + formatNumber("%.3f", s.step_band.lo) + ", " +
         formatNumber("%.3f", s.step_band.hi) + "] | " +
         formatNumber("%.0f%%", 100.0 * s.fraction_in_band) + " |\n";
}

}  // namespace

std::vector<SuiteNeesCell> suiteNees(const SuiteResult& result) {
  std::vector<SuiteNeesCell> cells;
  for (const SuiteScenario& scenario : result.spec.scenarios) {
    for (const std::string& variant : scenario.variants) {
      SuiteNeesCell cell;
      cell.scenario = scenario.name;
      cell.variant = variant;
      std::vector<std::vector<NeesSample>> runs;
      for (const SuiteRunResult& r : result.runs) {
        if (r.id.scenario != scenario.name || r.id.variant != variant) continue;
        ++cell.runs_total;
        if (r.nees.empty()) {
          const std::string why = !r.nees_error.empty() ? r.nees_error
                                  : !r.error.empty()    ? r.error
                                                        : "no NEES steps";
          cell.left_out.push_back(r.id.label() + ": " + why);
        } else {
          runs.push_back(r.nees);
          cell.alignment = r.nees_alignment;
        }
      }
      cell.mc = aggregateNees(runs);
      cells.push_back(cell);
    }
  }
  return cells;
}

std::string suiteNeesMarkdown(const std::vector<SuiteNeesCell>& cells) {
  std::ostringstream md;
  md << "## NEES (Monte Carlo ANEES over seeds, 3 dof each; truth aligned to the estimate at "
        "the first estimated pose: 4-DoF yaw + position for the default tilt gauge, 6-DoF for "
        "imu_init.prior.tilt_gauge initial_frame)\n\n"
     << "At each time step the NEES averaged over the N runs; a consistent filter gives "
        "chi2(3N)/N, mean 3, inside the 95% band at 95% of the steps.\n\n";
  for (const SuiteNeesCell& c : cells) {
    md << "### " << c.scenario << " / " << c.variant << " (" << c.mc.runs << " of " << c.runs_total
       << " runs, " << c.mc.position.steps << " steps, " << describe(c.alignment) << ")\n\n";
    md << "| NEES | ANEES mean | median | 95% band per step | steps in band |\n"
       << "|:---|---:|---:|---:|---:|\n";
    md << neesRow("position", c.mc.position) << neesRow("orientation", c.mc.orientation) << "\n";
    for (const std::string& l : c.left_out) md << "- without NEES: " << l << "\n";
    if (!c.left_out.empty()) md << "\n";
  }
  return md.str();
}

nlohmann::json suiteNeesJson(const std::vector<SuiteNeesCell>& cells) {
  nlohmann::json j = nlohmann::json::array();
  for (const SuiteNeesCell& c : cells) {
    j.push_back({{"scenario", c.scenario},
                 {"variant", c.variant},
                 {"runs", c.mc.runs},
                 {"runs_total", c.runs_total},
                 {"left_out", c.left_out},
                 {"confidence", c.mc.position.confidence},
                 {"alignment", describe(c.alignment)},
                 {"position", summaryJson(c.mc.position, c.mc.position_t_s)},
                 {"orientation", summaryJson(c.mc.orientation, c.mc.orientation_t_s)}});
  }
  return j;
}

}  // namespace omnilivo
