#!/usr/bin/env bash
# `granmix analyze` throughput (issue 14): frames and particles per second at N = 1e4 and 1e5, for
# extended XYZ and GSD, and the share of the time spent reading (a run with --skip of all frames but
# two reads every frame and analyses two). Synthetic fluid-like frames (random positions at
# phi = 0.5, Maxwellian velocities) written by python3-gsd and a plain XYZ writer.
# Usage: bench/analyze_throughput.sh [build/bin/granmix]
set -euo pipefail
granmix=$(realpath "${1:-build/bin/granmix}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
for N in 10000 100000; do
  frames=20
  /usr/bin/python3 - "$N" "$frames" <<'PY'
import sys, numpy as np, gsd.hoomd
N, F = int(sys.argv[1]), int(sys.argv[2])
Frame = getattr(gsd.hoomd, "Frame", None) or gsd.hoomd.Snapshot
q = 0.476; L = np.sqrt(np.pi * (N / 2 * q * q + N / 2) / (4 * 0.5))
rng = np.random.default_rng(1)
typ = np.array([0] * (N // 2) + [1] * (N - N // 2))
with gsd.hoomd.open(f"t{N}.gsd", "wb") as g, open(f"t{N}.xyz", "w") as x:
    for k in range(F):
        pos = rng.uniform(0, L, (N, 2)); vel = rng.normal(0, 1, (N, 2))
        fr = Frame(); fr.configuration.step = k; fr.configuration.box = [L, L, 0, 0, 0, 0]
        fr.particles.N = N; fr.particles.types = ["S", "L"]; fr.particles.typeid = typ
        fr.particles.position = np.column_stack([pos - L / 2, np.zeros(N)]); fr.particles.velocity = np.column_stack([vel, np.zeros(N)])
        fr.log["time"] = np.array([float(k)]); g.append(fr)
        x.write(f"{N}\nLattice=\"{L!r} 0 0 0 {L!r} 0 0 0 1\" Properties=species:S:1:pos:R:3:velo:R:3 Time={k} pbc=\"T T F\"\n")
        x.write("".join(f"{'S' if t == 0 else 'L'} {p[0]!r} {p[1]!r} 0 {v[0]!r} {v[1]!r} 0\n" for t, p, v in zip(typ, pos, vel)))
PY
  for fmt in xyz gsd; do
    file="t$N.$fmt"
    t0=$(date +%s.%N); "$granmix" analyze "$file" --blocks 2 > /dev/null 2>&1; t1=$(date +%s.%N)
    "$granmix" analyze "$file" --blocks 2 --skip $((frames - 2)) > /dev/null 2>&1; t2=$(date +%s.%N)
    /usr/bin/python3 -c "
N, F, full, read2 = $N, $frames, $t1 - $t0, $t2 - $t1
# read2 = reading F frames + analysing 2; full = reading F + analysing F
analyse = max(full - read2, 0) / (F - 2); read = max(read2 - 2 * analyse, 0)
print(f'$fmt N = {N:>6}: {F / full:7.2f} frames/s, {N * F / full:9.3g} particles/s; reading ~{100 * read / full:4.1f} % of the time')"
  done
  # In one process: granmix's readers against a plain buffered read of the same bytes.
  reader=$(dirname "$granmix")/granmix_bench_trajectory_read
  if [ -x "$reader" ]; then "$reader" "t$N.xyz" "t$N.gsd"; fi
done
