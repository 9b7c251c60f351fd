#!/usr/bin/env bash
# The smoke-test caps GRANMIX_MAX_N / GRANMIX_MAX_TIME (README, "Environment variables"): a
# capped run really runs with the capped N and times, says so on stderr and records the caps
# in its provenance; an uncapped run has no run_caps; a bad cap is an error naming the
# variable. And `sample --resume` of a run that has finished reports it and prints its results.
source "$(dirname "$0")/scratch.sh"
run=(--phi 0.5 --alpha 0.9 --blocks 4 --seed 3)
GRANMIX_MAX_N=300 GRANMIX_MAX_TIME=1.5 "$granmix" sample "${run[@]}" --N 2000 --time 20 --equilibrate 5 --out capped \
  > /dev/null 2> capped.err || { echo "FAIL: capped run"; failures=$((failures+1)); }
"$granmix" sample "${run[@]}" --N 300 --time 1.5 --equilibrate 1.5 --out plain > /dev/null 2> plain.err ||
  { echo "FAIL: plain run"; failures=$((failures+1)); }
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import json, sys
capped = json.load(open("capped/summary.json")); plain = json.load(open("plain/summary.json"))
p = capped["provenance"]["parameters"]
bad = []
if (p["N"], p["time"], p["equilibrate"]) != (300, 1.5, 1.5): bad.append(f"capped parameters {p['N']}, {p['time']}, {p['equilibrate']}")
if capped["provenance"].get("run_caps") != {"GRANMIX_MAX_N": "300", "GRANMIX_MAX_TIME": "1.5"}: bad.append("run_caps missing")
if "run_caps" in plain["provenance"]: bad.append("an uncapped run records run_caps")
# the capped run is the run the capped flags describe: the same trajectory, so the same numbers
for k in ("T_S", "T_L", "chi_LS"):
    if capped[k] != plain[k]: bad.append(f"{k}: capped {capped[k]} vs the same flags given {plain[k]}")
err = open("capped.err").read()
for needle in ("GRANMIX_MAX_N caps --N 2000 to 300", "GRANMIX_MAX_TIME caps --time 20 to 1.5", "GRANMIX_MAX_TIME caps --equilibrate 5 to 1.5"):
    if needle not in err: bad.append(f"stderr lacks {needle!r}")
print("\n".join("FAIL: " + b for b in bad) or "ok: caps applied, reported and recorded")
sys.exit(1 if bad else 0)
PY
# A start read from a file keeps its own N (a cap there would contradict the file), and a
# targeted run's default limit (10 x --time) is capped like an explicit --max-time.
GRANMIX_MAX_N=100 GRANMIX_MAX_TIME=1.5 "$granmix" sample --init plain/final.xyz --time 1 --equilibrate 0.5 --blocks 4 \
  --out fromfile > /dev/null 2> fromfile.err || { echo "FAIL: capped run from a file: $(cat fromfile.err)"; failures=$((failures+1)); }
grep -q '"N": 300' fromfile/summary.json && ! grep -q "caps --N" fromfile.err ||
  { echo "FAIL: the file start's N was capped"; failures=$((failures+1)); }
GRANMIX_MAX_TIME=2 "$granmix" sample "${run[@]}" --N 300 --time 1 --target-error 0.0001 --out targeted > /dev/null 2> targeted.err
grep -q "caps --max-time 10 to 2" targeted.err && grep -q '"production_time": 2' targeted/summary.json ||
  { echo "FAIL: the default --max-time escaped the cap: $(cat targeted.err)"; failures=$((failures+1)); }
GRANMIX_MAX_N=abc expect_error "error: GRANMIX_MAX_N = abc is outside the allowed range" sample --N 400 --time 1
GRANMIX_MAX_TIME=-1 expect_error "GRANMIX_MAX_TIME = -1 is outside the allowed range" scan --phi 0.3 --N 300 --out s.csv
GRANMIX_MAX_N=1 expect_error "GRANMIX_MAX_N = 1" dsmc --phi 0.1 --chi 1,1,1
# resume of a finished run: exit 0, its summary on stdout, nothing rerun
"$granmix" sample --resume plain > resumed.json 2> resumed.err
rc=$?
if [ "$rc" -ne 0 ] || ! grep -q "has finished; nothing to resume" resumed.err || ! cmp -s resumed.json plain/summary.json; then
  echo "FAIL: resume of a finished run (rc=$rc): $(cat resumed.err)"; failures=$((failures+1))
else
  echo "ok: resume of a finished run says so and prints its summary"
fi
echo "$failures failures"
[ "$failures" -eq 0 ]
