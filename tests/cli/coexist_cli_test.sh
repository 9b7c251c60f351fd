#!/usr/bin/env bash
# `granmix coexist` at a small size: at alpha = 1 both coexisting phases are at T_b
# (equilibrium); a global phi well below coexistence melts the slab ("all fluid"),
# one at the slab's own density leaves no liquid ("all crystal"). Usage: coexist_cli_test.sh GRANMIX
set -u
granmix=$1
py=/usr/bin/python3
failures=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
run=(coexist --N 1200 --alpha 1 --Tb 25 --equilibrate 20 --sample-interval 0.5 --replicas 2)
"$granmix" "${run[@]}" --phi 0.84 --time 20 -o eq.json || { echo "FAIL: coexist at phi = 0.84"; failures=$((failures+1)); }
"$granmix" "${run[@]}" --phi 0.70 --time 10 -o melt.json || { echo "FAIL: coexist at phi = 0.70"; failures=$((failures+1)); }
"$granmix" "${run[@]}" --phi 0.856 --time 10 -o full.json || { echo "FAIL: coexist at phi = 0.856"; failures=$((failures+1)); }
$py - <<'PY' || failures=$((failures+1))
import json, sys
bad = 0
eq = json.load(open("eq.json"))
if eq["outcome"] != "coexistence": print("FAIL: no coexistence at 0.84:", eq["outcome"]); bad += 1
else:
    for phase in ("T_liquid", "T_crystal"):
        m, e = eq[phase]["mean"], eq[phase]["error"]
        # Equilibrium: T = T_b exactly; 4 sigma + 2% (few liquid bins at this size).
        if abs(m - 25) > 4 * e + 0.5: print("FAIL:", phase, m, "+-", e); bad += 1
    if not eq["phi_liq"]["mean"] < eq["phi_sol"]["mean"]: print("FAIL: phi_liq >= phi_sol"); bad += 1
    if abs(eq["phi_sol_tanh"]["mean"] - eq["phi_sol"]["mean"]) > 0.01: print("FAIL: tanh and q4 routes disagree"); bad += 1
if json.load(open("melt.json"))["outcome"] != "all fluid": print("FAIL: phi = 0.70 did not melt"); bad += 1
if json.load(open("full.json"))["outcome"] != "all crystal": print("FAIL: phi = 0.856 not all crystal"); bad += 1
print("python checks:", bad, "failures")
sys.exit(1 if bad else 0)
PY
"$granmix" coexist --replicas 0 --phi 0.84 > /dev/null 2>&1 && { echo "FAIL: --replicas 0 accepted"; failures=$((failures+1)); }
echo "$failures failures"
[ "$failures" -eq 0 ]
