#!/usr/bin/env bash
# Are --target-error's error bars honest at full size (issue 17)? 20 seeds of one point at the
# seed's parameters (q 0.476, x_S 0.5, alpha 0.94, T_b 34.175, gamma 1), N = 10 000 by default,
# each run stopped by the rule at 0.3 % on T_S and T_L; the spread (sample standard deviation) of
# the 20 means against the mean reported error, for T_S and T_L. The ratio of an honest error is
# 1 within the spread's own uncertainty (~16 % for 20 seeds). One run at a time on one core.
# Usage: bench/target_error_honesty.sh [GRANMIX]; env N (10000), PHI (0.6), SEEDS (20), TARGET (0.003).
set -euo pipefail
g=${1:-build/bin/granmix}
N=${N:-10000}; PHI=${PHI:-0.6}; SEEDS=${SEEDS:-20}; TARGET=${TARGET:-0.003}
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
start=$(date +%s.%N)
for seed in $(seq 1 "$SEEDS"); do
  "$g" sample --q 0.476 --xs 0.5 --alpha 0.94 --Tb 34.175 --gamma 1 --N "$N" --phi "$PHI" --equilibrate 2 --time 4 \
    --blocks 8 --max-time 400 --target "T_S=$TARGET" --target "T_L=$TARGET" --seed "$seed" --out "$work/s$seed" > /dev/null 2>&1
done
end=$(date +%s.%N)
/usr/bin/python3 - "$work" "$SEEDS" "$N" "$PHI" "$start" "$end" <<'PY'
import json, statistics, sys
work, seeds = sys.argv[1], int(sys.argv[2])
runs = [json.load(open(f"{work}/s{s}/summary.json")) for s in range(1, seeds + 1)]
print(f"N = {sys.argv[3]}, phi = {sys.argv[4]}, {seeds} seeds, {float(sys.argv[6]) - float(sys.argv[5]):.0f} s")
for key in ("T_S", "T_L"):
    means = [r[key] for r in runs]; errors = [r[key + "_err"] for r in runs]
    spread, reported = statistics.stdev(means), statistics.mean(errors)
    reached = sum(1 for r in runs if r["target"]["reached"])
    print(f"{key}: mean {statistics.mean(means):.4f}, spread of the means {spread:.4g}, mean reported error {reported:.4g}, "
          f"ratio {spread / reported:.2f}; target reached in {reached}/{seeds}; production {min(r['target']['production_time'] for r in runs):g}-"
          f"{max(r['target']['production_time'] for r in runs):g}")
PY
