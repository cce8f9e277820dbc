#!/usr/bin/env bash
# End-to-end tests of `relsafe observability` and of `relsafe simulate --gramian-window`, as a user runs them.
# Usage: observability_cli_test.sh RELSAFE_BINARY SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"  # bin, src, work; check, contains, finish

params="$src/examples/params/thesis-4.4.yaml"
grid="x=-3:3:61,y=-3:3:61,psi=0:90:3"

# 1. A normal run produces the promised files.
"$bin" observability "$params" --grid "$grid" --out "$work/ok" > "$work/out.txt" 2> "$work/err.txt"
check "exit 0" test $? -eq 0
for f in grid.csv worst.csv flags.json observability.json; do check "file $f" test -s "$work/ok/$f"; done
for f in map_psi000 map_psi045 map_psi090 map_worst; do
  check "figure $f.png" test -s "$work/ok/$f.png"
  check "script $f.gp" test -s "$work/ok/$f.gp"
done
check "PNG signature" bash -c "head -c 8 '$work/ok/map_worst.png' | od -An -c | grep -q 'P   N   G'"
check "grid.csv has one row per pose" test "$(wc -l < "$work/ok/grid.csv")" -eq $((61 * 61 * 3 + 1))
check "grid.csv header" contains "$work/ok/grid.csv" "x,y,psi_deg,lambda1,lambda2,lambda3,condition,rank,crlb_position,flags,kinds"
# Thesis layout: all four tags collinear exactly on y = 0 at psi = 0 (61 cells), never at 45 or 90 degrees.
check "flags: 61 all-collinear cells" contains "$work/ok/flags.json" '"all_collinear": 61'
check "flags: kind listed per pose" contains "$work/ok/flags.json" '"kinds": ['
check "flags: exact predicate named" contains "$work/ok/flags.json" "Exact_predicates_inexact_constructions_kernel"
check "collinear row has rank 1" bash -c "grep -c '^[-0-9.e]*,0,0,.*,1,inf,1,all_collinear' '$work/ok/grid.csv' | grep -q '^5[0-9]$'"
check "summary: range variance w^2/3" contains "$work/ok/observability.json" '"value": 0.08333333333333333'
check "summary records the seed" contains "$work/ok/observability.json" '"seed": 1'
check "summary: rank tolerance" contains "$work/ok/observability.json" '"rank_tolerance": 1e-12'
check "terminal: V" contains "$work/out.txt" "sigma^2 = w^2/3"
check "terminal: exact flags" contains "$work/out.txt" "exact flags (CGAL)"
check "terminal: adversarial pose" contains "$work/out.txt" "adversarial pose search (seed 1)"
check "no staging left" bash -c "! ls -a '$work' | grep -q partial"

# 2. Determinism: 1 vs 2 threads give identical files; the seed changes the search only.
"$bin" observability "$params" --grid "$grid" --threads 1 --no-plots -q --search --starts 8 --out "$work/t1"
"$bin" observability "$params" --grid "$grid" --threads 2 --no-plots -q --search --starts 8 --out "$work/t2"
for f in grid.csv worst.csv flags.json observability.json search.json; do
  check "same $f for 1 and 2 threads" cmp -s "$work/t1/$f" "$work/t2/$f"
done
"$bin" observability "$params" --grid "$grid" --no-plots -q --search --starts 8 --seed 2 --out "$work/t3"
check "same grid for another seed" cmp -s "$work/t1/grid.csv" "$work/t3/grid.csv"
check "other seed, other search" bash -c "! cmp -s '$work/t1/search.json' '$work/t3/search.json'"
check "search records the seed" contains "$work/t3/search.json" '"seed": 2'
check "search names NLopt" contains "$work/t3/search.json" "NLopt LN_COBYLA"

# 3. Layout comparison.
"$bin" observability "$params" --grid "x=-4:4:21,y=-4:4:21,psi=0:270:4" --layouts "$src/examples/layouts/compare.yaml" \
  --starts 8 --out "$work/lay" > "$work/lay.txt"
check "layouts: exit 0" test $? -eq 0
check "layouts: table file" test -s "$work/lay/layouts/layouts.csv"
check "layouts: figure" test -s "$work/lay/layouts/layouts.png"
check "layouts: six rows" test "$(wc -l < "$work/lay/layouts/layouts.csv")" -eq 7
check "layouts: table printed" contains "$work/lay.txt" "triangle + pair"
check "layouts: in the summary" contains "$work/lay/observability.json" '"layouts": ['

# 4. Noise of kind none: unit variance, said so.
"$bin" observability "$params" --grid "x=1:2:3,y=1:2:3,psi=0" --set 'sensors.range_noise={kind: none}' --no-plots \
  --out "$work/none" > "$work/none.txt"
check "noise none: exit 0" test $? -eq 0
check "noise none: unit variance said" contains "$work/none.txt" "unit variance"
check "noise none: recorded" contains "$work/none/observability.json" '"unit_fallback": true'

# 5. Bad input: exit 2, option/file + key + expectation named, nothing written.
"$bin" observability "$params" --grid "x=-1:1:3,q=0:1:2" --out "$work/bad_out" 2> "$work/err.txt"
check "bad grid axis: exit 2" test $? -eq 2
check "bad grid axis: names --grid" contains "$work/err.txt" "--grid"
check "bad grid axis: names the axis" contains "$work/err.txt" "key 'q'"
check "bad grid axis: says what was expected" contains "$work/err.txt" "expected an axis name x, y or psi"
"$bin" observability "$params" --grid "x=1:0:3" --out "$work/bad_out" 2> "$work/err.txt"
check "bad grid range: exit 2" test $? -eq 2
check "bad grid range: expected" contains "$work/err.txt" "expected LO <= HI"
"$bin" observability "$params" --grid "x=-1:1:abc" --out "$work/bad_out" 2> "$work/err.txt"
check "bad grid count: exit 2" test $? -eq 2
mkdir -p "$work/bad"
sed 's/R: 0.5/R: -1/' "$params" > "$work/bad/params.yaml"
"$bin" observability "$work/bad/params.yaml" --out "$work/bad_out" 2> "$work/err.txt"
check "bad R: exit 2" test $? -eq 2
check "bad R: names the file" contains "$work/err.txt" "params.yaml"
check "bad R: names the key" contains "$work/err.txt" "safety.R"
printf 'layouts:\n  - name: a\n    tags1: [[0, 0], [0, 0]]\n' > "$work/bad/layouts.yaml"
"$bin" observability "$params" --layouts "$work/bad/layouts.yaml" --out "$work/bad_out" 2> "$work/err.txt"
check "bad layout: exit 2" test $? -eq 2
check "bad layout: names the key" contains "$work/err.txt" "layouts[0].tags1[1]"
check "bad layout: expected" contains "$work/err.txt" "distinct"
"$bin" observability "$params" --rank-tol 2 --out "$work/bad_out" 2> "$work/err.txt"
check "bad rank tol: exit 2" test $? -eq 2
check "bad rank tol: named" contains "$work/err.txt" "--rank-tol"
"$bin" observability "$work/nope.yaml" --out "$work/bad_out" 2> "$work/err.txt"
check "missing params: exit 2" test $? -eq 2
"$bin" observability 2> "$work/err.txt"
check "missing argument: exit 2" test $? -eq 2
check "nothing half-written" test ! -e "$work/bad_out"

# 6. An existing directory that is not a relsafe output is never replaced; an earlier output is.
mkdir -p "$work/precious" && echo keep > "$work/precious/notes.txt"
"$bin" observability "$params" --grid "$grid" --out "$work/precious" -q 2> "$work/err.txt"
check "foreign dir: exit 2" test $? -eq 2
check "foreign dir: untouched" contains "$work/precious/notes.txt" keep
"$bin" observability "$params" --grid "x=1:2:3,y=1:2:3,psi=0" --no-plots -q --out "$work/ok"
check "rerun replaces the output" test ! -e "$work/ok/map_psi045.png"

# 7. simulate --gramian-window: per-step Gramian, coloured trajectories, poor windows in summary.json.
sc="$src/examples/scenarios/s442_cor1_vs_prop2.yaml"
"$bin" simulate "$sc" --runs 2 --gramian-window 20 --out "$work/sim" > "$work/sim.txt"
check "gramian: exit 0" test $? -eq 0
check "gramian: per-run CSV" test -s "$work/sim/cor1/runs/run_001_gramian.csv"
check "gramian: CSV header" contains "$work/sim/cor1/runs/run_000_gramian.csv" "t,k,x1,y1,x2,y2,gram_lmin1,gram_cond1"
check "gramian: figure" test -s "$work/sim/gramian_trajectories.png"
check "gramian: summary block" contains "$work/sim/summary.json" '"gramian"'
check "gramian: poor windows listed" contains "$work/sim/summary.json" '"poor": ['
check "gramian: terminal" contains "$work/sim.txt" "observability Gramian over 20 steps"
check "gramian: existing outputs kept" test -s "$work/sim/cor1/runs/run_000.csv"
"$bin" simulate "$sc" --runs 2 --no-plots -q --out "$work/sim0"
check "gramian off by default" test ! -e "$work/sim0/cor1/runs/run_000_gramian.csv"
check "run CSV unchanged by the option" cmp -s "$work/sim/cor1/runs/run_000.csv" "$work/sim0/cor1/runs/run_000.csv"
"$bin" simulate "$sc" --gramian-window -3 --out "$work/bad_out" 2> "$work/err.txt"
check "bad gramian window: exit 2" test $? -eq 2
check "bad gramian window: named" contains "$work/err.txt" "--gramian-window"

finish
