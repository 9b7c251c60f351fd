#!/usr/bin/env bash
# Generated over every subcommand and every numeric flag its --help lists: a non-finite or
# subnormal value of a FLOAT flag, and a signed, fractional or hex value of an integer flag,
# exits 2 with the flag named in the house form "--flag = value is outside the allowed range".
# Usage: every_flag_bad_numbers_test.sh GRANMIX
# shellcheck source=scratch.sh
source "$(dirname "$0")/scratch.sh"
checked=0
subcommands=("predict" "hcs" "relax" "sample" "scan" "coexist" "coexist-scan" "fit chi" "fit temperature" "fit profile")
# One error message per bad input: the flag named once, "is outside the allowed range" once.
once_only() {
  local names ranges
  names=$(grep -oE -- "$2( |$|=|,)" <<< "$4" | wc -l)
  ranges=$(grep -o "is outside the allowed range" <<< "$4" | wc -l)
  if [ "$names" -gt 1 ] || [ "$ranges" -gt 1 ]; then
    echo "FAIL: granmix $1 $2 $3 names the flag $names times, the range $ranges times: $4"; failures=$((failures+1))
  fi
}
for sub in "${subcommands[@]}"; do
  # shellcheck disable=SC2086
  flags=$("$granmix" $sub --help 2>/dev/null | grep -oE '^ +--[a-zA-Z0-9-]+ (FLOAT|UINT|INT)' | sort -u)
  [ -n "$flags" ] || { echo "FAIL: no numeric flags found for $sub"; failures=$((failures+1)); continue; }
  while read -r flag type; do
    if [ "$type" = FLOAT ]; then values=(nan inf -inf 4.9e-324); else values=(-1 1.5 0x10); fi
    for v in "${values[@]}"; do
      # shellcheck disable=SC2086
      err=$(timeout 20 "$granmix" $sub "$flag" "$v" 2>&1 >/dev/null); rc=$?
      checked=$((checked+1))
      if [ "$rc" -ne 2 ] || [[ "$err" != *"$flag = $v is outside the allowed range"* && "$err" != *"Could not convert: $flag = $v"* ]]; then
        echo "FAIL: granmix $sub $flag $v -> rc=$rc: $err"; failures=$((failures+1))
      fi
      once_only "$sub" "$flag" "$v" "$err"
    done
    # A finite value far outside any range (checked by the library, not the CLI's own
    # validators): if refused, the message names the flag once and the range once.
    if [ "$type" = FLOAT ]; then v=-1e300; else v=4000000000; fi
    # shellcheck disable=SC2086
    err=$(timeout 5 "$granmix" $sub "$flag" "$v" 2>&1 >/dev/null); rc=$?
    checked=$((checked+1))
    [ "$rc" -eq 2 ] && once_only "$sub" "$flag" "$v" "$err"
  done <<< "$flags"
done
echo "$checked cases, $failures failures"
[ "$checked" -gt 300 ] || { echo "FAIL: only $checked cases"; exit 1; }
[ "$failures" -eq 0 ]
