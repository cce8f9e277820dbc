#!/usr/bin/env bash
# End-to-end tests of `relsafe certify`, as a user (or a CI gate) runs it.
# Usage: certify_cli_test.sh RELSAFE_BINARY SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"  # bin, src, work; check, contains, finish
cd "$work" || exit 1
status_of() { "$py" - "$1" "$2" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
print(next(c["status"] for c in j["claims"] if c["id"] == sys.argv[2]))
PY
}
strip_timing() { "$py" - "$1" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
j.pop("seconds", None)
for c in j["claims"]:
    c.pop("seconds", None)
print(json.dumps(j, sort_keys=True))
PY
}
t44="$src/examples/params/thesis-4.4.yaml"
ex1="$src/examples/params/example1.yaml"
quick=(--max-boxes 300000 --search-budget 3000)

# 1. Everything proved -> exit 0; JSON and report at the given paths, the figure beside the report.
"$bin" certify "$t44" --claims prop2.boundary,assumption.kb_ball,qp.feasible.prop2 --search-budget 3000 \
  --json "$work/cert.json" --report "$work/cert.md" > "$work/out.txt"
check "all proved: exit 0" test $? -eq 0
check "table" contains "$work/out.txt" "prop2.boundary"
check "summary line" contains "$work/out.txt" "3 proved, 0 falsified, 0 unknown"
check "JSON schema" contains "$work/cert.json" '"schema": "relsafe.certificate/1"'
check "prop2.boundary proved" test "$(status_of "$work/cert.json" prop2.boundary)" = proved
check "report written" contains "$work/cert.md" "# Certificate: thesis-4.4"
check "figure beside the report" test -s "$work/cert_qp_feasibility.png"
check "figure's data beside it" test -s "$work/cert_qp_feasibility.csv"
check "report links the figure" contains "$work/cert.md" "cert_qp_feasibility.png"
check "no --out directory made" test ! -e "$work/out/certify"

# 2. A falsified claim -> exit 1, with the exact witness of Example 1's kind.
"$bin" certify "$ex1" --claims cor1.boundary "${quick[@]}" --json "$work/ex1.json" -q
check "falsified: exit 1" test $? -eq 1
check "cor1.boundary falsified" test "$(status_of "$work/ex1.json" cor1.boundary)" = falsified
check "witness recorded" contains "$work/ex1.json" '"p_hat": "('

# 3. Budget too small for a proof -> unknown -> exit 3, coverage below 100 %.
"$bin" certify "$t44" --claims prop2.everywhere --max-boxes 1000 --search-budget 500 --json "$work/unk.json" -q
check "unknown: exit 3" test $? -eq 3
check "unknown status" test "$(status_of "$work/unk.json" prop2.everywhere)" = unknown
check "coverage reported" "$py" -c "import json,sys; c=json.load(open('$work/unk.json'))['claims'][0]; sys.exit(0 if 0 <= c['coverage'] < 1 else 1)"

# 4. Default output directory: certificate.json, report.md and the figure, atomically.
"$bin" certify "$t44" --claims thm6.markov,qp.feasible.cor1 "${quick[@]}" -q
check "default dir: exit 0" test $? -eq 0
check "default certificate" test -s "$work/out/certify/certificate.json"
check "default report" test -s "$work/out/certify/report.md"
check "default figure" test -s "$work/out/certify/qp_feasibility.png"
check "figure script kept" test -s "$work/out/certify/qp_feasibility.gp"
check "markov says analytic" contains "$work/out/certify/report.md" "analytic"

# 5. Same verdicts, boxes and margins for 1 and 2 threads.
"$bin" certify "$t44" --claims thm5.inclusion,prop2.boundary "${quick[@]}" --threads 1 --json "$work/t1.json" -q
"$bin" certify "$t44" --claims thm5.inclusion,prop2.boundary "${quick[@]}" --threads 2 --json "$work/t2.json" -q
check "same certificate for 1 and 2 threads" test "$(strip_timing "$work/t1.json")" = "$(strip_timing "$work/t2.json")"

# 6. Bad input: exit 2, the file, the key and what was expected; nothing written.
sed 's/R: 0.5/R: -1/' "$t44" > "$work/badR.yaml"
"$bin" certify "$work/badR.yaml" --out "$work/bad_out" > "$work/bad.txt" 2>&1
check "bad R: exit 2" test $? -eq 2
check "bad R: names the file" contains "$work/bad.txt" "badR.yaml"
check "bad R: names the key" contains "$work/bad.txt" "safety.R"
check "bad R: no output" test ! -e "$work/bad_out"
"$bin" certify "$t44" --claims prop3.boundary --out "$work/bad_out" > "$work/bad2.txt" 2>&1
check "unknown claim id: exit 2" test $? -eq 2
check "unknown claim id: lists the ids" contains "$work/bad2.txt" "qp.feasible.thm6"
check "unknown claim id: no output" test ! -e "$work/bad_out"
"$bin" certify "$t44" --budget 0 > "$work/bad3.txt" 2>&1
check "bad budget: exit 2" test $? -eq 2
"$bin" certify "$work/missing.yaml" > "$work/bad4.txt" 2>&1
check "missing file: exit 2" test $? -eq 2

# 7. Shares that do not sum to one are a verdict, not a rejection.
sed 's/w: \[0.5, 0.5\]/w: [0.5, 0.6]/' "$t44" > "$work/shares.yaml"
"$bin" certify "$work/shares.yaml" --claims assumption.weights --json "$work/sh.json" -q
check "weights: exit 1" test $? -eq 1
check "weights falsified" test "$(status_of "$work/sh.json" assumption.weights)" = falsified
check "weights witness exact" contains "$work/sh.json" '"11/10"'

# 8. Remark 3's decaying bound: the printed condition's derivative step is falsified, the corrected one proved
#    exactly; the certificate says when the inclusion first fails along M(t); witnesses read in decimals.
rm3="$src/examples/params/thesis-remark3.yaml"
"$bin" certify "$rm3" --claims thm5.decrease,thm5_decay.decrease,thm5.inclusion "${quick[@]}" \
  --json "$work/rm3.json" --report "$work/rm3.md" -q
check "remark 3: exit 1" test $? -eq 1
check "thm5.decrease falsified" test "$(status_of "$work/rm3.json" thm5.decrease)" = falsified
check "thm5_decay.decrease proved" test "$(status_of "$work/rm3.json" thm5_decay.decrease)" = proved
check "proved by exact multipliers" test "$("$py" - "$work/rm3.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
c = next(c for c in j["claims"] if c["id"] == "thm5_decay.decrease")
print(c["method"].startswith("exact multipliers") and c["margin"] == 0.0)
PY
)" = True
check "inclusion failure time" test "$("$py" - "$work/rm3.json" <<'PY'
import json, math, sys
d = json.load(open(sys.argv[1]))["iss_decay"]
print(abs(d["inclusion_failure_time"] - math.log(0.1 * 31 / 2) / 1.5) < 1e-9 and abs(d["lambda"] - 1.5) < 1e-12)
PY
)" = True
check "report states the failure time" contains "$work/rm3.md" "first fails at **t = 0.29217"
check "report witness in decimals" contains "$work/rm3.md" "- witness (decimals; the exact rationals are in certificate.json):"

# 9. Joint feasibility (qp.joint.*, only when named): prop2 on thesis-4.4 with neighbours at >= 2R is
#    falsified by two opposite neighbours (one neighbour alone is proved); beyond its crowding limit
#    d* = sqrt((2R + gamma)^2 + gamma kb / (w alpha)) it is proved for every k up to --joint-k.
joint_field() { "$py" - "$1" "$2" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
print(j["qp_joint"][0][sys.argv[2]])
PY
}
"$bin" certify "$t44" --claims qp.joint.prop2 --json "$work/joint.json" --report "$work/joint.md" --no-plots -q
check "joint prop2: exit 1" test $? -eq 1
check "joint prop2 falsified" test "$(status_of "$work/joint.json" qp.joint.prop2)" = falsified
check "joint prop2: largest k proved 1" test "$(joint_field "$work/joint.json" largest_proved_k)" = 1
check "joint prop2: fails at k = 2" test "$(joint_field "$work/joint.json" failing_k)" = 2
check "joint prop2: d* is the closed form" "$py" -c "import json,math,sys; d=json.load(open('$work/joint.json'))['qp_joint'][0]['crowding_limit']; sys.exit(0 if abs(d - math.sqrt(1.3**2 + 0.3*0.7072/0.25)) < 1e-9 else 1)"
check "joint prop2: the witness's two neighbours" contains "$work/joint.json" '"neighbour_2"'
check "joint prop2: report section" contains "$work/joint.md" "## Joint feasibility (crowding)"
"$bin" certify --help > "$work/help.txt"
check "joint claims only when named" contains "$work/help.txt" "only when named: qp.joint.cor1"
"$bin" certify "$t44" --claims qp.joint.prop2 --joint-distance 1.6 --joint-k 8 --json "$work/joint2.json" -q
check "joint prop2 beyond d*: exit 0" test $? -eq 0
check "joint prop2 beyond d*: largest k proved 8" test "$(joint_field "$work/joint2.json" largest_proved_k)" = 8
"$bin" certify "$t44" --claims qp.joint.prop2 --joint-k 0 --out "$work/bad_joint" > "$work/bad5.txt" 2>&1
check "bad --joint-k: exit 2" test $? -eq 2
check "bad --joint-k: names the option" contains "$work/bad5.txt" "--joint-k"
check "bad --joint-k: no output" test ! -e "$work/bad_joint"
"$bin" certify "$t44" --claims qp.joint.prop2 --joint-distance 9 --out "$work/bad_joint" > "$work/bad6.txt" 2>&1
check "bad --joint-distance: exit 2" test $? -eq 2
check "bad --joint-distance: no output" test ! -e "$work/bad_joint"

# 10. Per-pair shares: --shares, or a swarm scenario's shares:, certify each distinct w once.
share_list() { "$py" - "$1" "$2" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
print(",".join(str(c["share"]) for c in j["claims"] if c["id"] == sys.argv[2]))
PY
}
"$bin" certify "$t44" --claims qp.joint.prop2,thm5.inclusion --shares 0.25,0.5,0.25 --search-budget 500 --json "$work/sh2.json" -q
check "shares: each distinct w once" test "$(share_list "$work/sh2.json" qp.joint.prop2)" = "0.25,0.5"
check "shares: a claim without w once" test "$(share_list "$work/sh2.json" thm5.inclusion)" = "None"
sed -e "s#^params: .*#params: $t44#" -e 's#^sensing: {range: 6.0}#sensing: {range: 6.0}\nshares: [{pair: [1, 3], w: [0.25, 0.75]}]#' \
  "$src/examples/scenarios/swarm8_circle_swap.yaml" > "$work/swarm_shares.yaml"
"$bin" certify "$work/swarm_shares.yaml" --claims qp.joint.prop2 --json "$work/sh3.json" -q
check "swarm scenario: exit 1" test $? -eq 1
check "swarm scenario's shares (and safety.w for the other pairs)" test "$(share_list "$work/sh3.json" qp.joint.prop2)" = "0.25,0.5,0.75"
"$bin" certify "$t44" --claims qp.joint.prop2 --shares 0.5,x --out "$work/bad_sh" > "$work/bad7.txt" 2>&1
check "bad --shares: exit 2" test $? -eq 2
check "bad --shares: names the option" contains "$work/bad7.txt" "--shares"
check "bad --shares: no output" test ! -e "$work/bad_sh"

finish "certify CLI"
