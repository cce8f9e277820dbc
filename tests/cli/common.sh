# Shared by the CLI end-to-end tests, each run as SCRIPT RELSAFE_BINARY SOURCE_DIR: `source` it first.
# It sets bin and src from those arguments, py (the Python interpreter CMake found, passed by ctest as
# RELSAFE_PYTHON) and work, a scratch directory removed at exit; then `check NAME CONDITION...` counts a
# check, and `finish` ends the script with the counts.
set -u
bin="$1"
src="$2"
py="${RELSAFE_PYTHON:?the Python interpreter CMake found (ctest sets it)}"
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
finish() {  # finish [LABEL]: the counts; fails if any check failed
  echo "${1:+$1: }$pass passed, $fail failed"
  test "$fail" -eq 0
}
