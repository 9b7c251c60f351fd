#!/usr/bin/env bash
# Regenerates the S1-branch contact values (tests/data/s1_chi/, README there): the
# sampler started from a perfect S1 crystal at q = 0.476, x_S = 0.5, phi = 0.84..0.93.
#   fit.csv         alpha = 1 (NVE): the data the prefactor of docs Eq. (31) is fitted to
#   validation.csv  alpha = 1, another seed and N: the held-out check of the model
#   seed.csv        alpha = 0.94, T_b = 34.175, gamma = 1 (the seed's parameters): the data
#                   the inelastic factor of Eq. (31) is fitted to
#   alpha085.csv, alpha097.csv  alpha = 0.85 and 0.97 (T_b = 34.175): its held-out check
#   seed_fluid.csv  the fluid branch at the seed's parameters (phi = 0.2, 0.5, 0.75)
# Resumable and MPI-able like make_reference_chi.sh (GRANMIX, OUT, JOBS, MPIRUN, TIME).
set -euo pipefail
cd "$(dirname "$0")/.."
GRANMIX=${GRANMIX:-build/bin/granmix}
OUT=${OUT:-tests/data/s1_chi}
TIME=${TIME:-40}
JOBS=${JOBS:-$(nproc)}
MPIRUN=${MPIRUN:-}
PHI=0.84,0.85,0.86,0.87,0.88,0.89,0.9,0.91,0.92,0.93
mkdir -p "$OUT"
run() {  # name N seed branch phi model-flags...
  local name=$1 N=$2 seed=$3 branch=$4 phi=$5; shift 5
  $MPIRUN "$GRANMIX" scan --q 0.476 --xs 0.5 "$@" --N "$N" --equilibrate 10 --time "$TIME" --blocks 20 \
    --sample-interval 0.05 --seed "$seed" --branch "$branch" --phi "$phi" --jobs "$JOBS" \
    --out "$OUT/$name.csv" --work "${WORK:-/tmp/granmix-s1-chi}/$name.points"
  rm -f "$OUT/$name.csv.provenance.json"
}
run fit 1800 11 s1 "$PHI" --alpha 1 --gamma 0 --Tb 25
run validation 3200 23 s1 "$PHI" --alpha 1 --gamma 0 --Tb 25
run seed 1800 37 s1 "$PHI" --alpha 0.94 --gamma 1 --Tb 34.175
run alpha085 1800 41 s1 "$PHI" --alpha 0.85 --gamma 1 --Tb 34.175
run alpha097 1800 43 s1 "$PHI" --alpha 0.97 --gamma 1 --Tb 34.175
run seed_fluid 2000 47 fluid 0.2,0.5,0.75 --alpha 0.94 --gamma 1 --Tb 34.175
