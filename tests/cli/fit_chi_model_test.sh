#!/usr/bin/env bash
# `fit temperature --chi-model`: alpha fitted to a table of temperatures alone (no chi
# columns), chi_ij from the theory. Truth: the sampler run at alpha = 0.9. Second method: the
# same fit with the table's measured chi. The Maxwellian theory runs a few per cent cold
# (issue 15), so both fits land slightly above 0.9 and the data reject them (p < 1e-3 is
# reported, not hidden); the test asks that the two agree and sit within 0.01 of the truth.
# Usage: fit_chi_model_test.sh GRANMIX
# shellcheck source=scratch.sh
source "$(dirname "$0")/scratch.sh"
"$granmix" scan --alpha 0.9 --Tb 25 --N 1000 --time 30 --equilibrate 5 --branch fluid --phi 0.1,0.2,0.3,0.4 \
  --seed 4 --out full.csv 2>/dev/null || { echo "FAIL: scan"; exit 1; }
/usr/bin/python3 - <<'PY'
import csv
rows = list(csv.DictReader(l for l in open("full.csv") if not l.startswith("#")))
cols = ["branch", "phi", "T_S", "T_S_err", "T_L", "T_L_err", "T", "T_err"]
with open("T_only.csv", "w") as out:
    out.write(",".join(cols) + "\n")
    for r in rows: out.write(",".join(r[c] for c in cols) + "\n")
PY
# Without --chi-model a T-only table is refused, naming the missing column.
"$granmix" fit temperature --table T_only.csv --free alpha --Tb 25 2> err.txt >/dev/null && { echo "FAIL: T-only table accepted without --chi-model"; failures=$((failures+1)); }
grep -q "missing column 'chi_SS'" err.txt || { echo "FAIL: no message naming chi_SS: $(cat err.txt)"; failures=$((failures+1)); }
"$granmix" fit temperature --table T_only.csv --chi-model lens --free alpha --alpha 0.8 --Tb 25 > model.json 2> model.err || { echo "FAIL: --chi-model fit: $(cat model.err)"; failures=$((failures+1)); }
"$granmix" fit temperature --table full.csv --free alpha --alpha 0.8 --override-table-model > measured.json 2>/dev/null || { echo "FAIL: measured-chi fit"; failures=$((failures+1)); }
# Inside lens's validated range (phi <= 0.4 here) the fit is silent about chi; a T-only row at
# phi = 0.75 (beyond 0.65) gets its chi_warning and one warning line.
grep -q "chi model" model.err && { echo "FAIL: a chi warning inside the validated range: $(cat model.err)"; failures=$((failures+1)); }
{ cat T_only.csv; tail -1 T_only.csv | awk -F, 'BEGIN{OFS=","} {$2="0.75"; print}'; } > T_dense.csv
"$granmix" fit temperature --table T_dense.csv --chi-model lens --Tb 25 --alpha 0.9 > dense.json 2> dense.err || { echo "FAIL: dense fit: $(cat dense.err)"; failures=$((failures+1)); }
grep -q "warning: the chi model at phi = 0.75: phi > 0.65" dense.err || { echo "FAIL: no chi warning at 0.75: $(cat dense.err)"; failures=$((failures+1)); }
/usr/bin/python3 -c "
import json; p = json.load(open('dense.json'))['points']
assert [('chi_warning' in x) for x in p] == [False] * 4 + [True], p" || { echo "FAIL: chi_warning on the 0.75 point only"; failures=$((failures+1)); }
"$granmix" fit temperature --table T_only.csv --chi-model glass --free alpha --Tb 25 2> bad.txt >/dev/null && { echo "FAIL: unknown model accepted"; failures=$((failures+1)); }
grep -q "chi-model = glass" bad.txt || { echo "FAIL: unknown model not named: $(cat bad.txt)"; failures=$((failures+1)); }
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import json, sys
m = json.load(open("model.json")); d = json.load(open("measured.json"))
a, b = m["fit"]["parameters"]["alpha"], d["fit"]["parameters"]["alpha"]
print(f"alpha: chi model {a['value']:.5f} +- {a['error']:.5f}, measured chi {b['value']:.5f} +- {b['error']:.5f}, truth 0.9")
ok = True
if abs(a["value"] - b["value"]) > 2 * max(a["error"], b["error"]):
    print("FAIL: the --chi-model fit and the measured-chi fit disagree"); ok = False
if abs(a["value"] - 0.9) > 0.01:
    print("FAIL: alpha from the T-only table is not within 0.01 of the truth"); ok = False
if "theory model lens" not in m["provenance"]["parameters"]["chi_source"]:
    print("FAIL: the provenance does not say where chi came from"); ok = False
# The fit reports its quality either way (rejected or not), with its p-value.
if not all(k in m["fit"] for k in ("p_value", "reduced_chi2", "rejected")):
    print("FAIL: fit quality not reported"); ok = False
if m["fit"]["rejected"] and "reject" not in open("model.err").read():
    print("FAIL: a rejected fit without a warning on stderr"); ok = False
sys.exit(0 if ok else 1)
PY
# --strict: a quality warning exits 3 (the JSON still written); without a warning it changes nothing.
"$granmix" fit temperature --table T_only.csv --chi-model lens --free alpha --alpha 0.8 --Tb 25 --strict > strict.json 2> strict.err
rc=$?
if /usr/bin/python3 -c "import json,sys; sys.exit(0 if json.load(open('model.json'))['fit']['rejected'] else 1)"; then
  [ "$rc" -eq 3 ] || { echo "FAIL: --strict on a rejected fit exited $rc, not 3"; failures=$((failures+1)); }
  grep -q -- "--strict" strict.err || { echo "FAIL: --strict gave no message"; failures=$((failures+1)); }
else
  [ "$rc" -eq 0 ] || { echo "FAIL: --strict on an accepted fit exited $rc"; failures=$((failures+1)); }
fi
cmp -s strict.json model.json || { echo "FAIL: --strict changed the output"; failures=$((failures+1)); }
# A deliberately wrong chi model on chi data: the (F1) fit of an exp(3 phi) table is rejected; --strict exits 3.
/usr/bin/python3 - <<'PY'
import math
with open("wrong.csv", "w") as f:
    f.write("phi,chi_SS,chi_SS_err,chi_LS,chi_LS_err,chi_LL,chi_LL_err\n")
    for phi in (0.05, 0.15, 0.25, 0.35, 0.45, 0.55, 0.62, 0.7, 0.75, 0.8):
        c = math.exp(3 * phi)
        f.write(f"{phi},{c},{0.002*c},{c},{0.002*c},{c},{0.002*c}\n")
PY
"$granmix" fit chi --table wrong.csv --branch fluid > wrong.json 2> wrong.err; rc=$?
[ "$rc" -eq 0 ] && grep -q "warning" wrong.err || { echo "FAIL: wrong model: rc=$rc, $(cat wrong.err)"; failures=$((failures+1)); }
"$granmix" fit chi --table wrong.csv --branch fluid --strict > /dev/null 2> wrong.err; rc=$?
[ "$rc" -eq 3 ] || { echo "FAIL: fit chi --strict on a rejected model exited $rc"; failures=$((failures+1)); }
echo "$failures failures"
[ "$failures" -eq 0 ]
