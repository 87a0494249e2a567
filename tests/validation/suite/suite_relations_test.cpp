// The expected relations of a suite (validation/suite/suite_relations.h): the YAML that declares
// them, and the check on an ATE table: a chain holds on a row exactly when each adjacent pair
// does, a pair [a, b] and its reverse both hold only on a tie, rows without a figure are not
// evaluated, and only the rows of the relation's motion are checked.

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
  const std::vector<std::pair<std::string, std::string>> bad{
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
