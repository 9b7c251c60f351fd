#!/usr/bin/env bash
# `granmix scan`: a failed point is reported and does not lose the others; a
# resumed scan skips finished points and gives the same table; an MPI scan with
# 2 ranks gives the same table as the serial scan. Usage: scan_cli_test.sh GRANMIX
set -u
granmix=$(realpath "$1")
failures=0
# shellcheck source=common.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"  # expect_error
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
args=(scan --N 300 --time 1 --equilibrate 0.5 --sample-interval 0.05 --blocks 4 --phi 0.3,0.6 --branch both --seed 3)

"$granmix" "${args[@]}" --jobs 2 --out serial.csv 2> serial.log || { echo "FAIL: serial scan"; cat serial.log; failures=$((failures+1)); }
[ "$(grep -v '^#' serial.csv | tail -n +2 | wc -l)" -eq 4 ] || { echo "FAIL: expected 4 rows"; failures=$((failures+1)); }
grep -q '^fluid,0.3,' serial.csv && grep -q '^s1,0.6,' serial.csv || { echo "FAIL: rows for both branches"; failures=$((failures+1)); }
for col in branch phi T_S T_S_err T_L T_L_err T T_err chi_SS chi_SS_err chi_LS chi_LS_err chi_LL chi_LL_err q4 q4_err F_S1 F_S1_err; do
  grep -v '^#' serial.csv | head -1 | tr , '\n' | grep -qx "$col" || { echo "FAIL: column $col missing"; failures=$((failures+1)); }
done
# The table feeds predict: its fluid rows; its s1 rows (S1 starts at 0.3 and 0.6) melted, so
# they are no crystal and predict says so rather than using them.
"$granmix" predict --chi-table serial.csv --branch fluid --phi 0.45 --format csv > /dev/null || { echo "FAIL: predict from scan"; failures=$((failures+1)); }
expect_error "every s1 row melted during its run (F_S1 < 0.5 at phi = 0.3, 0.6)" predict --chi-table serial.csv --branch s1 --format csv

# --branch both above the densest fluid start: S1 only there, said on stderr, no failed point (exit 0).
"$granmix" scan --N 300 --time 0.5 --equilibrate 0.2 --sample-interval 0.05 --blocks 2 --phi 0.5,0.86 --branch both \
  --seed 3 --out both.csv 2> both.log || { echo "FAIL: --branch both past 0.82 failed"; cat both.log; failures=$((failures+1)); }
grep -q "no fluid start above phi = 0.82 (random close packing): phi = 0.86 run on the S1 branch only" both.log ||
  { echo "FAIL: no note for the fluid point left out"; cat both.log; failures=$((failures+1)); }
[ "$(grep -v '^#' both.csv | tail -n +2 | cut -d, -f1 | tr '\n' ' ')" = "fluid s1 s1 " ] ||
  { echo "FAIL: both.csv rows: $(cut -d, -f1,2 both.csv | tr '\n' ' ')"; failures=$((failures+1)); }

# Resume: everything finished -> all skipped, same table; one point lost -> only it reruns.
"$granmix" "${args[@]}" --out serial.csv 2> again.log
grep -q "0/0 points done, 0 failed, 4 skipped" again.log || grep -q "wrote serial.csv (4 of 4" again.log || { echo "FAIL: resume did not skip"; cat again.log; failures=$((failures+1)); }
cp serial.csv first.csv
rm serial.csv.points/point-00002.json
"$granmix" "${args[@]}" --out serial.csv 2> partial.log
grep -q "1/1 points done, 0 failed, 3 skipped" partial.log || { echo "FAIL: partial resume"; cat partial.log; failures=$((failures+1)); }
cmp -s first.csv serial.csv || { echo "FAIL: the resumed scan's table differs"; failures=$((failures+1)); }
# Other parameters with the same work directory are refused, not mixed.
"$granmix" "${args[@]}" --alpha 0.9 --out serial.csv 2> mixed.log && { echo "FAIL: mixed parameters accepted"; failures=$((failures+1)); }
grep -q "different scan" mixed.log || { echo "FAIL: no message for mixed parameters"; cat mixed.log; failures=$((failures+1)); }

# A failing point (fluid start above 0.82) is reported; the other rows survive; exit 3.
"$granmix" scan --N 300 --time 1 --equilibrate 0.5 --blocks 4 --phi 0.5,0.87 --branch fluid --out fail.csv 2> fail.log
rc=$?
[ "$rc" -eq 3 ] || { echo "FAIL: exit code $rc for a failed point (want 3)"; failures=$((failures+1)); }
grep -q "point fluid phi = 0.87 failed" fail.log || { echo "FAIL: failure not reported"; cat fail.log; failures=$((failures+1)); }
[ "$(grep -v '^#' fail.csv | tail -n +2 | wc -l)" -eq 1 ] || { echo "FAIL: the good point was lost"; failures=$((failures+1)); }
expect_bad() { "$granmix" "$@" 2> bad.log >/dev/null; local rc=$?; [ $rc -eq 2 ] || { echo "FAIL: granmix $* rc=$rc"; failures=$((failures+1)); }; }
expect_bad scan --phi 0.5 --branch liquid --out x.csv
expect_bad scan --out x.csv
expect_bad scan --phi-range 0.1:0.5 --out x.csv

# MPI: 2 ranks, same table as the serial scan (per-point seeds do not depend on ranks).
if command -v mpirun >/dev/null 2>&1 && "$granmix" --mpi-support 2>/dev/null | grep -q yes; then
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 \
    timeout 300 mpirun -n 2 "$granmix" "${args[@]}" --jobs 1 --out mpi.csv 2> mpi.log \
    || { echo "FAIL: mpirun scan"; cat mpi.log; failures=$((failures+1)); }
  cmp -s first.csv mpi.csv || { echo "FAIL: MPI table differs from the serial one"; diff first.csv mpi.csv | head; failures=$((failures+1)); }
else
  echo "FAIL: this build has no MPI support (scripts/setup.sh installs OpenMPI)"; failures=$((failures+1))
fi

# An S1 start far below the crystal's stability melts: the scan says so, and predict leaves the row out.
"$granmix" scan --phi 0.3 --branch s1 --N 200 --time 0.5 --equilibrate 0.5 --out melted.csv > /dev/null 2> melted.err ||
  { echo "FAIL: s1 scan at 0.3"; failures=$((failures+1)); }
grep -q "scan: note: the S1 crystal melted at phi = 0.3" melted.err || { echo "FAIL: no melting note: $(cat melted.err)"; failures=$((failures+1)); }
expect_error "every s1 row melted during its run" predict --chi-table melted.csv --branch s1 --phi 0.3

echo "$failures failures"
[ "$failures" -eq 0 ]
