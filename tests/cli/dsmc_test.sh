#!/usr/bin/env bash
# `granmix dsmc` and `predict/hcs --sonine` from the command line: bad input names the flag,
# value and range (exit 2); --resume refuses other flags; a run checkpointed into --out and
# resumed from its last checkpoint gives the uninterrupted run's numbers bit for bit; outputs
# carry provenance and no NaN; the DSMC agrees with `predict --sonine` at a small size (the
# sharp comparison is tests/sim/dsmc_test.cpp).
# Usage: dsmc_test.sh GRANMIX
# shellcheck source=scratch.sh
source "$(dirname "$0")/scratch.sh"
expect_error "N = 1" dsmc --N 1
expect_error "dt-factor" dsmc --dt-factor 0.9
expect_error "gamma" dsmc --cooling --gamma 2
expect_error "blocks" dsmc --blocks 1
expect_error "chi" dsmc --chi 0,0,0
expect_error "phi" dsmc --phi 1.2
expect_error "sonine" predict --coexistence 0.8,0.86 --sonine
"$granmix" dsmc --phi 0.1 --chi 1,1,1 --alpha 0.85 --N 3000 --time 20 --blocks 5 --seed 3 > full.json \
  || { echo "FAIL: dsmc run"; failures=$((failures+1)); }
"$granmix" dsmc --phi 0.1 --chi 1,1,1 --alpha 0.85 --N 3000 --time 20 --blocks 5 --seed 3 --out run \
  --checkpoint-every 300 > out.json || { echo "FAIL: dsmc --out"; failures=$((failures+1)); }
[ -f run/checkpoint.bin ] && [ -f run/summary.json ] || { echo "FAIL: no checkpoint or summary in --out"; failures=$((failures+1)); }
expect_error "nothing with --resume" dsmc --resume run --N 5
"$granmix" dsmc --resume run > resumed.json || { echo "FAIL: --resume"; failures=$((failures+1)); }
"$granmix" predict --phi 0.1 --chi 1,1,1 --alpha 0.85 --sonine > sonine.json || { echo "FAIL: predict --sonine"; failures=$((failures+1)); }
"$granmix" hcs --phi 0.1 --chi 1,1,1 --alpha 0.85 --sonine > hcs.json || { echo "FAIL: hcs --sonine"; failures=$((failures+1)); }
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import json, math, sys
full, out, res = (json.load(open(f)) for f in ("full.json", "out.json", "resumed.json"))
son, hcs = json.load(open("sonine.json")), json.load(open("hcs.json"))
ok = True
def finite(x):
    if isinstance(x, dict): return all(finite(v) for v in x.values())
    if isinstance(x, list): return all(finite(v) for v in x)
    return not isinstance(x, float) or math.isfinite(x)
for name, j in (("dsmc", full), ("resumed", res), ("sonine", son), ("hcs", hcs)):
    if not finite(j): print(f"FAIL: non-finite number in {name}"); ok = False
for k in ("T_S", "T_L", "a2_S", "a2_L", "T_S_err", "collisions"):
    if not (full[k] == out[k] == res[k]):
        print(f"FAIL: {k}: full {full[k]}, with checkpoints {out[k]}, resumed {res[k]}"); ok = False
p = res["provenance"]["parameters"]
if p["seed"] != 3 or p["N"] != 3000 or p["driving"] != "langevin": print("FAIL: provenance", p); ok = False
for i in ("S", "L"):
    d, s = full["T_" + i], son["T_" + i]
    err = full["T_" + i + "_err"]
    print(f"T_{i}: DSMC {d:.4f} +- {err:.4f}, Sonine {s:.4f}, Maxwell {son['maxwellian']['T_' + i]:.4f}")
    if abs(d - s) > 4 * err + 0.003 * s: print(f"FAIL: DSMC and Sonine disagree on T_{i}"); ok = False
    if abs(full["a2_" + i] - son["a2_" + i]) > 4 * full["a2_" + i + "_err"] + 0.005: print(f"FAIL: a2_{i}"); ok = False
if not ("a2_S" in hcs and hcs["theory"] == "sonine" and "maxwellian" in hcs): print("FAIL: hcs --sonine keys"); ok = False
sys.exit(0 if ok else 1)
PY
# The Enskog factors' model says where it was not validated (hcs, relax, dsmc like predict).
"$granmix" hcs --phi 0.75 > hcs_dense.json 2> hcs_dense.err || { echo "FAIL: hcs at 0.75"; failures=$((failures+1)); }
grep -q "granmix hcs: warning: chi model 'lens' at phi = 0.75: phi > 0.65" hcs_dense.err && grep -q '"chi_warning"' hcs_dense.json ||
  { echo "FAIL: hcs chi warning: $(cat hcs_dense.err)"; failures=$((failures+1)); }
"$granmix" hcs --phi 0.5 2> hcs_ok.err > /dev/null
[ ! -s hcs_ok.err ] || { echo "FAIL: hcs warned inside the validated range: $(cat hcs_ok.err)"; failures=$((failures+1)); }
# Runs that cannot mean what they report are refused before they start: white noise without
# dissipation (T grew to 279 +- 22 and was printed as a steady state), more blocks than --time holds
# (--blocks 100000 ran 1e4 time units for --time 1), scales whose fourth moments underflow.
expect_error "--driving = white-noise is outside the allowed range (not with alpha = 1" dsmc --driving white-noise --alpha 1 --N 500 --time 1 --equilibrate 0.5
expect_error "--blocks = 100000 is outside the allowed range [2," dsmc --N 300 --time 1 --equilibrate 0.5 --blocks 100000
# More blocks than --time holds snapshots at --sample-every: the snapshots come more often, the run keeps its --time.
"$granmix" dsmc --N 300 --time 1 --equilibrate 0 --blocks 15 --format json > many_blocks.json ||
  { echo "FAIL: dsmc --blocks 15 --time 1"; failures=$((failures+1)); }
/usr/bin/python3 -c "
import json, sys
j = json.load(open('many_blocks.json'))
sys.exit(0 if abs(j['production_time'] - 1.0) < 0.1 and abs(j['production_time'] - j['steps'] * j['time_step']) < 1e-9 else 1)" many_blocks.json ||
  { echo "FAIL: dsmc --blocks 15 did not keep --time 1: $(head -c 300 many_blocks.json)"; failures=$((failures+1)); }
expect_error "--Tb = 1e-300 is outside the allowed range [1e-100, 1e12]" dsmc --Tb 1e-300 --N 300 --time 1
expect_error "--mass-ratio = 1e-300 is outside the allowed range [1e-6, 1e6]" dsmc --mass-ratio 1e-300 --N 300 --time 1
expect_error "--mass-ratio = 1e-300 is outside the allowed range [1e-6, 1e6]" predict --phi 0.3 --mass-ratio 1e-300
[ "$failures" -eq 0 ] && echo "dsmc CLI: all checks passed"
exit "$failures"
