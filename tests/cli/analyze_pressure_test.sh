#!/usr/bin/env bash
# Z from a pressure in the trajectory file (docs/sampler.md §9): the frames of a granmix run
# rewritten by the formats' own tools with a pressure per frame, P_k = Z0 (N/A) T_k + noise that
# averages out, Z0 = the run's collisional-virial Z (Eq. S3): (1) python3-gsd with HOOMD's logged
# log/md/compute/ThermodynamicQuantities/pressure (the total pressure); (2) ASE's extended XYZ with
# a SinglePointCalculator stress (ASE's sign convention, configurational part only: analyze adds
# N T / A). Both must give Z0 within their block errors (and the two the same Z), the table a Z
# column; a file without pressures gives none and says so in the JSON.
# Usage: analyze_pressure_test.sh GRANMIX
# shellcheck source=scratch.sh
source "$(dirname "$0")/scratch.sh"
"$granmix" sample --N 600 --phi 0.5 --alpha 0.9 --Tb 2 --equilibrate 1 --time 4 --sample-interval 0.1 --blocks 4 --seed 8 \
  --trajectory t.gsd --out run > /dev/null 2>&1 || { echo "FAIL: sample"; exit 1; }
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import json
import numpy as np
import gsd.hoomd, ase, ase.io
from ase.calculators.singlepoint import SinglePointCalculator
Z0 = json.load(open("run/summary.json"))["Z"]
rng = np.random.default_rng(2)
m = {0: 0.476 ** 2, 1: 1.0}
Frame = getattr(gsd.hoomd, "Frame", None) or gsd.hoomd.Snapshot
with gsd.hoomd.open("t.gsd", "rb") as g, gsd.hoomd.open("p.gsd", "wb") as out:
    atoms = []
    for f in g:
        L = f.configuration.box
        A, N = L[0] * L[1], f.particles.N
        mass = np.array([m[t] for t in f.particles.typeid])
        T = 0.5 * (mass * (f.particles.velocity[:, :2] ** 2).sum(axis=1)).sum() / N
        P = Z0 * N * T / A * (1 + 0.01 * rng.standard_normal())
        h = Frame(); h.configuration.box = L; h.configuration.step = f.configuration.step; h.configuration.dimensions = 2
        h.particles.N = N; h.particles.types = f.particles.types; h.particles.typeid = f.particles.typeid
        h.particles.position = f.particles.position; h.particles.velocity = f.particles.velocity
        h.log["md/compute/ThermodynamicQuantities/pressure"] = np.array([P])
        out.append(h)
        a = ase.Atoms(symbols=["H" if t == 0 else "He" for t in f.particles.typeid],
                      positions=f.particles.position + np.array([L[0] / 2, L[1] / 2, 0]), cell=[L[0], L[1], 1], pbc=[True, True, False])
        a.set_masses(mass)  # before the velocities: ASE stores momenta
        a.set_velocities(f.particles.velocity)
        virial = P - N * T / A  # ASE's stress: configurational, tension positive
        a.calc = SinglePointCalculator(a, stress=np.array([-virial, -virial, 0, 0, 0, 0]))
        atoms.append(a)
ase.io.write("p.xyz", atoms, format="extxyz")
PY
"$granmix" analyze p.gsd --blocks 4 --format json -o gsd.json 2>/dev/null || { echo "FAIL: analyze p.gsd"; failures=$((failures+1)); }
"$granmix" analyze p.xyz --blocks 4 --format json -o xyz.json 2>/dev/null || { echo "FAIL: analyze p.xyz"; failures=$((failures+1)); }
"$granmix" analyze p.gsd --blocks 4 -o gsd.csv 2>/dev/null || failures=$((failures+1))
"$granmix" analyze t.gsd --blocks 4 --format json -o none.json 2>/dev/null || failures=$((failures+1))
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import json, sys
Z0 = json.load(open("run/summary.json"))["Z"]
ok = True
values = {}
for name in ("gsd", "xyz"):
    z = json.load(open(f"{name}.json"))["results"][0]["Z"]
    values[name] = z["mean"]
    print(f"{name}: Z = {z['mean']:.4f} +- {z['error']:.4f} (the run's {Z0:.4f})")
    if not (0 < z["error"] < 0.02 * Z0 and abs(z["mean"] - Z0) < 4 * z["error"]): print(f"FAIL: {name} Z"); ok = False
if abs(values["gsd"] - values["xyz"]) > 1e-4 * Z0: print("FAIL: GSD and XYZ pressures give different Z"); ok = False
header = open("gsd.csv").read().splitlines()[1].split(",")
if "Z" not in header or header.index("Z") != header.index("chi_LL_contact_err") + 1: print("FAIL: Z column"); ok = False
r = json.load(open("none.json"))["results"][0]
if "Z" in r or "not measured" not in r.get("Z_note", ""): print("FAIL: a file without pressures"); ok = False
sys.exit(0 if ok else 1)
PY
printf '2\nLattice="5 0 0 0 5 0 0 0 1" Properties=species:S:1:pos:R:3 stress="1 2 3"\nH 1 1 0\nH 3 3 0\n' > badstress.xyz
expect_error "stress" analyze badstress.xyz --blocks 2
echo "$failures failures"
[ "$failures" -eq 0 ]
