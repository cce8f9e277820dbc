#!/usr/bin/env bash
# Applies .clang-format to every tracked C++ file, in place (clang-format 14, Debian 12's: another version formats
# differently). scripts/lint.sh --all --format-only checks the result; docs/contributing.md.
#   scripts/format.sh             every tracked .cpp and .hpp
#   scripts/format.sh FILE...     these files
# Exit status 0: done; 2: clang-format missing or not version 14.
set -euo pipefail
cd "$(dirname "$0")/.."
tool=$(command -v clang-format-14 || command -v clang-format || true)
[ -n "$tool" ] || { echo "scripts/format.sh: clang-format not found (Debian: apt-get install clang-format)" >&2; exit 2; }
version=$("$tool" --version | sed -n 's/.*version \([0-9]*\)\..*/\1/p')
[ "$version" = 14 ] || { echo "scripts/format.sh: $tool is version $version, the configuration is for 14" >&2; exit 2; }
if [ $# -gt 0 ]; then
  printf '%s\0' "$@"
else
  git ls-files -z -- '*.cpp' '*.hpp'
fi | xargs -0 -r -n 32 -P "$(nproc)" "$tool" -i
