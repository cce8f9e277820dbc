#!/usr/bin/env bash
# First command of the README: installs what is missing, builds relsafe (Release) and runs the main
# job on the bundled default set — the §4.4.2 comparison of Corollary 1 and Proposition 2.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset release -DRELSAFE_BUILD_TESTS=OFF >/dev/null
cmake --build --preset release --target relsafe -j "$(nproc)"
out=out/s442
build/release/cli/relsafe simulate examples/scenarios/s442_cor1_vs_prop2.yaml --out "$out" "$@"
echo
echo "Open $out/distance.png and $out/trajectories.png; per-run CSV files are in $out/<variant>/runs/."
echo "The relsafe binary is build/release/cli/relsafe (try: build/release/cli/relsafe simulate --help)."
