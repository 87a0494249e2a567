#include "validation/suite/suite_relations.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "validation/suite/suite_cells.h"

namespace omnilivo {
namespace {

std::string mm(double ate_m) {
  if (!std::isfinite(ate_m)) return "–";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f", ate_m * 1e3);
  return buf;
}

}  // namespace

int RelationCheck::evaluated() const {
  int n = 0;
  for (const RelationRow& r : rows) n += r.evaluated ? 1 : 0;
  return n;
}

int RelationCheck::holding() const {
  int n = 0;
  for (const RelationRow& r : rows) n += r.holds ? 1 : 0;
  return n;
}

std::vector<RelationCheck> checkRelations(const SuiteResult& result) {
  std::vector<RelationCheck> checks;
  // The table's cells (suite_cells.h): the relation compares the means the ATE table prints.
  const SuiteCells ate =
      collectSuiteCells(result, [](const SuiteRunResult& r) { return r.ate_rmse_m; });
  for (const SuiteRelation& rel : result.spec.relations) {
    RelationCheck check;
    check.relation = rel;
    for (const SuiteScenario& sc : result.spec.scenarios) {
      if (rel.on != "all" && sc.motion() != rel.on) continue;
      RelationRow row;
      row.scenario = sc.name;
      row.motion = sc.motion();
      row.scene = sc.scene;
      row.evaluated = true;
      for (const std::string& v : rel.order) {
        row.ate.push_back(cellMean(ate, sc.name, v));
        row.evaluated = row.evaluated && std::isfinite(row.ate.back());
      }
      row.holds = row.evaluated;
      for (size_t i = 1; i < row.ate.size() && row.holds; ++i) {
        row.holds = row.ate[i - 1] <= row.ate[i];
      }
      check.rows.push_back(row);
    }
    checks.push_back(check);
  }
  return checks;
}

std::vector<std::string> failedGates(const std::vector<RelationCheck>& checks) {
  std::vector<std::string> failed;
  for (const RelationCheck& c : checks) {
    if (!c.relation.gate || c.holding() == c.evaluated()) continue;
    std::string line = c.relation.label() + " (gated): does not hold on";
    const char* sep = " ";
    for (const RelationRow& r : c.rows) {
      if (!r.evaluated || r.holds) continue;
      line += sep + r.scenario + " (";
      for (size_t i = 0; i < r.ate.size(); ++i) {
        const char* op = i == 0 ? "" : r.ate[i - 1] <= r.ate[i] ? " <= " : " > ";
        line += op + c.relation.order[i] + " " + mm(r.ate[i]) + " mm";
      }
      line += ")";
      sep = ", ";
    }
    failed.push_back(line);
  }
  return failed;
}

std::string relationsMarkdown(const std::vector<RelationCheck>& checks) {
  if (checks.empty()) return "";
  std::ostringstream md;
  md << "\n## Expected relations (mean ATE over seeds, mm; reported; a gated one that does not "
        "hold fails the suite)\n";
  for (const RelationCheck& c : checks) {
    md << "\n**" << c.relation.label() << "**" << (c.relation.gate ? " (gated)" : "")
       << ": holds on " << c.holding() << " of " << c.evaluated() << " rows";
    if (c.evaluated() < static_cast<int>(c.rows.size())) {
      md << " (" << c.rows.size() - c.evaluated() << " without a figure)";
    }
    md << "\n\n| scenario | scene |";
    for (const std::string& v : c.relation.order) md << " " << v << " |";
    md << " holds |\n|:---|:---|";
    for (size_t i = 0; i < c.relation.order.size(); ++i) md << "---:|";
    md << ":---:|\n";
    for (const RelationRow& r : c.rows) {
      md << "| " << r.motion << " | " << (r.scene.empty() ? "–" : r.scene) << " |";
      for (double a : r.ate) md << " " << mm(a) << " |";
      md << " " << (!r.evaluated ? "–" : r.holds ? "yes" : "**no**") << " |\n";
    }
  }
  return md.str();
}

nlohmann::json relationsJson(const std::vector<RelationCheck>& checks) {
  nlohmann::json j = nlohmann::json::array();
  for (const RelationCheck& c : checks) {
    nlohmann::json rows = nlohmann::json::array();
    for (const RelationRow& r : c.rows) {
      nlohmann::json ate = nlohmann::json::array();
      for (double a : r.ate) ate.push_back(std::isfinite(a) ? nlohmann::json(a) : nlohmann::json());
      rows.push_back({{"scenario", r.scenario},
                      {"motion", r.motion},
                      {"scene", r.scene},
                      {"ate_rmse_m", ate},
                      {"evaluated", r.evaluated},
                      {"holds", r.holds}});
    }
    j.push_back({{"relation", c.relation.label()},
                 {"on", c.relation.on},
                 {"order", c.relation.order},
                 {"gate", c.relation.gate},
                 {"evaluated", c.evaluated()},
                 {"holding", c.holding()},
                 {"rows", rows}});
  }
  return j;
}

}  // namespace omnilivo
