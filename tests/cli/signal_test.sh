#!/usr/bin/env bash
# SIGTERM / SIGINT end a `granmix sample` run cleanly: a checkpoint is written at the next
# snapshot, the exit code is 128 + signal, the message says how to continue, and
# `--resume` finishes the run (docs/sampler.md §7).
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
echo "$failures failures"
[ "$failures" -eq 0 ]
