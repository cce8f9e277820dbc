# Shared by the CLI end-to-end tests: `source` it, then call `check NAME CONDITION...` and end with `finish`.
pass=0
fail=0
check() {  # check NAME CONDITION...
  local name="$1"
  shift
  if "$@"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAILED: $name"; fi
}
contains() { grep -qF -- "$2" "$1"; }
finish() {  # finish [LABEL]: the counts; fails if any check failed
  echo "${1:+$1: }$pass passed, $fail failed"
  test "$fail" -eq 0
}
