#!/usr/bin/env bash
# The main job: install what is missing, build, run the chain, print the result and the outputs.
# Today the chain is `omnilivo evaluate` on the bundled TUM fr1/xyz pair; it grows into
# simulate -> run -> evaluate -> report as the estimator and the simulator land.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
BUILD=${OMNILIVO_BUILD_DIR:-$ROOT/build}
OUT=${OMNILIVO_DEMO_OUT:-$ROOT/out/demo}
SHARED=$(cd "$ROOT/.." && pwd)/shared

bash ci/install-deps.sh
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD" -j2 --target omnilivo
mkdir -p "$OUT"
"$BUILD/bin/omnilivo" evaluate "$SHARED/testdata/freiburg1_xyz-groundtruth.txt" \
  "$SHARED/testdata/freiburg1_xyz-rgbdslam.txt" --json "$OUT/ate.json"
echo "demo: metrics written to $OUT/ate.json"
