#!/usr/bin/env bash
# Memory and time bounds under hostile input, end to end: a campaign's memory does not grow with its
# runs, a long log replays in bounded memory with decimated figures, endless or non-physical inputs
# are refused with exit 2 naming the option or file:line:column and key, and every search ends within
# its time budget and says so.
# Usage: hostile_bounds_test.sh RELSAFE_BINARY SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"  # bin, src, work; check, contains, finish
lines() { wc -l < "$1" | tr -d ' '; }
json() {  # json FILE PYTHON-EXPRESSION-ON-j
  "$py" -c "import json,sys; j=json.load(open(sys.argv[1])); print($2)" "$1"
}
# Maximum resident set size in kB of a command (empty when /usr/bin/time is missing).
max_rss() {
  [ -x /usr/bin/time ] || return 0
  # Under AddressSanitizer (the `ci` preset) freed memory is held in a quarantine that would count as growth.
  ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}quarantine_size_mb=0:thread_local_quarantine_size_kb=0" \
    /usr/bin/time -f '%M' -o "$work/rss.txt" "$@" > /dev/null 2>&1
  cat "$work/rss.txt"
}
# Exit status and stderr of a command expected to fail: refused NAME WHAT COMMAND...
refused() {
  local name="$1" what="$2"
  shift 2
  timeout 60 "$@" > /dev/null 2> "$work/err.txt"
  local rc=$?
  check "$name: exit 2" test "$rc" -eq 2
  check "$name: says '$what'" contains "$work/err.txt" "$what"
}

sc="$src/examples/scenarios/s442_cor1_vs_prop2.yaml"
t44="$src/examples/params/thesis-4.4.yaml"
short=(--variant cor1 --set simulation.duration=5 --no-plots -q)  # 20 steps a run: the run count is what these checks vary

# 1. simulate: the memory of a campaign does not grow with its runs.
rss_small=$(max_rss "$bin" simulate "$sc" "${short[@]}" --threads 2 --runs 50 --out "$work/m50")
rss_large=$(max_rss "$bin" simulate "$sc" "${short[@]}" --threads 2 --runs 2000 --out "$work/m2000")
if [ -n "$rss_small" ]; then
  echo "max RSS: 50 runs $rss_small kB, 2000 runs $rss_large kB"
  check "2000 runs in about the memory of 50" test $((rss_large - rss_small)) -lt 16000
fi
check "runs.csv: one row per run" test "$(lines "$work/m2000/cor1/runs.csv")" -eq 2001
check "time series for the first 100 runs only" test -s "$work/m2000/cor1/runs/run_099.csv"
check "no time series beyond --series" test ! -e "$work/m2000/cor1/runs/run_100.csv"
check "summary.json lists the first 100 runs" test "$(json "$work/m2000/summary.json" 'len(j["variants"][0]["runs"])')" -eq 100
check "summary.json totals count every run" test "$(json "$work/m2000/summary.json" 'j["variants"][0]["totals"]["runs"]')" -eq 2000

# --series N|all, and the same files for any thread count.
"$bin" simulate "$sc" --variant cor1 --set simulation.duration=20 -q --runs 5 --series 2 --log --out "$work/s2"
check "--series 2: run_001.csv" test -s "$work/s2/cor1/runs/run_001.csv"
check "--series 2: no run_002.csv" test ! -e "$work/s2/cor1/runs/run_002.csv"
check "--series 2: logs of those runs only" test ! -e "$work/s2/cor1/logs/run_002.uwb.csv"
check "--series 2: distance figure plots them" contains "$work/s2/distance.gp" "for [k=0:1]"
check "--series 2: recorded in summary.json" contains "$work/s2/summary.json" '"series": 2'
"$bin" simulate "$sc" "${short[@]}" --runs 30 --series all --threads 1 --out "$work/a1"
"$bin" simulate "$sc" "${short[@]}" --runs 30 --series all --threads 2 --out "$work/a2"
check "--series all" test -s "$work/a1/cor1/runs/run_029.csv"
check "same runs.csv for 1 and 2 threads" cmp -s "$work/a1/cor1/runs.csv" "$work/a2/cor1/runs.csv"
check "same summary.json for 1 and 2 threads" cmp -s "$work/a1/summary.json" "$work/a2/summary.json"
refused "--series -1" "--series" "$bin" simulate "$sc" --series -1 --out "$work/bad"
refused "--series many" "or 'all'" "$bin" simulate "$sc" --series many --out "$work/bad"

# 2. replay: a long log in bounded memory; the figures read a decimated copy.
"$bin" simulate "$sc" --variant prop2 --runs 1 --series 1 --log --no-plots -q --set simulation.duration=15000 \
  --out "$work/long"
log="$work/long/prop2/logs/run_000.uwb.csv"
check "long log: 60001 rows" test "$(grep -vc '^#' "$log")" -eq 60002
rss_long=$(max_rss "$bin" replay "$log" --no-plots -q --out "$work/rep_long")
"$bin" simulate "$sc" --variant prop2 --runs 1 --log --no-plots -q --out "$work/shortlog"
rss_short=$(max_rss "$bin" replay "$work/shortlog/prop2/logs/run_000.uwb.csv" --no-plots -q --out "$work/rep_short")
if [ -n "$rss_long" ]; then
  echo "max RSS of replay: 601 rows $rss_short kB, 60001 rows $rss_long kB"
  # At most 20000 rows kept for the figures (about 10 MB) and the quantile sketch (at most 1 MiB).
  check "replay memory does not grow with the rows" test $((rss_long - rss_short)) -lt 24000
fi
check "replay.csv has every row" test "$(lines "$work/rep_long/replay.csv")" -eq 60002
check "replay_plot.csv at most 20000 rows" test "$(lines "$work/rep_long/replay_plot.csv")" -le 20001
check "replay.json names the decimation" test "$(json "$work/rep_long/replay.json" 'j["figure_rows"]["stride"]')" -ge 4
check "short log: no decimated copy" test ! -e "$work/rep_short/replay_plot.csv"

# 3. Endless and non-log inputs.
refused "/dev/zero as a log" "/dev/zero:1: expected lines of at most 65536 bytes" \
  "$bin" replay /dev/zero --params "$t44" --out "$work/bad"
refused "/dev/zero, parameter set from the log" "/dev/zero:1" "$bin" replay /dev/zero --out "$work/bad"
refused "a directory as the log" "expected a log file, got a directory" "$bin" replay "$work" --params "$t44" --out "$work/bad"
check "nothing written" test ! -e "$work/bad"

# 4. Non-physical numbers and trailing junk: options and log headers.
good="$work/shortlog/prop2/logs/run_000.uwb.csv"
for bad in "--Q -1" "--Q nan" "--Q inf" "--P0 -1" "--P0 nan" "--beta -1" "--beta nan" "--V inf" "--V 0" "--gate nan" \
  "--activation-range -1" "--activation-range nan"; do
  set -- $bad
  refused "replay $bad" "$1: expected" "$bin" replay "$good" "$@" --out "$work/bad"
done
refused "--init with junk" "--init: expected 'x,y,psi'" "$bin" replay "$good" --init 1,2,3junk --out "$work/bad"
refused "--calibrate-bias with junk" "--calibrate-bias: expected 'all' or T0:T1" \
  "$bin" replay "$good" --calibrate-bias 0:5junk --out "$work/bad"
refused "falsify --covariance with junk" "--covariance: expected Pxx,Pxy,Pyy" \
  "$bin" falsify "$t44" --claims thm6.markov --covariance 1,0,1junk
edit() { sed "$1" "$good" > "$work/edited.uwb.csv"; }
edit 's/ Q=[^ ]*/ Q=inf/'
refused "header Q=inf" "edited.uwb.csv:3:57: key 'ekf.Q'" "$bin" replay "$work/edited.uwb.csv" --out "$work/bad"
edit 's/^# ekf: \(.*\)$/# ekf: \1 Q=1/'
refused "header Q twice" "key 'ekf.Q': expected each key at most once" \
  "$bin" replay "$work/edited.uwb.csv" --out "$work/bad"
edit 's/ V=[^ ]*/ V=0/'
refused "header V=0 blamed on the file" "edited.uwb.csv:3:" "$bin" replay "$work/edited.uwb.csv" --out "$work/bad"
check "header V=0: the key, not --V" contains "$work/err.txt" "key 'ekf.V'"
edit 's/^# ekf:/# ekff:/'
refused "header key typo" "key 'ekff': unknown header key" "$bin" replay "$work/edited.uwb.csv" --out "$work/bad"
check "header key typo: lists the keys" contains "$work/err.txt" "params, ekf, init or unicycle"
edit '8s/^\([^,]*\),[^,]*/\1,-2/'
"$bin" replay "$work/edited.uwb.csv" --no-plots -q --out "$work/rep_negative" 2>"$work/err.txt"
check "a negative range is replayed" test $? -eq 0
check "a negative range: warned" contains "$work/err.txt" "1 measured range(s) below 0 m"
check "a negative range: counted" "$py" -c "import json,sys; j=json.load(open(sys.argv[1])); \
sys.exit(0 if sum(p['negative'] for v in j['views'] for p in v['pairs']) == 1 else 1)" "$work/rep_negative/replay.json"
edit '3a ## recorded by the simulator'
"$bin" replay "$work/edited.uwb.csv" --no-plots -q --out "$work/rep_comment"
check "a '##' comment is fine" test $? -eq 0

# 5. Every search ends within its time budget, says so, and proves or falsifies nothing because of it.
start=$SECONDS
"$bin" falsify "$t44" --claims prop2.everywhere,cor1.boundary --budget 100000000 --time-budget 2 -q --json "$work/f.json"
check "falsify --budget 1e8: ends within its time budget" test $((SECONDS - start)) -lt 30
check "falsify: stopped_by time budget" test "$(json "$work/f.json" 'j["claims"][0]["stopped_by"]')" = "time budget"
check "falsify: a theorem is not falsified" test "$(json "$work/f.json" 'j["claims"][0]["verdict"]')" = "no_violation_found"
check "falsify: the time budget is recorded" test "$(json "$work/f.json" 'j["time_budget"]')" = "2.0"
"$bin" falsify "$src/examples/params/example1.yaml" --claims cor1.boundary --budget 3000 -q --json "$work/f0.json"
check "falsify: normal budgets end by the evaluation budget" \
  test "$(json "$work/f0.json" 'j["claims"][0]["stopped_by"]')" = "evaluation budget"
start=$SECONDS
"$bin" counterexample "$t44" --claim prop2.everywhere --budget 100000000 --time-budget 2 > "$work/cx.txt"
check "counterexample --budget 1e8: ends" test $((SECONDS - start)) -lt 30
check "counterexample: says the time budget stopped it" contains "$work/cx.txt" "time budget (2 s) reached"
start=$SECONDS
"$bin" certify "$t44" --claims prop2.everywhere --search-budget 100000000 --budget 4 --json "$work/cert.json" > /dev/null
check "certify --search-budget 1e8: ends within its budget" test $((SECONDS - start)) -lt 30
check "certify: unknown, not proved" test "$(json "$work/cert.json" '[e for e in j["claims"]][0]["status"]')" = "unknown"
check "certify: the note names the time budget" contains "$work/cert.json" "the time budget stopped the witness search"
start=$SECONDS
"$bin" observability "$t44" --search --starts 100000 --time-budget 3 --no-twin --no-plots -q --out "$work/obs"
check "observability --starts 100000: ends" test $((SECONDS - start)) -lt 60
check "observability: stopped_by time budget" \
  test "$(json "$work/obs/observability.json" 'j["adversarial_pose"]["stopped_by"]')" = "time budget"
sed 's/rho_max: .*/rho_max: 1e308/' "$t44" > "$work/huge.yaml"
refused "observability with rho_max 1e308" "key 'domain.rho_max'" \
  "$bin" observability "$work/huge.yaml" --no-twin --no-plots -q --out "$work/bad"
refused "--time-budget 0" "--time-budget: expected seconds in (0, 86400]" "$bin" falsify "$t44" --time-budget 0
refused "--time-budget too long" "--time-budget" "$bin" observability "$t44" --time-budget 1e6 --out "$work/bad"
refused "--budget beyond its maximum" "expected an integer from 100 to 100000000" \
  "$bin" falsify "$t44" --budget 100000001
refused "--starts beyond its maximum" "expected 1 to 100000 search starts" \
  "$bin" observability "$t44" --starts 100001 --out "$work/bad"
refused "--search-budget beyond its maximum" "expected an integer from 100 to 100000000" \
  "$bin" certify "$t44" --search-budget 100000001

finish
