#!/usr/bin/env bash
# clang-format and clang-tidy over the tree (Debian 12: the packages clang-format and clang-tidy, version 14;
# .clang-format, .clang-tidy; docs/contributing.md). Not part of .ci/run: clang-tidy parses every translation
# unit again (minutes on two cores).
#   scripts/lint.sh              what this branch changes: the changed lines (format) and the translation units
#                                that compile a changed file (tidy), against the merge base with $RELSAFE_LINT_BASE
#                                (default: main, else origin/main)
#   scripts/lint.sh --all        every file and every translation unit
#   --format-only, --tidy-only   one of the two
# Exit status 0: clean; 1: a finding (printed); 2: usage, or a tool missing.
set -euo pipefail
cd "$(dirname "$0")/.."

for tool in clang-format git-clang-format clang-tidy run-clang-tidy; do
  command -v "$tool" >/dev/null || { echo "scripts/lint.sh: $tool not found (Debian: apt-get install clang-format clang-tidy)" >&2; exit 2; }
done

all=0 format=1 tidy=1
for a in "$@"; do
  case "$a" in
    --all) all=1 ;;
    --format-only) tidy=0 ;;
    --tidy-only) format=0 ;;
    *) echo "usage: scripts/lint.sh [--all] [--format-only | --tidy-only]" >&2; exit 2 ;;
  esac
done

base=""
if [ "$all" = 0 ]; then
  ref="${RELSAFE_LINT_BASE:-main}"
  git rev-parse -q --verify "$ref" >/dev/null || ref="origin/$ref"  # a clone has origin/main only
  base=$(git merge-base HEAD "$ref")
fi
changed() {  # the C++ files changed since $base (committed or not), or every tracked one
  if [ "$all" = 1 ]; then
    git ls-files -- '*.cpp' '*.hpp'
  else
    git diff --name-only --diff-filter=d "$base" -- '*.cpp' '*.hpp'
  fi
}

status=0
if [ "$format" = 1 ]; then
  if [ "$all" = 1 ]; then
    changed | xargs -r clang-format --dry-run -Werror || status=1
  else
    # only the changed lines: the tree predates .clang-format
    out=$(git clang-format --diff "$base" -- $(changed) 2>&1 || true)
    case "$out" in
      "" | "no modified files to format" | "clang-format did not modify any files") ;;
      *) printf '%s\n' "$out"; status=1 ;;
    esac
  fi
fi

if [ "$tidy" = 1 ]; then
  # The `ci` build's compilation database: its unity batches are the translation units (configuring writes them,
  # nothing needs to be built). The GCC-only options of the build are not clang's.
  [ -f build/ci/compile_commands.json ] || cmake --preset ci >/dev/null
  mapfile -t files < <(changed)
  units=()
  if [ "$all" = 1 ]; then
    units=(".*")
  elif [ ${#files[@]} -gt 0 ]; then
    if printf '%s\n' "${files[@]}" | grep -q '\.hpp$'; then
      units=(".*")  # a header: every unit that may include it
    else
      for f in "${files[@]}"; do
        units+=("$PWD/$f")
        while IFS= read -r u; do units+=("$u"); done < <(grep -l -F "$PWD/$f" build/ci -r --include='unity_*_cxx.cxx' || true)
      done
    fi
  fi
  if [ ${#units[@]} -gt 0 ]; then
    run-clang-tidy -p build/ci -quiet -j "$(nproc)" -extra-arg=-Wno-unknown-warning-option -extra-arg=-Wno-error \
      "${units[@]}" 2>&1 | sed -e 's/\x1b\[[0-9;]*m//g' >build/ci/clang-tidy.log || true  # (it always colours)
    if grep -E "^[^ ]+:[0-9]+:[0-9]+: (warning|error): " build/ci/clang-tidy.log | sort -u | grep .; then
      status=1
    fi
  fi
fi
exit "$status"
