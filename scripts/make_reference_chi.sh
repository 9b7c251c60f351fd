#!/usr/bin/env bash
# Regenerates the reference table of equilibrium contact values chi_ij(phi)
# (tests/data/reference_chi/, README there): the sampler at alpha = 1 without a bath
# (NVE, exact equilibrium) for q in {0.3, 0.476, 0.7, 1}, x_S in {0.25, 0.5, 0.75},
# sigma_LS = sqrt(q) and additive, phi from 0.05 to 0.82. One `granmix scan` per
# case: resumable (rerun the script; finished points are skipped) and MPI-able
# (MPIRUN="mpirun -n 4" bash scripts/make_reference_chi.sh).
# Environment: GRANMIX (the CLI, default build/bin/granmix), OUT (directory),
# N, TIME_DILUTE, TIME, EQUILIBRATE, BLOCKS, JOBS, MPIRUN.
# Two scans per case: phi <= 0.2 runs longer (TIME_DILUTE), since collisions are
# rare there and the collision-route chi_ij error is one over the root of their count.
set -euo pipefail
cd "$(dirname "$0")/.."
GRANMIX=${GRANMIX:-build/bin/granmix}
OUT=${OUT:-tests/data/reference_chi}
N=${N:-2000}
TIME=${TIME:-40}
TIME_DILUTE=${TIME_DILUTE:-300}
EQUILIBRATE=${EQUILIBRATE:-10}
BLOCKS=${BLOCKS:-20}
JOBS=${JOBS:-$(nproc)}
MPIRUN=${MPIRUN:-}
PHI_DILUTE=0.05,0.1,0.2
PHI_DENSE=0.3,0.4,0.5,0.6,0.65,0.7,0.74,0.77,0.8,0.82
mkdir -p "$OUT"
case_index=0
for q in 0.3 0.476 0.7 1; do
  for xs in 0.25 0.5 0.75; do
    for rule in geometric additive; do
      # At q = 1 both rules give sigma_LS = 1: one case.
      if [ "$q" = 1 ] && [ "$rule" = additive ]; then continue; fi
      case_index=$((case_index + 1))
      name="q${q}_xs${xs}_${rule}"
      flags=()
      [ "$rule" = additive ] && flags+=(--additive)
      echo "reference chi: case $case_index ($name)" >&2
      for part in dilute dense; do
        if [ $part = dilute ]; then phi=$PHI_DILUTE; time=$TIME_DILUTE; seed=$((1000 * case_index + 1))
        else phi=$PHI_DENSE; time=$TIME; seed=$((1000 * case_index + 101)); fi
        $MPIRUN "$GRANMIX" scan --q "$q" --xs "$xs" "${flags[@]}" --alpha 1 --gamma 0 --Tb 25 \
          --N "$N" --equilibrate "$EQUILIBRATE" --time "$time" --blocks "$BLOCKS" --sample-interval 0.05 \
          --seed "$seed" --branch fluid --phi "$phi" --jobs "$JOBS" \
          --out "$OUT/${name}_$part.csv" --work "${WORK:-/tmp/granmix-reference-chi}/${name}_$part.points"
        rm -f "$OUT/${name}_$part.csv.provenance.json"  # the table's first line carries it
      done
    done
  done
done
echo "reference chi: $case_index cases in $OUT" >&2
