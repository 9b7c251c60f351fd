#!/usr/bin/env bash
# A full disk (a small tmpfs; needs root to mount, else the test is skipped with exit 77):
#  1. a run whose periodic checkpoint hits ENOSPC stops with exit 4 and a message naming the
#     file and "No space left on device"; the previous checkpoint is intact, no temp file is
#     left, and once space is freed `--resume` finishes the run bit-identical to an
#     uninterrupted one;
#  2. `predict -o` over an existing output on the full disk exits 4 and leaves the old file.
# Usage: full_disk_test.sh GRANMIX
# shellcheck source=scratch.sh
source "$(dirname "$0")/scratch.sh"
mkdir disk
if ! mount -t tmpfs -o size=4m tmpfs disk 2>/dev/null; then
  echo "skip: cannot mount a tmpfs here (needs root)"
  exit 77
fi
trap 'keep_rc=$?; umount "$tmp/disk" 2>/dev/null; (exit $keep_rc); finish_scratch' EXIT
run=(--N 800 --phi 0.5 --alpha 0.9 --Tb 2 --equilibrate 0.5 --time 30 --sample-interval 0.05 --blocks 2 --seed 3
     --checkpoint-every 0.25)
"$granmix" sample "${run[@]}" --out reference > /dev/null || { echo "FAIL: the reference run"; exit 1; }
"$granmix" sample "${run[@]}" --out disk/run > /dev/null 2> err.txt &
pid=$!
for _ in $(seq 400); do [ -e disk/run/checkpoint.bin ] && break; sleep 0.01; done
[ -e disk/run/checkpoint.bin ] || { echo "FAIL: no checkpoint appeared"; exit 1; }
cp disk/run/checkpoint.bin saved.bin  # the checkpoint as it was when the disk filled
dd if=/dev/zero of=disk/filler bs=4k 2> /dev/null || true  # fills the disk (ENOSPC ends dd)
wait "$pid"; rc=$?
if [ "$rc" -eq 0 ]; then
  echo "note: the run finished before the disk filled; nothing to check"
else
  [ "$rc" -eq 4 ] || { echo "FAIL: exit $rc on a full disk, expected 4: $(cat err.txt)"; failures=$((failures+1)); }
  grep -q "No space left on device" err.txt || { echo "FAIL: no errno text: $(cat err.txt)"; failures=$((failures+1)); }
  grep -q "disk/run/" err.txt || { echo "FAIL: the file is not named: $(cat err.txt)"; failures=$((failures+1)); }
  ls disk/run | grep -q '\.tmp' && { echo "FAIL: a temp file left on the full disk: $(ls disk/run)"; failures=$((failures+1)); }
  # The checkpoint on disk is a whole one (the one saved, or a later one written before the
  # disk filled): it resumes once there is space again, to the uninterrupted run's result.
  rm -f disk/filler
  "$granmix" sample --resume disk/run > /dev/null 2> err2.txt || { echo "FAIL: resume after the full disk: $(cat err2.txt)"; failures=$((failures+1)); }
  cmp -s reference/final.xyz disk/run/final.xyz || { echo "FAIL: the resumed run differs from the uninterrupted one"; failures=$((failures+1)); }
  echo "ok: full disk -> exit 4: $(head -c 300 err.txt)"
fi
# 2. An existing output is kept when the new one cannot be written.
rm -rf disk/run
"$granmix" predict --phi 0.3 -o disk/out.json || { echo "FAIL: predict"; failures=$((failures+1)); }
cp disk/out.json before.json
dd if=/dev/zero of=disk/filler bs=4k 2> /dev/null || true
"$granmix" predict --phi-range 0.1:0.7:400 -o disk/out.json 2> err3.txt > /dev/null; rc=$?
[ "$rc" -eq 4 ] || { echo "FAIL: predict -o on a full disk exited $rc: $(cat err3.txt)"; failures=$((failures+1)); }
cmp -s before.json disk/out.json || { echo "FAIL: the old output was damaged"; failures=$((failures+1)); }
ls disk | grep -q '\.tmp' && { echo "FAIL: a temp file left: $(ls disk)"; failures=$((failures+1)); }
grep -q "No space left on device" err3.txt && echo "ok: predict -o on a full disk -> exit 4: $(cat err3.txt)"
rm -f disk/filler
echo "$failures failures"
[ "$failures" -eq 0 ]
