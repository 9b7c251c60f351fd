#!/usr/bin/env bash
# Bad input to `granmix predict` (and hcs/relax) must exit non-zero with a
# message naming the flag, the value and the allowed range; good input must
# print a converged steady state. Usage: predict_cli_test.sh GRANMIX DATA_DIR
set -u
granmix=$1
data=$2
failures=0

source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

p=(predict)
expect_error "--phi = 0 is outside the allowed range (0, 0.84)" "${p[@]}" --phi 0
expect_error "--phi = -0.2" "${p[@]}" --phi -0.2
expect_error "--phi = 0.9 is outside the allowed range (0, 0.84) for chi model 'lens'" "${p[@]}" --phi 0.9
expect_error "--phi = 0.85" "${p[@]}" --phi 0.85 --chi-model henderson
expect_error "--phi = 1 is outside the allowed range (0, 1)" "${p[@]}" --phi 1 --chi 1,1,1
expect_error "--alpha = 1.2 is outside the allowed range (0, 1]" "${p[@]}" --phi 0.1 --alpha 1.2
expect_error "--alpha = 0 is outside the allowed range (0, 1]" "${p[@]}" --phi 0.1 --alpha 0
expect_error "--alpha-ls = -0.5" "${p[@]}" --phi 0.1 --alpha-ls -0.5
expect_error "--q = 1.5 is outside the allowed range (0, 1]" "${p[@]}" --phi 0.1 --q 1.5
expect_error "--q = 0 is outside" "${p[@]}" --phi 0.1 --q 0
expect_error "--xs = 1.1 is outside the allowed range [0, 1]" "${p[@]}" --phi 0.1 --xs 1.1
expect_error "--xs = -0.1" "${p[@]}" --phi 0.1 --xs -0.1
expect_error "--Tb = 0 is outside the allowed range (0, inf)" "${p[@]}" --phi 0.1 --Tb 0
expect_error "--Tb = -3" "${p[@]}" --phi 0.1 --Tb -3
expect_error "--gamma = -1 is outside the allowed range [0, inf)" "${p[@]}" --phi 0.1 --gamma -1
expect_error "gamma = 0: no energy input" "${p[@]}" --phi 0.1 --gamma 0
expect_error "--mass-ratio = -1" "${p[@]}" --phi 0.1 --mass-ratio -1
expect_error "--sigma-ls = 0.2 is outside the allowed range [q, 1]" "${p[@]}" --phi 0.1 --sigma-ls 0.2
expect_error "--chi = 1,-1,1 is outside the allowed range three values chi_SS,chi_LS,chi_LL each in [0, inf)" "${p[@]}" --phi 0.1 --chi 1,-1,1
expect_error "--chi = 1,1 is outside the allowed range 3 comma-separated" "${p[@]}" --phi 0.1 --chi 1,1
expect_error "--chi = a,b,c" "${p[@]}" --phi 0.1 --chi a,b,c
expect_error "exactly one of --chi, --chi-model, --chi-table" "${p[@]}" --phi 0.1 --chi 1,1,1 --chi-model henderson
expect_error "--chi-model = carnahan" "${p[@]}" --phi 0.1 --chi-model carnahan
expect_error "--solver = broyden is outside the allowed range {newton, gsl, kinsol}" "${p[@]}" --phi 0.1 --solver broyden
expect_error "--format = xml" "${p[@]}" --phi 0.1 --format xml
expect_error "--driving = vibrated" "${p[@]}" --phi 0.1 --driving vibrated
expect_error "--phi-range = 0.1:0.5" "${p[@]}" --phi-range 0.1:0.5
expect_error "--phi-range = 0.1:0.5:0" "${p[@]}" --phi-range 0.1:0.5:0
expect_error "--phi = missing" "${p[@]}"
expect_error "white-noise thermostat without dissipative collisions" "${p[@]}" --phi 0.1 --alpha 1 --driving white-noise
expect_error "missing column 'chi_LS'" "${p[@]}" --phi 0.15 --chi-table "$data/chi_table_missing_column.csv"
expect_error "chi_table_not_a_number.csv:3: column 'chi_LL' holds 'abc'" "${p[@]}" --phi 0.15 --chi-table "$data/chi_table_not_a_number.csv"
expect_error "--phi = 0.8 is outside the allowed range [0.1, 0.7]" "${p[@]}" --phi 0.8 --chi-table "$data/chi_table_two_branches.csv" --branch fluid
expect_error "--branch = fluid is outside the allowed range (not with --chi: constant values have no branch)" "${p[@]}" --phi 0.1 --chi 1,1,1 --branch fluid
expect_error "--branch = crystal is outside the allowed range {fluid, s1}" "${p[@]}" --phi 0.1 --branch crystal
expect_error "--phi = 0.8 is outside the allowed range [0.84, 0.96335" "${p[@]}" --phi 0.8 --branch s1
expect_error "--xs = 0.6 is outside the allowed range {0.5} for chi model 's1-cell'" "${p[@]}" --phi 0.88 --branch s1 --xs 0.6
expect_error "--coexistence = 0.86,0.83 is outside the allowed range phi_liq,phi_sol with 0 < phi_liq < phi_sol < 1" "${p[@]}" --coexistence 0.86,0.83
expect_error "--phi = 0.85 is outside the allowed range (0, 0.84) for chi model 'lens'" "${p[@]}" --coexistence 0.85,0.9
expect_error "Could not convert" "${p[@]}" --phi abc
expect_error "--phi = 0.9" hcs --phi 0.9
expect_error "--times = 1:2" relax --phi 0.1 --times 1:2

# Good input: converged JSON with the documented keys, no NaN anywhere.
out=$("$granmix" predict --phi 0.1 --chi 1,1,1 --format json) || { echo "FAIL: predict --phi 0.1 --chi 1,1,1"; failures=$((failures+1)); }
for key in '"phi"' '"T_S"' '"T_L"' '"T"' '"T_ratio"' '"chi_SS"' '"chi_LS"' '"chi_LL"' '"converged": true' '"git_revision"' '"version"' '"parameters"'; do
  [[ "$out" == *$key* ]] || { echo "FAIL: JSON lacks $key"; failures=$((failures+1)); }
done
if grep -Eqiw 'nan|inf' <<<"$out"; then echo "FAIL: NaN in output"; failures=$((failures+1)); fi
# The s1 branch of a two-branch table drives predict at crystal densities.
"$granmix" predict --phi 0.87 --chi-table "$data/chi_table_two_branches.csv" --branch s1 --format csv >/dev/null \
  || { echo "FAIL: predict with an s1 table"; failures=$((failures+1)); }
# --output writes the file atomically and leaves no temporary behind.
tmp=$(mktemp -d)
"$granmix" predict --phi-range 0.1:0.5:5 --format csv -o "$tmp/curve.csv" || failures=$((failures+1))
[ "$(grep -vc '^#' "$tmp/curve.csv")" -eq 6 ] || { echo "FAIL: curve.csv should hold a header and 5 rows"; failures=$((failures+1)); }
[ "$(ls "$tmp" | wc -l)" -eq 1 ] || { echo "FAIL: temporary files left in $tmp"; failures=$((failures+1)); }
rm -rf "$tmp"

# A chi model used beyond its validation says so: on stderr (once per caveat) and per point.
warn_dir=$(mktemp -d)
"$granmix" predict --phi-range 0.5:0.8:4 > "$warn_dir/out.json" 2> "$warn_dir/err.txt" || failures=$((failures+1))
grep -q "warning: chi model 'lens' at phi = 0.7 .. 0.8 (2 points): phi > 0.65" "$warn_dir/err.txt" ||
  { echo "FAIL: no lens warning beyond 0.65: $(cat "$warn_dir/err.txt")"; failures=$((failures+1)); }
/usr/bin/python3 -c "
import json, sys
rows = json.load(open(sys.argv[1]))
sys.exit(0 if [('chi_warning' in r) for r in rows] == [False, False, True, True] else 1)" "$warn_dir/out.json" ||
  { echo "FAIL: chi_warning on the points beyond 0.65 only"; failures=$((failures+1)); }
"$granmix" predict --phi 0.5 > /dev/null 2> "$warn_dir/err.txt"
[ ! -s "$warn_dir/err.txt" ] || { echo "FAIL: a warning inside the validated range: $(cat "$warn_dir/err.txt")"; failures=$((failures+1)); }
rm -rf "$warn_dir"

# relax records the contact values its whole relaxation used, as predict evaluates them at that phi.
relax_dir=$(mktemp -d)
"$granmix" relax --phi 0.3 --from-Tb 50 --times 0:1:2 --format json > "$relax_dir/relax.json" || failures=$((failures+1))
"$granmix" predict --phi 0.3 > "$relax_dir/predict.json" || failures=$((failures+1))
/usr/bin/python3 -c "
import json, sys
p = json.load(open(sys.argv[1]))['provenance']['parameters']
q = json.load(open(sys.argv[2]))
ok = p.get('chi_model') == 'lens' and 'chi_validity' in p and all(p.get(k) == q[k] for k in ('chi_SS', 'chi_LS', 'chi_LL'))
sys.exit(0 if ok else 1)" "$relax_dir/relax.json" "$relax_dir/predict.json" ||
  { echo "FAIL: relax's provenance lacks its chi model or values"; failures=$((failures+1)); }
rm -rf "$relax_dir"

# A table of both branches (scan --branch auto) without --branch: the branch whose rows span the phi.
two="$data/chi_table_two_branches.csv"
"$granmix" predict --phi 0.4 --chi-table "$two" --format csv > auto_fluid.csv || { echo "FAIL: predict --phi 0.4 on a two-branch table"; failures=$((failures+1)); }
"$granmix" predict --phi 0.4 --chi-table "$two" --branch fluid --format csv > explicit_fluid.csv
[ "$(tail -n 1 auto_fluid.csv)" = "$(tail -n 1 explicit_fluid.csv)" ] || { echo "FAIL: phi 0.4 did not read the fluid rows"; failures=$((failures+1)); }
"$granmix" predict --phi 0.87 --chi-table "$two" --format csv > auto_s1.csv || { echo "FAIL: predict --phi 0.87 on a two-branch table"; failures=$((failures+1)); }
"$granmix" predict --phi 0.87 --chi-table "$two" --branch s1 --format csv > explicit_s1.csv
[ "$(tail -n 1 auto_s1.csv)" = "$(tail -n 1 explicit_s1.csv)" ] || { echo "FAIL: phi 0.87 did not read the s1 rows"; failures=$((failures+1)); }
expect_error "holds both branches (fluid 0.1 .. 0.7; s1 0.86 .. 0.9) and neither spans" predict --phi 0.8 --chi-table "$two"
expect_error "choose one with --branch" predict --chi-table "$two"

echo "$failures failures"
[ "$failures" -eq 0 ]
