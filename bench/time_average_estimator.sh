#!/usr/bin/env bash
# The time-averaged temperature estimator against the snapshot one (issue 17 item 2,
# docs/sampler.md §6), on the same runs: the seed's parameters (alpha 0.94, T_b 34.175), one
# fluid point, at snapshot intervals 0.05-1. Effective samples per second = (T / error)^2 / wall
# seconds: the gain is the ratio of the two estimators' values in one run (same work).
# Usage: bench/time_average_estimator.sh [GRANMIX]; env N (4000), PHI (0.5), TIME (40).
set -euo pipefail
g=${1:-build/bin/granmix}
N=${N:-4000}; PHI=${PHI:-0.5}; TIME=${TIME:-40}
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
echo "N = $N, phi = $PHI, production $TIME, 20 blocks"
echo
echo "| sample interval | wall s | T_S err, time average | T_S err, snapshots | effective samples/s, time average | snapshots | gain |"
echo "|---|---|---|---|---|---|---|"
for dt in 0.05 0.2 1.0; do
  start=$(date +%s.%N)
  "$g" sample --alpha 0.94 --Tb 34.175 --N "$N" --phi "$PHI" --equilibrate 5 --time "$TIME" --blocks 20 \
    --sample-interval "$dt" --seed 3 > "$work/s.json"
  end=$(date +%s.%N)
  /usr/bin/python3 - "$work/s.json" "$dt" "$start" "$end" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); wall = float(sys.argv[4]) - float(sys.argv[3])
a = (j["T_S"] / j["T_S_err"]) ** 2 / wall
b = (j["T_S_snapshot"] / j["T_S_snapshot_err"]) ** 2 / wall
print(f"| {sys.argv[2]} | {wall:.1f} | {100 * j['T_S_err'] / j['T_S']:.3f} % | {100 * j['T_S_snapshot_err'] / j['T_S_snapshot']:.3f} % | {a:.3g} | {b:.3g} | {a / b:.2f} |")
PY
done
