#!/usr/bin/env bash
# End-to-end tests of proofs anyone can check: `relsafe certify --proof DIR` and `relsafe check-proof DIR`.
# Usage: proof_cli_test.sh RELSAFE_BINARY SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"  # bin, src, work; check, contains, finish
cd "$work" || exit 1
t44="$src/examples/params/thesis-4.4.yaml"
claims=thm5.inclusion,thm6.boundary,qp.feasible.prop2,thm6.markov,assumption.kb_ball,assumption.weights,thm5.decrease,lipschitz.linear
claims=$claims,prop1.sampled,activation.range,prop2.everywhere,prop2.sampled
# tamper FILE KIND: rewrites a proof file in place; prints the index of the box it altered (or that follows the split)
tamper() { "$py" - "$1" "$2" <<'PY'
import json, sys
path, kind = sys.argv[1], sys.argv[2]
p = json.load(open(path))
boxes = p["boxes"]
if kind == "remove":
    k = 3
    del boxes[k]
elif kind == "bound":
    k = 2
    lo = float.fromhex(boxes[k]["lo"][1]); hi = float.fromhex(boxes[k]["hi"][1])
    boxes[k]["lo"][1] = (lo + (hi - lo) / 4).hex()
elif kind == "split":
    # the first split whose low part is a leaf: that leaf no longer matches its recorded bounds
    t = next(i for i, x in enumerate(p["tree"]) if isinstance(x, list) and isinstance(p["tree"][i + 1], int))
    c, at = p["tree"][t][0], float.fromhex(p["tree"][t][1])
    k = p["tree"][t + 1]
    lo, hi = float.fromhex(boxes[k]["lo"][c]), float.fromhex(boxes[k]["hi"][c])
    p["tree"][t][1] = (lo + (at - lo) / 2).hex()
elif kind == "lambda":
    k = next(i for i, b in enumerate(boxes) if b["discharged_by"] == "conclusion" and float.fromhex(b["lambda"]) > 0)
    boxes[k]["lambda"] = (float.fromhex(boxes[k]["lambda"]) * 50 + 10).hex()
json.dump(p, open(path, "w"))
print(k)
PY
}

# 1. Proofs of several claims, by three methods, all valid; the methods without export say so.
"$bin" certify "$t44" --claims "$claims" --search-budget 3000 --max-boxes 5000 --threads 1 --proof "$work/proof" --json "$work/cert.json" -q
check "certify --proof: exit 0" test $? -eq 0
for c in thm5.inclusion thm6.boundary qp.feasible.prop2 thm6.markov assumption.kb_ball assumption.weights thm5.decrease \
  lipschitz.linear prop1.sampled activation.range prop2.everywhere prop2.sampled; do
  check "proof file $c" test -s "$work/proof/$c.json"
done
check "box method recorded" contains "$work/proof/thm5.inclusion.json" '"method": "box"'
check "duality method recorded" contains "$work/proof/thm6.boundary.json" '"method": "duality"'
check "lambda recorded" contains "$work/proof/thm6.boundary.json" '"lambda": "0x'
check "mean-value form recorded" contains "$work/proof/thm6.boundary.json" '"form": "mean-value"'
check "markov method recorded" contains "$work/proof/thm6.markov.json" '"method": "markov"'
check "assumption method recorded" contains "$work/proof/assumption.kb_ball.json" '"method": "assumption"'
check "multipliers recorded" contains "$work/proof/thm5.decrease.json" '"method": "exact-multipliers"'
check "attained margin recorded" contains "$work/proof/lipschitz.linear.json" '"method": "attained-margin"'
check "closed form recorded" contains "$work/proof/activation.range.json" '"method": "closed-form"'
check "sibling lemma named" contains "$work/proof/prop2.sampled.json" '"file": "prop2.everywhere.json"'
"$bin" check-proof "$work/proof" > "$work/check.txt"
check "check-proof: exit 0 (all valid)" test $? -eq 0
check "inclusion valid" contains "$work/check.txt" "thm5.inclusion.json: thm5.inclusion: valid"
check "duality valid" contains "$work/check.txt" "thm6.boundary.json: thm6.boundary: valid"
check "qp valid" contains "$work/check.txt" "qp.feasible.prop2.json: qp.feasible.prop2: valid"
check "markov valid" contains "$work/check.txt" "thm6.markov.json: thm6.markov: valid (markov method, margin >= "
check "kb_ball valid" contains "$work/check.txt" "assumption.kb_ball.json: assumption.kb_ball: valid (assumption method"
check "weights valid" contains "$work/check.txt" "assumption.weights.json: assumption.weights: valid"
check "multipliers valid" contains "$work/check.txt" "thm5.decrease.json: thm5.decrease: valid (exact-multipliers method"
check "attained margin valid" contains "$work/check.txt" "lipschitz.linear.json: lipschitz.linear: valid (attained-margin method"
check "share lemmas valid" contains "$work/check.txt" "prop1.sampled.json: prop1.sampled: valid (share-lemmas method"
check "closed form valid" contains "$work/check.txt" "activation.range.json: activation.range: valid (closed-form method"
check "sibling lemma valid" contains "$work/check.txt" "prop2.sampled.json: prop2.sampled: valid (share-lemmas method"
check "counts" contains "$work/check.txt" "12 valid, 0 rejected, 0 not checkable"
# A method without export: its file says so, and check-proof never calls it valid (exit 3).
mkdir "$work/partial"
cp "$work/proof/thm5.inclusion.json" "$work/partial/"
echo '{"schema": "relsafe.proof/1", "claim": "x.sampled", "checkable": false, "method": "share lemmas", "reason": "r"}' \
  > "$work/partial/x.sampled.json"
"$bin" check-proof "$work/partial" > "$work/partial.txt"
check "some not checkable: exit 3" test $? -eq 3
check "not checkable named" contains "$work/partial.txt" "x.sampled: not checkable: share lemmas"
check "never valid when not checkable" test "$(grep -c 'x.sampled: valid' "$work/partial.txt")" -eq 0

# 2. The same bytes whatever the thread count.
"$bin" certify "$t44" --claims "$claims" --search-budget 3000 --max-boxes 5000 --threads 2 --proof "$work/proof2" --json "$work/cert2.json" -q
check "2 threads: same proof files" diff -r -x .relsafe-output "$work/proof" "$work/proof2"

# 3. Tampered proofs are rejected, naming the box, exit 1.
for kind in remove bound split lambda; do
  d="$work/t-$kind"
  mkdir "$d"
  file=thm6.boundary.json
  [ "$kind" = bound ] && file=thm5.inclusion.json
  cp "$work/proof/$file" "$d/"
  k=$(tamper "$d/$file" "$kind")
  "$bin" check-proof "$d" > "$d/out.txt"
  check "tampered ($kind): exit 1" test $? -eq 1
  check "tampered ($kind): box $k named" contains "$d/out.txt" "REJECTED at box $k:"
done

# 3b. Tampered exact proofs are rejected, naming the piece, exit 1 (a removed key is bad input: exit 2).
# edit FILE PYTHON: runs the statement on the proof `p`, rewrites the file
edit() { "$py" - "$1" "$2" <<'PY'
import json, sys
path = sys.argv[1]
p = json.load(open(path))
exec(sys.argv[2])
json.dump(p, open(path, "w"))
PY
}
n=0
while IFS='|' read -r file change piece; do
  n=$((n + 1))
  d="$work/e-$n"
  mkdir "$d"
  cp "$work/proof/$file" "$d/"
  [ "$file" = prop2.sampled.json ] && cp "$work/proof/prop2.everywhere.json" "$d/"  # its sibling lemma
  edit "$d/$file" "$change"
  "$bin" check-proof "$d" > "$d/out.txt" 2>&1
  check "tampered $file ($change): exit 1" test $? -eq 1
  check "tampered $file: $piece named" contains "$d/out.txt" "REJECTED: $piece"
done <<'TAMPER'
assumption.kb_ball.json|del p["corners"][3]|corner 3: missing
assumption.kb_ball.json|p["corners"][0]["norm2"] = "1/3"|corner 0: the recorded
assumption.weights.json|p["inputs"]["w1"] = "1/3"|sum: the recorded
thm6.markov.json|p["expected_gamma1"] = "1/3"|expected_gamma1:
thm6.markov.json|p["r_threshold"]["lo"] = "0x1p+3"|r_threshold:
thm5.decrease.json|del p["multipliers"][1]|remainder:
thm5.decrease.json|p["multipliers"][0]["lambda"] = "-2"|multiplier 0
lipschitz.linear.json|p["multipliers"][0]["lambda"] = "1"|remainder:
lipschitz.linear.json|p["constant"] = "-1"|constant:
prop1.sampled.json|del p["lemmas"][0]["cases"][1]|lemma 0 (prop1.everywhere): case 1: missing
prop1.sampled.json|p["constants"]["Ts"] = "10"|lemma 0: the everywhere form covers
activation.range.json|p["speed"]["s"] = "1/10"|speed: s = 1/10 is below kb
activation.range.json|del p["speed"]["corners"][3]|speed: corner 3: missing
activation.range.json|p["range_error"]["noise"] = "1"|range_error: the recorded total
activation.range.json|p["inputs"]["activation_range"] = "1"|closest_distance:
prop2.sampled.json|p["lemmas"][0]["fnv1a64"] = "0000000000000000"|lemma 0 (prop2.everywhere.json): the file has
prop2.sampled.json|del p["lemmas"][0]|lemmas: 0 recorded
prop2.sampled.json|p["constants"]["Ts"] = "10"|lemma 0 (prop2.everywhere.json): the everywhere form covers
prop2.sampled.json|del p["other_robot"]|other_robot: missing (a file written before
prop2.sampled.json|p["other_robot"]["gamma"] = "1/4"|lemmas: none is the other robot's
TAMPER
# 3c. A `.sampled` file whose lemma is a sibling file: the sibling missing, or altered, rejects it, naming it.
mkdir "$work/s-missing" && cp "$work/proof/prop2.sampled.json" "$work/s-missing/"
"$bin" check-proof "$work/s-missing" > "$work/s-missing/out.txt"
check "sibling missing: exit 1" test $? -eq 1
check "sibling missing: named" contains "$work/s-missing/out.txt" \
  "prop2.sampled: REJECTED: lemma 0 (prop2.everywhere.json): missing from the proof directory"
mkdir "$work/s-altered" && cp "$work/proof/prop2.sampled.json" "$work/proof/prop2.everywhere.json" "$work/s-altered/"
k=$(tamper "$work/s-altered/prop2.everywhere.json" remove)
"$bin" check-proof "$work/s-altered" > "$work/s-altered/out.txt"
check "sibling altered: exit 1" test $? -eq 1
check "sibling altered: its box named" contains "$work/s-altered/out.txt" "prop2.everywhere: REJECTED at box $k:"
check "sibling altered: the sampled entry rejected" contains "$work/s-altered/out.txt" \
  "prop2.sampled: REJECTED: lemma 0 (prop2.everywhere.json): the file has"
# 3d. Per-pair shares w, 1 - w: each `.sampled` file names the lemma at its w and the one at 1 - w; all check, the same
# bytes whatever the thread count.
for t in 1 2; do
  "$bin" certify "$t44" --claims prop2.everywhere,prop2.sampled --shares 0.25,0.75 --search-budget 100 --max-boxes 6000 \
    --threads $t --proof "$work/shares$t" --json "$work/shares$t.json" -q
  check "--shares, $t threads: exit 0 (every entry proved)" test $? -eq 0
done
check "--shares: same proof files" diff -r -x .relsafe-output "$work/shares1" "$work/shares2"
check "--shares: w = 0.25 names 0.75" "$py" -c '
import json, sys
j = json.load(open(sys.argv[1]))
sys.exit([l["file"] for l in j["lemmas"]] != ["prop2.everywhere.w0.25.json", "prop2.everywhere.w0.75.json"])' \
  "$work/shares1/prop2.sampled.w0.25.json"
"$bin" check-proof "$work/shares1" > "$work/shares1.txt"
check "--shares: check-proof exit 0" test $? -eq 0
check "--shares: sampled valid" contains "$work/shares1.txt" "prop2.sampled.w0.75.json: prop2.sampled: valid (share-lemmas"
check "--shares: counts" contains "$work/shares1.txt" "4 valid, 0 rejected, 0 not checkable"

mkdir "$work/e-key" && cp "$work/proof/thm6.markov.json" "$work/e-key/"
edit "$work/e-key/thm6.markov.json" 'del p["z_star"]'
"$bin" check-proof "$work/e-key" > "$work/e-key/out.txt" 2> "$work/e-key/err.txt"
check "removed key: exit 2" test $? -eq 2
check "removed key: named" contains "$work/e-key/err.txt" "z_star"
check "removed key: no verdict" test ! -s "$work/e-key/out.txt"

# 4. Bad input: exit 2, `relsafe: error:`, no verdict.
"$bin" check-proof "$work/nowhere" 2> "$work/err.txt"
check "missing dir: exit 2" test $? -eq 2
check "missing dir: message" contains "$work/err.txt" "relsafe: error:"
mkdir "$work/bad" && echo "{not json" > "$work/bad/x.json"
"$bin" check-proof "$work/bad" > "$work/bad.txt" 2>&1
check "not JSON: exit 2" test $? -eq 2
echo '{"schema": "relsafe.certificate/1"}' > "$work/bad/x.json"
"$bin" check-proof "$work/bad" > "$work/bad.txt" 2>&1
check "not a proof: exit 2" test $? -eq 2
finish proof_cli
