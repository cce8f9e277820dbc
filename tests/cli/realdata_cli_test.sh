#!/usr/bin/env bash
# End-to-end tests of real-recording support (docs/bring-your-own-data.md): `relsafe synth-log`, then
# `relsafe replay` on its log with the affine bias, the noise calibration, both views and the twin-aware
# estimator; the lock-out warning on a mis-modelled replay; bad inputs refused with exit 2, nothing written.
# Usage: realdata_cli_test.sh RELSAFE_BINARY SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"  # bin, src, work; check, contains, finish
json() {  # json FILE PYTHON-EXPRESSION-ON-j
  "$py" -c "import json,sys; j=json.load(open(sys.argv[1])); print($2)" "$1"
}

# A short recording (120 s) of the bundled spec, seeded.
sed 's/^duration: .*/duration: 120/; s|^params: ../params/|params: '"$src"'/examples/params/|' \
  "$src/examples/synthetic/two-robots-hexagon.yaml" > "$work/spec.yaml"
"$bin" synth-log "$work/spec.yaml" --out "$work/log.csv" --seed 3 > "$work/synth.txt"
check "synth-log: exit 0" test $? -eq 0
check "synth-log: seed recorded in the log" contains "$work/log.csv" "seed 3"
check "synth-log: 120 rows" test "$(grep -vc '^#' "$work/log.csv")" -eq 121
check "synth-log: 36 ranges and std columns" bash -c "grep -v '^#' '$work/log.csv' | head -1 | grep -q 'range_6_12.*std_6_12'"
"$bin" synth-log "$work/spec.yaml" --out "$work/log_again.csv" --seed 3 -q
check "synth-log: same seed, same log" cmp -s "$work/log.csv" "$work/log_again.csv"

# Replay with the recommended default, then with the affine bias and the noise calibrated on 0:60.
"$bin" replay "$work/log.csv" --out "$work/raw" --no-plots -q
check "replay: exit 0" test $? -eq 0
check "replay: recommended estimator" contains "$work/raw/replay.json" '"ekf_source": "the recommended continuous-time estimator"'
"$bin" replay "$work/log.csv" --out "$work/cal" --no-plots --calibrate-bias 0:60 --bias-model affine --calibrate-noise \
  --view both --burn-in 5 > "$work/cal.txt"
check "replay calibrated: exit 0" test $? -eq 0
check "replay: in-sample and out-of-sample" contains "$work/cal.txt" "out of sample"
check "replay: both views in the JSON" test "$(json "$work/cal/replay.json" "len(j['views'])")" -eq 2
check "replay: robot 2's rows" test -s "$work/cal/replay_view2.csv"
check "replay: options recorded" test "$(json "$work/cal/replay.json" \
  "j['options']['calibration']['bias_model'] + ' ' + str(j['options']['burn_in']) + ' ' + str(j['options']['calibration']['window'])")" = "affine 5.0 [0.0, 60.0]"
check "replay: the prior's source recorded" contains "$work/cal/replay.json" "the first row's ground truth"
check "replay: burn-in rows left out" test "$(json "$work/cal/replay.json" "j['burn_in_rows']")" -eq 5
check "replay: the affine model lowers the out-of-sample RMSE" "$py" -c "
import json; a=json.load(open('$work/raw/replay.json')); b=json.load(open('$work/cal/replay.json'))
assert b['calibration']['out_of_sample']['position_rmse'] < a['position_rmse'], (a['position_rmse'], b['calibration'])"
check "replay: a common-mode variance found" "$py" -c "
import json; b=json.load(open('$work/cal/replay.json')); assert 0.0005 < b['calibration']['common_mode_variance'] < 0.006"
"$bin" replay "$work/log.csv" --out "$work/twin" --no-plots -q --estimator twin_ekf
check "replay twin_ekf: exit 0" test $? -eq 0
check "replay twin_ekf: recorded; hexagons have no twin" test "$(json "$work/twin/replay.json" \
  "j['options']['estimator'] + ' ' + str(j['wrong_basin_steps'])")" = "twin_ekf None"

# Differential-drive robots: the open-loop analysis at the offset point, in (v, omega).
"$bin" replay "$work/log.csv" --out "$work/uni" --no-plots --unicycle 0.1 > "$work/uni.txt" 2> "$work/uni_err.txt"
check "replay --unicycle: exit 0" test $? -eq 0
check "replay --unicycle: recorded" test "$(json "$work/uni/replay.json" \
  "j['options']['robots']['model'] + ' ' + str(j['options']['robots']['offset']) + ' ' + str(j['unicycle']['offset'])")" = "unicycle 0.1 0.1"
check "replay --unicycle: the synthetic robots drive like unicycles" test "$(json "$work/uni/replay.json" \
  "not j['unicycle']['lateral_velocity_suspect']")" = True
check "replay --unicycle: no lateral-velocity warning" test ! -s "$work/uni_err.txt"
check "replay --unicycle: per-family turn rates" test "$(json "$work/uni/replay.json" \
  "all('turn_limited_steps' in f['unicycle'] for f in j['families'])")" = True
check "replay --unicycle: (v, omega) columns" bash -c "head -1 '$work/uni/replay.csv' | grep -q 'thm6_v,thm6_omega'"
check "replay --unicycle: the report's table" contains "$work/uni.txt" "turn-limited"

# The thesis's form at 1 Hz with a 3-sigma gate locks out: warned, recorded, recovered.
"$bin" replay "$work/log.csv" --out "$work/lock" --no-plots -q --gate 3 \
  --ekf 'prediction=euler_thesis process_noise=per_step Q=0.0025 update=joint' 2> "$work/lock.txt"
check "lock-out: exit 0" test $? -eq 0
check "lock-out: warned" contains "$work/lock.txt" "gate lock-out at t ="
check "lock-out: in replay.json" test "$(json "$work/lock/replay.json" "len(j['gate_lockouts']) > 0")" = True

# certify --errors: the measured gamma and moments, the statements, the provenance in the certificate.
"$bin" certify "$src/examples/params/hexagon-6.yaml" --errors "$work/cal/replay.json" --quantile 0.8 --confidence 0.9 \
  --claims qp.feasible.prop2,qp.feasible.thm6 --out "$work/cert" --no-plots > "$work/cert.txt"
rc=$?
check "certify --errors: a verdict (0, 1 or 3)" test $rc -eq 0 -o $rc -eq 1 -o $rc -eq 3
check "certify --errors: the gamma statement" contains "$work/cert.txt" "Robot 1: the measured gamma (the 0.8-quantile of |e|"
check "certify --errors: the source recorded" contains "$work/cert/certificate.json" '"source": "'"$work/cal/replay.json"'"'
check "certify --errors: the method recorded" contains "$work/cert/certificate.json" "binomial order-statistic bound"
check "certify --errors: gamma replaced" "$py" -c "
import json; c=json.load(open('$work/cert/certificate.json')); m=c['measured_errors']['views'][0]['gamma']['upper_bound']
assert abs(c['parameter_set']['safety']['gamma'][0] - m) < 1e-12, (c['parameter_set']['safety'], m)"
check "certify --errors: the report section" contains "$work/cert/report.md" "## Measured errors"
rm -rf "$work/bad"
"$bin" certify "$src/examples/params/hexagon-6.yaml" --errors "$work/cal/replay.json" --out "$work/bad" 2> "$work/err.txt"
check "certify --errors, too few values: exit 2" test $? -eq 2
check "certify --errors, too few values: said" contains "$work/err.txt" "nearly independent errors for a 95 % bound"
check "certify --errors, too few values: nothing written" test ! -e "$work/bad"

# Bad inputs: exit 2, the place named, nothing written.
refused() {  # refused NAME EXPECTED-TEXT ARGS...: exit 2, the text on stderr, no output directory
  local name="$1" text="$2"
  shift 2
  rm -rf "$work/bad"
  "$bin" "$@" --out "$work/bad" > /dev/null 2> "$work/err.txt"
  local rc=$?
  check "$name: exit 2" test $rc -eq 2
  check "$name: message" contains "$work/err.txt" "$text"
  check "$name: nothing written" test ! -e "$work/bad"
}
refused "window outside the log" "expected a calibration window that holds rows of the log" \
  replay "$work/log.csv" --calibrate-bias 500:600
refused "more tags than the parameter set" "log.csv:4:2: key 'range_1_7'" \
  replay "$work/log.csv" --params "$src/examples/params/thesis-4.4.yaml"
"$py" - "$work/log.csv" "$work/nan_std.csv" "$work/neg_std.csv" "$work/back.csv" <<'PY'
import sys
lines = open(sys.argv[1]).read().split("\n")
cols = next(l for l in lines if l and not l.startswith("#")).split(",")
first = next(i for i, l in enumerate(lines) if l and not l.startswith("#")) + 1
def edit(path, fn):
    out = list(lines)
    cells = out[first + 3].split(",")
    fn(cells)
    out[first + 3] = ",".join(cells)
    open(path, "w").write("\n".join(out))
k = cols.index("std_2_8")
edit(sys.argv[2], lambda c: c.__setitem__(k, "nan"))
edit(sys.argv[3], lambda c: c.__setitem__(k, "-0.1"))
edit(sys.argv[4], lambda c: c.__setitem__(0, "0.25"))
PY
for f in nan_std neg_std back; do
  case $f in nan_std|neg_std) text="key 'std_2_8'" ;; back) text="key 't'" ;; esac
  refused "$f" "$text" replay "$work/$f.csv"
done
refused "a bad --ekf entry" "key 'ekf.update'" replay "$work/log.csv" --ekf 'update=batch'
refused "a bad view" "--view" replay "$work/log.csv" --view 3
refused "a unicycle offset of 0" "--unicycle" replay "$work/log.csv" --unicycle 0
refused "a unicycle offset beyond R" "0 < l < R" replay "$work/log.csv" --unicycle 5

# A simulated pair of unicycles: its log says so (`# unicycle: l`), replay reads it, --unicycle overrides it.
"$bin" simulate "$src/examples/scenarios/s442_cor1_vs_prop2.yaml" --variant prop2 --runs 1 --log --no-plots -q \
  --set simulation.duration=10 --set 'model={kind: unicycle, offset: 0.1}' --out "$work/unisim"
check "simulate --log of unicycles: exit 0" test $? -eq 0
unilog="$work/unisim/prop2/logs/run_000.uwb.csv"
check "simulate --log of unicycles: the header line" grep -qx '# unicycle: 0.1' "$unilog"
"$bin" replay "$unilog" --out "$work/unihead" --no-plots -q
check "replay: the offset from the log's header" test "$(json "$work/unihead/replay.json" \
  "str(j['unicycle']['offset']) + ' ' + j['options']['robots']['offset_source']")" = "0.1 the log's '# unicycle:' line"
"$bin" replay "$unilog" --out "$work/uniopt" --no-plots -q --unicycle 0.2
check "replay: --unicycle overrides the header" test "$(json "$work/uniopt/replay.json" \
  "str(j['unicycle']['offset']) + ' ' + j['options']['robots']['offset_source']")" = "0.2 option"
sed 's/^# unicycle: .*/# unicycle: -0.1/' "$unilog" > "$work/uni_bad.csv"
refused "a bad '# unicycle:' line" "uni_bad.csv:5:13: key 'unicycle': expected the unicycles' offset l > 0" \
  replay "$work/uni_bad.csv"
sed 's/^# unicycle: .*/# unicycle: 5/' "$unilog" > "$work/uni_big.csv"
refused "a '# unicycle:' offset beyond R" "0 < l < R" replay "$work/uni_big.csv"
rm -f "$work/none.csv"
"$bin" synth-log "$work/spec.yaml" --out "$work/none.csv" --seed 3 --quiet 2> /dev/null
check "synth-log: a valid spec writes" test -s "$work/none.csv"
printf 'params: %s/examples/params/hexagon-6.yaml\nerror: {correlation: 1.5}\n' "$src" > "$work/bad_spec.yaml"
"$bin" synth-log "$work/bad_spec.yaml" --out "$work/bad_log.csv" 2> "$work/err.txt"
check "synth-log bad spec: exit 2" test $? -eq 2
check "synth-log bad spec: key named" contains "$work/err.txt" "key 'error.correlation'"
check "synth-log bad spec: nothing written" test ! -e "$work/bad_log.csv"

finish realdata_cli
