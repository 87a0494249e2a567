#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/) with clang in build-fuzz and runs each for SECONDS on a
# temporary copy of its seed corpus (fuzz/corpus/<target>/ plus the fixed crash inputs in
# tests/fuzz_regressions/inputs/<target>/), so the repository is not modified. Fails on any
# finding (crash, sanitizer report, contract violation, leak, timeout, out-of-memory); the
# crashing input is copied to $BUILD/fuzz-findings/. Prints the executions per target.
#
#   ci/fuzz.sh [SECONDS] [TARGET...]      default 60 s each, every *_fuzzer target
#   env: OMNILIVO_FUZZ_BUILD_DIR (default build-fuzz), OMNILIVO_JOBS (build jobs, default 1)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
SECS=${1:-60}
shift || true
BUILD=${OMNILIVO_FUZZ_BUILD_DIR:-$ROOT/build-fuzz}
JOBS=${OMNILIVO_JOBS:-1}

if ! command -v clang++ >/dev/null; then
  echo "fuzz.sh: clang++ not found (apt-get install clang libclang-rt-14-dev)" >&2
  exit 1
fi
start=$(date +%s)
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DOMNILIVO_BUILD_FUZZERS=ON -DOMNILIVO_BUILD_TESTS=OFF -DOMNILIVO_BUILD_BENCHMARKS=OFF \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG" \
  "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG" >/dev/null
if [ $# -gt 0 ]; then
  targets=("$@")
else
  targets=()
  for src in fuzz/*_fuzzer.cpp; do targets+=("$(basename "$src" .cpp)"); done
fi
cmake --build "$BUILD" --target "${targets[@]}" -j"$JOBS"
echo "fuzz.sh: build finished in $(( $(date +%s) - start )) s"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
findings="$BUILD/fuzz-findings"
export ASAN_OPTIONS=${ASAN_OPTIONS:-"detect_leaks=1:allocator_may_return_null=0"}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-"print_stacktrace=1:halt_on_error=1"}
failed=()
summary=""
total_execs=0
fuzz_start=$(date +%s)
for target in "${targets[@]}"; do
  name=${target%_fuzzer}
  exe="$BUILD/fuzz/$target"
  [ -x "$exe" ] || { echo "fuzz.sh: $exe was not built" >&2; failed+=("$target"); continue; }
  dir="$work/$name"
  mkdir -p "$dir/corpus" "$dir/tmp"
  cp -r "fuzz/corpus/$name/." "$dir/corpus/" 2>/dev/null || true
  cp -r "tests/fuzz_regressions/inputs/$name/." "$dir/corpus/" 2>/dev/null || true
  log="$dir/log"
  rc=0
  (cd "$dir" && TMPDIR="$dir/tmp" "$exe" -max_total_time="$SECS" -timeout=20 \
     -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$dir/" corpus) >"$log" 2>&1 || rc=$?
  execs=$(grep -o "stat::number_of_executed_units: [0-9]*" "$log" | awk '{print $2}' | tail -1)
  execs=${execs:-0}
  total_execs=$((total_execs + execs))
  cov=$(grep -o "cov: [0-9]*" "$log" | tail -1 | awk '{print $2}')
  if [ "$rc" -ne 0 ]; then
    failed+=("$target")
    mkdir -p "$findings"
    for a in "$dir"/crash-* "$dir"/leak-* "$dir"/timeout-* "$dir"/oom-*; do
      [ -e "$a" ] && cp "$a" "$findings/${name}_$(basename "$a")"
    done
    echo "=== $target: FINDING (exit $rc) ==="
    grep -E "ERROR|runtime error|contract violated|SUMMARY|#[0-9]+ 0x" "$log" | head -40 || true
    echo "    artifacts: $(ls "$findings" 2>/dev/null | grep "^${name}_" | tr '\n' ' ')"
  fi
  line=$(printf "  %-24s %10s execs  %5s s  cov %-6s %s" "$target" "$execs" "$SECS" "${cov:-?}" \
         "$([ "$rc" -eq 0 ] && echo ok || echo FINDING)")
  echo "$line"
  summary+="$line"$'\n'
done
echo "fuzz.sh: executions per target (${SECS} s each, $(( $(date +%s) - fuzz_start )) s of fuzzing)"
printf "%s" "$summary"
echo "  total                    $total_execs execs"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz.sh: findings in: ${failed[*]} (inputs in $findings)" >&2
  exit 1
fi
echo "fuzz.sh: no findings"
