#!/usr/bin/env bash
# End-to-end tests of the relsafe command line, as a user runs it.
# Usage: cli_test.sh RELSAFE_BINARY SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"  # bin, src, work; check, contains, finish

sc="$src/examples/scenarios/s442_cor1_vs_prop2.yaml"

# 1. A normal run produces the promised files.
"$bin" simulate "$sc" --runs 3 --out "$work/ok" -q
check "exit 0" test $? -eq 0
check "summary.json" test -s "$work/ok/summary.json"
check "run CSV" test -s "$work/ok/cor1/runs/run_002.csv"
check "prop2 CSV" test -s "$work/ok/prop2/runs/run_000.csv"
for f in trajectories distance estimation_error min_distance_hist; do
  check "figure $f.png" test -s "$work/ok/$f.png"
  check "script $f.gp" test -s "$work/ok/$f.gp"
done
check "PNG signature" bash -c "head -c 8 '$work/ok/distance.png' | od -An -c | grep -q 'P   N   G'"
check "summary records the seed" contains "$work/ok/summary.json" '"seed": 442'
check "summary has per-run fields" contains "$work/ok/summary.json" '"collision_steps"'
check "no staging left" bash -c "! ls -a '$work' | grep -q partial"

# 2. Determinism: same seed, 1 vs 2 threads -> byte-identical summary and CSV.
"$bin" simulate "$sc" --runs 4 --seed 9 --threads 1 --no-plots -q --out "$work/t1"
"$bin" simulate "$sc" --runs 4 --seed 9 --threads 2 --no-plots -q --out "$work/t2"
check "same summary for 1 and 2 threads" cmp -s "$work/t1/summary.json" "$work/t2/summary.json"
check "same CSV for 1 and 2 threads" cmp -s "$work/t1/prop2/runs/run_003.csv" "$work/t2/prop2/runs/run_003.csv"
"$bin" simulate "$sc" --runs 4 --seed 10 --no-plots -q --out "$work/t3"
check "other seed, other numbers" bash -c "! cmp -s '$work/t1/summary.json' '$work/t3/summary.json'"

# 3. Bad input: exit 2, file + key + expectation named, nothing written.
mkdir -p "$work/bad"
sed 's/R: 0.5/R: -1/' "$src/examples/params/thesis-4.4.yaml" > "$work/bad/params.yaml"
sed "s#params: ../params/thesis-4.4.yaml#params: params.yaml#" "$sc" > "$work/bad/scenario.yaml"
"$bin" simulate "$work/bad/scenario.yaml" --out "$work/bad_out" 2> "$work/err.txt"
check "bad R: exit 2" test $? -eq 2
check "bad R: names the file" contains "$work/err.txt" "params.yaml"
check "bad R: names the key" contains "$work/err.txt" "safety.R"
check "bad R: says what was expected" contains "$work/err.txt" "expected a number > 0"
check "bad R: no output dir" test ! -e "$work/bad_out"

"$bin" simulate "$sc" --set filter.famly=cor1 --out "$work/bad_out" 2> "$work/err.txt"
check "typo key: exit 2" test $? -eq 2
check "typo key: named" contains "$work/err.txt" "filter.famly"
"$bin" simulate "$sc" --filter prop3 --out "$work/bad_out" 2> "$work/err.txt"
check "bad family: exit 2" test $? -eq 2
check "bad family: lists choices" contains "$work/err.txt" "prop2"
"$bin" simulate "$work/nope.yaml" --out "$work/bad_out" 2> "$work/err.txt"
check "missing file: exit 2" test $? -eq 2
printf 'name: [unclosed\n' > "$work/bad/broken.yaml"
"$bin" simulate "$work/bad/broken.yaml" --out "$work/bad_out" 2> "$work/err.txt"
check "broken YAML: exit 2" test $? -eq 2
check "broken YAML: line given" contains "$work/err.txt" "line"
"$bin" simulate "$sc" --runs 0 --out "$work/bad_out" 2> "$work/err.txt"
check "runs 0: exit 2" test $? -eq 2
"$bin" simulate 2> "$work/err.txt"
check "missing argument: exit 2" test $? -eq 2
check "nothing half-written" test ! -e "$work/bad_out"

# 4. An existing directory that is not a relsafe output is never replaced.
mkdir -p "$work/precious" && echo keep > "$work/precious/notes.txt"
"$bin" simulate "$sc" --runs 1 --out "$work/precious" -q 2> "$work/err.txt"
check "foreign dir: exit 2" test $? -eq 2
check "foreign dir: untouched" contains "$work/precious/notes.txt" keep
# ... while an earlier output is replaced whole.
"$bin" simulate "$sc" --runs 1 --no-plots --out "$work/ok" -q
check "rerun replaces the output" test ! -e "$work/ok/cor1/runs/run_002.csv"

# 5. Replay: simulate --log, then replay the log; a bad log is rejected with its line and column.
"$bin" simulate "$sc" --runs 1 --variant prop2 --log --no-plots -q --out "$work/sim"
check "log written" test -s "$work/sim/prop2/logs/run_000.uwb.csv"
"$bin" replay "$work/sim/prop2/logs/run_000.uwb.csv" --out "$work/rep" -q
check "replay exit 0" test $? -eq 0
check "replay.json" contains "$work/rep/replay.json" '"position_rmse"'
check "replay figures" test -s "$work/rep/errors.png"
check "replay residual figure" test -s "$work/rep/residuals.png"
check "replay finds the parameter set from the log" contains "$work/rep/replay.json" '"name": "thesis-4.4"'
awk 'NR==7{$0="0.5,1,1,1,1,0,0,0,0,0,0,0,0,0,0,0,0,0"} {print}' "$work/sim/prop2/logs/run_000.uwb.csv" > "$work/bad.uwb.csv"
"$bin" replay "$work/bad.uwb.csv" --params "$src/examples/params/thesis-4.4.yaml" --out "$work/rep_bad" 2> "$work/err.txt"
check "bad log: exit 2" test $? -eq 2
check "bad log: line and column" contains "$work/err.txt" "bad.uwb.csv:8:1"
check "bad log: nothing written" test ! -e "$work/rep_bad"

finish
