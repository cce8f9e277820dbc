#!/usr/bin/env bash
# First command of the README: installs what is missing, builds relsafe (Release) and runs the main
# job on the bundled default parameter set — the certificate of the §4.4 parameter set: every claim of
# the thesis proved, falsified or unknown (docs/certify.md). It also builds the Python module and, as root,
# installs it where Debian's python3 finds it, so that `import relsafe` works in a new shell (docs/python.md).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset release -DRELSAFE_BUILD_TESTS=OFF >/dev/null
cmake --build --preset release --target relsafe -j "$(nproc)"
python_note="The Python module was not built (pybind11-dev or python3-dev missing)."
if grep -q '^RELSAFE_BUILD_PYTHON:BOOL=ON' build/release/CMakeCache.txt; then
  cmake --build --preset release --target _relsafe -j "$(nproc)"
  py=$(sed -n 's/^Python3_EXECUTABLE:[A-Z]*=//p' build/release/CMakeCache.txt)
  if [ "$(id -u)" -eq 0 ]; then
    cmake --install build/release --component python >/dev/null
    python_note="The Python module is installed: $py -c 'import relsafe' (docs/python.md)."
  else
    python_note="Python: PYTHONPATH=$PWD/build/release/python $py -c 'import relsafe' (docs/python.md)."
  fi
fi
out=out/certify
status=0
build/release/cli/relsafe certify examples/params/thesis-4.4.yaml --out "$out" "$@" || status=$?
if [ "$status" -eq 2 ]; then exit 2; fi  # bad input: the message above says which file and key
echo
case "$status" in
  0) echo "Every claim is proved." ;;
  1) echo "Some claims are falsified (exit status 1) — for this set that is the thesis's point: Corollary 1 ignores the estimation error." ;;
  3) echo "No claim is falsified, some are unknown within the budget (exit status 3)." ;;
esac
echo "Read the report: $out/report.md (certificate: $out/certificate.json, figure: $out/qp_feasibility.png)."
echo "The relsafe binary is build/release/cli/relsafe (try: build/release/cli/relsafe --help)."
echo "$python_note"
