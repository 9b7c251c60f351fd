#!/usr/bin/env bash
# `--format json|csv|table` on hcs, fit chi, sample, dsmc, analyze (and csv|json|table on relax):
# the table holds every number of the JSON under its flattened key (to the table's 10 digits), the
# CSV's one row holds every JSON value exactly (Python's csv module reads it; a numeric array of
# more than 8 values is named in its comment line instead), the relax forms hold the same series,
# and a bad format is refused naming the flag.
# Usage: result_formats_test.sh GRANMIX DATA_DIR
# shellcheck source=scratch.sh
source "$(dirname "$0")/scratch.sh"
data_dir=$(realpath "$2")
"$granmix" hcs --phi 0.3 --alpha 0.8 --sonine > hcs.json && "$granmix" hcs --phi 0.3 --alpha 0.8 --sonine --format table > hcs.txt ||
  { echo "FAIL: hcs"; failures=$((failures+1)); }
"$granmix" fit chi --branch fluid --table "$data_dir/chi_table_two_branches.csv" > chi.json 2> /dev/null &&
  "$granmix" fit chi --branch fluid --table "$data_dir/chi_table_two_branches.csv" --format table > chi.txt 2> /dev/null || { echo "FAIL: fit chi"; failures=$((failures+1)); }
"$granmix" hcs --phi 0.3 --alpha 0.8 --sonine --format csv > hcs.csv || { echo "FAIL: hcs csv"; failures=$((failures+1)); }
"$granmix" fit chi --branch fluid --table "$data_dir/chi_table_two_branches.csv" --format csv > chi.csv 2> /dev/null || { echo "FAIL: fit chi csv"; failures=$((failures+1)); }
run=(--N 200 --phi 0.5 --time 1 --equilibrate 0.5 --seed 7)
"$granmix" sample "${run[@]}" > sample.json 2> /dev/null && "$granmix" sample "${run[@]}" --format csv > sample.csv 2> /dev/null &&
  "$granmix" sample "${run[@]}" --trajectory traj.xyz > /dev/null 2>&1 || { echo "FAIL: sample"; failures=$((failures+1)); }
"$granmix" dsmc --N 500 --phi 0.3 --time 2 --equilibrate 1 --seed 3 > dsmc.json 2> /dev/null &&
  "$granmix" dsmc --N 500 --phi 0.3 --time 2 --equilibrate 1 --seed 3 --format csv > dsmc.csv 2> /dev/null || { echo "FAIL: dsmc"; failures=$((failures+1)); }
"$granmix" analyze traj.xyz --format json > analyze.json 2> /dev/null && "$granmix" analyze traj.xyz --format csv --output /dev/null 2> /dev/null &&
  "$granmix" analyze traj.xyz --format table > analyze.table 2> /dev/null || { echo "FAIL: analyze"; failures=$((failures+1)); }
# A one-species run's table leaves the absent species out (its JSON drops those keys), not 0 +- 0.
"$granmix" sample --N 200 --xs 0 --phi 0.5 --time 1 --equilibrate 0.2 --format table > xs0.txt 2> /dev/null &&
  grep -q "(no S disks)" xs0.txt && ! grep -qE "^ *(T_S|chi_SS|chi_LS)" xs0.txt && grep -qE "^ *T_L " xs0.txt ||
  { echo "FAIL: the x_S = 0 table"; cat xs0.txt; failures=$((failures+1)); }
for f in csv json table; do
  "$granmix" relax --phi 0.3 --from-Tb 10 --times 0:2:5 --format $f > relax.$f || { echo "FAIL: relax --format $f"; failures=$((failures+1)); }
done
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import json, math, sys
bad = []
def flatten(j, prefix, out):
    if isinstance(j, dict):
        for k, v in j.items():
            if not prefix and k == "provenance": continue
            flatten(v, f"{prefix}/{k}" if prefix else k, out)
    elif isinstance(j, list):
        if all(isinstance(v, (int, float)) for v in j):
            if len(j) <= 8: out[prefix] = j
        else:
            for i, v in enumerate(j): flatten(v, f"{prefix}/{i}", out)
    else:
        out[prefix] = j
for name in ("hcs", "chi"):
    want = {}
    flatten(json.load(open(f"{name}.json")), "", want)
    lines = [l for l in open(f"{name}.txt") if not l.startswith("#")]
    got = {l.split()[0]: l.split(None, 1)[1].strip() if len(l.split()) > 1 else "" for l in lines}
    for k, v in want.items():
        if k not in got: bad.append(f"{name}: {k} missing from the table"); continue
        if isinstance(v, bool): ok = got[k] == str(v).lower()
        elif isinstance(v, (int, float)): ok = math.isclose(float(got[k]), v, rel_tol=1e-9, abs_tol=1e-300)
        elif isinstance(v, list): ok = all(math.isclose(float(a), b, rel_tol=1e-9, abs_tol=1e-300) for a, b in zip(got[k].split(), v))
        else: ok = got[k] == str(v).strip()
        if not ok: bad.append(f"{name}: {k} = {got[k]} in the table, {v} in the JSON")
    if len(got) != len(want): bad.append(f"{name}: {len(got)} table rows, {len(want)} JSON values")
import csv as csvmodule
for name in ("hcs", "chi", "sample", "dsmc"):
    want = {}
    flatten(json.load(open(f"{name}.json")), "", want)
    lines = open(f"{name}.csv").read().splitlines()
    comments = [l for l in lines if l.startswith("#")]
    rows = list(csvmodule.reader([l for l in lines if not l.startswith("#")]))
    if len(rows) != 2 or len(rows[0]) != len(rows[1]): bad.append(f"{name}: not one header and one row"); continue
    got = dict(zip(rows[0], rows[1]))
    expected = {}
    for k, v in want.items():
        if isinstance(v, list):
            for i, x in enumerate(v): expected[f"{k}/{i}"] = x
        else: expected[k] = v
    for k, v in expected.items():
        if k not in got: bad.append(f"{name} csv: {k} missing"); continue
        if "per_second" in k or "wall" in k: continue  # two runs: the same numbers but their timing
        if isinstance(v, bool): ok = got[k] == str(v).lower()
        elif isinstance(v, (int, float)): ok = float(got[k]) == v
        elif v is None: ok = got[k] == "null"
        else: ok = got[k] == str(v)
        if not ok: bad.append(f"{name} csv: {k} = {got[k]!r}, {v!r} in the JSON")
    if len(got) != len(expected): bad.append(f"{name} csv: {len(got)} columns, {len(expected)} JSON values")
    long_arrays = []
    def find_long(j, prefix):
        if isinstance(j, dict):
            for k, v in j.items():
                if prefix or k != "provenance": find_long(v, f"{prefix}/{k}" if prefix else k)
        elif isinstance(j, list):
            if all(isinstance(v, (int, float)) for v in j):
                if len(j) > 8: long_arrays.append(prefix)
            else:
                for i, v in enumerate(j): find_long(v, f"{prefix}/{i}")
    find_long(json.load(open(f"{name}.json")), "")
    for k in long_arrays:
        if not any(f"{k} (" in c for c in comments): bad.append(f"{name} csv: the long array {k} is not named")
    if not comments or '"command"' not in comments[0]: bad.append(f"{name} csv: no provenance line")
want = {}
flatten(json.load(open("analyze.json")), "", want)
got = {l.split()[0]: l.split(None, 1)[1].strip() if len(l.split()) > 1 else "" for l in open("analyze.table") if not l.startswith("#")}
for k, v in want.items():
    if isinstance(v, (int, float)) and not isinstance(v, bool) and not math.isclose(float(got.get(k, "nan")), v, rel_tol=1e-9, abs_tol=1e-300):
        bad.append(f"analyze table: {k}")
j = json.load(open("relax.json"))
csv = [l.strip().split(",") for l in open("relax.csv") if not l.startswith("#")][1:]
tab = [l.split() for l in open("relax.table") if not l.startswith("#")][1:]
for k in range(len(j["t"])):
    for col, key in enumerate(("t", "T_S", "T_L", "T")):
        if float(csv[k][col]) != j[key][k]: bad.append(f"relax csv {key}[{k}]")
        if not math.isclose(float(tab[k][col]), j[key][k], rel_tol=1e-7, abs_tol=1e-12): bad.append(f"relax table {key}[{k}]")
print("FAIL:", bad[:10]) if bad else print("ok: tables and CSV rows hold every JSON number; relax csv = json = table")
sys.exit(1 if bad else 0)
PY
expect_error "--format = xml is outside the allowed range {json, csv, table}" hcs --phi 0.3 --format xml
expect_error "--format = xml is outside the allowed range {json, csv, table}" sample --format xml
expect_error "--format = xml is outside the allowed range {csv, json, table}" analyze traj.xyz --format xml
expect_error "--format = xml is outside the allowed range {csv, json, table}" relax --phi 0.3 --format xml
echo "$failures failures"
[ "$failures" -eq 0 ]
