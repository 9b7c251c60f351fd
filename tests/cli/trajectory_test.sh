#!/usr/bin/env bash
# `granmix sample --trajectory`: extended-XYZ frames that ASE (python3-ase, the format's own
# reader) reads with species, positions, velocities, masses and cell; granmix reads them back
# to the same doubles; a run killed (-9) after a checkpoint and resumed writes the same file,
# byte for byte, as an uninterrupted run. Also final.xyz through ASE.
# Usage: trajectory_test.sh GRANMIX
# shellcheck source=scratch.sh
source "$(dirname "$0")/scratch.sh"
run=(--N 400 --phi 0.6 --alpha 0.9 --Tb 2 --equilibrate 1 --time 4 --sample-interval 0.1 --blocks 4 --seed 9)
"$granmix" sample "${run[@]}" --trajectory whole.xyz --trajectory-every 0.2 --out whole > /dev/null || { echo "FAIL: sample --trajectory"; exit 1; }
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import json, sys
import numpy as np
import ase.io
frames = ase.io.read("whole.xyz", index=":")
s = json.load(open("whole/summary.json"))
ok = True
def fail(msg):
    global ok
    print("FAIL:", msg); ok = False
# Production lasts 4 time units with a snapshot every 0.1: 40 snapshots, a frame every second one.
if len(frames) != 20: fail(f"{len(frames)} frames, expected 20")
times = [f.info["Time"] for f in frames]
if not np.allclose(np.diff(times), 0.2, rtol=0, atol=1e-9): fail(f"frame times not 0.2 apart: {times[:4]}")
a = frames[-1]
symbols = a.get_chemical_symbols()
if symbols.count("H") != s["N_S"] or symbols.count("He") != s["N_L"]: fail("species counts differ from the run's N_S, N_L")
if list(a.arrays["type"][:3]) and set(a.arrays["type"]) != {"S", "L"}: fail("type column is not S/L")
cell = a.get_cell()
if abs(cell[0][0] - s["Lx"]) > 1e-9 * s["Lx"] or abs(cell[1][1] - s["Ly"]) > 1e-9 * s["Ly"]: fail("cell differs from Lx, Ly")
if list(a.get_pbc()) != [True, True, False]: fail(f"pbc {a.get_pbc()}")
m = a.get_masses()
q = 0.476
if not (np.allclose(m[a.arrays["type"] == "S"], q * q) and np.allclose(m[a.arrays["type"] == "L"], 1.0)): fail("masses")
v = a.get_velocities()  # ASE: momenta / masses
if not np.allclose(v[:, :2], a.arrays["velo"][:, :2], rtol=1e-12, atol=1e-14): fail("ASE's velocities differ from velo")
pos = a.get_positions()
if not (np.all(pos[:, 0] >= 0) and np.all(pos[:, 0] < s["Lx"]) and np.all(pos[:, 2] == 0)): fail("positions outside the box")
# Kinetic energy per disk from ASE's arrays: 2 T per disk in 2D, T the run's mean temperature (roughly).
ke = 0.5 * np.sum(m * np.sum(v * v, axis=1)) / len(a)
if not 0.5 * s["T"] < ke < 2 * s["T"]: fail(f"kinetic energy per disk {ke} vs T = {s['T']}")
final = ase.io.read("whole/final.xyz")
if len(final) != 400 or abs(final.get_cell()[0][0] - s["Lx"]) > 1e-9 * s["Lx"]: fail("ASE cannot read final.xyz")
if not np.allclose(final.get_velocities()[:, :2], final.arrays["velo"][:, :2], rtol=1e-12, atol=1e-14): fail("final.xyz velocities")
sys.exit(0 if ok else 1)
PY
# granmix continues from the trajectory's last frame (--init reads the last frame).
"$granmix" sample --N 400 --alpha 0.9 --Tb 2 --equilibrate 0 --time 0.5 --blocks 2 --init whole.xyz > /dev/null ||
  { echo "FAIL: --init from the trajectory"; failures=$((failures+1)); }
# Kill -9 after the first checkpoint, resume: the same trajectory, byte for byte.
"$granmix" sample "${run[@]}" --trajectory cut.xyz --trajectory-every 0.2 --out cut --checkpoint-every 1 > /dev/null &
pid=$!
for _ in $(seq 200); do [ -e cut/checkpoint.bin ] && break; sleep 0.02; done
kill -9 "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
if [ -e cut/summary.json ]; then
  echo "note: the run finished before the kill; the resume check is vacuous this time"
else
  "$granmix" sample --resume cut > /dev/null || { echo "FAIL: resume"; failures=$((failures+1)); }
fi
"$granmix" sample "${run[@]}" --trajectory ref.xyz --trajectory-every 0.2 --out ref --checkpoint-every 1 > /dev/null || failures=$((failures+1))
cmp -s ref.xyz cut.xyz || { echo "FAIL: the resumed run's trajectory differs from the uninterrupted one"; failures=$((failures+1)); }
# Bad values are named.
"$granmix" sample "${run[@]}" --trajectory t.xyz --trajectory-every 0.15 2> err.txt > /dev/null && failures=$((failures+1))
grep -q "trajectory-every = 0.15 is outside the allowed range multiples of --sample-interval" err.txt || { echo "FAIL: $(cat err.txt)"; failures=$((failures+1)); }
# A frame every 1e300 snapshots would overflow the int it is counted in: refused before the cast.
"$granmix" sample "${run[@]}" --trajectory t.xyz --trajectory-every 1e300 2> err.txt > /dev/null && failures=$((failures+1))
grep -q "at most 1e9 of them" err.txt || { echo "FAIL: $(cat err.txt)"; failures=$((failures+1)); }
"$granmix" sample "${run[@]}" --trajectory t.dcd 2> err.txt > /dev/null && failures=$((failures+1))
grep -q "trajectory = t.dcd" err.txt || { echo "FAIL: $(cat err.txt)"; failures=$((failures+1)); }
echo "$failures failures"
[ "$failures" -eq 0 ]
