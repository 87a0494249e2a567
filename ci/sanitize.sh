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
targets=(test_core test_core_filter test_lidar_map test_lidar_update test_vision_camera
         test_vision_image test_vision_map test_vision_update test_io_text test_io_rosbag
         test_packets test_pipeline test_fuzz_regressions omnilivo)
labels='^(core|core/filter|lidar/map|lidar/update|vision/camera|vision/image|vision/map'
labels+='|vision/update|io/text|io/rosbag|packets|fuzz_regressions)$'
# tests/pipeline holds long integration runs (15-100 s each under the sanitizers): only its quick
# suites and the SIGINT/SIGTERM/read-error runs of `omnilivo run` are part of this.
pipeline_quick='^(EstimatorConfigYaml|MapIo|LioPreprocess|LioMapCloud|FrameLog|ChiSquare|RunInterrupt)[.]'

# --quick: the unit and property tests of the filter, LiDAR and vision layers (which run the core
# library's code too); the Lie-group, packet-builder, I/O, pipeline and bag tests only in the
# full run (the packet builder and the parsers are also covered by the clang fuzz targets, which
# run with ASan + UBSan). -O1: -O0 builds no faster and runs the property tests far slower.
if [ "${1:-}" = "--quick" ]; then
  targets=(test_core_filter test_lidar_map test_lidar_update test_vision_camera test_vision_image
           test_vision_map test_vision_update)
  labels='^(core/filter|lidar/map|lidar/update|vision/camera|vision/image|vision/map'
  labels+='|vision/update)$'
  pipeline_quick=''
fi

# Per file, not unity: the Makefile generator builds the targets named below one after the
# other and a unity batch is one compile, so a unity build here runs on one core most of the
# time. Per file, each target's files use both cores, and this build also proves that every file
# compiles on its own.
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
  (cd "$BUILD" && ctest --output-on-failure -j"$JOBS" --timeout 900 -L '^pipeline$' \
     -R "$pipeline_quick")
fi
echo "sanitize.sh: sanitized tests passed in $(( $(date +%s) - built )) s" \
     "(build + tests $(( $(date +%s) - start )) s)"
