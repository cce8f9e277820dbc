#!/usr/bin/env bash
# End-to-end tests of the trust features (docs/trust.md): wrong-basin counts in `relsafe simulate`,
# `relsafe consistency` with calibration, the twin section of `relsafe observability`.
# Usage: twin_cli_test.sh RELSAFE_BINARY SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"  # bin, src, work; check, contains, finish
json() {  # json FILE PYTHON-EXPRESSION-ON-j
  "$py" -c "import json,sys; j=json.load(open(sys.argv[1])); print($2)" "$1"
}

sc="$src/examples/scenarios/s442_twin_vs_ekf.yaml"

# 1. simulate: the twin-aware estimator next to the plain EKF, wrong-basin counts in summary.json.
"$bin" simulate "$sc" --runs 3 --out "$work/sim" -q
check "simulate: exit 0" test $? -eq 0
check "simulate: estimator recorded" contains "$work/sim/summary.json" '"estimator": "twin_ekf"'
check "simulate: wrong_basin_steps in totals" contains "$work/sim/summary.json" '"wrong_basin_steps"'
check "simulate: NEES band in totals" contains "$work/sim/summary.json" '"fraction_in_band"'
check "simulate: CSV has the wrong-basin column" bash -c "head -1 '$work/sim/twin_ekf/runs/run_000.csv' | grep -q wrong1"
check "simulate: trajectory figure" test -s "$work/sim/trajectories.png"
planted_plain=$(json "$work/sim/summary.json" "[v for v in j['variants'] if v['name']=='ekf_planted'][0]['totals']['wrong_basin_steps']")
planted_twin=$(json "$work/sim/summary.json" "[v for v in j['variants'] if v['name']=='twin_planted'][0]['totals']['wrong_basin_steps']")
check "simulate: planted start, plain EKF stays in the wrong basin (> 150 robot-steps)" test "$planted_plain" -gt 150
check "simulate: planted start, twin-aware leaves it (< 1/3 of the plain EKF's)" test $((3 * planted_twin)) -lt "$planted_plain"
coll=$(json "$work/sim/summary.json" "[v for v in j['variants'] if v['name']=='twin_planted'][0]['totals']['runs_with_collision']")
check "simulate: planted start, twin-aware has no collision" test "$coll" -eq 0

# Determinism of the twin-aware estimator: 1 vs 2 threads.
"$bin" simulate "$sc" --variant twin_ekf --runs 4 --seed 9 --threads 1 --no-plots -q --out "$work/t1"
"$bin" simulate "$sc" --variant twin_ekf --runs 4 --seed 9 --threads 2 --no-plots -q --out "$work/t2"
check "same summary for 1 and 2 threads" cmp -s "$work/t1/summary.json" "$work/t2/summary.json"

# 2. consistency with calibration.
"$bin" consistency "$src/examples/scenarios/s52_twin_vs_ekf.yaml" --variant ekf --runs 6 --seed 3 --calibrate \
  --calibration-runs 6 --out "$work/cons" -q
check "consistency: exit 0" test $? -eq 0
check "consistency: json" test -s "$work/cons/consistency.json"
check "consistency: per-step NEES csv" test -s "$work/cons/ekf/nees.csv"
check "consistency: NEES figure" test -s "$work/cons/nees.png"
check "consistency: violation figure" test -s "$work/cons/violation_rates.png"
kappa=$(json "$work/cons/consistency.json" "j['variants'][0]['calibration']['moment_inflation']")
check "consistency: calibrated kappa >= 1" "$py" -c "import sys; sys.exit(0 if float('$kappa') >= 1 else 1)"
check "consistency: calibration seed differs" test "$(json "$work/cons/consistency.json" "j['variants'][0]['calibration']['seed']")" -eq 4
check "consistency: nominal rate eta/2" test "$(json "$work/cons/consistency.json" "j['variants'][0]['evaluation']['violation']['nominal_rate']")" = "0.25"
"$bin" consistency "$sc" --calibrate --seed 5 --calibration-seed 5 --out "$work/bad" 2> "$work/err.txt"
check "consistency: same seeds refused (exit 2)" test $? -eq 2
check "consistency: names the option" contains "$work/err.txt" "--calibration-seed"
check "consistency: nothing written" test ! -e "$work/bad"

# 3. bad estimator kind: exit 2 with the choices.
"$bin" simulate "$sc" --set estimator.kind=twin --out "$work/bad" 2> "$work/err.txt"
check "bad kind: exit 2" test $? -eq 2
check "bad kind: lists twin_ekf" contains "$work/err.txt" "twin_ekf"

# 4. observability: the twin maps beside the information map (when the verify layer is built).
if "$bin" observability --help > /dev/null 2>&1; then
  "$bin" observability "$src/examples/params/thesis-4.4.yaml" --grid "x=-4:4:21,y=-4:4:21,psi=0:270:4" \
    --out "$work/obs" -q
  check "observability: exit 0" test $? -eq 0
  check "observability: twin section" contains "$work/obs/observability.json" '"twin"'
  check "observability: twin grid" test -s "$work/obs/twin_grid.csv"
  check "observability: twin distance figure" test -s "$work/obs/twin_distance.png"
  check "observability: separation figure" test -s "$work/obs/twin_separation.png"
  # A two-line title must be split in gnuplot, not carry a literal backslash-n inside one quoted string.
  check "observability: separation title has no literal \\n" bash -c "! grep -F 'set title' '$work/obs/twin_separation.gp' | grep -qF '\\\\n'"
fi

finish
