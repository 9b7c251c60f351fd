#!/usr/bin/env bash
# The seed's direct-coexistence results at a small size (N = 2000, L_x = 4 L_y, 4 replicas):
#  - at alpha = 0.94, T_b = 34.175 the crystal is hotter than the fluid, in T and in each T_i,
#    by more than three standard errors;
#  - at alpha = 1 the coexistence densities do not depend on T_b (hard disks; runs of equal
#    length in collision times);
#  - lever rule: for three global phi inside the coexistence region phi_liq and phi_sol agree
#    within errors and the crystal fraction grows linearly with phi.
# Usage: coexist_physics_test.sh GRANMIX
set -u
granmix=$1
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
run=(coexist --N 2000 --aspect 4 --equilibrate 30 --time 30 --sample-interval 0.5 --replicas 4)
"$granmix" "${run[@]}" --phi 0.83 --alpha 0.94 --Tb 34.175 -o hot.json || exit 1
# Theory alone (lens at phi_liq, s1-cell at phi_sol) at the densities this run measured.
coex=$($py -c "import json; h = json.load(open('hot.json')); print(f\"{h['phi_liq']['mean']},{h['phi_sol']['mean']}\")")
"$granmix" predict --coexistence "$coex" --alpha 0.94 --Tb 34.175 -o theory.json || exit 1
# T_b only sets the time scale of hard disks: compare runs of equal length in collision
# times (t ~ 1/sqrt(T_b)): 30 time units at T_b = 25 and 18.75 at T_b = 64.
tb=(coexist --N 2000 --aspect 4 --sample-interval 0.25 --replicas 4 --phi 0.82 --alpha 1)
"$granmix" "${tb[@]}" --Tb 25 --equilibrate 30 --time 30 -o tb25.json || exit 1
"$granmix" "${tb[@]}" --Tb 64 --equilibrate 18.75 --time 18.75 -o tb64.json || exit 1
for phi in 0.81 0.82 0.83; do "$granmix" "${run[@]}" --phi $phi --alpha 1 --Tb 25 -o lever-$phi.json || exit 1; done
$py - <<'PY'
import json, math, sys
bad = 0
def ok(cond, message):
    global bad
    print(("ok: " if cond else "FAIL: ") + message)
    bad += 0 if cond else 1
hot = json.load(open("hot.json"))
ok(hot["outcome"] == "coexistence", "coexistence at alpha = 0.94")
for key in ("T_crystal_minus_liquid", "T_S_crystal_minus_liquid", "T_L_crystal_minus_liquid"):
    d = hot[key]
    ok(d["mean"] > 3 * d["error"] > 0, f"{key} = {d['mean']:.4f} +- {d['error']:.4f} (crystal hotter by > 3 sigma)")
# The theory's difference within a factor 2 of the measured one (of a value within two
# standard errors of it: a bulk theory for a slab of a few lattice rows, docs/coexistence.md §4).
th = json.load(open("theory.json"))
m, e = hot["T_crystal_minus_liquid"]["mean"], hot["T_crystal_minus_liquid"]["error"]
ok(th["hotter"] == "crystal", f"theory: the crystal is hotter (T_crystal - T_liquid = {th['difference']:.4f})")
ok((m - 2 * e) / 2 <= th["difference"] <= 2 * (m + 2 * e),
   f"theory {th['difference']:.4f} within a factor 2 of the measured {m:.4f} +- {e:.4f}")
a, b = json.load(open("tb25.json")), json.load(open("tb64.json"))
for key in ("phi_liq", "phi_sol"):
    x, y = a[key], b[key]
    ok(abs(x["mean"] - y["mean"]) < 3 * math.hypot(x["error"], y["error"]) + 0.003,
       f"alpha = 1: {key} at T_b = 25 ({x['mean']:.4f} +- {x['error']:.4f}) and 64 ({y['mean']:.4f} +- {y['error']:.4f})")
lever = [json.load(open(f"lever-{p}.json")) for p in ("0.81", "0.82", "0.83")]
ok(all(l["outcome"] == "coexistence" for l in lever), "three global phi inside the coexistence region")
for key in ("phi_liq", "phi_sol"):
    v = [l[key] for l in lever]
    spread = max(x["mean"] for x in v) - min(x["mean"] for x in v)
    err = max(x["error"] for x in v)
    ok(spread < 3 * math.sqrt(2) * err + 0.003, f"lever rule: {key} independent of the global phi (spread {spread:.4f})")
f = [l["crystal_fraction"]["mean"] for l in lever]
ok(f[0] < f[1] < f[2], f"crystal fraction grows with phi: {f}")
# Linear: the middle point on the line through the ends, within 0.05 (bins of 2.2 sigma_L).
ok(abs(f[1] - 0.5 * (f[0] + f[2])) < 0.05, "crystal fraction linear in phi")
print(bad, "failed")
sys.exit(1 if bad else 0)
PY
