#!/usr/bin/env bash
# Hostile inputs against the outputs and figures of every command (docs/security.md, "Outputs and
# figures"): names and paths that try to run commands through gnuplot or a shell, variant names used as
# paths, directories that are not relsafe's, output paths that fail late, interrupted runs.
# Usage: hostile_outputs_test.sh RELSAFE_BINARY SOURCE_DIR
set -u
bin="$1"
src="$2"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1  # commands' default outputs (out/...) land here, never in the source tree
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"  # check, contains, finish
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
  "! grep -rnE '(std::|[^_a-z])(system|popen)\\(' '$src/cli' '$src/core' '$src/verify' '$src/certify' --include='*.cpp' --include='*.hpp'"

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

check "nothing ran from any name" no_hacked
finish
