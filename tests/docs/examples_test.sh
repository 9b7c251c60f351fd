#!/usr/bin/env bash
# Runs, as written, every line of every ```sh block of README.md and docs/*.md, in order, in
# one scratch directory (so a later line sees what an earlier one wrote, and shell variables
# carry over). Sizes come down through the documented smoke-test caps GRANMIX_MAX_N and
# GRANMIX_MAX_TIME (README, "Environment variables"), never by editing an example.
#
# Before the examples, the input files they name but do not make are made here: scan.csv
# (both branches with the table's model line), my_md.csv (a user's table without one,
# columns renamed) and runs/slab/profiles.csv. `build` and `scripts` in the scratch directory
# point at the build tree and the repository's scripts, so `./build/bin/granmix` and
# `PYTHONPATH=build/python` work as in a checkout.
#
# Not run, each for the reason printed (any other line that fails, or prints NaN/inf, fails
# the test; a line matching no rule is run):
#   bash scripts/main-job.sh | scripts/test.sh  the quick start itself (CI runs the test
#       command; the main job is checked from a clean clone)
#   the venv / pip lines  package/pip_install runs exactly these commands
#   tests/notebooks/run_notebooks.py  notebooks/execute runs it
#   lines with "..."  placeholders, not commands
# `cmake --install` lines run with DESTDIR (CMake's staging variable) set to a scratch
# directory: they install everything, but under it.
#
# Usage: examples_test.sh BUILD_DIR SOURCE_DIR
set -u
build=$(realpath "$1")
src=$(realpath "$2")
failures=0
ran=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
ln -s "$build" build
ln -s "$src/scripts" scripts
export PATH="$build/bin:$PATH"
export HOME="$tmp/home"
mkdir -p "$HOME"
export GRANMIX_MAX_N=${GRANMIX_MAX_N:-500} GRANMIX_MAX_TIME=${GRANMIX_MAX_TIME:-2.5}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1  # README: needed by mpirun as root
export OMPI_MCA_rmaps_base_oversubscribe=1                        # README: --oversubscribe on 2 cores

# ---- the inputs the examples name but do not make ----
model=(--q 0.476 --xs 0.5 --alpha 0.94 --Tb 34.175)
run=(--N 400 --time 3 --equilibrate 1 --blocks 4 --seed 5)
granmix scan "${model[@]}" "${run[@]}" --branch fluid --phi 0.3,0.55,0.7,0.8 --out input-fluid.csv 2>/dev/null || failures=$((failures+1))
granmix scan "${model[@]}" "${run[@]}" --branch s1 --phi 0.86,0.88,0.9 --out input-s1.csv 2>/dev/null || failures=$((failures+1))
{ cat input-fluid.csv; tail -n +3 input-s1.csv; } > scan.csv
granmix sample "${model[@]}" --N 800 --init slab --aspect 3 --phi 0.84 --time 2 --equilibrate 1 --blocks 4 --out runs/slab >/dev/null 2>&1 || failures=$((failures+1))
/usr/bin/python3 - <<'PY'
import csv
rows = list(csv.DictReader(l for l in open("input-fluid.csv") if not l.startswith("#")))
cols = ["phi", "chi_SS", "chi_SS_err", "chi_LS", "chi_LS_err", "chi_LL", "chi_LL_err", "T_S", "T_S_err", "T_L", "T_L_err", "T", "T_err"]
rename = {"T_S": "Tsmall", "T_S_err": "dTsmall"}
with open("my_md.csv", "w") as out:
    out.write(",".join(rename.get(c, c) for c in cols) + "\n")
    for r in rows: out.write(",".join(r[c] for c in cols) + "\n")
PY
[ "$failures" -eq 0 ] || echo "FAIL: making the example inputs"

# ---- every sh line of README.md and docs/*.md, in file order ----
/usr/bin/python3 - "$src" > examples.tsv <<'PY'
import pathlib, sys
src = pathlib.Path(sys.argv[1])
for path in [src / "README.md", *sorted((src / "docs").glob("*.md"))]:
    inside, pending = False, ""
    for number, line in enumerate(path.read_text().splitlines(), 1):
        if line.startswith("```"):
            inside = line.strip() in ("```sh", "```bash")
            continue
        if not inside or not line.strip():
            continue
        if line.rstrip().endswith("\\"):  # a continued line: join it with the next
            pending += line.rstrip()[:-1] + " "
            continue
        print(f"{path.relative_to(src)}:{number}\t{pending + line}")
        pending = ""
PY
skip_reason() {
  case "$1" in
    "bash scripts/main-job.sh"*|"bash scripts/test.sh"*) echo "the quick start itself (CI runs the test command; the main job is checked from a clean clone)" ;;
    *"-m venv "*|*"pip install"*|*"granmix-venv/bin/python"*) echo "package/pip_install runs these commands" ;;
    *"run_notebooks.py"*) echo "notebooks/execute runs it" ;;
    *"..."*) echo "a placeholder, not a command" ;;
    *) return 1 ;;
  esac
}
while IFS=$'\t' read -r where line; do
  if reason=$(skip_reason "$line"); then
    echo "skip ($reason): $where: $line"
    continue
  fi
  ran=$((ran + 1))
  case "$line" in
    "cmake --install"*) (export DESTDIR="$tmp/stage"; eval "$line") < /dev/null > out.txt 2> err.txt ;;
    *) eval "$line" < /dev/null > out.txt 2> err.txt ;;  # mpirun would read the example list
  esac
  rc=$?
  # A --target-error example shortened by this test's own GRANMIX_MAX_TIME cap cannot reach its
  # target: exit 3 with the cap and the missed-target warning named is the documented outcome.
  if [ "$rc" -eq 3 ] && grep -q "GRANMIX_MAX_TIME caps --max-time" err.txt &&
    grep -q "reached before the target errors" err.txt; then
    echo "ok (target missed under this test's GRANMIX_MAX_TIME cap: exit 3, as documented): $where: $line"
  elif [ "$rc" -ne 0 ]; then
    echo "FAIL (exit $rc): $where: $line"; tail -5 err.txt; failures=$((failures+1))
  elif grep -Eqiw 'nan|-nan|inf' out.txt; then
    echo "FAIL: NaN or inf in the output of $where: $line"; failures=$((failures+1))
  else
    echo "ok: $where: $line"
  fi
done < examples.tsv
# The seed figure's example (README "Reproducing the seed figure") must leave its vector copies and
# error bars: chi_ij errors and the relative error's error in every point of the fit's JSON.
for f in full.png full.svg full.pdf; do [ -s "$f" ] || { echo "FAIL: the seed figure example wrote no $f"; failures=$((failures+1)); }; done
/usr/bin/python3 - <<'PY' || failures=$((failures+1))
import json, sys
points = json.load(open("full.json"))["points"]
bad = [p["phi"] for p in points if not (p["relative_error_err"] > 0 and "chi_LL_err" in p and p["chi_LL_err"] > 0)]
print("FAIL: points without error bars at phi", bad) if bad else print("ok: every point of full.json has its error bars")
sys.exit(1 if bad else 0)
PY
total=$(wc -l < examples.tsv)
[ "$ran" -ge 40 ] || { echo "FAIL: only $ran of $total example lines ran"; failures=$((failures+1)); }
echo "$ran of $total example lines run, $failures failures"
[ "$failures" -eq 0 ]
