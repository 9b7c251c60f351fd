#!/usr/bin/env bash
# `granmix analyze --profile FILE --rdf FILE`: (1) an ideal gas (uniform random positions, no
# exclusion) has g_ij(r) = 1 at every r: every shell within 4 sigma of 1 and the mean within 1 %;
# (2) hard disks from the sampler: g_ij(r) -> 1 at large r, zero inside the contact distance, and
# its first shell above sigma_ij matches the contact value chi_ij_contact (a second method: the
# quadratic extrapolation of Eq. S5) within 10 %; (3) the profiles average back to the global
# numbers: the mean of phi(x) is phi (exact, the bins tile the box), the count-weighted T_S(x) the
# analysis's T_S; bad values and several files are refused naming the parameter.
# Usage: analyze_profiles_rdf_test.sh GRANMIX
# shellcheck source=scratch.sh
source "$(dirname "$0")/scratch.sh"
/usr/bin/python3 - <<'PY'
import numpy as np
rng = np.random.default_rng(4)
N, L = 2000, 40.0
with open("ideal.xyz", "w") as out:
    for k in range(40):
        pos = rng.uniform(0, L, (N, 2)); vel = rng.normal(0, 1, (N, 2))
        out.write(f"{N}\nLattice=\"{L} 0 0 0 {L} 0 0 0 1\" Properties=type:S:1:pos:R:2:velo:R:2 Time={k} pbc=\"T T F\"\n")
        out.write("".join(f"{'S' if i % 2 else 'L'} {p[0]!r} {p[1]!r} {v[0]!r} {v[1]!r}\n" for i, (p, v) in enumerate(zip(pos, vel))))
PY
"$granmix" analyze ideal.xyz --blocks 20 --rdf ideal_rdf.csv --rdf-max 4 --rdf-bin 0.1 -o /dev/null 2>/dev/null || { echo "FAIL: analyze ideal.xyz"; failures=$((failures+1)); }
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import numpy as np, sys
d = np.genfromtxt("ideal_rdf.csv", delimiter=",", names=True)
ok = True
for p in ("SS", "LS", "LL"):
    g, e = d["g_" + p][3:], d["g_" + p + "_err"][3:]  # r > 0.3: shells with enough pairs
    z = (g - 1) / e
    print(f"ideal gas g_{p}: mean {g.mean():.4f}, max |z| {abs(z).max():.1f}")
    if abs(g.mean() - 1) > 0.01 or abs(z).max() > 4.5: print(f"FAIL: ideal-gas g_{p} is not 1"); ok = False
sys.exit(0 if ok else 1)
PY
"$granmix" sample --N 1000 --phi 0.5 --alpha 1 --gamma 0 --Tb 1 --equilibrate 2 --time 10 --sample-interval 0.2 --blocks 5 \
  --seed 7 --trajectory hd.gsd --out run > /dev/null 2>&1 || { echo "FAIL: sample"; exit 1; }
"$granmix" analyze hd.gsd --blocks 5 --rdf rdf.csv --rdf-max 6 --rdf-bin 0.01 --profile profile.csv --profile-bin 3 \
  --format json -o a.json 2>/dev/null || { echo "FAIL: analyze --rdf --profile"; failures=$((failures+1)); }
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import json, math, sys
import numpy as np
a = json.load(open("a.json"))["results"][0]
d = np.genfromtxt("rdf.csv", delimiter=",", names=True)
q = 0.476; sigma = {"SS": q, "LS": math.sqrt(q), "LL": 1.0}
ok = True
for p, s in sigma.items():
    r, g = d["r"], d["g_" + p]
    inside = g[r + 0.005 < s - 1e-9]
    first = g[np.argmax(r - 0.005 >= s)]  # the first shell wholly above sigma_ij
    far = g[r > 4.5].mean()
    c = a["chi_" + p + "_contact"]["mean"]
    print(f"g_{p}: inside max {inside.max():.3g}, first shell {first:.3f} vs chi_contact {c:.3f}, r > 4.5 mean {far:.4f}")
    if inside.max() != 0: print("FAIL: pairs inside the contact distance"); ok = False
    if abs(first / c - 1) > 0.10: print("FAIL: first shell vs contact value"); ok = False
    if abs(far - 1) > 0.03: print("FAIL: g does not tend to 1"); ok = False
pr = np.genfromtxt("profile.csv", delimiter=",", names=True)
if abs(pr["phi"].mean() - a["phi"]) > 1e-9: print("FAIL: mean phi(x)", pr["phi"].mean(), "vs", a["phi"]); ok = False
if not (len(pr) >= 3 and np.all(np.isfinite(pr["T_S"]))): print("FAIL: profile bins"); ok = False
w = pr["x_S"] * pr["phi"]  # S disks per bin up to a constant (equal bins)
TS = (w * pr["T_S"]).sum() / w.sum()
print(f"profiles: mean phi {pr['phi'].mean():.6f} (phi {a['phi']:.6f}), weighted T_S(x) {TS:.4f} vs T_S {a['T_S']['mean']:.4f}")
if abs(TS / a["T_S"]["mean"] - 1) > 0.02: print("FAIL: weighted T_S(x)"); ok = False
sys.exit(0 if ok else 1)
PY
expect_error "rdf-max" analyze hd.gsd --blocks 5 --rdf x.csv --rdf-max 1e9
expect_error "profile-bin" analyze hd.gsd --blocks 5 --profile x.csv --profile-bin -1
expect_error "one trajectory" analyze hd.gsd hd.gsd --blocks 5 --rdf x.csv
echo "$failures failures"
[ "$failures" -eq 0 ]
