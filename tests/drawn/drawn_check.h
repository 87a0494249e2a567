#pragma once
// Running a drawn-scenario property: each case simulates and estimates a whole sequence, so these
// properties run a small fixed number of cases (default kDefaultDrawnCases; a property may give
// its own) instead of RC_PARAMS's max_success, and OMNILIVO_DRAWN_CASES=N sets N for every
// property (a long local or cluster run). RC_PARAMS's seed (mixed with the property's name, so
// that properties draw different scenarios) and reproduce= still apply, so CI is reproducible. The
// failure is reported to GoogleTest as RC_GTEST_PROP does (rapidcheck/gtest.h), followed by how to
// rerun; the time per case (simulation + estimation) is printed.
//
// Shrinking reruns the property once per candidate, so it is given a budget: once the property
// has simulated kDefaultShrinkRuns runs beyond two per case (OMNILIVO_DRAWN_SHRINK_RUNS=N changes
// it), every further candidate is discarded unrun and RapidCheck reports the smallest failing case
// found so far. Candidates whose scenario is unchanged reuse their run (drawn_run.h) and cost
// nothing.
//
//   DRAWN_PROP(Filter, NeesStaysInItsBand, 3) {
//     const DrawnCase c = *genDrawnCase(params);
//     ...RC_ASSERT(...);
//   }

#include <utility>

#include <gtest/gtest.h>
#include <rapidcheck.h>

namespace omnilivo::drawn {

inline constexpr int kDefaultDrawnCases = 3;
inline constexpr int kDefaultShrinkRuns = 60;

/// OMNILIVO_DRAWN_CASES when set to a positive number, else `cases`.
int drawnCases(int cases);

/// Checks the property with drawnCases(cases) cases under the current GoogleTest test.
void checkDrawnProperty(const rc::detail::Property& property, int cases);

/// Called first in every evaluation of the running property: discards it (RC_DISCARD) once the
/// runs of the cases and the shrinking budget are spent.
void countDrawnEvaluation();

template <typename Testable>
void checkDrawn(Testable&& testable, int cases) {
  checkDrawnProperty(rc::detail::toProperty(std::forward<Testable>(testable)), cases);
}

}  // namespace omnilivo::drawn

/// A GoogleTest test checking a RapidCheck property (no arguments: it draws inside) on `Cases`
/// drawn cases (see above).
#define DRAWN_PROP(TestCase, Name, Cases)            \
  void drawnPropImpl_##TestCase##_##Name();          \
                                                     \
  TEST(TestCase, Name) {                             \
    ::omnilivo::drawn::checkDrawn(                   \
        [] {                                         \
          ::omnilivo::drawn::countDrawnEvaluation(); \
          drawnPropImpl_##TestCase##_##Name();       \
        },                                           \
        (Cases));                                    \
  }                                                  \
                                                     \
  void drawnPropImpl_##TestCase##_##Name()
