#!/usr/bin/env bash
# The main job: install what is missing, build, then the whole chain on the default scenario
# (turning, three cameras, CI size): simulate -> run (full estimator) -> evaluate -> report,
# through `omnilivo suite validation/suites/demo.yaml`. Prints the ATE, the time per frame and
# where the trajectory, the colored map and the HTML report are.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
BUILD=${OMNILIVO_BUILD_DIR:-$ROOT/build}
OUT=${OMNILIVO_DEMO_OUT:-$ROOT/out/demo}

start=$(date +%s)
bash ci/install-deps.sh
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DOMNILIVO_BUILD_SIM=ON >/dev/null
cmake --build "$BUILD" -j2 --target omnilivo
built=$(date +%s)

status=0
"$BUILD/bin/omnilivo" suite validation/suites/demo.yaml -o "$OUT" || status=$?

/usr/bin/python3 - "$OUT/results.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
for run in r["runs"]:
    d = run["run_dir"]
    ate = run["ate_rmse_m"]
    print("demo: %s  %s" % (run["label"], run["verdict"]))
    print("  ATE RMSE (SE3-aligned)  %s" % ("%.4f m" % ate if ate is not None else "n/a"))
    if run["frame_ms_mean"] is not None:
        print("  time per frame          mean %.1f ms, p95 %.1f ms (%d frames)" % (
            run["frame_ms_mean"], run["frame_ms_p95"], run["frames"]))
    print("  colored map points      %d" % run["colored_points"])
    dur, rtf_run, rtf_chain = run.get("duration_s"), run.get("rtf_run"), run.get("rtf_chain")
    if rtf_run is not None:
        sim = run.get("simulate_wall_s")
        print("  real-time factor        run %.2f, chain %s (wall / %.1f s of sequence; < 1 is "
              "faster than real time)" % (rtf_run, "%.2f" % rtf_chain if rtf_chain is not None
                                          else "n/a", dur))
        print("  wall time               simulate %s%s, run %.1f s, evaluate %.2f s" % (
            "%.1f s" % sim if sim is not None else "n/a",
            " (cached)" if run.get("simulate_cached") else "", run["wall_s"],
            run.get("evaluate_wall_s") or 0.0))
    print("  sequence                %s" % run["sequence_dir"])
    print("  trajectory              %s/trajectory.tum" % d)
    print("  colored map             %s/colored_map.ply (and .pcd)" % d)
print("  report                  %s/report.html" % sys.argv[1].rsplit("/", 1)[0])
PY
echo "demo: chain took $(( $(date +%s) - built )) s after the build (exit status $status)"
exit $status
