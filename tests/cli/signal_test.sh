#!/usr/bin/env bash
# SIGTERM / SIGINT end a `granmix sample` run cleanly: a checkpoint is written at the next
# snapshot, the exit code is 128 + signal, the message says how to continue, and
# `--resume` finishes the run (docs/sampler.md §7); between far-apart snapshots the engine
# itself stops within 2^20 events.
# Usage: signal_test.sh GRANMIX
# shellcheck source=scratch.sh
source "$(dirname "$0")/scratch.sh"
run=(--N 6000 --phi 0.6 --alpha 0.94 --equilibrate 2 --time 40 --seed 3)
for sig in TERM INT; do
  "$granmix" sample "${run[@]}" --out "r$sig" > /dev/null 2> "err$sig.txt" &
  pid=$!
  for _ in $(seq 100); do [ -e "r$sig/run.json" ] && break; sleep 0.05; done
  sleep 0.5
  kill -"$sig" "$pid"
  wait "$pid"; rc=$?
  expected=$([ "$sig" = TERM ] && echo 143 || echo 130)
  if [ -e "r$sig/summary.json" ]; then echo "note: the run finished before SIG$sig; nothing to check"; continue; fi
  [ "$rc" -eq "$expected" ] || { echo "FAIL: SIG$sig exit code $rc, expected $expected"; failures=$((failures+1)); }
  grep -q "stopped by a signal (checkpoint written at t = " "err$sig.txt" || { echo "FAIL: SIG$sig message: $(cat "err$sig.txt")"; failures=$((failures+1)); }
  grep -q "granmix sample --resume r$sig" "err$sig.txt" || { echo "FAIL: no resume hint"; failures=$((failures+1)); }
  [ -s "r$sig/checkpoint.bin" ] || { echo "FAIL: no checkpoint after SIG$sig"; failures=$((failures+1)); }
  ls "r$sig" | grep -q '\.tmp' && { echo "FAIL: a temp file left behind"; failures=$((failures+1)); }
  if [ "$sig" = TERM ]; then
    "$granmix" sample --resume "r$sig" > resumed.json || { echo "FAIL: resume after SIGTERM"; failures=$((failures+1)); }
    /usr/bin/python3 -c "
import json, math, sys
j = json.load(open('resumed.json'))
sys.exit(0 if all(math.isfinite(j[k]) and j[k] > 0 for k in ('T_S', 'T_L', 'chi_LL')) else 1)" ||
      { echo "FAIL: the resumed run's summary"; failures=$((failures+1)); }
  fi
done
# Snapshots far apart (every 50 time units, seconds of wall time each): the signal is honoured
# inside the stretch (the engine polls the flag every 2^20 events), not at the next snapshot.
"$granmix" sample --N 6000 --phi 0.6 --equilibrate 0 --time 200 --blocks 2 --sample-interval 50 --seed 4 \
  --out rlong > /dev/null 2> errlong.txt &
pid=$!
for _ in $(seq 200); do [ -e rlong/run.json ] && break; sleep 0.05; done
sleep 1
kill -TERM "$pid"
wait "$pid"; rc=$?
[ "$rc" -eq 143 ] || { echo "FAIL: long stretch: exit $rc"; failures=$((failures+1)); }
t_stop=$(sed -n 's/.*checkpoint written at t = \([0-9.e+-]*\)).*/\1/p' errlong.txt)
/usr/bin/python3 -c "import sys; sys.exit(0 if 0 < float(sys.argv[1]) < 50 else 1)" "${t_stop:-nan}" ||
  { echo "FAIL: the stop waited for the snapshot at t = 50: $(cat errlong.txt)"; failures=$((failures+1)); }
echo "$failures failures"
[ "$failures" -eq 0 ]
