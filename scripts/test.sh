#!/usr/bin/env bash
# Second command of the README: installs what is missing, builds everything with
# -Wall -Wextra -Werror (preset `ci`) and runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset ci >/dev/null
cmake --build --preset ci -j "$(nproc)"
ctest --preset ci "$@"
