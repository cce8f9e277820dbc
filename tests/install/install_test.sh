#!/usr/bin/env bash
# Installs the build tree into a temporary prefix and builds a consumer project with find_package(relsafe).
set -euo pipefail
build="$1"
src="$2"
# The sanitizer flags of the build, if any: the consumers link the sanitizer runtimes that the installed (instrumented)
# libraries need, and compile their own code uninstrumented, as the tree's test executables do (the property-test
# example: 36 -> 15 CPU-s to compile at -O2).
link_flags="${3:-}"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$src/tests/install/consumer" -B "$work/build" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_EXE_LINKER_FLAGS="$link_flags" >/dev/null
cmake --build "$work/build" >/dev/null
# The consumer checks a proof the installed `relsafe` writes (relsafe::proofcheck, docs/certify.md).
"$work/prefix/bin/relsafe" certify "$src/examples/params/thesis-4.4.yaml" --claims qp.feasible.prop2 --search-budget 500 \
  --threads 1 --proof "$work/proof" --json "$work/certificate.json" -q
"$work/build/consumer" "$work/proof/qp.feasible.prop2.json"
# The property-test example (examples/property-test): a user's own filter tested with the installed
# generators and checkers and Debian's RapidCheck; it exits 0 only when its correct filter passes and
# its naive one is caught.
cmake -S "$src/examples/property-test" -B "$work/property-test" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_EXE_LINKER_FLAGS="$link_flags" >/dev/null
cmake --build "$work/property-test" >/dev/null
RC_PARAMS="seed=20261214" "$work/property-test/my_filter_properties"  # a fixed draw, as for the tree's own property tests
# The Python package, when built: importable from its install directory (docs/python.md), with the
# interpreter CMake found.
if [ -n "${RELSAFE_PYTHON:-}" ]; then
  site=$(ls -d "$work"/prefix/lib/python3*/*-packages 2>/dev/null | head -n 1)
  if [ -z "$site" ]; then echo "the Python package was not installed under $work/prefix/lib" >&2; exit 1; fi
  # shellcheck disable=SC2086  # RELSAFE_PYTHON_ENV: VAR=value words (the sanitizer runtimes in a sanitized build)
  (cd "$work" && env ${RELSAFE_PYTHON_ENV:-} PYTHONPATH="$site" "$RELSAFE_PYTHON" -c "import relsafe; assert relsafe.__file__.startswith('$site'), relsafe.__file__; print('python relsafe', relsafe.__version__)")
fi
