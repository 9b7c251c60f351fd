#!/usr/bin/env bash
# Runs, as written, every `granmix predict`, `fit`, `hcs`, `analyze` and `sample --trajectory` line of the
# README's sh blocks (with `granmix` the built CLI), after making the input files the
# examples name: scan.csv (both branches), runs/s1 (a sampled S1 run), my_md.csv (a user's
# table without a model line, columns renamed) and runs/slab/profiles.csv.
# Usage: readme_examples_test.sh GRANMIX README
set -u
granmix=$(realpath "$1")
readme=$(realpath "$2")
failures=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
model=(--q 0.476 --xs 0.5 --alpha 0.94 --Tb 34.175)
run=(--N 400 --time 3 --equilibrate 1 --blocks 4 --seed 5)
"$granmix" scan "${model[@]}" "${run[@]}" --branch fluid --phi 0.3,0.55,0.7,0.8 --out fluid.csv 2>/dev/null || failures=$((failures+1))
"$granmix" scan "${model[@]}" "${run[@]}" --branch s1 --phi 0.86,0.88,0.9 --out s1.csv 2>/dev/null || failures=$((failures+1))
{ cat fluid.csv; tail -n +3 s1.csv; } > scan.csv
"$granmix" sample "${model[@]}" --N 800 --init s1 --phi 0.88 --time 2 --equilibrate 1 --blocks 4 --out runs/s1 >/dev/null || failures=$((failures+1))
"$granmix" sample "${model[@]}" --N 800 --init slab --aspect 3 --phi 0.84 --time 2 --equilibrate 1 --blocks 4 --out runs/slab >/dev/null || failures=$((failures+1))
/usr/bin/python3 - <<'PY'
import csv
rows = list(csv.DictReader(l for l in open("fluid.csv") if not l.startswith("#")))
cols = ["phi", "chi_SS", "chi_SS_err", "chi_LS", "chi_LS_err", "chi_LL", "chi_LL_err", "T_S", "T_S_err", "T_L", "T_L_err", "T", "T_err"]
rename = {"T_S": "Tsmall", "T_S_err": "dTsmall"}
with open("my_md.csv", "w") as out:
    out.write(",".join(rename.get(c, c) for c in cols) + "\n")
    for r in rows: out.write(",".join(r[c] for c in cols) + "\n")
PY
examples=$(awk '/^```sh/{f=1;next}/^```/{f=0}f' "$readme" | grep -E '^granmix (predict|fit|hcs|analyze) |^granmix sample .*(--trajectory|--target-error)')
count=0
while IFS= read -r line; do
  command=${line%%#*}  # drop the trailing comment
  count=$((count + 1))
  if ! eval "\"$granmix\" ${command#granmix }" > out.txt 2> err.txt; then
    echo "FAIL: $line"; cat err.txt; failures=$((failures+1))
  elif grep -Eqiw 'nan|-nan|inf' out.txt; then
    echo "FAIL: NaN or inf in the output of: $line"; failures=$((failures+1))
  else
    echo "ok: $line"
  fi
done <<< "$examples"
[ "$count" -ge 10 ] || { echo "FAIL: only $count examples found in $readme"; failures=$((failures+1)); }
echo "$count examples, $failures failures"
[ "$failures" -eq 0 ]
