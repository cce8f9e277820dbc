#!/usr/bin/env bash
# Hostile inputs against the outputs and figures of every command (docs/security.md, "Outputs and
# figures"): names and paths that try to run commands through gnuplot or a shell, variant names used as
# paths, directories that are not relsafe's, output paths that fail late, interrupted runs.
# Usage: hostile_outputs_test.sh RELSAFE_BINARY SOURCE_DIR
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"  # bin, src, work; check, contains, finish
cd "$work" || exit 1  # commands' default outputs (out/...) land here, never in the source tree
no_hacked() {  # no file made by an injected command (removed once reported, so each check stands alone)
  local found
  found=$(find "$work" -name 'HACKED*' -print -quit)
  find "$work" -name 'HACKED*' -delete
  test -z "$found"
}
has() { "$bin" "$1" --help > /dev/null 2>&1; }  # the verify and certify layers are optional
no_gp_log() { test -z "$(find "$1" -name '*.gp.log' -print -quit)"; }
line_has() { grep -F -- "$2" "$1" | grep -qF -- "$3"; }  # line_has FILE TEXT1 TEXT2: a line holds both

params="$src/examples/params/thesis-4.4.yaml"
sc="$src/examples/scenarios/s442_cor1_vs_prop2.yaml"
have_gnuplot=false
command -v gnuplot > /dev/null && have_gnuplot=true
figure() {  # figure NAME FILE: the PNG was rendered (when gnuplot is installed)
  if $have_gnuplot; then check "$1" test -s "$2"; fi
}

# Names that try every way out of a gnuplot string: backquotes (run by gnuplot inside double quotes),
# $(...), quotes of both kinds, ;, a newline (would end the command), @macros, system(), enhanced text.
evil_name='x`touch HACKED1` $(touch HACKED2); it'"'"'s "q" @x system("touch HACKED3") ^_{b}&~'
yaml_name=$(printf '%s' "$evil_name" | sed 's/\\/\\\\/g; s/"/\\"/g')
with_name() {  # with_name FILE: FILE with its top-level name replaced by the hostile one
  grep -v '^name:' "$1"
  printf 'name: "%s"\n' "$yaml_name"
}
with_name "$params" | sed "s|^name: \"\(.*\)\"$|name: \"\1\\\\nset output 'HACKED4.png'\"|" > evil_params.yaml
with_name "$sc" | sed "s|params: ../params/|params: $src/examples/params/|; s|{name: prop2,|{name: p+2_x.v-1,|" > evil_scenario.yaml

# 1. gnuplot runs nothing from names and paths; the figures render and keep the text.
"$bin" simulate evil_scenario.yaml --runs 2 --log --out 'sim`touch HACKED5`$(touch HACKED6)' -q 2> err.txt
check "simulate: exit 0" test $? -eq 0
sim='sim`touch HACKED5`$(touch HACKED6)'
figure "simulate: trajectories rendered" "$sim/trajectories.png"
figure "simulate: estimation error rendered" "$sim/estimation_error.png"
check "simulate: no gnuplot errors" no_gp_log "$sim"
check "simulate: title text kept literally" contains "$sim/distance.gp" "set title 'x\`touch HACKED1\` \$(touch HACKED2); it''s \"q\" @x system(\"touch HACKED3\") ^_{b}&~: true distance"
check "simulate: title noenhanced" line_has "$sim/distance.gp" "set title 'x" "' noenhanced"
check "simulate: key of a variant name noenhanced" line_has "$sim/distance.gp" "title (k==0 ? 'p+2_x.v-1'" "noenhanced"
cp "$sim/cor1/logs/run_000.uwb.csv" 'log`touch HACKED7`$(touch HACKED8)'"'"'.csv'
"$bin" replay 'log`touch HACKED7`$(touch HACKED8)'"'"'.csv' --params "$params" --out rep -q
check "replay: exit 0" test $? -eq 0
figure "replay: figure rendered" rep/relative_trajectory.png
check "replay: log path quoted" contains rep/relative_trajectory.gp "HACKED8)''.csv' noenhanced"
"$bin" consistency evil_scenario.yaml --runs 2 --out cons -q
check "consistency: exit 0" test $? -eq 0
figure "consistency: NEES figure rendered" cons/nees.png
check "consistency: no gnuplot errors" no_gp_log cons
if has certify; then
  "$bin" certify evil_params.yaml --claims qp.feasible.prop2 --out cert -q
  check "certify: exit 0" test $? -eq 0
  figure "certify: figure rendered" cert/qp_feasibility.png
  check "certify: newline in a name does not end the command" bash -c "! grep -q \"^set output 'HACKED4\" cert/qp_feasibility.gp"
  "$bin" certify "$params" --claims qp.feasible.prop2 --report "r'\`touch HACKED9\`.md" -q
  check "certify: report with a quote in its name" test $? -eq 0
  figure "certify: figure beside that report" "r'\`touch HACKED9\`_qp_feasibility.png"
fi
if has observability; then
  with_name "$src/examples/layouts/compare.yaml" | sed "s|- name: crossed|- name: \"cr\`touch HACKED10\`{x}_y'\"|" \
    > evil_layouts.yaml
  "$bin" observability evil_params.yaml --grid "x=-3:3:7,y=-3:3:7,psi=0:180:2" --layouts evil_layouts.yaml --out obs -q
  check "observability: exit 0" test $? -eq 0
  figure "observability: layout figure rendered" obs/layouts/layouts.png
  figure "observability: twin figure rendered (two-line title)" obs/twin_separation.png
  check "observability: no gnuplot errors" no_gp_log obs
  check "observability: two-line title joined by a double-quoted newline" \
    line_has obs/twin_separation.gp "set title '" "'.\"\\n\".'"
fi
if has counterexample; then
  with_name "$src/examples/params/example1.yaml" > evil_example1.yaml
  "$bin" counterexample evil_example1.yaml --claim cor1.boundary --budget 4000 --replay cx > /dev/null
  check "counterexample: exit 0" test $? -eq 0
  figure "counterexample: figure rendered" cx/distance.png
fi
check "gnuplot ran no command from a name or path" no_hacked

# 2. No shell: output paths with shell syntax are plain names; gnuplot is found in PATH's absolute
# directories only (a relative entry would resolve inside the figure directory).
"$bin" simulate "$sc" --runs 1 --out 'o;touch HACKED11;' -q
check "simulate --out with ;: exit 0" test $? -eq 0
check "simulate --out with ;: directory of that name" test -f 'o;touch HACKED11;/summary.json'
if has certify; then
  "$bin" certify "$params" --claims qp.feasible.prop2 --report 'r;touch HACKED12;.md' -q
  check "certify --report with ;: exit 0" test $? -eq 0
  check "certify --report with ;: file of that name" test -s 'r;touch HACKED12;.md'
fi
mkdir -p fakebin
printf '#!/bin/sh\ntouch "%s/HACKED13"\n' "$work" > fakebin/gnuplot
chmod +x fakebin/gnuplot
PATH="fakebin:$PATH" "$bin" simulate "$sc" --runs 1 --out rel_path -q
check "a relative PATH entry is not searched" no_hacked
PATH=/nonexistent "$bin" simulate "$sc" --runs 1 --out no_gnuplot > out.txt
check "no gnuplot: exit 0" test $? -eq 0
check "no gnuplot: figures skipped" contains out.txt "figures skipped: gnuplot not found"
check "no gnuplot: scripts kept" test -s no_gnuplot/distance.gp
check "shell ran no command from a path" no_hacked
check "no system() or popen() in the sources" bash -c \
  "! grep -rnE '(std::|[^_a-z])(system|popen)\\(' '$src/cli' '$src/core' '$src/verify' '$src/certify' '$src/bench' \
     '$src/examples' '$src/tests' --include='*.cpp' --include='*.hpp' --include='*.h'"

# 3. Variant names are single, plain path components, refused when the scenario is loaded.
long=$(printf 'v%.0s' $(seq 300))
for bad in '../../escaped' "$work/abs" '.' '..' 'cor1/runs' "$long" 'COR1' 'summary.json' 'nees.PNG' '-x' '.hidden' \
  'a b' 'a$(touch HACKED14)'; do
  sed "s|params: ../params/|params: $src/examples/params/|; s|{name: prop2,|{name: '$bad',|" "$sc" > bad_variant.yaml
  "$bin" simulate bad_variant.yaml --runs 1 --out bad_variant_out -q 2> err.txt
  check "variant '${bad:0:20}': exit 2" test $? -eq 2
  check "variant '${bad:0:20}': key named" contains err.txt "bad_variant.yaml: key 'variants[1].name': expected"
  check "variant '${bad:0:20}': nothing written" test ! -e bad_variant_out
done
check "variant '../../escaped': nothing outside --out" test ! -e "$(dirname "$work")/escaped"
check "variant '/abs': nothing at the absolute path" test ! -e "$work/abs"
check "variant error quotes the name" contains err.txt "got 'a\$(touch HACKED14)'"
"$bin" consistency bad_variant.yaml --runs 2 --out bad_variant_out -q 2> err.txt
check "consistency: bad variant exit 2" test $? -eq 2

# 4. Only relsafe's own outputs (marked by .relsafe-output) are replaced.
mkdir -p foreign && echo '{}' > foreign/summary.json && echo keep > foreign/ch1.tex
"$bin" simulate "$sc" --runs 1 --out foreign -q 2> err.txt
check "dir with summary.json: exit 2" test $? -eq 2
check "dir with summary.json: untouched" contains foreign/ch1.tex keep
check "dir with summary.json: message names --out" contains err.txt "relsafe: error: --out: "
check "dir with summary.json: message names the marker" contains err.txt ".relsafe-output"
mkdir -p forged && echo 'relsafe output directory' > forged/.relsafe-output && echo keep > forged/ch2.tex
"$bin" simulate "$sc" --runs 1 --out forged -q 2> err.txt
check "marker with another first line: exit 2" test $? -eq 2
check "marker with another first line: untouched" contains forged/ch2.tex keep
check "committed output carries the marker" contains rep/.relsafe-output "relsafe output directory; safe to replace by relsafe"
check "marker names the command" contains rep/.relsafe-output "command: replay"
echo extra > rep/extra.txt
"$bin" replay "$sim/cor1/logs/run_000.uwb.csv" --params "$params" --out rep --no-plots -q
check "an earlier relsafe output is replaced" test ! -e rep/extra.txt
mkdir -p empty_dir
"$bin" simulate "$sc" --runs 1 --no-plots --out empty_dir -q
check "an empty directory is used" test -s empty_dir/summary.json
if has certify; then
  mkdir -p cert_foreign && echo '{}' > cert_foreign/certificate.json
  "$bin" certify "$params" --claims qp.feasible.prop2 --out cert_foreign -q 2> err.txt
  check "certify: dir with certificate.json refused" test $? -eq 2
  check "certify: left as it was" test "$(ls -A cert_foreign)" = certificate.json
fi

# 5. Every output path is checked before any work; nothing is left behind.
mkdir -p existing_dir && echo x > somefile
run_refused() {  # run_refused NAME OPTION ARGS...: exit 2 and the option named
  local name="$1" option="$2"
  shift 2
  "$bin" "$@" 2> err.txt > /dev/null
  check "$name: exit 2" test $? -eq 2
  check "$name: names $option" contains err.txt "relsafe: error: $option: "
}
run_refused "simulate --out under a file" --out simulate "$sc" --runs 1 --out somefile/sub -q
check "simulate --out under a file: plain message" bash -c "! grep -q 'filesystem error' err.txt"
run_refused "simulate --out a file" --out simulate "$sc" --runs 1 --out somefile -q
run_refused "simulate --out empty" --out simulate "$sc" --runs 1 --out '' -q
run_refused "simulate --out with a newline" --out simulate "$sc" --runs 1 --out "$(printf 'a\nb')" -q
if test -d /proc/self; then
  run_refused "simulate --out in /proc" --out simulate "$sc" --runs 1 --out /proc/relsafe_out -q
  check "simulate --out in /proc: plain message" bash -c "! grep -q 'filesystem error' err.txt"
fi
run_refused "replay --out empty" --out replay "$sim/cor1/logs/run_000.uwb.csv" --params "$params" --out '' -q
run_refused "consistency --out empty" --out consistency "$sc" --out '' -q
if has certify; then
  run_refused "certify --json a directory" --json certify "$params" --claims qp.feasible.prop2 --json existing_dir -q
  check "certify --json a directory: no .tmp" test ! -e existing_dir.tmp
  run_refused "certify --report a directory" --report certify "$params" --claims qp.feasible.prop2 --report existing_dir -q
  check "certify --report a directory: no figure files" test -z "$(ls | grep existing_dir_)"
  mkdir -p fig_dir/r_qp_feasibility.png
  run_refused "certify --report whose figure is a directory" --report certify "$params" --claims qp.feasible.prop2 \
    --report fig_dir/r.md -q
  check "certify --report whose figure is a directory: no report" test ! -e fig_dir/r.md
  run_refused "certify --json /dev/null" --json certify "$params" --claims qp.feasible.prop2 --json /dev/null -q
  check "/dev/null is still a device" test -c /dev/null
  run_refused "certify --out empty" --out certify "$params" --out '' -q
  check "certify --out empty: no default output" test ! -e out/certify
  run_refused "certify --json empty" --json certify "$params" --json '' -q
  run_refused "certify --report empty" --report certify "$params" --report '' -q
  run_refused "certify --json under a file" --json certify "$params" --json somefile/c.json -q
  echo mine > c.json.tmp
  "$bin" certify "$params" --claims qp.feasible.prop2 --json c.json -q
  check "certify --json: written" test -s c.json
  check "certify --json: a user's NAME.tmp untouched" contains c.json.tmp mine
  check "certify --json: no temporary file left" test -z "$(ls -A | grep '\.tmp-')"
  "$bin" certify "$params" --claims qp.feasible.prop2 --json new_parent/deeper/c.json -q
  check "certify --json: missing parent directories created" test -s new_parent/deeper/c.json
fi
if has falsify; then
  run_refused "falsify --json empty" --json falsify "$params" --json '' -q
  run_refused "falsify --json a directory" --json falsify "$params" --json existing_dir -q
fi
if has counterexample; then
  ex1="$src/examples/params/example1.yaml"
  run_refused "counterexample --replay a file" --replay counterexample "$ex1" --claim cor1.boundary --replay somefile
  run_refused "counterexample --replay empty" --replay counterexample "$ex1" --claim cor1.boundary --replay ''
fi
if has observability; then
  run_refused "observability --out empty" --out observability "$params" --out '' -q
fi
check "nothing half-written" test -z "$(find "$work" -name '.*partial-*' -print -quit)"

# 6. Interrupts: the staging directory is removed, exit 128 + signal; stale staging of dead processes
# is removed, a live process's is not.
dead=999999
while kill -0 "$dead" 2> /dev/null; do dead=$((dead + 1)); done
mkdir -p sig ".stale.partial-$dead.old" "sig/.long.partial-$dead" "sig/.long.partial-$$"
echo x > "sig/.long.partial-$dead/file"
for signal in INT TERM; do
  set -m  # the job gets SIGINT at its default (a non-interactive shell ignores it in jobs started with &)
  "$bin" simulate "$sc" --runs 100000 --threads 1 --out "sig/long" -q &
  pid=$!
  set +m
  for _ in $(seq 100); do test -d "sig/.long.partial-$pid" && break; sleep 0.1; done
  check "SIG$signal: staging directory present while running" test -d "sig/.long.partial-$pid"
  sleep 0.5
  kill -s "$signal" "$pid"
  wait "$pid"
  rc=$?
  if test "$signal" = INT; then expected=130; else expected=143; fi
  check "SIG$signal: exit $expected" test "$rc" -eq "$expected"
  check "SIG$signal: staging directory removed" test ! -e "sig/.long.partial-$pid"
  check "SIG$signal: no output" test ! -e sig/long
done
check "stale staging of a dead process removed" test ! -e "sig/.long.partial-$dead"
check "staging of a live process kept" test -d "sig/.long.partial-$$"
"$bin" simulate "$sc" --runs 1 --no-plots --out stale -q
check "stale .old of a dead process removed" test ! -e ".stale.partial-$dead.old"

# 7. Messages.
"$bin" bogus 2> err.txt
check "unknown command: exit 2" test $? -eq 2
check "unknown command: named" contains err.txt "relsafe: error: unknown command 'bogus'; expected one of: "
check "unknown command: lists simulate" contains err.txt "simulate"

check "nothing ran from any name" no_hacked
finish
