#!/usr/bin/env bash
# Installs the build tree into a temporary prefix and builds a consumer project with find_package(relsafe).
set -euo pipefail
build="$1"
src="$2"
flags="${3:-}"  # the sanitizer flags of the build, if any
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$src/tests/install/consumer" -B "$work/build" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" >/dev/null
cmake --build "$work/build" >/dev/null
"$work/build/consumer"
