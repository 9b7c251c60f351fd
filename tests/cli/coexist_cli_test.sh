#!/usr/bin/env bash
# `granmix coexist` at a small size: at alpha = 1 both coexisting phases are at T_b
# (equilibrium; global phi = 0.82, mid-way between phi_liq ~ 0.80 and phi_sol ~ 0.85: at 0.84
# the thin liquid layer of N = 1200 crystallises in some replicas); a global phi well below coexistence melts the slab ("all fluid"),
# one at the slab's own density leaves no liquid ("all crystal"). Usage: coexist_cli_test.sh GRANMIX
set -u
granmix=$1
py=/usr/bin/python3
failures=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
run=(coexist --N 1200 --alpha 1 --Tb 25 --equilibrate 20 --sample-interval 0.5 --replicas 2)
"$granmix" "${run[@]}" --phi 0.82 --time 20 -o eq.json || { echo "FAIL: coexist at phi = 0.82"; failures=$((failures+1)); }
"$granmix" "${run[@]}" --phi 0.70 --time 10 -o melt.json || { echo "FAIL: coexist at phi = 0.70"; failures=$((failures+1)); }
"$granmix" "${run[@]}" --phi 0.856 --time 10 -o full.json || { echo "FAIL: coexist at phi = 0.856"; failures=$((failures+1)); }
$py - <<'PY' || failures=$((failures+1))
import json, sys
bad = 0
eq = json.load(open("eq.json"))
if eq["outcome"] != "coexistence": print("FAIL: no coexistence at 0.82:", eq["outcome"]); bad += 1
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

# --calibrate: starting from a compressed slab (crystal density 0.88 instead of ~0.85), the
# iteration must bring |a_x/a_y - 1| down and report the spacing it used.
"$granmix" "${run[@]}" --phi 0.82 --time 10 --crystal-phi 0.88 --calibrate --calibrate-iterations 3 -o cal.json \
  || { echo "FAIL: coexist --calibrate"; failures=$((failures+1)); }
$py - <<'PY' || failures=$((failures+1))
import json, sys
c = json.load(open("cal.json"))
steps = c.get("calibration", [])
print("calibration:", [(round(s["a_y"], 4), round(s["strain"], 4)) for s in steps])
ok = len(steps) >= 2 and abs(steps[-1]["strain"]) < abs(steps[0]["strain"]) and "a_y" in c["lattice"]
ok = ok and abs(steps[-1]["strain"]) < 0.02
print("ok" if ok else "FAIL: calibration did not reduce the strain")
sys.exit(0 if ok else 1)
PY

# coexist-scan: the alpha = 1 reference is added; a rerun skips finished points and writes
# the same table; 2 MPI ranks give the same table as one process.
cs=(coexist-scan --N 1200 --aspect 4 --phi 0.82 --equilibrate 10 --time 5 --sample-interval 0.5 --replicas 1 --alphas 0.94 --Tbs 25)
"$granmix" "${cs[@]}" --out pd.csv 2> pd.log || { echo "FAIL: coexist-scan"; cat pd.log; failures=$((failures+1)); }
[ "$(tail -n +2 pd.csv | wc -l)" -eq 2 ] || { echo "FAIL: expected alpha = 0.94 and the alpha = 1 reference"; failures=$((failures+1)); }
grep -q '^1,25,' pd.csv || { echo "FAIL: no alpha = 1 reference row"; failures=$((failures+1)); }
# One replica: its errors are unknown, so the _err columns are empty (they read 0, "exact", before).
awk -F, 'NR > 1 && $4 != "" && $5 != "" { bad = 1 } END { exit bad }' pd.csv ||
  { echo "FAIL: a one-replica coexist-scan wrote an error: $(cat pd.csv)"; failures=$((failures+1)); }
cp pd.csv first.csv
start=$(date +%s)
"$granmix" "${cs[@]}" --out pd.csv 2> /dev/null
cmp -s first.csv pd.csv || { echo "FAIL: resumed coexist-scan differs"; failures=$((failures+1)); }
[ $(( $(date +%s) - start )) -lt 3 ] || { echo "FAIL: the rerun recomputed finished points"; failures=$((failures+1)); }
if "$granmix" --mpi-support | grep -q yes; then
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 \
    timeout 300 mpirun -n 2 "$granmix" "${cs[@]}" --jobs 1 --out mpi.csv 2> mpi.log || { echo "FAIL: mpirun coexist-scan"; cat mpi.log; failures=$((failures+1)); }
  cmp -s first.csv mpi.csv || { echo "FAIL: MPI coexist-scan table differs"; diff first.csv mpi.csv; failures=$((failures+1)); }
fi
echo "$failures failures"
[ "$failures" -eq 0 ]
