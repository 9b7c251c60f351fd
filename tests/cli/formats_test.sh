#!/usr/bin/env bash
# One granmix trajectory in four formats, written by the formats' own tools from the same arrays:
# LAMMPS text dump (%.17g), extended XYZ by python3-ase, GSD by python3-gsd (float32, types A/B),
# H5MD by h5py (doubles, integer species) — `granmix analyze` gives the same results for each as
# for granmix's own extended XYZ (to round-off; GSD to float32 precision). Then 1000 mutated H5MD
# and 1000 mutated GSD files: each is read or refused with exit 2, never a crash.
# Usage: formats_test.sh GRANMIX
# shellcheck source=scratch.sh
source "$(dirname "$0")/scratch.sh"
"$granmix" sample --N 300 --phi 0.5 --alpha 0.9 --Tb 2 --equilibrate 1 --time 3 --sample-interval 0.1 --blocks 3 \
  --seed 4 --trajectory t.xyz --trajectory-every 0.2 > /dev/null || { echo "FAIL: sample"; exit 1; }
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import numpy as np, h5py, ase.io
import gsd.hoomd
Frame = getattr(gsd.hoomd, "Frame", None) or gsd.hoomd.Snapshot
frames = ase.io.read("t.xyz", index=":")
L = [np.diag(a.get_cell())[:2] for a in frames]
pos = [a.get_positions()[:, :2] for a in frames]
vel = [a.arrays["velo"][:, :2] for a in frames]
typ = [np.array([1 if s == "S" else 2 for s in a.arrays["type"]]) for a in frames]
times = [a.info["Time"] for a in frames]
# LAMMPS dump, atoms shuffled (LAMMPS writes them in any order), columns in another order.
rng = np.random.default_rng(1)
with open("t.dump", "w") as f:
    for k in range(len(frames)):
        order = rng.permutation(len(pos[k]))
        f.write(f"ITEM: TIMESTEP\n{k}\nITEM: TIME\n{times[k]!r}\nITEM: NUMBER OF ATOMS\n{len(order)}\n")
        f.write(f"ITEM: BOX BOUNDS pp pp pp\n0 {L[k][0]!r}\n0 {L[k][1]!r}\n-0.5 0.5\nITEM: ATOMS vx x id type y vy\n")
        for i in order:
            f.write(f"{vel[k][i,0]!r} {pos[k][i,0]!r} {i+1} {typ[k][i]} {pos[k][i,1]!r} {vel[k][i,1]!r}\n")
# Extended XYZ by ASE (its own writer), velocities as momenta.
ase.io.write("ase.xyz", frames, format="extxyz")
# GSD by gsd.hoomd.
with gsd.hoomd.open("t.gsd", "wb") as f:
    for k in range(len(frames)):
        fr = Frame()
        fr.configuration.step = k
        fr.configuration.box = [L[k][0], L[k][1], 0, 0, 0, 0]
        fr.particles.N = len(pos[k])
        fr.particles.types = ["A", "B"]
        fr.particles.typeid = typ[k] - 1
        fr.particles.position = np.column_stack([pos[k] - L[k] / 2, np.zeros(len(pos[k]))])
        fr.particles.velocity = np.column_stack([vel[k], np.zeros(len(pos[k]))])
        fr.log["time"] = np.array([times[k]])
        f.append(fr)
# H5MD by h5py (specification 1.1): box fixed, position/velocity time-dependent, species fixed.
with h5py.File("t.h5md", "w") as f:
    h = f.create_group("h5md"); h.attrs["version"] = np.array([1, 1], dtype=np.int32)
    f["h5md"].create_group("author").attrs["name"] = "granmix test"
    c = f["h5md"].create_group("creator"); c.attrs["name"] = "h5py"; c.attrs["version"] = h5py.__version__
    p = f.create_group("particles/all")
    b = p.create_group("box"); b.attrs["dimension"] = np.int32(2)
    b.attrs["boundary"] = np.array([b"periodic", b"periodic"])
    b.create_dataset("edges", data=L[0])
    for name, data in (("position", pos), ("velocity", vel)):
        g = p.create_group(name)
        g.create_dataset("value", data=np.array(data))
        g.create_dataset("step", data=np.arange(len(frames)))
        g.create_dataset("time", data=np.array(times))
    p.create_dataset("species", data=typ[0].astype(np.int32))
PY
"$granmix" analyze t.xyz --blocks 3 --format json > ref.json || { echo "FAIL: analyze t.xyz"; failures=$((failures+1)); }
for file in t.dump ase.xyz t.gsd t.h5md; do
  extra=()
  [ "$file" = t.gsd ] && extra=(--species A=S,B=L)
  "$granmix" analyze "$file" "${extra[@]}" --blocks 3 --format json > "$file.json" 2> "$file.err" ||
    { echo "FAIL: analyze $file: $(cat "$file.err")"; failures=$((failures+1)); }
done
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import json, sys
ref = json.load(open("ref.json"))["results"][0]
ok = True
for name, tol in (("t.dump", 1e-12), ("ase.xyz", 1e-6), ("t.gsd", 2e-4), ("t.h5md", 1e-12)):
    r = json.load(open(name + ".json"))["results"][0]
    n = 0
    for k, v in ref.items():
        if isinstance(v, dict) and "mean" in v:
            n += 1
            t = tol * (10 if "chi" in k else 1)  # contact values: histogram bins amplify the rounding
            if abs(r[k]["mean"] - v["mean"]) > t * max(abs(v["mean"]), 1e-2):
                print(f"FAIL: {name}: {k} = {r[k]['mean']} vs {v['mean']}"); ok = False
    if r["N_S"] != ref["N_S"] or r["N"] != ref["N"]: print(f"FAIL: {name}: counts"); ok = False
    print(f"{name}: {n} quantities agree with granmix's own XYZ within {tol:g}" if ok else "")
sys.exit(0 if ok else 1)
PY
# Mutation fuzz through the CLI (the readers run in the process under test, HDF5 included).
/usr/bin/python3 - "$granmix" <<'PY' || failures=$((failures+1))
import random, subprocess, sys, os
granmix = sys.argv[1]
ok = True
for src in ("t.h5md", "t.gsd"):
    data = open(src, "rb").read()
    rng = random.Random(7)
    crashes = refused = 0
    for k in range(int(os.environ.get("GRANMIX_FUZZ_CASES", "1000"))):
        b = bytearray(data)
        if k % 3 == 0:
            for _ in range(rng.randint(1, 8)): b[rng.randrange(len(b))] ^= 1 << rng.randrange(8)
        elif k % 3 == 1:
            b = b[:rng.randrange(len(b))]
        else:
            i = rng.randrange(len(b)); b[i:i + 8] = rng.randbytes(8)
        name = "m" + os.path.splitext(src)[1]
        open(name, "wb").write(bytes(b))
        extra = ["--species", "A=S,B=L"] if src.endswith(".gsd") else []
        rc = subprocess.run([granmix, "analyze", name, "--blocks", "2", *extra], capture_output=True).returncode
        if rc not in (0, 2, 3): crashes += 1; print(f"FAIL: {src} mutation {k}: exit {rc}")
        refused += rc != 0
    print(f"{src}: {refused} of the mutated files refused, {crashes} crashes")
    ok = ok and crashes == 0
sys.exit(0 if ok else 1)
PY
[ "$failures" -eq 0 ] && echo "formats: all checks passed"
exit "$failures"
