#!/usr/bin/env bash
# The README's first command: installs dependencies, builds, and runs the main job at a
# small default size — measured vs predicted T(phi) on the fluid and S1 branches at the
# seed's parameters (q = 0.476, x_S = 0.5, alpha = 0.94, T_b = 34.175):
#   1. `granmix scan` runs the sampler at each phi (fluid start or perfect S1 crystal) and
#      collects T_S, T_L, chi_ij with errors into one chi table (results/chi_table.csv),
#   2. `granmix predict --chi-table` solves the kinetic theory with the measured chi_ij,
#   3. results/T_of_phi.csv holds measured and predicted T with the relative error,
#   4. `granmix fit temperature` fits chi_ij(phi) per branch and draws T(phi) with bands:
#      results/fit.json and the figure results/T_of_phi.png (scripts/plot_temperature.py),
#   5. `granmix predict --coexistence` gives the theory-only temperatures of the coexisting
#      fluid and S1 crystal (results/coexistence.txt): which phase is hotter.
# Environment overrides: N (default 1000), TIME (10), EQUILIBRATE (5), SEED (1).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
GRANMIX_BUILD_TARGETS=granmix bash scripts/build.sh  # only the CLI: the tests build the rest
g=./build/bin/granmix
N=${N:-1000}; TIME=${TIME:-10}; EQUILIBRATE=${EQUILIBRATE:-5}; SEED=${SEED:-1}
model=(--q 0.476 --xs 0.5 --alpha 0.94 --Tb 34.175 --gamma 1)
out=results
mkdir -p "$out"
table="$out/chi_table.csv"
run=(--N "$N" --time "$TIME" --equilibrate "$EQUILIBRATE" --seed "$SEED")
# Both branches in one scan (--branch auto: a fluid start up to phi = 0.82, a perfect S1 crystal
# above), state points in parallel on the local cores; resumable (results/chi_table.csv.points).
"$g" scan "${model[@]}" "${run[@]}" --branch auto --phi 0.05,0.2,0.4,0.6,0.75,0.8,0.86,0.88,0.90 --out "$table"
for branch in fluid s1; do
  "$g" predict "${model[@]}" --chi-table "$table" --branch "$branch" --format csv -o "$out/predicted-$branch.csv"
done
# Join measured (chi table) and predicted rows by branch and phi.
awk -F, '
  FNR == 1 { file++ }
  /^#/ { next }
  file <= 2 && $1 == "phi" { next }
  file <= 2 { pred[(file == 1 ? "fluid" : "s1") "," $1] = $4 "," $2 "," $3; next }
  $1 == "branch" { print "branch,phi,T_measured,T_err,T_S_measured,T_L_measured,T_theory,T_S_theory,T_L_theory,relative_error"; next }
  {
    split(pred[$1 "," $2], p, ",")
    printf "%s,%.6g,%.6g,%.2g,%.6g,%.6g,%.6g,%.6g,%.6g,%.4f\n", $1, $2, $7, $8, $3, $5, p[1], p[2], p[3], ($7 - p[1]) / p[1]
  }' "$out/predicted-fluid.csv" "$out/predicted-s1.csv" "$table" > "$out/T_of_phi.csv"
# Fitted chi_ij(phi) per branch -> smooth T(phi) with bands; the seed's figure as a PNG.
"$g" fit temperature "${model[@]}" --table "$table" -o "$out/fit.json"
/usr/bin/python3 scripts/plot_temperature.py "$out/fit.json" "$out/T_of_phi.png"
# Theory alone (no sampler input): the fluid's lens model and the S1 crystal's s1-cell model at
# the coexistence densities granmix coexist measures at these parameters (docs/coexistence.md §4).
"$g" predict "${model[@]}" --coexistence 0.8128,0.8588 --format table -o "$out/coexistence.txt"
echo
column -s, -t "$out/T_of_phi.csv" 2>/dev/null || cat "$out/T_of_phi.csv"
echo
cat "$out/coexistence.txt"
echo
echo "wrote $out/T_of_phi.csv (measured vs predicted), $out/T_of_phi.png (figure; .svg and .pdf beside it), $out/fit.json (fits, curves),"
echo "      $out/chi_table.csv (measured chi_ij; per-point results in $out/chi_table.csv.points),"
echo "      $out/coexistence.txt (theory alone: fluid vs S1 crystal at coexistence)"
