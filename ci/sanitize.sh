#!/usr/bin/env bash
# Builds the unit and property tests (and the `omnilivo` binary the pipeline tests run) with
# AddressSanitizer + UndefinedBehaviorSanitizer (-DOMNILIVO_SANITIZE=ON) in build-asan and runs
# them with ctest; any sanitizer report fails the test that triggered it. The simulator's tests
# (slow rendering/ray casting), the long pipeline integration runs and the benchmarks are not
# part of it.
#
#   ci/sanitize.sh [--quick]       env: OMNILIVO_ASAN_BUILD_DIR (default build-asan),
#                                       OMNILIVO_JOBS (default 2), RC_PARAMS (as ci/test.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
BUILD=${OMNILIVO_ASAN_BUILD_DIR:-$ROOT/build-asan}
JOBS=${OMNILIVO_JOBS:-2}

# Test executables (tests/<dir> -> test_<dir>) and their ctest labels (the directory).
targets=(test_core test_core_filter test_lidar test_vision test_vision_photometric test_io_text
         test_io_rosbag test_estimator test_estimator_pipeline test_fuzz_regressions omnilivo)
labels='^(core|core/filter|lidar|vision|vision/photometric|io/text|io/rosbag|estimator'
labels+='|fuzz_regressions)$'
# tests/estimator/pipeline holds long integration runs (15-100 s each under the sanitizers): only
# its quick suites and the SIGINT/SIGTERM/read-error runs of `omnilivo run` are part of this.
pipeline_quick='^(EstimatorConfigYaml|MapIo|LioPreprocess|LioMapCloud|FrameLog|ChiSquare|RunInterrupt)[.]'

# --quick (what ci/test.sh runs, to stay inside the CI budget): the unit and property tests of
# the filter, LiDAR map and vision layers (which run the core library's code too); no Lie-group
# unit tests (tests/core: fixed-size Eigen math whose three files cost ~3 min of this build), no
# packet-builder, I/O, pipeline or bag tests (the packet builder and the parsers are covered by
# the clang fuzz targets, which run with ASan + UBSan, and by the full run of this script).
# Measured on a clean 2-core machine with core and the packet builder still in: build 569 s,
# tests 41 s (ci/test.sh 1672 s in all, too close to 30 min). -O0 instead of -O1 was tried: the
# build was no faster and single property tests took ~1 min.
if [ "${1:-}" = "--quick" ]; then
  targets=(test_core_filter test_lidar test_vision)
  labels='^(core/filter|lidar|vision)$'
  pipeline_quick=''
fi

# Per-file, not unity: the Makefile generator builds the targets named below one after the
# other, and a unity batch is one compile, so a unity build here ran on one core most of the time
# (session 12: test_lidar's single sanitized batch alone took 7.5 min). Per file, each target's
# files use both cores, and this build also proves that every file compiles on its own.
start=$(date +%s)
cmake -S "$ROOT" -B "$BUILD" -DOMNILIVO_SANITIZE=ON -DOMNILIVO_BUILD_SIM=OFF -DOMNILIVO_UNITY_BUILD=OFF \
  -DOMNILIVO_BUILD_BENCHMARKS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" \
  "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" >/dev/null
cmake --build "$BUILD" --target "${targets[@]}" -j"$JOBS"
built=$(date +%s)
echo "sanitize.sh: build finished in $(( built - start )) s"

export ASAN_OPTIONS=${ASAN_OPTIONS:-"detect_leaks=1:abort_on_error=0:halt_on_error=1"}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-"print_stacktrace=1:halt_on_error=1"}
export RC_PARAMS=${RC_PARAMS:-"max_success=100 seed=20261213"}
(cd "$BUILD" && ctest --output-on-failure -j"$JOBS" --timeout 900 -L "$labels")
if [ -n "$pipeline_quick" ]; then
  (cd "$BUILD" && ctest --output-on-failure -j"$JOBS" --timeout 900 -L '^estimator/pipeline$' \
     -R "$pipeline_quick")
fi
echo "sanitize.sh: sanitized tests passed in $(( $(date +%s) - built )) s" \
     "(build + tests $(( $(date +%s) - start )) s)"
