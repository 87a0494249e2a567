#include "tests/drawn/drawn_check.h"

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "tests/drawn/drawn_run.h"

namespace omnilivo::drawn {
namespace {

/// FNV-1a of a property's id: each property draws its own scenarios from RC_PARAMS's seed.
uint64_t idHash(const std::string& id) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char ch : id) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  return h;
}

struct Budget {
  int64_t first_run = 0;  // drawnRunTally().runs when the property started
  int64_t limit = 0;      // runs; 0: none
  int64_t discarded = 0;
};

Budget& budget() {
  static Budget b;
  return b;
}

int shrinkRuns() {
  const char* env = std::getenv("OMNILIVO_DRAWN_SHRINK_RUNS");
  const int n = env != nullptr ? std::atoi(env) : -1;
  return n >= 0 ? n : kDefaultShrinkRuns;
}

}  // namespace

void countDrawnEvaluation() {
  Budget& b = budget();
  if (b.limit > 0 && drawnRunTally().runs - b.first_run >= b.limit) {
    ++b.discarded;
    RC_DISCARD("the shrinking budget is spent (OMNILIVO_DRAWN_SHRINK_RUNS)");
  }
}

int drawnCases(int cases) {
  const char* env = std::getenv("OMNILIVO_DRAWN_CASES");
  if (env == nullptr) return cases;
  const int n = std::atoi(env);
  return n > 0 ? n : cases;
}

void checkDrawnProperty(const rc::detail::Property& property, int cases) {
  const testing::TestInfo* info = testing::UnitTest::GetInstance()->current_test_info();
  rc::detail::TestMetadata metadata;
  metadata.id = std::string(info->test_suite_name()) + "/" + info->name();
  metadata.description = info->name();
  const uint64_t seed = rc::detail::configuration().testParams.seed;
  rc::detail::TestParams params = rc::detail::configuration().testParams;
  params.maxSuccess = drawnCases(cases);
  params.seed = seed ^ idHash(metadata.id);

  const DrawnRunTally before = drawnRunTally();
  budget() = Budget{before.runs, 2 * static_cast<int64_t>(params.maxSuccess) + shrinkRuns(), 0};
  const auto t0 = std::chrono::steady_clock::now();
  const rc::detail::TestResult result = rc::detail::checkProperty(property, metadata, params);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const DrawnRunTally after = drawnRunTally();
  const int64_t runs = after.runs - before.runs;
  std::printf(
      "[ drawn ] %s: %d cases asked, %lld simulated runs (shrinking included; %lld more reused) "
      "in %.1f s, %.1f s per run (seed %llu; more cases: OMNILIVO_DRAWN_CASES=N)\n",
      metadata.id.c_str(), params.maxSuccess, static_cast<long long>(runs),
      static_cast<long long>(after.reused - before.reused), wall_s,
      runs > 0 ? (after.wall_s - before.wall_s) / static_cast<double>(runs) : 0.0,
      static_cast<unsigned long long>(seed));
  if (budget().discarded > 0) {
    std::printf(
        "[ drawn ] %s: shrinking stopped at its budget, %lld candidates left unrun "
        "(OMNILIVO_DRAWN_SHRINK_RUNS=N for more)\n",
        metadata.id.c_str(), static_cast<long long>(budget().discarded));
  }
  budget() = Budget{};
  std::fflush(stdout);

  if (result.template is<rc::detail::SuccessResult>()) {
    const auto success = result.template get<rc::detail::SuccessResult>();
    if (!success.distribution.empty()) {
      rc::detail::printResultMessage(result, std::cout);
      std::cout << std::endl;
    }
    return;
  }
  std::ostringstream ss;
  rc::detail::printResultMessage(result, ss);
  ADD_FAILURE() << ss.str() << "\nRerun this property alone: RC_PARAMS=\"seed=" << seed
                << "\" OMNILIVO_DRAWN_CASES=" << params.maxSuccess << " " << OMNILIVO_BINARY_DIR
                << "/tests/test_properties --gtest_filter=" << info->test_suite_name() << "."
                << info->name();
}

}  // namespace omnilivo::drawn
