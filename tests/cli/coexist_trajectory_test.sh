#!/usr/bin/env bash
# `granmix coexist --trajectory FILE --trajectory-every DT`: one trajectory per replica, FILE with
# .r<k> before the extension; GSD read by python3-gsd and extended XYZ by python3-ase (the
# formats' own tools), as many frames as the production holds at DT, the run's N, box aspect
# (3, to within the whole S1 cells the slab needs) and phi; `granmix analyze` of a replica's frames gives the run's area fraction; a DT that is not a
# multiple of the sample interval is refused naming --trajectory-every.
# Usage: coexist_trajectory_test.sh GRANMIX
# shellcheck source=scratch.sh
source "$(dirname "$0")/scratch.sh"
run=(--N 400 --phi 0.84 --alpha 0.94 --equilibrate 0.5 --time 2 --sample-interval 0.1 --seed 3 --jobs 2)
"$granmix" coexist "${run[@]}" --replicas 2 --trajectory co.gsd --trajectory-every 0.5 -o co.json 2>/dev/null || { echo "FAIL: coexist --trajectory co.gsd"; failures=$((failures+1)); }
"$granmix" coexist "${run[@]}" --replicas 1 --trajectory co.xyz -o co_xyz.json 2>/dev/null || { echo "FAIL: coexist --trajectory co.xyz"; failures=$((failures+1)); }
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import os, sys
import gsd.hoomd, ase.io
ok = True
for k in (0, 1):
    with gsd.hoomd.open(f"co.r{k}.gsd", "rb") as g:
        n = len(g); f = g[n - 1]
        Lx, Ly = f.configuration.box[0], f.configuration.box[1]
        print(f"replica {k}: {n} GSD frames, N = {f.particles.N}, Lx/Ly = {Lx / Ly:.3f}")
        if n != 4: print("FAIL: expected 2 / 0.5 = 4 frames"); ok = False
        # make_slab fits whole S1 cells into the box: the aspect is the requested 3 to within a cell.
        if f.particles.N != 400 or not 2.5 < Lx / Ly < 3.5: print("FAIL: N or aspect"); ok = False
if os.path.exists("co.r1.gsd") and os.path.getsize("co.r0.gsd") == 0: ok = False
frames = ase.io.read("co.r0.xyz", index=":")
print(f"extended XYZ: {len(frames)} frames read by ASE, {len(frames[0])} atoms")
if len(frames) != 20 or len(frames[0]) != 400: print("FAIL: XYZ frames"); ok = False
if os.path.exists("co.r1.xyz"): print("FAIL: one replica wrote two files"); ok = False
sys.exit(0 if ok else 1)
PY
"$granmix" analyze co.r1.gsd --blocks 2 --format json -o a.json 2>/dev/null || { echo "FAIL: analyze co.r1.gsd"; failures=$((failures+1)); }
/usr/bin/python3 -c "
import json, sys
a = json.load(open('a.json'))['results'][0]
print('analyze phi', a['phi'])
sys.exit(0 if abs(a['phi'] - 0.84) < 1e-6 else 1)" || { echo "FAIL: phi of the replica trajectory"; failures=$((failures+1)); }
expect_error "trajectory-every" coexist "${run[@]}" --trajectory bad.gsd --trajectory-every 0.33
expect_error "trajectory" coexist "${run[@]}" --trajectory bad.txt
echo "$failures failures"
[ "$failures" -eq 0 ]
