// The expected relations of a suite (validation/suite/suite_relations.h): the YAML that declares
// them, and the check on an ATE table: a chain holds on a row exactly when each adjacent pair
// does, a pair [a, b] and its reverse both hold only on a tie, rows without a figure are not
// evaluated, and only the rows of the relation's motion are checked; a gated relation fails the
// suite exactly where it is evaluated and does not hold, and the tables name it.

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "tests/validation/test_support.h"
#include "validation/suite/suite_relations.h"
#include "validation/suite/suite_spec.h"
#include "validation/suite/suite_tables.h"

namespace omnilivo {
namespace {

using test::ScratchDir;
using test::writeText;

const std::vector<std::string> kVariants{"lio", "1-cam", "w/o cvtm", "full"};

// Scenarios "turning_cupola"-style: motion m<k>, scene s<k>; runs with the given ATE per
// (scenario, variant) and seed; NaN leaves that run without a figure.
SuiteResult makeResult(const std::vector<std::string>& motions,
                       const std::vector<std::vector<std::vector<double>>>& ate) {
  SuiteResult result;
  result.spec.name = "rel";
  for (const std::string& v : kVariants) result.spec.variants.push_back({v, ""});
  for (size_t i = 0; i < motions.size(); ++i) {
    SuiteScenario sc;
    sc.scene = "scene" + std::to_string(i);
    sc.name = motions[i] + "_" + sc.scene;
    sc.variants = kVariants;
    result.spec.scenarios.push_back(sc);
    for (size_t v = 0; v < kVariants.size(); ++v) {
      for (size_t s = 0; s < ate[i][v].size(); ++s) {
        SuiteRunResult r;
        r.id = {sc.name, kVariants[v], s + 1};
        r.ate_rmse_m = ate[i][v][s];
        r.passed = std::isfinite(r.ate_rmse_m);
        result.runs.push_back(r);
      }
    }
  }
  return result;
}

rc::Gen<double> genAte() {
  // Millimetre figures with ties likely (integers 1..6 mm) and a few runs without a figure.
  return rc::gen::map(rc::gen::inRange(0, 7), [](int k) {
    return k == 0 ? std::numeric_limits<double>::quiet_NaN() : k * 1e-3;
  });
}

SuiteResult genResult(int scenarios, int seeds) {
  std::vector<std::string> motions;
  std::vector<std::vector<std::vector<double>>> ate(static_cast<size_t>(scenarios));
  for (int i = 0; i < scenarios; ++i) {
    motions.push_back(*rc::gen::element<std::string>("turning", "corridor"));
    for (size_t v = 0; v < kVariants.size(); ++v) {
      ate[i].push_back(
          *rc::gen::container<std::vector<double>>(static_cast<size_t>(seeds), genAte()));
    }
  }
  return makeResult(motions, ate);
}

RC_GTEST_PROP(SuiteRelations, AChainHoldsExactlyWhereEveryAdjacentPairHolds, ()) {
  SuiteResult result = genResult(*rc::gen::inRange(1, 6), *rc::gen::inRange(1, 4));
  const std::string on = *rc::gen::element<std::string>("turning", "corridor", "all");
  result.spec.relations = {
      {on, {"full", "w/o cvtm", "lio"}}, {on, {"full", "w/o cvtm"}}, {on, {"w/o cvtm", "lio"}}};
  const std::vector<RelationCheck> checks = checkRelations(result);
  RC_ASSERT(checks.size() == 3u);
  RC_ASSERT(checks[0].rows.size() == checks[1].rows.size());
  for (size_t r = 0; r < checks[0].rows.size(); ++r) {
    RC_ASSERT(checks[0].rows[r].holds == (checks[1].rows[r].holds && checks[2].rows[r].holds));
    RC_ASSERT(checks[0].rows[r].evaluated ==
              (checks[1].rows[r].evaluated && checks[2].rows[r].evaluated));
    RC_ASSERT(!checks[0].rows[r].holds || checks[0].rows[r].evaluated);
  }
}

RC_GTEST_PROP(SuiteRelations, APairAndItsReverseBothHoldOnlyOnATie, ()) {
  SuiteResult result = genResult(*rc::gen::inRange(1, 6), *rc::gen::inRange(1, 4));
  result.spec.relations = {{"all", {"full", "lio"}}, {"all", {"lio", "full"}}};
  const std::vector<RelationCheck> checks = checkRelations(result);
  RC_ASSERT(checks[0].rows.size() == result.spec.scenarios.size());
  for (size_t r = 0; r < checks[0].rows.size(); ++r) {
    const RelationRow& fwd = checks[0].rows[r];
    const RelationRow& rev = checks[1].rows[r];
    RC_ASSERT(fwd.evaluated == rev.evaluated);
    if (!fwd.evaluated) continue;
    RC_ASSERT(fwd.holds || rev.holds);
    RC_ASSERT((fwd.holds && rev.holds) == (fwd.ate[0] == fwd.ate[1]));
  }
}

TEST(SuiteRelations, OnlyTheMotionsRowsWithMeansOverSeeds) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Variants lio, 1-cam, w/o cvtm, full; two seeds each.
  SuiteResult result = makeResult(
      {"turning", "corridor", "turning"},
      {{{3e-3, 3e-3}, {2e-3, 2e-3}, {2e-3, 4e-3}, {1e-3, 5e-3}},  // full 3.0 <= w/o cvtm 3.0
       {{1e-3, 1e-3}, {1e-3, 1e-3}, {1e-3, 1e-3}, {9e-3, 9e-3}},  // not a turning row
       {{3e-3, 3e-3}, {2e-3, 2e-3}, {nan, nan}, {1e-3, 1e-3}}});  // w/o cvtm has no figure
  result.spec.relations = {{"turning", {"full", "w/o cvtm"}}};
  const std::vector<RelationCheck> checks = checkRelations(result);
  ASSERT_EQ(checks.size(), 1u);
  ASSERT_EQ(checks[0].rows.size(), 2u);
  EXPECT_EQ(checks[0].rows[0].scenario, "turning_scene0");
  EXPECT_EQ(checks[0].rows[0].motion, "turning");
  EXPECT_DOUBLE_EQ(checks[0].rows[0].ate[0], 3e-3);
  EXPECT_DOUBLE_EQ(checks[0].rows[0].ate[1], 3e-3);
  EXPECT_TRUE(checks[0].rows[0].holds);
  EXPECT_FALSE(checks[0].rows[1].evaluated);
  EXPECT_EQ(checks[0].evaluated(), 1);
  EXPECT_EQ(checks[0].holding(), 1);

  const std::string md = suiteMarkdown(result);
  EXPECT_NE(md.find("**full <= w/o cvtm on turning**: holds on 1 of 1 rows (1 without a figure)"),
            std::string::npos)
      << md;
  const nlohmann::json j = suiteJson(result);
  ASSERT_EQ(j["relations"].size(), 1u);
  EXPECT_EQ(j["relations"][0]["holding"].get<int>(), 1);
  EXPECT_TRUE(j["relations"][0]["rows"][1]["ate_rmse_m"][1].is_null());
}

RC_GTEST_PROP(SuiteRelations, AGateFailsExactlyWhereItsRelationDoesNotHold, ()) {
  SuiteResult result = genResult(*rc::gen::inRange(1, 6), *rc::gen::inRange(1, 4));
  const int count = *rc::gen::inRange(1, 5);
  for (int k = 0; k < count; ++k) {
    SuiteRelation rel;
    rel.on = *rc::gen::element<std::string>("turning", "corridor", "all");
    rel.order = *rc::gen::element(std::vector<std::string>{"full", "lio"},
                                  std::vector<std::string>{"lio", "full"},
                                  std::vector<std::string>{"full", "w/o cvtm", "1-cam"});
    rel.gate = *rc::gen::arbitrary<bool>();
    result.spec.relations.push_back(rel);
  }
  const std::vector<RelationCheck> checks = checkRelations(result);
  const std::vector<std::string> failed = failedGates(checks);
  size_t expected = 0;
  for (const RelationCheck& c : checks) {
    bool fails = false;
    for (const RelationRow& r : c.rows) fails = fails || (r.evaluated && !r.holds);
    if (!c.relation.gate || !fails) continue;
    RC_ASSERT(expected < failed.size());
    const std::string& line = failed[expected++];
    RC_ASSERT(line.rfind(c.relation.label() + " (gated): does not hold on ", 0) == 0u);
    // Every failing row is named, and no other.
    for (const RelationRow& r : c.rows) {
      const bool named = line.find(" " + r.scenario + " (") != std::string::npos;
      RC_ASSERT(named == (r.evaluated && !r.holds));
    }
  }
  RC_ASSERT(failed.size() == expected);
}

TEST(SuiteRelations, AFailedGateIsNamedInTheTables) {
  // full 2 mm > lio 1 mm on the corridor row: "full <= lio" does not hold there.
  SuiteResult result = makeResult({"turning", "corridor"}, {{{3e-3}, {2e-3}, {2e-3}, {1e-3}},
                                                            {{1e-3}, {1e-3}, {1e-3}, {2e-3}}});
  result.spec.relations = {{"all", {"full", "lio"}, true}, {"turning", {"full", "lio"}, true}};
  result.failed_relations = failedGates(checkRelations(result));
  ASSERT_EQ(result.failed_relations.size(), 1u);
  EXPECT_EQ(result.failed_relations[0],
            "full <= lio on all (gated): does not hold on corridor_scene1 (full 2.00 mm > lio "
            "1.00 mm)");
  EXPECT_FALSE(result.passed());
  EXPECT_TRUE(result.failed.empty());
  const std::string md = suiteMarkdown(result);
  EXPECT_NE(md.find("All 8 runs passed, 1 gated relation FAILED"), std::string::npos) << md;
  EXPECT_NE(md.find("**full <= lio on all** (gated): holds on 1 of 2 rows"), std::string::npos)
      << md;
  EXPECT_NE(md.find("## Failed gated relations\n\n- full <= lio on all (gated)"), std::string::npos)
      << md;
  const nlohmann::json j = suiteJson(result);
  EXPECT_FALSE(j["passed"].get<bool>());
  ASSERT_EQ(j["failed_relations"].size(), 1u);
  EXPECT_EQ(j["failed_relations"][0], result.failed_relations[0]);
  EXPECT_TRUE(j["relations"][0]["gate"].get<bool>());
  EXPECT_EQ(j["relations"][0]["holding"].get<int>(), 1);

  // Reported only: the same figures fail nothing.
  for (SuiteRelation& rel : result.spec.relations) rel.gate = false;
  EXPECT_TRUE(failedGates(checkRelations(result)).empty());
  // Gated and holding on every row: nothing fails either.
  result.spec.relations = {{"all", {"w/o cvtm", "lio"}, true}};
  EXPECT_TRUE(failedGates(checkRelations(result)).empty());
}

TEST(SuiteRelations, YamlNamesTheBadEntry) {
  ScratchDir dir;
  writeText(dir.file("turning_cupola.yaml"), "name: turning_cupola\nscene: cupola.xml\n");
  writeText(dir.file("cupola.xml"), "<mujoco/>\n");
  const std::string head =
      "name: s\nvariants:\n  - name: full\n  - name: lio\n"
      "scenarios:\n  - scenario: turning_cupola.yaml\n";
  Result<SuiteSpec> ok = parseSuiteYaml(
      head +
          "relations:\n  - {on: turning, order: [full, lio]}\n  - {on: all, order: [lio, full]}\n",
      "s.yaml", dir.path());
  ASSERT_TRUE(ok.ok()) << ok.error();
  ASSERT_EQ(ok->relations.size(), 2u);
  EXPECT_EQ(ok->relations[0].label(), "full <= lio on turning");
  EXPECT_EQ(ok->relations[1].order, (std::vector<std::string>{"lio", "full"}));
  EXPECT_FALSE(ok->relations[0].gate);  // reported only unless gated
  Result<SuiteSpec> gated =
      parseSuiteYaml(head +
                         "relations:\n  - {on: turning, order: [full, lio], gate: true}\n"
                         "  - {on: all, order: [lio, full], gate: false}\n",
                     "s.yaml", dir.path());
  ASSERT_TRUE(gated.ok()) << gated.error();
  EXPECT_TRUE(gated->relations[0].gate);
  EXPECT_FALSE(gated->relations[1].gate);
  // A second scenario that runs `full` only: a gate on its motion could never be checked.
  writeText(dir.file("corridor_cupola.yaml"), "name: corridor_cupola\nscene: cupola.xml\n");
  const std::string two = head + "  - scenario: corridor_cupola.yaml\n    variants: [full]\n";
  ASSERT_TRUE(parseSuiteYaml(two + "relations:\n  - {on: corridor, order: [full, lio]}\n", "s.yaml",
                             dir.path())
                  .ok());
  ASSERT_TRUE(parseSuiteYaml(two + "relations:\n  - {on: all, order: [full, lio], gate: true}\n",
                             "s.yaml", dir.path())
                  .ok());
  const Result<SuiteSpec> unchecked =
      parseSuiteYaml(two + "relations:\n  - {on: corridor, order: [full, lio], gate: true}\n",
                     "s.yaml", dir.path());
  ASSERT_FALSE(unchecked.ok());
  EXPECT_NE(unchecked.error().find("gate"), std::string::npos) << unchecked.error();
  EXPECT_NE(unchecked.error().find("could never be checked"), std::string::npos)
      << unchecked.error();
  const std::vector<std::pair<std::string, std::string>> bad{
      {"relations:\n  - {on: turning, order: [full, lio], gate: maybe}\n", "gate"},
      {"relations:\n  - {on: turning, order: [full, lio], gate: [true]}\n", "gate"},
      {"relations:\n  - {on: turning, order: [full, nope]}\n", "nope"},
      {"relations:\n  - {on: turning, order: [full]}\n", "at least two"},
      {"relations:\n  - {on: turning, order: [full, full]}\n", "listed twice"},
      {"relations:\n  - {on: corridor, order: [full, lio]}\n", "corridor"},
      {"relations:\n  - {on: turning, order: [full, lio], strict: true}\n", "strict"},
      {"relations: {on: turning}\n", "relations"}};
  for (const auto& [text, needle] : bad) {
    Result<SuiteSpec> r = parseSuiteYaml(head + text, "s.yaml", dir.path());
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_NE(r.error().find(needle), std::string::npos) << r.error();
    EXPECT_NE(r.error().find("s.yaml"), std::string::npos) << r.error();
  }
}

}  // namespace
}  // namespace omnilivo
