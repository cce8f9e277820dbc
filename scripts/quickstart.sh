#!/usr/bin/env bash
# First command of the README: installs what is missing, builds relsafe (Release) and runs the main
# job on the bundled default parameter set — the certificate of the §4.4 parameter set: every claim of
# the thesis proved, falsified or unknown (docs/certify.md).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset release -DRELSAFE_BUILD_TESTS=OFF >/dev/null
cmake --build --preset release --target relsafe -j "$(nproc)"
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
