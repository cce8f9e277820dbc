#!/usr/bin/env bash
# End-to-end tests of `relsafe simulate` on swarms (docs/swarm.md): the bundled 8- and 50-robot
# scenarios with their long files, swarm metrics and figures; the same output for 1 and 2 threads; bad
# swarm input refused with the key, exit 2 and nothing written.
# Usage: swarm_cli_test.sh RELSAFE_BINARY SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"  # bin, src, work; check, contains, finish
json() {  # json FILE PYTHON-EXPRESSION-ON-j
  "$py" -c "import json,sys; j=json.load(open(sys.argv[1])); print($2)" "$1"
}
lines() { wc -l < "$1"; }

s8="$src/examples/scenarios/swarm8_circle_swap.yaml"
s50="$src/examples/scenarios/swarm50_random_swap.yaml"

# 1. Eight robots, three families, shortened: files, metrics, figures.
"$bin" simulate "$s8" --runs 2 --set simulation.duration=60 --out "$work/s8" -q
check "swarm8: exit 0" test $? -eq 0
check "swarm8: robot count in summary" test "$(json "$work/s8/summary.json" "j['robots']")" -eq 8
check "swarm8: numbering stated" contains "$work/s8/summary.json" '"robot_numbering"'
for v in cor1 prop2 thm6; do
  check "swarm8 $v: long file, one row per robot per step (+ header)" \
    test "$(lines "$work/s8/$v/runs/run_000_robots.csv")" -eq $((8 * 241 + 1))
  check "swarm8 $v: swarm series" test "$(lines "$work/s8/$v/runs/run_000_swarm.csv")" -eq 242
  check "swarm8 $v: 28 pairs" test "$(lines "$work/s8/$v/runs/run_000_pairs.csv")" -eq 29
  check "swarm8 $v: no two-robot file" test ! -e "$work/s8/$v/runs/run_000.csv"
done
check "swarm8: robots numbered from 1" test "$(tail -n +2 "$work/s8/cor1/runs/run_000_robots.csv" | cut -d, -f2 | sort -n | uniq | tr '\n' ' ')" = "1 2 3 4 5 6 7 8 "
check "swarm8: pairs file's minimum is the run's" "$py" -c "
import json,csv,sys
j=json.load(open('$work/s8/summary.json'))
run=[v for v in j['variants'] if v['name']=='prop2'][0]['runs'][0]
m=min(float(r['min_distance']) for r in csv.DictReader(open('$work/s8/prop2/runs/run_000_pairs.csv')))
s=min(float(r['min_distance']) for r in csv.DictReader(open('$work/s8/prop2/runs/run_000_swarm.csv')))
sys.exit(0 if abs(m-run['min_distance'])<1e-8*max(1,m) and abs(s-m)<1e-8*max(1,m) else 1)"
for k in collision_pairs robots_at_goal deadlocked_robots runs_with_deadlock moments_below_set_steps; do
  check "swarm8: totals.$k" contains "$work/s8/summary.json" "\"$k\""
done
check "swarm8: per-run deadlock list" contains "$work/s8/summary.json" '"deadlocks"'
check "swarm8: runs.csv has the swarm columns" bash -c "head -1 '$work/s8/cor1/runs.csv' | grep -q 'robots,collision_pairs,robots_at_goal,deadlocked_robots'"
# The trajectory figure's file: robot by robot, blank-line separated, the long file's poses at its steps
# (every step up to 1000 of them; beyond, every k-th and the last, at most 1001 a robot).
paths_match() {  # paths_match DIR ROBOTS STEPS_PER_ROBOT
  "$py" - "$@" << 'EOF'
import csv, sys
d, n, steps = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
with open(d + "/run_000_robots.csv") as f:
    poses = {(r["robot"], r["t"]): (r["x"], r["y"], r["psi"]) for r in csv.DictReader(f)}
blocks = open(d + "/run_000_paths.csv").read().split("\n\n")
assert blocks[0].split("\n")[0] == "robot,t,x,y,psi", blocks[0][:40]
blocks[0] = blocks[0].split("\n", 1)[1]
blocks = [b for b in blocks if b.strip()]
assert len(blocks) == n, len(blocks)
last_t = max(float(t) for _, t in poses)
for k, b in enumerate(blocks):
    rows = [line.split(",") for line in b.strip().split("\n")]
    assert all(r[0] == str(k + 1) for r in rows), k
    assert len(rows) == steps, (k, len(rows))
    assert float(rows[0][1]) == 0.0 and float(rows[-1][1]) == last_t, (rows[0], rows[-1])
    for r in rows:
        assert tuple(r[2:]) == poses[(r[0], r[1])], r
EOF
}
check "swarm8: the trajectory figure's paths are the long file's poses" paths_match "$work/s8/prop2/runs" 8 241
"$bin" simulate "$s8" --variant prop2 --runs 1 --set simulation.duration=300 --no-plots -q --out "$work/s8long"
check "swarm8, 1201 steps: the paths keep every second step and the last" paths_match "$work/s8long/prop2/runs" 8 601
if command -v gnuplot > /dev/null; then
  check "swarm8: the pairs' histogram counts each variant's pairs file" "$py" -c "
import csv, math, sys
rows = list(csv.DictReader(open('$work/s8/pair_min_distance_hist.csv')))
for v in ('cor1', 'prop2', 'thm6'):
    d = [float(r['min_distance']) for r in csv.DictReader(open('$work/s8/' + v + '/runs/run_000_pairs.csv'))]
    first = round(float(rows[0]['bin_lo']) / 0.1)  # the rows start at the first bin any variant fills
    got = [0] * first + [int(r[v]) for r in rows] + [0]
    sure, maybe = [0] * len(got), [0] * len(got)  # the file's 9 digits may put a pair at a bin edge either side
    for x in d:
        lo, hi = int(math.floor((x - 1e-7) / 0.1)), int(math.floor((x + 1e-7) / 0.1))
        if lo == hi: sure[lo] += 1
        else: maybe[lo] += 1; maybe[hi] += 1
    assert sum(got) == len(d), (v, sum(got), len(d))
    assert all(s <= g <= s + m for g, s, m in zip(got, sure, maybe)), (v, got, sure, maybe)
    assert all(abs(float(r['bin_lo']) - 0.1 * (k + first)) < 1e-12 for k, r in enumerate(rows))
"
  check "swarm8: the trajectory figure reads each paths file once" \
    bash -c "grep -q 'run_000_paths.csv' '$work/s8/swarm_trajectories.gp' && ! grep -q 'for \\[k=' '$work/s8/swarm_trajectories.gp'"
  for f in swarm_trajectories min_pairwise_distance pair_min_distance_hist min_distance_hist; do
    check "swarm8: figure $f" test -s "$work/s8/$f.png"
    check "swarm8: script $f.gp" test -s "$work/s8/$f.gp"
  done
fi

# 2. Fifty robots, one family, short: same output for 1 and 2 threads.
"$bin" simulate "$s50" --variant prop2 --runs 2 --set simulation.duration=20 --threads 1 --no-plots -q --out "$work/a1"
check "swarm50: exit 0" test $? -eq 0
"$bin" simulate "$s50" --variant prop2 --runs 2 --set simulation.duration=20 --threads 2 --no-plots -q --out "$work/a2"
check "swarm50: same summary for 1 and 2 threads" cmp -s "$work/a1/summary.json" "$work/a2/summary.json"
check "swarm50: same long file for 1 and 2 threads" cmp -s "$work/a1/prop2/runs/run_001_robots.csv" "$work/a2/prop2/runs/run_001_robots.csv"
check "swarm50: 1225 pairs" test "$(lines "$work/a1/prop2/runs/run_000_pairs.csv")" -eq 1226

# 3. Unicycles: the figure shows headings.
"$bin" simulate "$s8" --variant prop2 --runs 1 --set simulation.duration=20 --set 'model={kind: unicycle, offset: 0.1}' \
  --out "$work/uni" -q
check "unicycle: exit 0" test $? -eq 0
if command -v gnuplot > /dev/null; then
  check "unicycle: headings drawn" contains "$work/uni/swarm_trajectories.gp" "with vectors"
fi

# 4. Bad input: exit 2, the key, nothing written.
bad() {  # bad NAME KEY --set ...
  local name="$1" key="$2"
  shift 2
  "$bin" simulate "$s8" "$@" --out "$work/bad" -q 2> "$work/err.txt"
  check "$name: exit 2" test $? -eq 2
  check "$name: names $key" contains "$work/err.txt" "$key"
  check "$name: nothing written" test ! -e "$work/bad"
}
bad "one robot" "swarm.count" --set swarm.count=1
bad "sensing range 0" "sensing.range" --set sensing.range=0
bad "unknown layout" "swarm.layout" --set swarm.layout=grid
bad "offset >= R" "model.offset" --set 'model={kind: unicycle, offset: 0.6}'
bad "shares not summing" "shares[0].w" --set 'shares=[{pair: [1, 2], w: [0.5, 0.6]}]'
bad "two robots at one start" "robots[1].start" --set 'robots=[{start: [0, 0, 0]}, {start: [0, 0, 0]}]' --set 'swarm=null'
bad "robot without tags" "robots[1].tags" --set 'robots=[{start: [0, 0, 0]}, {start: [3, 0, 0], tags: []}]' --set 'swarm=null' --set 'sensing=null'
"$bin" simulate "$s8" --log --out "$work/bad" -q 2> "$work/err.txt"
check "--log on a swarm: exit 2" test $? -eq 2
check "--log on a swarm: nothing written" test ! -e "$work/bad"

"$bin" consistency "$s8" --runs 2 --out "$work/bad" 2> "$work/err.txt"
check "consistency on a swarm: exit 2" test $? -eq 2
check "consistency on a swarm: nothing written" test ! -e "$work/bad"
"$bin" simulate "$s8" --set swarm.count=300 --set 'swarm.radius=60' --set 'sensing=null' --out "$work/bad" -q 2> "$work/err.txt"
check "300 robots without a sensing range: exit 2" test $? -eq 2
check "300 robots without a sensing range: names sensing.range" contains "$work/err.txt" "sensing.range"

finish swarm_cli
