#!/usr/bin/env bash
# End-to-end tests of `relsafe sweep` and `relsafe sweep-merge` (docs/sweep.md): the bundled example,
# the same sweep.csv bytes for threads, shards + merge, a resumed run after a kill and after damaged
# cell files; every refusal exits 2 and writes nothing.
# Usage: sweep_cli_test.sh RELSAFE_BINARY SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"  # bin, src, work; check, contains, finish
cd "$work" || exit 1
t44="$src/examples/params/thesis-4.4.yaml"
spec_with() {  # spec_with FILE AXES...: a quick spec (4 cells unless the axes say otherwise)
  local f="$1"
  shift
  {
    echo "base: $t44"
    echo "axes:"
    for a in "$@"; do echo "  - $a"; done
    echo "compute: {claims: [cor1.boundary, prop2.boundary], feasibility: true, max_boxes: 1000, search_budget: 200, seed: 5}"
  } > "$f"
}
spec_with quick.yaml "{key: safety.gamma, values: [0.1, 0.4]}" "{key: safety.alpha, logspace: [0.25, 1, 2]}"

# 1. The bundled example: every output, one row per cell in index order.
"$bin" sweep "$src/examples/sweeps/thesis-gamma-kb.yaml" --out ex > ex.txt
check "example: exit 0" test $? -eq 0
check "example: sweep.csv has a header and 6 rows" test "$(wc -l < ex/sweep.csv)" -eq 7
check "example: columns" test "$(head -1 ex/sweep.csv | cut -d, -f1-5)" = "index,safety.gamma,safety.kb,prop1.boundary.verdict,prop1.boundary.margin"
check "example: rows in index order" test "$(cut -d, -f1 ex/sweep.csv | tail -n +2 | tr '\n' ' ')" = "0 1 2 3 4 5 "
check "example: sweep.json counts" "$py" -c "
import json, sys
j = json.load(open('ex/sweep.json'))
c = j['counts']['prop2.boundary']
sys.exit(0 if sum(c.values()) == 6 and len(j['cells']) == 6 and j['spec_hash'] else 1)"
check "example: summary" contains ex.txt "prop2.boundary"
check "example: one cell file per cell" test "$(ls ex/cells | wc -l)" -eq 6
check "example: report states the region" contains ex/report.md "prop2.boundary is **proved**"
check "example: report says cor1 is falsified" contains ex/report.md "cor1.boundary is **falsified**"
check "example: heat map data" test -s ex/heatmaps/prop2.boundary__safety.gamma__safety.kb.csv
check "example: heat map script" test -s ex/heatmaps/prop2.boundary__safety.gamma__safety.kb.gp
if command -v gnuplot > /dev/null; then
  check "example: heat map" test -s ex/heatmaps/prop2.boundary__safety.gamma__safety.kb.png
  check "example: report shows it" contains ex/report.md "(heatmaps/prop2.boundary__safety.gamma__safety.kb.png)"
fi

# 2. Threads do not change a byte.
"$bin" sweep quick.yaml --out serial -q
check "serial: exit 0" test $? -eq 0
"$bin" sweep quick.yaml --out threads --threads 2 -q
check "threads: exit 0" test $? -eq 0
check "threads: same sweep.csv" cmp -s serial/sweep.csv threads/sweep.csv
check "threads: same sweep.json" cmp -s serial/sweep.json threads/sweep.json

# 3. Shards 0/2 and 1/2, merged: the serial run's bytes.
"$bin" sweep quick.yaml --out s0 --shard 0/2 -q && "$bin" sweep quick.yaml --out s1 --shard 1/2 -q
check "shards: exit 0" test $? -eq 0
check "shard 0 holds the even cells" test "$(ls s0/cells | tr '\n' ' ')" = "00000000.cell 00000002.cell "
"$bin" sweep-merge s0 s1 --out merged -q
check "merge: exit 0" test $? -eq 0
check "merge: same sweep.csv" cmp -s serial/sweep.csv merged/sweep.csv
"$bin" sweep-merge s0 --out half -q 2> half.err
check "merge of an incomplete set: exit 2" test $? -eq 2
check "merge names what is missing" contains half.err "missing"
check "merge of an incomplete set writes nothing" test ! -e half
"$bin" sweep-merge s0 s1 s1 --out twice -q 2> twice.err
check "overlapping shards: exit 2" test $? -eq 2
check "overlap named" contains twice.err "overlap"

# 4. Resume: a run killed part-way, then rerun, ends with the same bytes (and skips finished cells).
spec_with resume.yaml "{key: safety.gamma, linspace: [0.05, 0.5, 8]}" "{key: safety.alpha, values: [0.5]}"
"$bin" sweep resume.yaml --out full -q
"$bin" sweep resume.yaml --out killed -q &
pid=$!
for _ in $(seq 1 200); do
  [ "$(ls killed/cells 2>/dev/null | grep -c '\.cell$')" -ge 2 ] && break
  sleep 0.05
done
kill -KILL "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
done_before=$(ls killed/cells | grep -c '\.cell$')
check "killed part-way" test "$done_before" -ge 1 -a "$done_before" -lt 8
check "killed: no sweep.csv yet" test ! -e killed/sweep.csv
"$bin" sweep resume.yaml --out killed > resumed.txt
check "resumed: exit 0" test $? -eq 0
check "resumed: skipped the finished cells" contains resumed.txt "$done_before finished before"
check "resumed: same sweep.csv" cmp -s full/sweep.csv killed/sweep.csv
check "resumed: no temporary files left" test -z "$(ls -A killed/cells | grep -v '\.cell$')"

# 5. Damaged cell files (truncated, one byte changed) are recomputed: the same bytes again.
cp -r full damaged
head -c 20 damaged/cells/00000003.cell > t && mv t damaged/cells/00000003.cell
sed -i '2s/proved/proven/; 2s/falsified/falsifies/' damaged/cells/00000005.cell
"$bin" sweep resume.yaml --out damaged > damaged.txt
check "damaged: exit 0" test $? -eq 0
check "damaged: two recomputed" contains damaged.txt "2 damaged and recomputed"
check "damaged: same sweep.csv" cmp -s full/sweep.csv damaged/sweep.csv

# 6. Ctrl-C: exit 130, no partial file under a final name, and the rerun completes.
set -m  # the job gets SIGINT at its default (a non-interactive shell ignores it in jobs started with &)
"$bin" sweep resume.yaml --out interrupted -q &
pid=$!
set +m
for _ in $(seq 1 200); do
  [ "$(ls interrupted/cells 2>/dev/null | grep -c '\.cell$')" -ge 1 ] && break
  sleep 0.05
done
kill -INT "$pid"
wait "$pid"
check "Ctrl-C: exit 130" test $? -eq 130
check "Ctrl-C: no temporary file left" test -z "$(ls -A interrupted/cells | grep -v '\.cell$')"
"$bin" sweep resume.yaml --out interrupted -q
check "Ctrl-C: rerun gives the same sweep.csv" cmp -s full/sweep.csv interrupted/sweep.csv

# 7. Refusals: exit 2, the spec file and the key named, nothing written.
refused() {  # refused NAME EXPECTED-TEXT SPEC-BODY [OPTIONS...]
  local name="$1" text="$2" body="$3"
  shift 3
  printf '%s\n' "$body" > bad.yaml
  "$bin" sweep bad.yaml --out "bad-$name" "$@" > /dev/null 2> bad.err
  local rc=$?
  check "$name: exit 2" test $rc -eq 2
  check "$name: message" contains bad.err "$text"
  check "$name: names the spec" contains bad.err "bad.yaml"
  check "$name: nothing written" test ! -e "bad-$name"
}
q="compute: {claims: [cor1.boundary], max_boxes: 1000, search_budget: 100}"
refused unknown-key "colour" "base: $t44
axes: [{key: safety.R, values: [0.5]}]
$q
colour: red"
refused empty-axis "non-empty list" "base: $t44
axes: [{key: safety.R, values: []}]
$q"
refused non-numeric "expected a number" "base: $t44
axes: [{key: safety.R, values: [0.5, big]}]
$q"
refused linspace-n "linspace" "base: $t44
axes: [{key: safety.R, linspace: [0.4, 0.6, 0]}]
$q"
refused logspace-bound "bounds > 0" "base: $t44
axes: [{key: safety.alpha, logspace: [0, 1, 3]}]
$q"
refused missing-key "safety.colour" "base: $t44
axes: [{key: safety.colour, values: [1]}]
$q"
refused loader-refuses "safety.gamma" "base: $t44
axes: [{key: safety.gamma, values: [-1]}]
$q"
refused too-many "--force" "base: $t44
axes: [{key: safety.alpha, linspace: [0.1, 1, 400]}, {key: safety.R, linspace: [0.4, 0.6, 400]}]
$q"
refused scenario-key "scenario base" "base: $t44
axes: [{key: estimator.Ts, values: [0.1]}]
$q"
refused monte-carlo-on-params "compute.monte_carlo" "base: $t44
axes: [{key: safety.R, values: [0.5]}]
compute: {monte_carlo: {runs: 3}}"
"$bin" sweep quick.yaml --out bad-shard --shard 2/2 2> bad.err
check "bad shard: exit 2" test $? -eq 2
check "bad shard: message" contains bad.err "--shard"
check "bad shard: nothing written" test ! -e bad-shard
spec_with other.yaml "{key: safety.gamma, values: [0.1, 0.2]}"
"$bin" sweep other.yaml --out serial 2> other.err
check "another spec in a used directory: exit 2" test $? -eq 2
check "another spec: said" contains other.err "another spec"
check "another spec: the directory untouched" cmp -s serial/sweep.csv threads/sweep.csv

# 8. A scenario base: Monte Carlo per cell, the collision rate with its interval; variants must be chosen.
cat > mc.yaml <<YAML
base: $src/examples/scenarios/s442_cor1_vs_prop2.yaml
variant: prop2
axes: [{key: params.safety.gamma, values: [0.1, 0.3]}]
compute: {claims: [cor1.boundary], max_boxes: 1000, search_budget: 100, monte_carlo: {runs: 3, seed: 4, interval: wilson}}
YAML
"$bin" sweep mc.yaml --out mc -q --no-plots
check "monte carlo: exit 0" test $? -eq 0
check "monte carlo: columns" contains mc/sweep.csv "mc.runs,mc.collisions,mc.rate,mc.lo,mc.hi"
check "monte carlo: 3 runs per cell, rate within its interval" "$py" -c "
import csv, sys
rows = list(csv.DictReader(open('mc/sweep.csv')))
ok = len(rows) == 2 and all(r['mc.runs'] == '3' and float(r['mc.lo']) <= float(r['mc.rate']) <= float(r['mc.hi']) for r in rows)
sys.exit(0 if ok else 1)"
check "monte carlo: seeds recorded" contains mc/sweep.json '"monte_carlo": '
grep -v '^variant:' mc.yaml > novariant.yaml
"$bin" sweep novariant.yaml --out novariant -q 2> novariant.err
check "scenario with variants, none named: exit 2" test $? -eq 2
check "scenario with variants: says to name one" contains novariant.err "name one"
check "scenario with variants: nothing written" test ! -e novariant

finish sweep_cli
