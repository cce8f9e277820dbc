#!/usr/bin/env bash
# `relsafe sweep` under `mpirun -np 2` writes the single-process run's sweep.csv bytes (docs/sweep.md).
# A build without MPI must refuse to run under mpirun; the test then reports SKIP (exit 77).
# Usage: sweep_mpi_cli_test.sh RELSAFE_BINARY SOURCE_DIR (ctest sets RELSAFE_SWEEP_MPI=ON|OFF)
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"  # bin, src, work; check, contains, finish
cd "$work" || exit 1
cat > quick.yaml <<YAML
base: $src/examples/params/thesis-4.4.yaml
axes:
  - {key: safety.gamma, linspace: [0.05, 0.5, 5]}
  - {key: safety.kb, values: [0.7072, 0.9]}
compute: {claims: [cor1.boundary, prop2.boundary], feasibility: true, max_boxes: 1000, search_budget: 200, seed: 9}
YAML
if [ "${RELSAFE_SWEEP_MPI:-OFF}" != ON ]; then
  OMPI_COMM_WORLD_SIZE=2 "$bin" sweep quick.yaml --out refused 2> refused.err
  check "no MPI: mpirun refused with exit 2" test $? -eq 2
  check "no MPI: says so" contains refused.err "built without MPI"
  check "no MPI: nothing written" test ! -e refused
  finish sweep_mpi_cli || exit 1
  echo "SKIP: this relsafe is built without MPI (RELSAFE_SWEEP_MPI=OFF)"
  exit 77
fi
mpi=(mpirun --oversubscribe -np 2)
[ "$(id -u)" -eq 0 ] && mpi+=(--allow-run-as-root)
"$bin" sweep quick.yaml --out serial -q
check "serial: exit 0" test $? -eq 0
"${mpi[@]}" "$bin" sweep quick.yaml --out ranks -q
check "2 ranks: exit 0" test $? -eq 0
check "2 ranks: same sweep.csv" cmp -s serial/sweep.csv ranks/sweep.csv
check "2 ranks: same sweep.json" cmp -s serial/sweep.json ranks/sweep.json
"${mpi[@]}" "$bin" sweep quick.yaml --out ranks > again.txt
check "2 ranks rerun: nothing left to compute" contains again.txt "10 finished before, 0 damaged and recomputed, 0 to compute"
cat > other.yaml <<YAML
base: $src/examples/params/thesis-4.4.yaml
axes: [{key: safety.gamma, values: [0.2]}]
compute: {claims: [cor1.boundary], max_boxes: 1000, search_budget: 100}
YAML
"${mpi[@]}" "$bin" sweep other.yaml --out ranks > /dev/null 2> other.err
check "2 ranks, another spec's directory: exit 2" test $? -eq 2
check "2 ranks, another spec: said" contains other.err "another spec"
finish sweep_mpi_cli
