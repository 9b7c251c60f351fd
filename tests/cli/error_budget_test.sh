#!/usr/bin/env bash
# scripts/error_budget.py on one row (phi = 0.2, alpha = 0.94, small sizes): its three parts add
# up to the measured difference T_MD - T_predict, recomputed here from the runs' own numbers; the
# DSMC fed the sampler's chi reproduces the sampler's collision frequencies (the collision-route chi
# is defined by them: a second method); the Sonine estimate of the non-Gaussian part has the DSMC's
# sign for the light species. Usage: error_budget_test.sh GRANMIX SCRIPT
# shellcheck source=scratch.sh
source "$(dirname "$0")/scratch.sh"
script=$(realpath "$2" 2>/dev/null || echo "$OLDPWD/$2")
/usr/bin/python3 "$script" --granmix "$granmix" --rows 0 --N 1000 --time 20 --dsmc-N 4000 --dsmc-time 30 --json budget.json \
  > budget.md || { echo "FAIL: error_budget.py"; exit 1; }
cat budget.md
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import json, sys
rows = json.load(open("budget.json"))
ok = True
r = rows[0]
for i, s in r["species"].items():
    total = 100 * (s["T_MD"] - s["T_predict"]) / s["T_MD"]
    parts = s["chi"] + s["non_gaussian"] + s["correlations"]
    if abs(total - s["total"]) > 1e-9 or abs(parts - total) > 1e-9:
        print(f"FAIL: species {i}: parts {parts} do not add up to {total}"); ok = False
    if abs(s["non_gaussian"]) > 3 * s["non_gaussian_err"] + 2.0:
        print(f"FAIL: species {i}: non-Gaussian part {s['non_gaussian']} implausibly large at alpha = 0.94"); ok = False
for p, c in r["collisions"].items():
    if c["frequency_MD"] > 0 and abs(c["frequency_DSMC"] / c["frequency_MD"] - 1) > 0.03:
        print(f"FAIL: pair {p}: DSMC frequency {c['frequency_DSMC']} vs sampler {c['frequency_MD']}"); ok = False
if r["species"]["S"]["non_gaussian_sonine"] <= 0:
    print("FAIL: the Sonine estimate of the light species' non-Gaussian part is not positive"); ok = False
if "seed" not in r["provenance"]["sample"]["parameters"]:
    print("FAIL: no provenance"); ok = False
sys.exit(0 if ok else 1)
PY
[ "$failures" -eq 0 ] && echo "error budget: all checks passed"
exit "$failures"
