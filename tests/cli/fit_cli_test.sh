#!/usr/bin/env bash
# End to end: a small scan on both branches, then `granmix fit`: the theory with
# the measured chi_ij must reproduce the measured T, S1 rows must have chi_SS = 0
# and phi chi_LL must jump down into the crystal; the alpha fit and the profile fit
# run; every bad-table case gets its documented error. Usage: fit_cli_test.sh GRANMIX
set -u
granmix=$1
py=/usr/bin/python3
failures=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
model=(--q 0.476 --xs 0.5 --alpha 0.94 --Tb 34.175)
run=(--N 600 --time 6 --equilibrate 3 --seed 2)
"$granmix" scan "${model[@]}" "${run[@]}" --branch fluid --phi 0.3,0.55,0.7,0.8 --out fluid.csv 2> /dev/null || failures=$((failures+1))
"$granmix" scan "${model[@]}" "${run[@]}" --branch s1 --phi 0.86,0.88,0.9 --out s1.csv 2> /dev/null || failures=$((failures+1))
{ cat fluid.csv; grep -v '^#' s1.csv | tail -n +2; } > table.csv
"$granmix" fit temperature --table table.csv "${model[@]}" --coexistence 0.8,0.86 -o theory.json || { echo "FAIL: fit temperature"; failures=$((failures+1)); }
# phi_liq = 0.83 lies past the fluid data (0.3-0.8): the theory's fluid model, said so on stderr.
"$granmix" fit temperature --table table.csv "${model[@]}" --coexistence 0.83,0.86 -o outside.json 2> outside.log || { echo "FAIL: fit temperature outside the data"; failures=$((failures+1)); }
grep -q "note: liquid at phi = 0.83 outside the fluid data \[0.3, 0.8\]: using the theory's lens chi model" outside.log || { echo "FAIL: no note on the extrapolation"; cat outside.log; failures=$((failures+1)); }
"$granmix" fit temperature --table table.csv --q 0.476 --xs 0.5 --Tb 34.175 --alpha 0.97 --free alpha -o alpha.json || { echo "FAIL: fit temperature --free alpha"; failures=$((failures+1)); }
"$granmix" fit chi --table table.csv --branch fluid -o chi_fluid.json || { echo "FAIL: fit chi fluid"; failures=$((failures+1)); }
"$granmix" fit chi --table table.csv --branch s1 -o chi_s1.json || { echo "FAIL: fit chi s1"; failures=$((failures+1)); }
# An S1 start at phi = 0.6 melts: its row (F_S1 ~ 0) must not enter the S1 fit.
"$granmix" scan "${model[@]}" "${run[@]}" --branch s1 --phi 0.6 --out melt.csv 2> /dev/null || failures=$((failures+1))
{ cat s1.csv; tail -n +3 melt.csv; } > s1_melt.csv
"$granmix" fit chi --table s1_melt.csv --branch s1 -o chi_melt.json 2> melt.log || { echo "FAIL: fit chi with a melted row"; failures=$((failures+1)); }
grep -q "note: s1 rows at phi = 0.6 have F_S1 < 0.5 (the crystal melted): left out of the S1 fit" melt.log \
  || { echo "FAIL: melted S1 row not flagged"; cat melt.log; failures=$((failures+1)); }
cmp -s <($py -c "import json; print(json.load(open('chi_s1.json'))['pairs'])") \
       <($py -c "import json; print(json.load(open('chi_melt.json'))['pairs'])") \
  || { echo "FAIL: the melted row changed the S1 fit"; failures=$((failures+1)); }
$py - <<'PY' || failures=$((failures+1))
import json, sys
t = json.load(open("theory.json"))
bad = 0
# Tolerance 5%: the theory assumes molecular chaos and Maxwellian velocities; at
# alpha = 0.94 the two chi routes differ by up to ~10% at phi = 0.8 (velocity
# correlations at contact), and the seed's own comparison (its panel c) is at this level.
for p in t["points"]:
    for k in ("T", "T_S", "T_L", "T_theory", "T_S_theory", "T_L_theory"):
        if not (p[k] > 0): print("FAIL: bad", k, p); bad += 1
    if abs(p["relative_error"]) > 0.05: print("FAIL: theory off by", p["relative_error"], "at", p["branch"], p["phi"]); bad += 1
s1 = [p for p in t["points"] if p["branch"] == "s1"]
fl = [p for p in t["points"] if p["branch"] == "fluid"]
if any(p["chi_SS"] > 1e-3 for p in s1): print("FAIL: S1 rows with chi_SS > 0"); bad += 1
top = max(fl, key=lambda p: p["phi"]); bottom = min(s1, key=lambda p: p["phi"])
if not bottom["phi"] * bottom["chi_LL"] < top["phi"] * top["chi_LL"]: print("FAIL: no jump down of phi chi_LL"); bad += 1
for b in ("fluid", "s1"):
    if len(t["curves"][b]["curve"]) < 10 or not all(c["T_err"] > 0 for c in t["curves"][b]["curve"]): print("FAIL: curve", b); bad += 1
c = t["coexistence"]
if c["hotter"] not in ("crystal", "liquid", "equal within errors"): print("FAIL: coexistence"); bad += 1
if not c["liquid"]["chi_source"].startswith("fitted fluid"): print("FAIL: inside the data the fitted model", c["liquid"]); bad += 1
o = json.load(open("outside.json"))["coexistence"]
if not o["liquid"]["chi_source"].startswith("lens (phi = 0.83 outside"): print("FAIL: outside the data", o["liquid"]); bad += 1
if not o["crystal"]["chi_source"].startswith("fitted s1"): print("FAIL: crystal inside its data", o["crystal"]); bad += 1
# Outside the data the theory's lens model stands in, beyond where it was validated: it says so.
if "phi > 0.65" not in o["liquid"].get("chi_warning", ""): print("FAIL: no chi_warning on the lens stand-in", o["liquid"]); bad += 1
if "chi_warning" in o["crystal"]: print("FAIL: a chi_warning on the fitted crystal", o["crystal"]); bad += 1
if not (o["liquid"]["T"] > 0 and o["crystal"]["T"] > 0): print("FAIL: temperatures", o); bad += 1
a = json.load(open("alpha.json"))["fit"]["parameters"]["alpha"]
if not (abs(a["value"] - 0.94) < 0.01 and a["error"] > 0): print("FAIL: alpha fit", a); bad += 1
s = json.load(open("chi_s1.json"))
# docs/fitting.md: S-S in S1 is held at zero when no row saw an S-S contact, and fitted
# when a defect gave some (a rare event in this short scan, but a legitimate one).
no_contacts = all(p["chi_SS"] == 0 for p in s1)
if s["pairs"]["chi_SS"]["fitted"] == no_contacts: print("FAIL: chi_SS fitted on S1 is", s["pairs"]["chi_SS"]["fitted"], "with S-S contacts", not no_contacts); bad += 1
print("python checks:", bad, "failures")
sys.exit(1 if bad else 0)
PY

source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
grep -v '^#' table.csv | cut -d, -f1-3,5- > missing.csv  # drops T_S_err
expect_error "missing column 'T_S_err'" fit temperature --table missing.csv
grep -v '^#' table.csv | sed '3s/^fluid,\([^,]*\),[^,]*,/fluid,\1,nan,/' > nan.csv
expect_error "nan.csv:3: column 'T_S' is not a finite number" fit temperature --table nan.csv
grep -v '^#' table.csv | awk -F, 'BEGIN{OFS=","} NR==2{$4=-0.5} {print}' > negative.csv
expect_error "negative.csv:2: column 'T_S_err' = -0.5 is a negative error" fit temperature --table negative.csv
grep -v '^#' table.csv | head -3 > two.csv
expect_error "too few" fit chi --table two.csv --branch fluid
expect_error "--branch = liquid" fit chi --table table.csv --branch liquid
expect_error "--free = beta" fit temperature --table table.csv --free beta
expect_error "cannot open" fit temperature --table nothing.csv

# Profile fit on a synthetic two-interface profile (phi_liq 0.826, phi_sol 0.855).
awk 'BEGIN{print "x,phi"; for(k=0;k<30;k++){x=(k+0.5)*2.2; t=0.826+0.0145*(tanh((x-20)/1.5)-tanh((x-45)/1.5)); print x "," t}}
     function tanh(u){return (exp(2*u)-1)/(exp(2*u)+1)}' > profile.csv
"$granmix" fit profile --profile profile.csv -o profile.json || { echo "FAIL: fit profile"; failures=$((failures+1)); }
$py -c "import json; p=json.load(open('profile.json')); assert abs(p['phi_liq']-0.826)<1e-4 and abs(p['phi_sol']-0.855)<1e-4, p" \
  || { echo "FAIL: profile values"; failures=$((failures+1)); }

# Coexistence densities from a profile's tanh fit instead of numbers.
"$granmix" fit temperature --table table.csv "${model[@]}" --coexistence-profile profile.csv -o coex.json \
  || { echo "FAIL: --coexistence-profile"; failures=$((failures+1)); }
$py -c "import json; c=json.load(open('coex.json'))['coexistence']; assert abs(c['phi_liq']-0.826)<1e-4 and c['crystal']['T']>0, c" \
  || { echo "FAIL: coexistence from the profile"; failures=$((failures+1)); }

echo "$failures failures"
[ "$failures" -eq 0 ]
