#!/usr/bin/env bash
# Instructions per collision of the sampler's production dynamics, counted by
# callgrind (valgrind: apt-get install valgrind): two runs of different simulated
# length from the same (deterministic) start, difference of instructions over
# difference of collisions, so the preparation cancels. Usage: bench/instructions_per_collision.sh [N=2000] [PHI=0.8] [BATH=0|1]
set -euo pipefail
cd "$(dirname "$0")/.."
N=${1:-2000}
PHI=${2:-0.8}
BATH=${3:-0}
bin=${GRANMIX_BENCH_BIN:-./build/bin/granmix_bench_sampler_fixed}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for t in 0.2 0.6; do
  valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.$t" "$bin" "$N" "$PHI" "$t" "$BATH" > "$tmp/out.$t" 2> /dev/null
done
ir() { callgrind_annotate "$1" 2> /dev/null | awk '/PROGRAM TOTALS/ {gsub(",", "", $1); print $1}'; }
coll() { awk '{print $2}' "$1"; }
i1=$(ir "$tmp/cg.0.2"); i2=$(ir "$tmp/cg.0.6")
c1=$(coll "$tmp/out.0.2"); c2=$(coll "$tmp/out.0.6")
echo "N = $N, phi = $PHI, bath = $BATH: $(( (i2 - i1) / (c2 - c1) )) instructions per collision ($((c2 - c1)) collisions)"
