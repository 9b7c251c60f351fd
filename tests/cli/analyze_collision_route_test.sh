#!/usr/bin/env bash
# The collision-route chi_ij from a trajectory's frames (docs/sampler.md Eq. S6: pairs that free
# flight from a frame brings to contact within k tau, extrapolated to tau = 0) against the
# sampler's own collision route (Eq. S4: the engine's collision counts), an independent truth:
# within 3 combined sigma for every pair, in equilibrium (alpha = 1) and at alpha = 0.85, where
# the contact route g_ij(sigma+) is ~15 % higher; the frame estimate must be the closer of the
# two there. Frames without velocities: no chi_ij columns, a note, chi_ij_contact still written.
# Usage: analyze_collision_route_test.sh GRANMIX
# shellcheck source=scratch.sh
source "$(dirname "$0")/scratch.sh"
for alpha in 1 0.85; do
  "$granmix" sample --N 1000 --alpha "$alpha" --Tb 2 --phi 0.5 --equilibrate 2 --time 15 --sample-interval 0.1 \
    --blocks 10 --seed 5 --trajectory "t$alpha.gsd" --out "r$alpha" > /dev/null 2>&1 || { echo "FAIL: sample alpha = $alpha"; exit 1; }
  "$granmix" analyze "t$alpha.gsd" --blocks 10 --format json -o "a$alpha.json" 2>/dev/null || { echo "FAIL: analyze"; failures=$((failures+1)); continue; }
  /usr/bin/python3 - "$alpha" <<'PY' || failures=$((failures+1))
import json, sys
alpha = sys.argv[1]
s = json.load(open(f"r{alpha}/summary.json")); a = json.load(open(f"a{alpha}.json"))["results"][0]
ok = True
for k in ("chi_SS", "chi_LS", "chi_LL"):
    m, e = a[k]["mean"], a[k]["error"]
    z = (m - s[k]) / (e * e + s[k + "_err"] ** 2) ** 0.5
    print(f"alpha = {alpha} {k}: frames {m:.4f} +- {e:.4f}, engine {s[k]:.4f} +- {s[k + '_err']:.4f} (z = {z:+.1f}), "
          f"contact route {a[k + '_contact']['mean']:.4f}")
    if not abs(z) < 3: print("FAIL: frames and engine disagree"); ok = False
    if not 0 < e < 0.05 * m: print("FAIL: implausible error bar"); ok = False
    if alpha != "1" and not abs(m - s[k]) < abs(a[k + "_contact"]["mean"] - s[k]):
        print("FAIL: the frame estimate is not the collision route (closer to the contact route)"); ok = False
sys.exit(0 if ok else 1)
PY
done
# Positions only: an extended-XYZ copy without velocities.
/usr/bin/python3 - <<'PY'
import gsd.hoomd
with gsd.hoomd.open("t1.gsd", "rb") as g, open("novel.xyz", "w") as out:
    for f in g:
        L = f.configuration.box
        out.write(f"{f.particles.N}\nLattice=\"{L[0]} 0 0 0 {L[1]} 0 0 0 1\" Properties=type:S:1:pos:R:2 pbc=\"T T F\"\n")
        for t, p in zip(f.particles.typeid, f.particles.position):
            out.write(f"{f.particles.types[t]} {p[0] + L[0] / 2} {p[1] + L[1] / 2}\n")
PY
"$granmix" analyze novel.xyz --blocks 4 -o novel.csv 2> novel.err || { echo "FAIL: analyze of a positions-only file"; failures=$((failures+1)); }
grep -q "no collision-route chi_ij" novel.err || { echo "FAIL: no note about the missing collision route"; failures=$((failures+1)); }
header=$(sed -n 2p novel.csv)
case ",$header," in *",chi_SS,"*) echo "FAIL: chi_SS column without velocities"; failures=$((failures+1)) ;; esac
case ",$header," in *",chi_SS_contact,"*) ;; *) echo "FAIL: chi_SS_contact missing"; failures=$((failures+1)) ;; esac
echo "$failures failures"
[ "$failures" -eq 0 ]
