#pragma once
// The expected relations of a suite (SuiteSpec::relations, e.g. the paper's "full <= w/o cvtm
// on turning") checked on its ATE table: per row (scenario) whose motion matches, the mean ATE
// over seeds of each variant in the relation's order, and whether it is non-decreasing along
// the order. Reported in results.md / results.json; a relation that does not hold is a finding,
// unless it is gated (SuiteRelation::gate): then a row where it is evaluated and does not hold
// fails the suite like a missed threshold (SuiteResult::failed_relations, exit status 2).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "validation/suite/suite_runner.h"

namespace omnilivo {

struct RelationRow {
  std::string scenario;     // SuiteScenario::name
  std::string motion;       // SuiteScenario::motion()
  std::string scene;        // SuiteScenario::scene
  std::vector<double> ate;  // mean ATE RMSE per variant of the order (NaN: no figure)
  bool evaluated = false;   // every variant of the order has a figure on this row
  bool holds = false;       // evaluated and ate[0] <= ate[1] <= ...
};

struct RelationCheck {
  SuiteRelation relation;
  std::vector<RelationRow> rows;  // the matching scenarios, in suite order
  int evaluated() const;
  int holding() const;
};

/// One check per SuiteSpec::relations entry, in order.
std::vector<RelationCheck> checkRelations(const SuiteResult& result);

/// One line per gated relation that does not hold on some evaluated row, naming the relation
/// and each such row with its figures: "full <= lio on corridor (gated): does not hold on
/// corridor (full 1.90 mm > lio 1.60 mm)". Empty when every gate holds.
std::vector<std::string> failedGates(const std::vector<RelationCheck>& checks);

/// "## Expected relations" with one table per relation ("" when the suite declares none).
std::string relationsMarkdown(const std::vector<RelationCheck>& checks);
nlohmann::json relationsJson(const std::vector<RelationCheck>& checks);

}  // namespace omnilivo
