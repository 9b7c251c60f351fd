#!/usr/bin/env bash
# GSD (HOOMD's format) both ways against python3-gsd, the format's own tools (docs/sampler.md §8):
# granmix's GSD trajectory read by gsd.hoomd holds the same frames as the same run's extended-XYZ
# trajectory (float32 positions, shifted to a box centred on the origin); a file written by
# gsd.hoomd (types A/B, chunks left to frame 0 in later frames) analysed by `granmix analyze`
# gives the XYZ trajectory's analysis; a resumed run writes the frames of an uninterrupted one;
# truncated files, tilted boxes, 3D and unmapped types are refused with a message, not a crash.
# Usage: gsd_test.sh GRANMIX
# shellcheck source=scratch.sh
source "$(dirname "$0")/scratch.sh"
run=(--N 400 --phi 0.6 --alpha 0.9 --Tb 2 --equilibrate 1 --time 4 --sample-interval 0.1 --blocks 4 --seed 9)
"$granmix" sample "${run[@]}" --trajectory t.xyz --trajectory-every 0.2 > xyz.json || { echo "FAIL: sample xyz"; exit 1; }
"$granmix" sample "${run[@]}" --trajectory t.gsd --trajectory-every 0.2 > gsd.json || { echo "FAIL: sample gsd"; exit 1; }
cat > check.py <<'PY'
import json, sys
import numpy as np
import gsd.hoomd
ok = True
def fail(msg):
    global ok
    print("FAIL:", msg); ok = False
def xyz_frames(path):  # minimal reader of granmix's own extended XYZ (the reader under test is granmix's)
    out, lines, k = [], open(path).read().splitlines(), 0
    while k < len(lines):
        n = int(lines[k]); info = lines[k + 1]
        lat = [float(x) for x in info.split('Lattice="')[1].split('"')[0].split()]
        t = float(info.split("Time=")[1].split()[0])
        rows = [l.split() for l in lines[k + 2:k + 2 + n]]
        # columns: species pos(3) velo(3) momenta(3) masses radius type
        pos = np.array([[float(r[1]), float(r[2])] for r in rows]); vel = np.array([[float(r[4]), float(r[5])] for r in rows])
        typ = [r[-1] for r in rows]
        out.append((lat[0], lat[4], t, pos, vel, typ)); k += 2 + n
    return out
X = xyz_frames("t.xyz")
with gsd.hoomd.open("t.gsd", "rb") as f:
    if len(f) != len(X): fail(f"{len(f)} GSD frames vs {len(X)} XYZ frames")
    types = list(f[0].particles.types)
    for k, (fr, (Lx, Ly, t, pos, vel, typ)) in enumerate(zip(f, X)):
        box = fr.configuration.box
        if abs(box[0] - Lx) > 1e-5 * Lx or abs(box[1] - Ly) > 1e-5 * Ly: fail(f"frame {k}: box {box[:2]} vs {Lx, Ly}")
        if fr.configuration.dimensions != 2: fail("dimensions")
        p = fr.particles.position[:, :2].astype(float) + [Lx / 2, Ly / 2]
        d = p - pos
        d -= np.round(d / [Lx, Ly]) * [Lx, Ly]
        if np.max(np.abs(d)) > 1e-5 * max(Lx, Ly): fail(f"frame {k}: positions differ by {np.max(np.abs(d))}")
        if not np.allclose(fr.particles.velocity[:, :2], vel, rtol=1e-6, atol=1e-6): fail(f"frame {k}: velocities")
        if [types[i] for i in fr.particles.typeid] != typ: fail(f"frame {k}: types")
        if abs(float(fr.log["time"][0]) - t) > 1e-12 * max(1, t): fail(f"frame {k}: log/time {fr.log['time']} vs {t}")
    m = f[0].particles.mass; tid = f[0].particles.typeid
    if not (np.allclose(m[tid == 0], 0.476 ** 2) and np.allclose(m[tid == 1], 1.0)): fail("masses")
# The other way: gsd.hoomd writes the XYZ frames with types A/B, typeid and velocity only in frame 0
# when unchanged (the schema's default rule), box centred on the origin.
with gsd.hoomd.open("py.gsd", "wb") as f:
    for k, (Lx, Ly, t, pos, vel, typ) in enumerate(X):
        fr = (getattr(gsd.hoomd, "Frame", None) or gsd.hoomd.Snapshot)()
        fr.configuration.step = 1000 * k
        fr.configuration.box = [Lx, Ly, 0, 0, 0, 0]
        fr.configuration.dimensions = 2
        fr.particles.N = len(pos)
        fr.particles.position = np.column_stack([pos - [Lx / 2, Ly / 2], np.zeros(len(pos))])
        fr.particles.velocity = np.column_stack([vel, np.zeros(len(pos))])
        if k == 0:
            fr.particles.types = ["A", "B"]
            fr.particles.typeid = [0 if s == "S" else 1 for s in typ]
        f.append(fr)
sys.exit(0 if ok else 1)
PY
/usr/bin/python3 check.py || failures=$((failures+1))
"$granmix" analyze t.xyz --blocks 4 --format json > a_xyz.json || { echo "FAIL: analyze xyz"; failures=$((failures+1)); }
"$granmix" analyze t.gsd --blocks 4 --format json > a_gsd.json || { echo "FAIL: analyze granmix gsd"; failures=$((failures+1)); }
"$granmix" analyze py.gsd --species A=S,B=L --timestep 0.0002 --blocks 4 --format json > a_py.json ||
  { echo "FAIL: analyze python gsd"; failures=$((failures+1)); }
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import json, sys
a, b, c = (json.load(open(f)) for f in ("a_xyz.json", "a_gsd.json", "a_py.json"))
ra, rb, rc = a["results"][0], b["results"][0], c["results"][0]
ok = True
compared = 0
for k, v in ra.items():
    if not (isinstance(v, dict) and "mean" in v): continue
    for name, r in (("granmix gsd", rb), ("python gsd", rc)):
        if k not in r: print(f"FAIL: {name} lacks {k}"); ok = False; continue
        compared += 1
        # float32 positions and velocities: agreement to ~1e-5 relative (chi, 2e-3). The contact route
        # counts pairs in a shell at contact: float32 rounding moves a pair across its edge now and
        # then, one count each (N = 400: ~3e-3 of chi_SS_contact), so there a tenth of the value's
        # statistical error, which such counts must stay far below, is allowed as well.
        tol = 2e-3 if "chi" in k else 1e-4
        allowed = tol * max(abs(v["mean"]), 1e-2)
        if k.endswith("_contact"): allowed = max(allowed, 0.1 * v["error"])
        if abs(r[k]["mean"] - v["mean"]) > allowed: print(f"FAIL: {name}: {k} = {r[k]['mean']} vs xyz {v['mean']}"); ok = False
if compared < 10: print(f"FAIL: only {compared} quantities compared"); ok = False
for name, r in (("granmix gsd", rb), ("python gsd", rc)):
    if r["N_S"] != ra["N_S"] or r["N_L"] != ra["N_L"]: print(f"FAIL: {name}: species counts"); ok = False
print(f"analysis of xyz, granmix gsd and python gsd agree ({compared} comparisons)" if ok else "")
sys.exit(0 if ok else 1)
PY
# Resume: a run killed after a checkpoint and resumed writes the frames of an uninterrupted run.
"$granmix" sample "${run[@]}" --trajectory cut.gsd --trajectory-every 0.2 --out cut --checkpoint-every 1 > /dev/null &
pid=$!
for _ in $(seq 200); do [ -e cut/checkpoint.bin ] && break; sleep 0.02; done
kill -9 "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
[ -e cut/summary.json ] || "$granmix" sample --resume cut > /dev/null || { echo "FAIL: resume"; failures=$((failures+1)); }
"$granmix" sample "${run[@]}" --trajectory ref.gsd --trajectory-every 0.2 --out ref --checkpoint-every 1 > /dev/null || failures=$((failures+1))
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import sys, numpy as np, gsd.hoomd
with gsd.hoomd.open("cut.gsd", "rb") as a, gsd.hoomd.open("ref.gsd", "rb") as b:
    ok = len(a) == len(b) and all(np.array_equal(x.particles.position, y.particles.position) and
                                  np.array_equal(x.log["time"], y.log["time"]) for x, y in zip(a, b))
print("resumed GSD trajectory equals the uninterrupted one" if ok else "FAIL: resumed GSD trajectory differs")
sys.exit(0 if ok else 1)
PY
# Broken and unsupported files: a message naming the file, exit 2, never a crash.
size=$(stat -c %s t.gsd)
for cut in 100 300 $((size / 2)) $((size - 7)); do
  head -c "$cut" t.gsd > torn.gsd
  "$granmix" analyze torn.gsd --blocks 2 > /dev/null 2> err.txt; rc=$?
  if [ "$rc" -ne 2 ] || ! grep -q "torn.gsd" err.txt; then
    # A cut inside the last frame's data leaves an index that points past the end: refused.
    echo "FAIL: torn GSD at $cut bytes: rc=$rc $(cat err.txt)"; failures=$((failures+1))
  fi
done
/usr/bin/python3 - <<'PY'
import gsd.hoomd, numpy as np
for name, box, dims, types in (("tilt.gsd", [10, 10, 0, 0.5, 0, 0], 2, ["S", "L"]), ("threed.gsd", [10, 10, 10, 0, 0, 0], 3, ["S", "L"]),
                               ("unmapped.gsd", [10, 10, 0, 0, 0, 0], 2, ["A", "B"])):
    with gsd.hoomd.open(name, "wb") as f:
        fr = (getattr(gsd.hoomd, "Frame", None) or gsd.hoomd.Snapshot)()
        fr.configuration.box = box; fr.configuration.dimensions = dims
        fr.particles.N = 2; fr.particles.types = types; fr.particles.typeid = [0, 1]
        fr.particles.position = [[0, 0, 0], [3, 0, 0]]
        f.append(fr)
PY
expect_error "tilted box" analyze tilt.gsd --blocks 2
expect_error "dimensions is not 2" analyze threed.gsd --blocks 2
expect_error "type 'A' is not mapped" analyze unmapped.gsd --blocks 2
[ "$failures" -eq 0 ] && echo "gsd: all checks passed"
exit "$failures"
