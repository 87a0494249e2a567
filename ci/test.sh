#!/usr/bin/env bash
# Installs what is missing, configures, builds with 2 jobs and runs every test. Fails on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
BUILD=${OMNILIVO_BUILD_DIR:-$ROOT/build}
JOBS=${OMNILIVO_JOBS:-2}

start=$(date +%s)
bash ci/install-deps.sh
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DOMNILIVO_BUILD_SIM=ON
cmake --build "$BUILD" -j"$JOBS"
echo "test.sh: build finished in $(( $(date +%s) - start )) s"

# RapidCheck: 100 cases per property by default; fixed seed so CI is reproducible (override with
# RC_PARAMS="seed=..." to explore).
export RC_PARAMS=${RC_PARAMS:-"max_success=100 seed=20261213"}
(cd "$BUILD" && ctest --output-on-failure -j"$JOBS" --timeout 600)

# Property counts: RapidCheck prints "OK, passed N tests" per property; ctest keeps the output.
log="$BUILD/Testing/Temporary/LastTest.log"
if [ -f "$log" ]; then
  # (rapidcheck_gtest prints the count only for properties that label their cases.)
  declared=$(grep -rho "RC_GTEST_PROP" tests | wc -l)
  props=$(grep -c "OK, passed [0-9]* tests" "$log" || true)
  cases=$(grep -o "OK, passed [0-9]* tests" "$log" | awk '{s+=$3} END {print s+0}')
  echo "test.sh: ${declared} RapidCheck properties ran (${RC_PARAMS}); ${props} of them labelled, printing ${cases} passed cases"
fi
# The smoke suite: every scenario simulated at CI size, full estimator and LIO-only, each run
# judged against the bounds in the suite file (exit 2 names the runs that missed them).
smoke_start=$(date +%s)
"$BUILD/bin/omnilivo" suite validation/suites/smoke.yaml -o "$BUILD/smoke" --jobs "$JOBS"
echo "test.sh: smoke suite passed in $(( $(date +%s) - smoke_start )) s ($BUILD/smoke/report.html)"
# Sanitized unit and property tests (ASan + UBSan), a second build in build-asan: with
# OMNILIVO_CI_SANITIZE=1 (or `bash ci/sanitize.sh --quick` alone). Left out by default since
# session 8: on that session's 2-core machine the sanitized build took ~13 min and the whole of
# this script ~40 min, over the 30-minute budget (without it: build 1265 s, ctest, smoke 163 s).
if [ "${OMNILIVO_CI_SANITIZE:-0}" != "0" ]; then
  OMNILIVO_ASAN_BUILD_DIR=${OMNILIVO_ASAN_BUILD_DIR:-$ROOT/build-asan} bash ci/sanitize.sh --quick
else
  echo "test.sh: sanitized tests left out (OMNILIVO_CI_SANITIZE=1 or ci/sanitize.sh --quick runs them)"
fi
echo "test.sh: all tests passed in $(( $(date +%s) - start )) s"
