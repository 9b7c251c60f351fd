#!/usr/bin/env bash
# Issue 16, items 5a and 6 (part): outputs never replace what is not a regular file (a FIFO
# is written through, a symlink's target is written and the link kept, a device node is
# written through); integer flags are decimal and bounded (no wrap, no octal); non-finite,
# denormal or bias-breaking values of aspect, dt, sample-interval exit 2 naming the flag.
# Usage: output_and_input_safety_test.sh GRANMIX
# shellcheck source=scratch.sh
source "$(dirname "$0")/scratch.sh"

# A FIFO: written through (a reader gets the JSON), still a FIFO afterwards.
mkfifo "$tmp/fifo"
cat "$tmp/fifo" > "$tmp/from_fifo" &
reader=$!
timeout 20 "$granmix" predict --phi 0.1 -o "$tmp/fifo" || { echo "FAIL: predict -o FIFO"; failures=$((failures+1)); }
wait $reader
[ -p "$tmp/fifo" ] || { echo "FAIL: the FIFO was replaced"; failures=$((failures+1)); }
grep -q '"T_S"' "$tmp/from_fifo" || { echo "FAIL: nothing came through the FIFO"; failures=$((failures+1)); }
# A symlink (dangling, relative): its target is written, the link stays a link.
ln -s target.json "$tmp/link.json"
"$granmix" predict --phi 0.1 -o "$tmp/link.json" || { echo "FAIL: predict -o symlink"; failures=$((failures+1)); }
[ -L "$tmp/link.json" ] || { echo "FAIL: the symlink was replaced"; failures=$((failures+1)); }
grep -q '"T_S"' "$tmp/target.json" || { echo "FAIL: the symlink's target was not written"; failures=$((failures+1)); }
# A device node in the scratch directory (needs root for mknod; /dev/full is ENOSPC).
if mknod "$tmp/full" c 1 7 2>/dev/null; then
  expect_error "$tmp/full: write failed (No space left on device)" predict --phi 0.1 -o "$tmp/full"
  [ -c "$tmp/full" ] || { echo "FAIL: the device node was replaced"; failures=$((failures+1)); }
  mknod "$tmp/null" c 1 3
  "$granmix" predict --phi 0.1 -o "$tmp/null" || { echo "FAIL: predict -o a null device"; failures=$((failures+1)); }
  [ -c "$tmp/null" ] || { echo "FAIL: the null device was replaced"; failures=$((failures+1)); }
else
  echo "skip: mknod needs root"
fi
expect_error "is a directory" predict --phi 0.1 -o "$tmp"

# Integers: decimal, bounded, no wrap, no octal.
s=(sample --N 200 --phi 0.3 --time 0.5 --equilibrate 0.1 --blocks 2)
expect_error "--seed = -1 is outside the allowed range a decimal integer in [0, 18446744073709551615]" "${s[@]}" --seed -1
expect_error "--seed = 18446744073709551616 is outside the allowed range" "${s[@]}" --seed 18446744073709551616
expect_error "--seed = 1e23 is outside the allowed range" "${s[@]}" --seed 1e23
expect_error "--N = 0500 is outside the allowed range a decimal integer in [2, 100000000]" sample --N 0500 --phi 0.3
expect_error "--blocks = 1 is outside the allowed range a decimal integer in [2, 1000000]" "${s[@]}" --blocks 1
expect_error "--jobs = -2 is outside the allowed range" scan --phi 0.3 --jobs -2 --out "$tmp/x.csv"
expect_error "--replicas = 0x10 is outside the allowed range" coexist --replicas 0x10
# Physical scales: finite, not denormal, within the documented limits.
expect_error "--aspect = inf is outside the allowed range (finite numbers, not subnormal)" "${s[@]}" --aspect inf
expect_error "--aspect = 1e+06 is outside the allowed range [0.01, 100]" "${s[@]}" --aspect 1e6
expect_error "--dt = 4.9e-324 is outside the allowed range (finite numbers, not subnormal)" "${s[@]}" --dt 4.9e-324
expect_error "--dt = 0.5 is outside the allowed range (0, 0.01/gamma] = (0, 0.01]" "${s[@]}" --dt 0.5
expect_error "--dt = 1e-09 is outside the allowed range [1e-6, inf)" "${s[@]}" --dt 1e-9
expect_error "--sample-interval = 1e-300 is outside the allowed range [1e-6, time] = [1e-6, 0.5]" "${s[@]}" --sample-interval 1e-300
expect_error "--time = inf" sample --N 200 --phi 0.3 --time inf
"$granmix" "${s[@]}" --dt 0.05 --allow-large-dt > /dev/null || { echo "FAIL: --allow-large-dt"; failures=$((failures+1)); }
# Values that made NaN or null in outputs: refused before running.
expect_error "--Tb = 1e-200 is outside the allowed range [1e-100, 1e100] for the sampler" "${s[@]}" --Tb 1e-200
printf 'phi,chi_SS,chi_SS_err,chi_LS,chi_LS_err,chi_LL,chi_LL_err\n0.1,1e300,1e298,1,0.01,1,0.01\n0.2,2,0.01,2,0.01,2,0.01\n0.3,3,0.01,3,0.01,3,0.01\n' > "$tmp/big.csv"
expect_error "big.csv:2: column 'chi_SS' = 1e+300 is outside [0, 1e6] (a contact value)" fit chi --table "$tmp/big.csv" --branch fluid

# Silent traps made explicit: a foreign checkpoint, flags with --resume, bath flags for hcs,
# and --validate saying what it checked.
c=(sample --N 300 --phi 0.5 --time 1 --equilibrate 0.2 --blocks 2 --checkpoint-every 0.5)
"$granmix" "${c[@]}" --seed 1 --out "$tmp/ra" > /dev/null || failures=$((failures+1))
"$granmix" "${c[@]}" --seed 2 --out "$tmp/rb" > /dev/null || failures=$((failures+1))
cp "$tmp/rb/checkpoint.bin" "$tmp/ra/checkpoint.bin"
rm "$tmp/ra/summary.json" "$tmp/rb/summary.json"  # as if killed after the last checkpoint: resumable
expect_error "the checkpoint is not the run of $tmp/ra/run.json (seed = 2 in the checkpoint, 1 in run.json)" sample --resume "$tmp/ra"
expect_error "--time = given with --resume" sample --resume "$tmp/rb" --time 40
# The exit codes README.md promises: a corrupted checkpoint is a bad input (2), not a failed run (3);
# an output directory that cannot be made is an output not written (4), not "other" (1).
printf 'garbage' | dd of="$tmp/rb/checkpoint.bin" bs=1 seek=100 conv=notrunc 2>/dev/null
"$granmix" sample --resume "$tmp/rb" > /dev/null 2> "$tmp/err"; rc=$?
{ [ "$rc" -eq 2 ] && grep -q "checkpoint checksum mismatch (corrupted)" "$tmp/err"; } ||
  { echo "FAIL: a corrupted checkpoint exited $rc: $(cat "$tmp/err")"; failures=$((failures+1)); }
for sub in "sample --N 100 --time 0.5 --equilibrate 0.1" "dsmc --N 500 --time 1 --equilibrate 0.5"; do
  # shellcheck disable=SC2086
  "$granmix" $sub --out /dev/null/x > /dev/null 2> "$tmp/err"; rc=$?
  { [ "$rc" -eq 4 ] && grep -q "/dev/null/x: cannot create the run directory (Not a directory)" "$tmp/err"; } ||
    { echo "FAIL: $sub --out /dev/null/x exited $rc: $(cat "$tmp/err")"; failures=$((failures+1)); }
done
expect_error "--Tb = given is outside the allowed range (none: hcs is free cooling without a bath" hcs --phi 0.2 --Tb 30
expect_error "--gamma = given" hcs --phi 0.2 --gamma 2
out=$("$granmix" sample --N 300 --phi 0.5 --time 0.5 --equilibrate 0.1 --blocks 2 --validate)
grep -q '"overlapping_pairs": 0' <<<"$out" && grep -q '"pairs_checked": 44850' <<<"$out" \
  || { echo "FAIL: --validate does not report what it checked"; failures=$((failures+1)); }
# Two processes on one output: the second is refused (an flock the kernel drops with the process).
"$granmix" scan --N 1000 --phi 0.7,0.75 --branch fluid --time 200 --jobs 1 --out "$tmp/busy.csv" 2>/dev/null &
first=$!
for _ in $(seq 50); do [ -e "$tmp/busy.csv.points/lock" ] && break; sleep 0.1; done
expect_error "the scan output $tmp/busy.csv is in use by another granmix process" scan --N 300 --phi 0.3 --branch fluid --time 1 --out "$tmp/busy.csv"
kill "$first"; wait "$first" 2>/dev/null
"$granmix" scan --N 300 --phi 0.3 --branch fluid --time 0.3 --equilibrate 0.1 --blocks 2 --out "$tmp/busy.csv" 2>/dev/null \
  || { echo "FAIL: the lock outlived the killed scan"; failures=$((failures+1)); }

# A start file fixes N and phi; free cooling says it is not a steady state.
"$granmix" sample --N 300 --phi 0.5 --time 0.3 --equilibrate 0.1 --blocks 2 --out "$tmp/start" > /dev/null || failures=$((failures+1))
expect_error "--N = 400 is outside the allowed range {300}: the disks of --init" sample --init "$tmp/start/final.xyz" --N 400 --time 0.3
expect_error "--phi = 0.6 is outside the allowed range {0.5" sample --init "$tmp/start/final.xyz" --phi 0.6 --time 0.3
"$granmix" sample --init "$tmp/start/final.xyz" --N 300 --time 0.3 --equilibrate 0.1 --blocks 2 > /dev/null \
  || { echo "FAIL: --init FILE with its own N"; failures=$((failures+1)); }
out=$("$granmix" sample --N 300 --phi 0.3 --gamma 0 --alpha 0.9 --time 0.5 --equilibrate 0.1 --blocks 2 2> "$tmp/cool.log")
grep -q '"stationary": false' <<<"$out" && grep -q "free cooling" "$tmp/cool.log" \
  || { echo "FAIL: free cooling not flagged"; failures=$((failures+1)); }
grep -q '"stationary": true' <<<"$("$granmix" "${s[@]}")" || { echo "FAIL: a bath run is stationary"; failures=$((failures+1)); }
echo "$failures failures"
[ "$failures" -eq 0 ]
