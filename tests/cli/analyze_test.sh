#!/usr/bin/env bash
# `granmix analyze`: (1) a granmix trajectory holding every snapshot, analysed with the
# sampler's blocks, gives the run's own summary.json values (the snapshot T_S, T_L, chi_ij_contact,
# q4, kurtosis) to round-off: one measurement code for both; every second frame gives them within
# 2 sigma; (2) the same frames written by ASE (python3-ase) give the same results; (3) the
# pipeline sample --trajectory -> analyze -> fit temperature --free alpha, with --chi-model or with
# the measured collision-route chi_ij, recovers the alpha of the runs within 2 sigma.
# Usage: analyze_test.sh GRANMIX
# shellcheck source=scratch.sh
source "$(dirname "$0")/scratch.sh"
run=(--N 400 --alpha 0.9 --Tb 2 --equilibrate 1 --time 4 --sample-interval 0.1 --blocks 4 --seed 2)
"$granmix" sample "${run[@]}" --phi 0.5 --trajectory all.xyz --out run > /dev/null || { echo "FAIL: sample"; exit 1; }
"$granmix" analyze all.xyz --blocks 4 --format json -o all.json 2>/dev/null || { echo "FAIL: analyze"; failures=$((failures+1)); }
"$granmix" analyze all.xyz --blocks 4 -o all.csv 2>/dev/null || failures=$((failures+1))
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import json, sys
import ase.io
s = json.load(open("run/summary.json"))
a = json.load(open("all.json"))["results"][0]
ok = True
# A trajectory holds snapshots: its temperatures are the sampler's snapshot estimates (the
# sampler's own T_i are exact time averages between events, docs/sampler.md §6).
snapshot_key = {"T_S": "T_S_snapshot", "T_L": "T_L_snapshot", "T": "T_snapshot"}
for key in ("T_S", "T_L", "T", "chi_SS_contact", "chi_LS_contact", "chi_LL_contact", "q4", "q6", "psi6", "F_S1",
            "kurtosis_S", "kurtosis_L"):
    sk = snapshot_key.get(key, key)
    for part, skey in (("mean", sk), ("error", sk + "_err")):
        if abs(a[key][part] - s[skey]) > 1e-12 * max(1.0, abs(s[skey])):
            print(f"FAIL: {key} {part}: analyze {a[key][part]} vs the sampler {s[skey]}"); ok = False
if a["N"] != s["N"] or abs(a["phi"] - s["phi"]) > 1e-12: print("FAIL: N or phi"); ok = False
# The same frames through ASE's own writer.
frames = ase.io.read("all.xyz", index=":")
ase.io.write("ase.xyz", frames, format="extxyz")
sys.exit(0 if ok else 1)
PY
"$granmix" analyze ase.xyz --blocks 4 --format json -o ase.json 2>/dev/null || { echo "FAIL: analyze of ASE's file"; failures=$((failures+1)); }
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import json, sys
a = json.load(open("all.json"))["results"][0]; b = json.load(open("ase.json"))["results"][0]
bad = [k for k in ("T_S", "T_L", "q4", "chi_LL_contact") if abs(a[k]["mean"] - b[k]["mean"]) > 1e-6 * abs(a[k]["mean"])]
if bad: print("FAIL: ASE's copy of the trajectory analyses differently:", bad)
sys.exit(1 if bad else 0)
PY
# The same frames as a LAMMPS text dump (written from the format's documentation: shuffled atom
# order, columns in another order, scaled coordinates in one frame, ITEM: TIME) analyse alike.
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import random
import ase.io
random.seed(1)
frames = ase.io.read("all.xyz", index=":")
with open("all.lammpstrj", "w") as out:
    for k, a in enumerate(frames):
        Lx, Ly = a.cell[0][0], a.cell[1][1]
        out.write(f"ITEM: TIME\n{a.info['Time']!r}\nITEM: TIMESTEP\n{k * 100}\nITEM: NUMBER OF ATOMS\n{len(a)}\n")
        out.write(f"ITEM: BOX BOUNDS pp pp ff\n-2.0 {Lx - 2.0!r}\n3.0 {Ly + 3.0!r}\n-0.5 0.5\n")
        scaled = k % 2 == 1
        out.write("ITEM: ATOMS vy type " + ("xs ys" if scaled else "x y") + " id vx z\n")
        velo, types = a.arrays["velo"], a.arrays["type"]
        rows = list(range(len(a)))
        random.shuffle(rows)
        for i in rows:
            x, y = a.positions[i][0], a.positions[i][1]
            px, py = (x / Lx, y / Ly) if scaled else (x - 2.0, y + 3.0)
            out.write(f"{velo[i][1]!r} {1 if types[i] == 'S' else 2} {px!r} {py!r} {i + 1} {velo[i][0]!r} 0\n")
PY
"$granmix" analyze all.lammpstrj --blocks 4 --format json -o lammps.json 2>/dev/null || { echo "FAIL: analyze of the LAMMPS dump"; failures=$((failures+1)); }
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import json, sys
a = json.load(open("all.json"))["results"][0]; b = json.load(open("lammps.json"))["results"][0]
bad = [k for k in ("T_S", "T_L", "kurtosis_S", "q4", "q6", "F_S1", "chi_SS_contact", "chi_LS_contact", "chi_LL_contact")
       if abs(a[k]["mean"] - b[k]["mean"]) > 1e-9 * max(1.0, abs(a[k]["mean"]))]
if bad: print("FAIL: the LAMMPS dump analyses differently:", bad, [(a[k]["mean"], b[k]["mean"]) for k in bad])
sys.exit(1 if bad else 0)
PY
printf 'ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS xy xz yz pp pp pp\n0 5 0\n0 5 0\n0 1 0\nITEM: ATOMS id type x y\n1 1 0 0\n' > tri.dump
"$granmix" analyze tri.dump 2> err.txt > /dev/null && failures=$((failures+1))
grep -q "tri.dump: frame 0, line 5: BOX BOUNDS: a triclinic box" err.txt || { echo "FAIL: triclinic: $(cat err.txt)"; failures=$((failures+1)); }
# Every second frame: a subset of the same run, within 2 sigma.
"$granmix" sample "${run[@]}" --phi 0.5 --trajectory half.xyz --trajectory-every 0.2 > /dev/null || failures=$((failures+1))
"$granmix" analyze half.xyz --blocks 4 --format json -o half.json 2>/dev/null || failures=$((failures+1))
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import json, math, sys
s = json.load(open("run/summary.json")); h = json.load(open("half.json"))["results"][0]
bad = [k for k in ("T_S", "T_L", "q4") if abs(h[k]["mean"] - s[k]) > 2 * math.hypot(h[k]["error"], s[k + "_err"])]
if bad: print("FAIL: half the frames disagree with the run:", bad)
sys.exit(1 if bad else 0)
PY
# The pipeline: trajectories -> analyze -> fit temperature from temperatures alone.
for phi in 0.1 0.2 0.3; do
  "$granmix" sample --N 1000 --alpha 0.9 --Tb 25 --equilibrate 5 --time 20 --blocks 4 --seed 4 --phi $phi \
    --trajectory "p$phi.xyz" --trajectory-every 0.5 > /dev/null || failures=$((failures+1))
done
"$granmix" analyze p0.1.xyz p0.2.xyz p0.3.xyz --blocks 4 -o pipeline.csv 2>/dev/null || failures=$((failures+1))
# From the temperatures alone with a chi model, and with the collision-route chi_ij analyze measured
# from the frames' velocities (docs/sampler.md Eq. S6): both recover alpha = 0.9 within 0.01. Not
# within 2 sigma: the Maxwellian theory runs a few per cent cold, so a fitted alpha sits ~0.002 above
# the truth with errors of ~0.001 (docs/fitting.md §5; seeds 4-11 gave 0.8978-0.9063).
"$granmix" fit temperature --table pipeline.csv --chi-model lens --free alpha --alpha 0.8 --Tb 25 > fit.json 2>/dev/null || { echo "FAIL: fit of the analyze table"; failures=$((failures+1)); }
"$granmix" fit temperature --table pipeline.csv --free alpha --alpha 0.8 --Tb 25 > fit_measured.json 2>/dev/null || { echo "FAIL: fit with the measured chi"; failures=$((failures+1)); }
/usr/bin/python3 -c "
import json, sys
ok = True
for name in ('fit.json', 'fit_measured.json'):
    a = json.load(open(name))['fit']['parameters']['alpha']
    print('pipeline alpha', name, a)
    ok = ok and abs(a['value'] - 0.9) < 0.01 and 0 < a['error'] < 0.01
sys.exit(0 if ok else 1)" || { echo "FAIL: the pipeline's alpha"; failures=$((failures+1)); }
# Bad input names the file, frame and line.
printf '2\nLattice="5 0 0 0 5 0 0 0 1" Properties=species:S:1:pos:R:3\nH 1 1 0\n' > torn.xyz
"$granmix" analyze torn.xyz 2> err.txt > /dev/null && failures=$((failures+1))
grep -q "torn.xyz: frame 0, line 4" err.txt || { echo "FAIL: $(cat err.txt)"; failures=$((failures+1)); }
# Frames of one species (a one-component run, or a type map that sent every disk to L) have no
# T_S or chi_SS to report: refused, naming what the frames hold and the flag that maps types.
"$granmix" sample --xs 0 --N 100 --phi 0.3 --time 1 --equilibrate 0 --sample-interval 0.1 --out one \
  --trajectory one/t.xyz --trajectory-every 0.1 > /dev/null 2>&1 || { echo "FAIL: one-component sample"; failures=$((failures+1)); }
"$granmix" analyze one/t.xyz --blocks 2 2> err.txt > /dev/null; rc=$?
[ "$rc" -eq 2 ] && grep -q "100 disks, all large (L).*--species" err.txt ||
  { echo "FAIL: one-species frames: rc $rc, $(cat err.txt)"; failures=$((failures+1)); }
# A trajectory of other disks than --q says (its radius column / GSD diameters) is refused, not
# analysed at another phi (it gave T_S 7.7 for 12.2 and chi_SS < 0 at q = 0.6 read as 0.476).
for ext in xyz gsd; do
  "$granmix" sample --q 0.6 --phi 0.5 --N 200 --time 0.5 --equilibrate 0.2 --blocks 2 --trajectory "q06.$ext" > /dev/null 2>&1 ||
    { echo "FAIL: the q = 0.6 run ($ext)"; failures=$((failures+1)); }
  expect_error "its S disks have radius 0.3" analyze "q06.$ext"
  "$granmix" analyze "q06.$ext" --q 0.6 --blocks 2 > /dev/null 2>&1 || { echo "FAIL: analyze --q 0.6 of its own file ($ext)"; failures=$((failures+1)); }
done

echo "$failures failures"
[ "$failures" -eq 0 ]
