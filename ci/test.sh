#!/usr/bin/env bash
# Installs what is missing, configures, builds with 2 jobs and runs every check and test; fails on
# any failure. Prints each stage's time.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
BUILD=${OMNILIVO_BUILD_DIR:-$ROOT/build}
JOBS=${OMNILIVO_JOBS:-2}

start=$(date +%s)
stage_start=$start
stage() {  # stage NAME: prints the time since the previous stage
  local now; now=$(date +%s)
  echo "test.sh: $1 finished in $(( now - stage_start )) s"
  stage_start=$now
}

bash ci/install-deps.sh
stage "install"

# Source checks: the include rules of docs/architecture.md, and the formatting of .clang-format.
python3 ci/check_layers.py
mapfile -t sources < <(git ls-files '*.h' '*.cpp')
clang-format --dry-run --Werror "${sources[@]}"
echo "test.sh: ${#sources[@]} files formatted as .clang-format says"
stage "source checks"

cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DOMNILIVO_BUILD_SIM=ON
cmake --build "$BUILD" -j"$JOBS"
stage "build"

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
stage "ctest"

# The smoke suite: every scenario simulated at CI size, full estimator and LIO-only, each run
# judged against the bounds in the suite file (exit 2 names the runs that missed them).
"$BUILD/bin/omnilivo" suite validation/suites/smoke.yaml -o "$BUILD/smoke" --jobs "$JOBS"
stage "smoke suite ($BUILD/smoke/report.html)"

# Sanitized unit and property tests (ASan + UBSan), a second build in build-asan: with
# OMNILIVO_CI_SANITIZE=1 (or `bash ci/sanitize.sh --quick` alone).
if [ "${OMNILIVO_CI_SANITIZE:-0}" != "0" ]; then
  OMNILIVO_ASAN_BUILD_DIR=${OMNILIVO_ASAN_BUILD_DIR:-$ROOT/build-asan} bash ci/sanitize.sh --quick
  stage "sanitized tests"
else
  echo "test.sh: sanitized tests left out (OMNILIVO_CI_SANITIZE=1 or ci/sanitize.sh --quick runs them)"
fi
echo "test.sh: all tests passed in $(( $(date +%s) - start )) s"
