#!/usr/bin/env bash
# Hostile inputs to every command: each must exit 2 with a message naming the file or option (and the key),
# before any work and without writing anything. Regression tests of the hostile-input review
# (docs/security.md, "Inputs and limits").
# Usage: hostile_inputs_test.sh RELSAFE_BINARY SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"  # bin, src, work; check, contains, finish
P="$src/examples/params/thesis-4.4.yaml"
S="$src/examples/scenarios/s442_cor1_vs_prop2.yaml"
cd "$work" || exit 1

# refused NAME MESSAGE_PART COMMAND...: exit 2, stderr holds MESSAGE_PART, no out/ directory written.
refused() {
  local name="$1" want="$2"
  shift 2
  rm -rf "$work/out" "$work/err.txt"
  timeout 120 "$@" > /dev/null 2> "$work/err.txt"
  local rc=$?
  if [ "$rc" -eq 2 ] && grep -qF -- "$want" "$work/err.txt" && [ ! -e "$work/out" ]; then
    pass=$((pass + 1))
  else
    fail=$((fail + 1))
    echo "FAILED: $name (exit $rc, wanted 2 and '$want'):"
    sed 's/^/    /' "$work/err.txt" | head -5
  fi
}
# edited FILE FROM TO: a copy of the parameter set with FROM replaced by TO.
edited() { sed "s#$2#$3#" "$P" > "$work/$1"; echo "$work/$1"; }

# --- B. finite values whose derived quantities overflowed (SIGFPE in GMP before) ---
big_rho=$(edited rho.yaml 'rho_max: 8.0' 'rho_max: 1e308')
big_kb=$(edited kb.yaml 'kb: 0.7072' 'kb: 1e300')
big_alpha=$(edited alpha.yaml 'alpha: 0.5' 'alpha: 1e300')
tiny_eta=$(edited eta.yaml 'eta: 0.5' 'eta: 1e-300')
for cmd in "certify --out out -q" "falsify --budget 100 -q" "counterexample --claim cor1.boundary"; do
  # shellcheck disable=SC2086
  refused "$cmd rho_max 1e308" "domain.rho_max" "$bin" $cmd "$big_rho"
  # shellcheck disable=SC2086
  refused "$cmd kb 1e300" "safety.kb" "$bin" $cmd "$big_kb"
  # shellcheck disable=SC2086
  refused "$cmd alpha 1e300" "safety.alpha" "$bin" $cmd "$big_alpha"
  # shellcheck disable=SC2086
  refused "$cmd eta 1e-300 (derived)" "safety.eta" "$bin" $cmd "$tiny_eta"
done
refused "covariance 1e308" "--covariance" "$bin" falsify "$P" --claims thm6.markov --covariance 1e308,0,1e308
refused "covariance junk" "--covariance" "$bin" falsify "$P" --claims thm6.markov --covariance 1,2,3junk
refused "covariance nan" "--covariance" "$bin" falsify "$P" --claims thm6.markov --covariance nan,0,1
refused "covariance count" "--covariance" "$bin" falsify "$P" --claims thm6.markov --covariance 1,0

# --- C. YAML strictness and files ---
printf '%s\n' "$(cat "$P")" "---" "safety: {R: -1}" > "$work/two_docs.yaml"
refused "second document" "one YAML document" "$bin" certify "$work/two_docs.yaml" --out out -q
awk '{print} /^  R: 0.5$/ {print "  R: -1"}' "$P" > "$work/dup.yaml"
refused "duplicate key" "safety.R" "$bin" falsify "$work/dup.yaml" --budget 100 -q
printf 'name: caf\xe9\n' > "$work/latin1.txt"
sed "s#^name: .*#$(cat "$work/latin1.txt")#" "$P" > "$work/utf8.yaml"
refused "invalid UTF-8 in a name" "UTF-8" "$bin" observability "$work/utf8.yaml" --out out -q --no-plots
# A path on the command line that is not UTF-8 would reach summary.json at the end of the work: refused first.
bad_name=$(printf 'sc\xff.yaml')
cp "$S" "$work/$bad_name" && sed -i "s#params: ../params/#params: $src/examples/params/#" "$work/$bad_name"
refused "invalid UTF-8 in a command-line path" "command line (argument 2)" "$bin" simulate "$work/$bad_name" --runs 1 --out out
refused "invalid UTF-8 in --out" "UTF-8" "$bin" simulate "$S" --runs 1 --out "$(printf 'out\xff')"
check "nothing written under the non-UTF-8 --out" test ! -e "$work/$(printf 'out\xff')"
mkdir -p "$work/dir.yaml"
for cmd in certify falsify counterexample; do
  extra=""
  [ "$cmd" = counterexample ] && extra="--claim cor1.boundary"
  # shellcheck disable=SC2086
  refused "$cmd on a directory" "got a directory" "$bin" $cmd "$work/dir.yaml" $extra
done
refused "certify /dev/zero" "/dev/zero" "$bin" certify /dev/zero --out out -q
refused "simulate /dev/zero" "/dev/zero" "$bin" simulate /dev/zero --out out -q
refused "layouts on a directory" "got a directory" "$bin" observability "$P" --layouts "$work/dir.yaml" --out out -q
sed 's#^description: .*#description: [not, a, string]#' "$S" | sed "s#params: ../params/thesis-4.4.yaml#params: $P#" \
  > "$work/desc.yaml"
refused "description not a string" "description" "$bin" simulate "$work/desc.yaml" --out out -q

# --- D. CLI options ---
refused "seed -1" "--seed" "$bin" simulate "$S" --seed -1 --runs 1 --out out -q
refused "seed 2^64" "--seed" "$bin" falsify "$P" --seed 18446744073709551616 --budget 100 -q
refused "seed 1e3" "--seed" "$bin" certify "$P" --seed 1e3 --out out -q
refused "seed counterexample" "--seed" "$bin" counterexample "$P" --claim cor1.boundary --seed -5
refused "seed observability" "--seed" "$bin" observability "$P" --seed x --out out -q
refused "calibration seed" "--calibration-seed" "$bin" consistency "$S" --calibrate --calibration-seed -1 --out out -q
for cmd in simulate consistency; do
  refused "$cmd threads -1" "--threads" "$bin" $cmd "$S" --threads -1 --out out -q
  refused "$cmd threads 1025" "--threads" "$bin" $cmd "$S" --threads 1025 --out out -q
done
refused "certify threads -1" "--threads" "$bin" certify "$P" --threads -1 --out out -q
refused "falsify threads 5000" "--threads" "$bin" falsify "$P" --threads 5000 -q
refused "gramian-poor nan" "--gramian-poor" "$bin" simulate "$S" --gramian-poor nan --out out -q
refused "gramian-poor -1" "--gramian-poor" "$bin" simulate "$S" --gramian-poor -1 --out out -q
refused "empty --set value" "simulation.duration" "$bin" simulate "$S" --set simulation.duration= --out out -q
refused "--set variants" "variants" "$bin" simulate "$S" --set 'variants=[]' --out out -q
refused "calibration-runs without calibrate" "--calibrate" "$bin" consistency "$S" --calibration-runs 3 --out out -q
refused "Ts 1e308: no step" "simulation.duration" "$bin" simulate "$S" --set estimator.Ts=1e308 --out out -q
refused "Ts 1e-6: too many steps" "simulation.duration" "$bin" simulate "$S" --set estimator.Ts=1e-6 --out out -q
refused "twin-motion count" "--twin-motion" "$bin" observability "$P" --twin-motion a,b,c --out out -q
refused "twin-motion nan" "--twin-motion" "$bin" observability "$P" --twin-motion nan,0,0 --out out -q
refused "twin-motion junk" "--twin-motion" "$bin" observability "$P" --twin-motion 0,0.2,0x --out out -q
refused "grid inf" "--grid" "$bin" observability "$P" --grid x=0:inf:3 --out out -q
refused "grid huge" "--grid" "$bin" observability "$P" --grid x=-1e300:1e300:3 --out out -q
refused "duration nan" "--duration" "$bin" counterexample "$P" --claim cor1.boundary --duration nan
refused "runs 0" "--runs" "$bin" simulate "$S" --runs 0 --out out -q
refused "runs junk" "--runs" "$bin" simulate "$S" --runs 3x --out out -q
refused "budget nan" "--budget" "$bin" certify "$P" --budget nan --out out -q

# --- E. a scenario's own set: blamed on the scenario and the set key ---
sed "s#params: ../params/thesis-4.4.yaml#params: $P\nset:\n  params.safety.R: -1#" "$S" > "$work/own_set.yaml"
refused "own set blamed on the scenario" "own_set.yaml: key 'set.params.safety.R'" \
  "$bin" simulate "$work/own_set.yaml" --out out -q

# Valid inputs still run (the checks refuse only what they should).
"$bin" falsify "$P" --claims thm6.markov --covariance 0.01,0,0.01 --budget 100 -q > /dev/null 2>&1
rc=$?
check "valid covariance accepted (exit $rc)" test "$rc" -le 1
"$bin" simulate "$S" --seed 18446744073709551615 --runs 1 --threads 1 --no-plots -q --out "$work/max_seed" > /dev/null
check "seed 2^64-1 accepted" test $? -eq 0
check "seed 2^64-1 recorded" contains "$work/max_seed/summary.json" '"seed": 18446744073709551615'

finish "hostile inputs"
