#!/usr/bin/env bash
# Installs the Debian 12 packages relsafe builds on, only those that are missing.
# Idempotent: a second run installs nothing. Needs root (or sudo) only when something is missing.
set -euo pipefail

packages=(
  cmake ninja-build g++ pkg-config       # toolchain
  libeigen3-dev                          # fixed-size linear algebra on the hot paths
  libyaml-cpp-dev                        # parameter sets and scenarios
  nlohmann-json3-dev                     # summary.json and certificates
  libfmt-dev                             # terminal tables and messages
  libcli11-dev                           # the relsafe command line
  libgtest-dev googletest                # unit tests
  librapidcheck-dev                      # property tests
  libnlopt-cxx-dev                       # global and local optimizers: falsifier, QP test oracle
  coinor-libipopt-dev                    # interior-point NLP with exact derivatives (falsifier refinement)
  libcgal-dev libgmp-dev libmpfr-dev     # exact rationals, sound intervals, exact geometric predicates
  libbenchmark-dev                       # bench/
  gnuplot-nox                            # figures (PNG via the pngcairo terminal)
  openmpi-bin libopenmpi-dev             # `relsafe sweep` under mpirun (optional: without it, threads and --shard)
  python3                                # Debian's interpreter: the CLI tests read JSON with it
  python3-dev pybind11-dev               # the Python module relsafe (python/)
  python3-pybind11                       # pybind11's Python side (its CMake files for other builds)
  python3-numpy                          # the module's arrays in and out
  python3-pytest                         # the Python test suite (python/tests, in ctest)
  python3-matplotlib                     # the Python example's figures (examples/python)
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "relsafe: installing missing packages: ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
