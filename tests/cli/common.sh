# Helpers of the CLI tests, sourced by a test script: a scratch directory $work (removed at exit),
# check NAME CONDITION... (counts passes and failures), contains FILE TEXT, and finish (the summary
# line and the exit status).
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
pass=0
fail=0
check() {  # check NAME CONDITION...
  local name="$1"
  shift
  if "$@"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAILED: $name"; fi
}
contains() { grep -qF -- "$2" "$1"; }
finish() {
  echo "$pass passed, $fail failed"
  test "$fail" -eq 0
}
