#!/usr/bin/env bash
# kill -9 at 20 moments spread over a run (from a fixed-seed sequence), each followed by
# `--resume` (repeated until the run is done): the final state, the trajectory and every
# physics number of summary.json are bit-identical to the uninterrupted run's. A kill before
# the first checkpoint leaves nothing to resume: --resume must refuse with exit 2, and the
# run is started again. Checkpoints are written atomically, so no kill can leave a torn
# one (docs/sampler.md §7). GRANMIX_KILL_MOMENTS=N changes the 20. Usage: kill_resume_test.sh GRANMIX
# shellcheck source=scratch.sh
source "$(dirname "$0")/scratch.sh"
run=(--N 1500 --phi 0.7 --alpha 0.9 --Tb 2 --equilibrate 1 --time 8 --sample-interval 0.05 --blocks 4 --seed 11
     --checkpoint-every 0.25 --trajectory-every 0.5)
start=$(date +%s.%N)
"$granmix" sample "${run[@]}" --out ref --trajectory ref/traj.xyz > /dev/null || { echo "FAIL: the reference run"; exit 1; }
duration=$(/usr/bin/python3 -c "import sys; print(float(sys.argv[1]) - float(sys.argv[2]))" "$(date +%s.%N)" "$start")
echo "reference run: $duration s"
moments=${GRANMIX_KILL_MOMENTS:-20}
refused=0
for k in $(seq 1 "$moments"); do
  # Moment k: a fixed fraction (golden-ratio sequence) of the reference duration.
  wait_s=$(/usr/bin/python3 -c "import sys; k, d = int(sys.argv[1]), float(sys.argv[2]); print(((k * 0.6180339887498949) % 1.0) * 0.95 * d + 0.02 * d)" "$k" "$duration")
  dir="k$k"
  "$granmix" sample "${run[@]}" --out "$dir" --trajectory "$dir/traj.xyz" > /dev/null 2>&1 &
  pid=$!
  sleep "$wait_s"
  kill -9 "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
  for attempt in 1 2 3; do
    [ -e "$dir/summary.json" ] && break
    if [ -e "$dir/checkpoint.bin" ]; then
      "$granmix" sample --resume "$dir" > /dev/null 2> err.txt || { echo "FAIL: moment $k: resume: $(cat err.txt)"; failures=$((failures+1)); break; }
    else
      "$granmix" sample --resume "$dir" > /dev/null 2> err.txt; rc=$?
      [ "$rc" -eq 2 ] || { echo "FAIL: moment $k: resume without a checkpoint exited $rc"; failures=$((failures+1)); }
      refused=$((refused+1))
      "$granmix" sample "${run[@]}" --out "$dir" --trajectory "$dir/traj.xyz" > /dev/null || { echo "FAIL: moment $k: fresh run"; failures=$((failures+1)); break; }
    fi
  done
  cmp -s ref/final.xyz "$dir/final.xyz" || { echo "FAIL: moment $k ($wait_s s): final.xyz differs"; failures=$((failures+1)); }
  cmp -s ref/traj.xyz "$dir/traj.xyz" || { echo "FAIL: moment $k ($wait_s s): the trajectory differs"; failures=$((failures+1)); }
  /usr/bin/python3 - ref/summary.json "$dir/summary.json" <<'PY' || { echo "FAIL: moment $k: summary differs"; failures=$((failures+1)); }
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
skip = ("production_wall_seconds", "collisions_per_second", "provenance")
diff = [k for k in a if k not in skip and a[k] != b.get(k)]
if diff: print("differing keys:", diff[:8])
sys.exit(1 if diff else 0)
PY
done
echo "$moments kills, $refused before the first checkpoint (resume refused, run started again)"
echo "$failures failures"
[ "$failures" -eq 0 ]
