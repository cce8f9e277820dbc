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
if command -v gnuplot > /dev/null; then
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
