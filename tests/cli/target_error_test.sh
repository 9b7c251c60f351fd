#!/usr/bin/env bash
# --target-error / --target / --max-time through the CLI (docs/sampler.md §6a): a reachable
# target is reached and reported per key; an unreachable one ends at --max-time with a warning
# and exit 3 (sample; results written) or exit 3 and target_missed = 1 (scan); bad values are named; coexist refuses.
# Usage: target_error_test.sh GRANMIX
# shellcheck source=scratch.sh
source "$(dirname "$0")/scratch.sh"
run=(--N 300 --phi 0.5 --alpha 0.94 --Tb 34.175 --equilibrate 0.5 --time 2 --blocks 4 --sample-interval 0.05 --seed 5)
# --max-time well above the ~10-25 time units this point needs (seeds 5-8 measured): the default,
# 10 --time = 20, is checked on its own below.
"$granmix" sample "${run[@]}" --target-error 0.01 --target chi_SS=0.02 --max-time 100 --out reach > /dev/null 2> reach.err ||
  { echo "FAIL: a reachable target: $(cat reach.err)"; failures=$((failures+1)); }
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import json, sys
j = json.load(open("reach/summary.json"))
t = j["target"]
bad = []
if not t["reached"] or t["termination"] != "converged": bad.append("not reached")
want = {"T_S": 0.01, "T_L": 0.01, "chi_SS": 0.02, "chi_LS": 0.01, "chi_LL": 0.01}
for k, e in want.items():
    if t["keys"][k]["target"] != e: bad.append(f"{k} target {t['keys'][k]['target']}")
    if not t["keys"][k]["relative_error"] <= e: bad.append(f"{k} error {t['keys'][k]['relative_error']}")
    if not t["keys"][k]["effective_samples"] > 0: bad.append(f"{k} effective samples")
# The summary's own errors are the ones the rule judged.
if abs(j["T_S_err"] / j["T_S"] - t["keys"]["T_S"]["relative_error"]) > 1e-12: bad.append("T_S_err is not the judged error")
if not t["production_time"] >= 2: bad.append("production shorter than --time")
p = j["provenance"]["parameters"]
if p["target_error"]["chi_SS"] != 0.02 or p["max_time"] != 100: bad.append("provenance lacks the targets")
if "target_warning" in j: bad.append("a warning on a reached target")
print("FAIL:", bad) if bad else print("ok: target reached after", t["production_time"], "time units, t0 =", t["equilibration_time"])
sys.exit(1 if bad else 0)
PY
# The default limit: 10 --time.
"$granmix" sample "${run[@]}" --target-error 0.5 --out loose > /dev/null 2> loose.err || { echo "FAIL: loose target"; failures=$((failures+1)); }
/usr/bin/python3 -c 'import json, sys; sys.exit(json.load(open("loose/summary.json"))["provenance"]["parameters"]["max_time"] != 20)' ||
  { echo "FAIL: the default --max-time is not 10 --time = 20"; failures=$((failures+1)); }
"$granmix" sample "${run[@]}" --target-error 0.0005 --max-time 3 --out miss > miss.json 2> miss.err; rc=$?
[ "$rc" -eq 3 ] || { echo "FAIL: sample with a missed target exited $rc (want 3, as scan)"; failures=$((failures+1)); }
grep -q '"reached": false' miss.json || { echo "FAIL: a missed target's results were not written to stdout"; failures=$((failures+1)); }
grep -q "max-time 3 reached before the target errors" miss.err || { echo "FAIL: no warning: $(cat miss.err)"; failures=$((failures+1)); }
grep -q '"reached": false' miss/summary.json && grep -q '"termination": "no_convergence"' miss/summary.json ||
  { echo "FAIL: reached not false, or termination not no_convergence"; failures=$((failures+1)); }
"$granmix" scan --N 300 --phi 0.5 --branch fluid --equilibrate 0.5 --time 1 --blocks 4 --target-error 0.0005 \
  --max-time 2 --out scan.csv > /dev/null 2> scan.err; rc=$?
[ "$rc" -eq 3 ] || { echo "FAIL: scan with a missed target exited $rc"; failures=$((failures+1)); }
tail -1 scan.csv | grep -q ',2,1$' || { echo "FAIL: the row lacks production_time 2, target_missed 1: $(tail -1 scan.csv)"; failures=$((failures+1)); }
expect_error "--max-time = 5 is outside the allowed range (only with --target-error" sample "${run[@]}" --max-time 5
expect_error "--target = chi_XX=0.1 is outside the allowed range KEY=E" sample "${run[@]}" --target chi_XX=0.1
expect_error "--target-error (T_S) = 1.5 is outside the allowed range [0, 1)" sample "${run[@]}" --target-error 1.5
expect_error "--max-time = 1 is outside the allowed range [time, inf)" sample "${run[@]}" --target-error 0.01 --max-time 1
expect_error "--target-error = given is outside the allowed range (none for coexist" coexist --N 200 --target-error 0.01
echo "$failures failures"
[ "$failures" -eq 0 ]
