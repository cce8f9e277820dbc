#!/usr/bin/env bash
# End-to-end tests of `relsafe falsify` and `relsafe counterexample`, as a user runs them.
# Usage: falsify_cli_test.sh RELSAFE_BINARY SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"  # bin, src, work; check, contains, finish
# The verdict of claim $2 in JSON file $1 (the line after its "id").
verdict_of() { "$py" - "$1" "$2" <<'EOF'
import json, sys
j = json.load(open(sys.argv[1]))
print(next(c["verdict"] for c in j["claims"] if c["id"] == sys.argv[2]))
EOF
}
# JSON without the wall-clock fields, for determinism checks.
strip_seconds() { "$py" - "$1" <<'EOF'
import json, sys
j = json.load(open(sys.argv[1]))
for c in j["claims"]:
    c.pop("seconds", None)
print(json.dumps(j, sort_keys=True))
EOF
}

ex1="$src/examples/params/example1.yaml"
t44="$src/examples/params/thesis-4.4.yaml"

# 1. falsify: table on the terminal, JSON for machines.
"$bin" falsify "$ex1" --claims cor1.boundary,prop2.boundary,thm6.markov --budget 3000 --json "$work/ex1.json" > "$work/out.txt"
check "falsify exit 0" test $? -eq 0
check "table header" contains "$work/out.txt" "max violation"
check "table row" contains "$work/out.txt" "cor1.boundary"
check "JSON written" test -s "$work/ex1.json"
check "cor1.boundary falsified" test "$(verdict_of "$work/ex1.json" cor1.boundary)" = falsified
check "prop2.boundary no violation" test "$(verdict_of "$work/ex1.json" prop2.boundary)" = no_violation_found
check "thm6.markov no violation" test "$(verdict_of "$work/ex1.json" thm6.markov)" = no_violation_found
check "seed recorded" contains "$work/ex1.json" '"seed": 1,'
check "witness named" contains "$work/ex1.json" '"p_hat.x"'
check "exact value" contains "$work/ex1.json" '"max_violation_exact"'
check "markov report" contains "$work/ex1.json" '"worst_case"'

# 2. Same seed, same result for 1 and 2 threads.
"$bin" falsify "$t44" --claims cor1.everywhere,prop1.everywhere,thm5.inclusion --budget 2000 --threads 1 -q --json "$work/t1.json"
"$bin" falsify "$t44" --claims cor1.everywhere,prop1.everywhere,thm5.inclusion --budget 2000 --threads 2 -q --json "$work/t2.json"
check "same JSON for 1 and 2 threads" test "$(strip_seconds "$work/t1.json")" = "$(strip_seconds "$work/t2.json")"
"$bin" falsify "$t44" --claims cor1.everywhere --budget 2000 --seed 5 -q --json "$work/t3.json"
check "seed 5 recorded" contains "$work/t3.json" '"seed": 5,'

# 3. A scenario file is accepted (it references a parameter set: one schema).
"$bin" falsify "$src/examples/scenarios/s442_cor1_vs_prop2.yaml" --claims prop2.boundary --budget 1000 -q --json "$work/sc.json"
check "scenario input: exit 0" test $? -eq 0
check "scenario input: set name" contains "$work/sc.json" '"name": "thesis-4.4"'

# 4. Bad input: exit 2, what was expected named, nothing written.
"$bin" falsify "$ex1" --claims cor1.boundry --json "$work/bad.json" 2> "$work/err.txt"
check "unknown claim: exit 2" test $? -eq 2
check "unknown claim: lists ids" contains "$work/err.txt" "prop2.everywhere"
check "unknown claim: no JSON" test ! -e "$work/bad.json"
"$bin" falsify "$ex1" --budget 0 2> "$work/err.txt"
check "budget 0: exit 2" test $? -eq 2
check "budget 0: says --budget" contains "$work/err.txt" "--budget"
"$bin" falsify "$work/nope.yaml" 2> "$work/err.txt"
check "missing file: exit 2" test $? -eq 2
sed 's/R: 0.5/R: -1/' "$ex1" > "$work/badR.yaml"
"$bin" falsify "$work/badR.yaml" --json "$work/bad.json" 2> "$work/err.txt"
check "bad R: exit 2" test $? -eq 2
check "bad R: names the key" contains "$work/err.txt" "safety.R"
check "bad R: no JSON" test ! -e "$work/bad.json"
"$bin" falsify "$ex1" --claims cor1.boundary --budget 200 --json "$work/no/such/dir/out.json" -q
check "JSON dir missing: created" test -s "$work/no/such/dir/out.json"
echo x > "$work/plain_file"
"$bin" falsify "$ex1" --json "$work/plain_file/out.json" 2> "$work/err.txt"
check "JSON under a file: exit 2" test $? -eq 2
check "JSON under a file: --json named" contains "$work/err.txt" "relsafe: error: --json: "
"$bin" falsify "$ex1" --covariance 1,2 2> "$work/err.txt"
check "bad covariance: exit 2" test $? -eq 2

# 5. counterexample: a small exact instance like Example 1, replayed with figures.
"$bin" counterexample "$ex1" --claim cor1.boundary --budget 4000 --replay "$work/cx" > "$work/cx.txt"
check "counterexample exit 0" test $? -eq 0
check "counterexample found" contains "$work/cx.txt" "COUNTEREXAMPLE (checked in exact arithmetic)"
check "conclusion fails" contains "$work/cx.txt" "[FAILS] p^T v <= 0 (4.19)"
check "hypotheses hold" contains "$work/cx.txt" "hypotheses (all hold exactly)"
check "replay says collision" contains "$work/cx.txt" "drops below 2R"
for f in counterexample.json counterexample.txt scenario.yaml replay.csv distance.png boundary_condition.png trajectories.png; do
  check "replay file $f" test -s "$work/cx/$f"
done
check "replay JSON found" contains "$work/cx/counterexample.json" '"found": true'
check "no staging left" bash -c "! ls -a '$work' | grep -q partial"
# The replay's scenario runs through `relsafe simulate` and shows the collision there too.
"$bin" simulate "$work/cx/scenario.yaml" --no-plots -q --out "$work/sim"
check "replay scenario simulates" test $? -eq 0
check "simulate sees the collision" bash -c "\"$py\" -c \"import json,sys; j=json.load(open('$work/sim/summary.json')); sys.exit(0 if j['variants'][0]['totals']['runs_with_collision'] == 1 else 1)\""

# 6. No counterexample to a theorem: said so, nothing replayed.
"$bin" counterexample "$ex1" --claim prop2.boundary --budget 2000 --replay "$work/cx2" > "$work/cx2.txt"
check "theorem: exit 0" test $? -eq 0
check "theorem: no counterexample" contains "$work/cx2.txt" "no counterexample found"
check "theorem: no replay dir" test ! -e "$work/cx2"
"$bin" counterexample "$ex1" --claim nope 2> "$work/err.txt"
check "bad claim: exit 2" test $? -eq 2
mkdir -p "$work/precious" && echo keep > "$work/precious/notes.txt"
"$bin" counterexample "$ex1" --claim cor1.boundary --budget 2000 --replay "$work/precious" > /dev/null 2> "$work/err.txt"
check "foreign dir: exit 2" test $? -eq 2
check "foreign dir: untouched" contains "$work/precious/notes.txt" keep

finish
