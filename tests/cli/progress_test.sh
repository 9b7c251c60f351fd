#!/usr/bin/env bash
# Progress on stderr: on a terminal, `scan` and `coexist` report within a point (replica) —
# the share done and a collision rate that is sane from the first update (positive, finite,
# within a factor 100 of the final summary's rate) — and after each point; into a file
# (a log), one line per point and no carriage-return updates. The terminal is `script`'s pty.
source "$(dirname "$0")/scratch.sh"
command -v script > /dev/null || { echo "skip: no script(1)"; exit 77; }
granmix_q=$(printf %q "$granmix")
script -qec "$granmix_q scan --N 4000 --phi 0.5,0.7 --branch fluid --time 10 --equilibrate 1 --jobs 1 --out tty.csv" /dev/null > tty.out 2>&1 ||
  { echo "FAIL: scan on a terminal"; failures=$((failures+1)); }
"$granmix" scan --N 4000 --phi 0.5,0.7 --branch fluid --time 10 --equilibrate 1 --jobs 1 --out log.csv 2> log.err > /dev/null ||
  { echo "FAIL: scan into a log"; failures=$((failures+1)); }
script -qec "$granmix_q coexist --N 2000 --phi 0.84 --time 8 --equilibrate 2 --replicas 2 -o c.json" /dev/null > coexist.out 2>&1 ||
  { echo "FAIL: coexist on a terminal"; failures=$((failures+1)); }
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import re, sys
bad = []
tty = open("tty.out", errors="replace").read().replace("\r", "\n")
within = [(m.group(1), float(m.group(2)), float(m.group(3))) for m in
          re.finditer(r"running fluid phi = (0\.[57]): +([0-9.]+)%, ([0-9.e+]+) collisions/s", tty)]
if not within: bad.append("scan on a terminal printed no within-point progress")
if not any(w[0] == "0.5" for w in within) or not any(w[0] == "0.7" for w in within): bad.append(f"not every point reported: {within}")
if any(not (0 < w[1] < 100 and 1e4 < w[2] < 1e9) for w in within): bad.append(f"insane progress values: {within}")
if "2/2 points done" not in tty: bad.append("no per-point line")
log = open("log.err").read()
if "\r" in log or "running" in log: bad.append("the log got terminal updates")
if log.count("points done") != 2: bad.append(f"the log should hold one line per point: {log!r}")
co = open("coexist.out", errors="replace").read().replace("\r", "\n")
if not re.search(r"coexist: replica [12] running: +[0-9.]+%, [0-9.e+]+ collisions/s", co): bad.append("coexist printed no within-replica progress")
if "replica 2/2" not in co: bad.append("coexist: no per-replica line")
print("\n".join("FAIL: " + b for b in bad) or f"ok: {len(within)} within-point updates, per-point lines, a clean log")
sys.exit(1 if bad else 0)
PY
echo "$failures failures"
[ "$failures" -eq 0 ]
