#!/usr/bin/env bash
# Time to answer (issue 17, docs/sampler.md §6a): `granmix sample --target-error E` at the
# seed's parameters (q 0.476, x_S 0.5, alpha 0.94, T_b 34.175, gamma 1) over the main job's nine
# phi (fluid 0.05-0.8 from a fluid start, S1 0.86-0.90 from the crystal), one point at a time on
# one core. Prints a Markdown table: the production time the rule chose, the equilibration it
# detected, the achieved relative errors, whether the target was reached, and the wall seconds.
# Usage: bench/target_error_time.sh [GRANMIX]; env N (10000), TARGET (0.003), SEED (1),
# TARGET_KEYS ("" = all five keys, chi_SS dropped on S1; e.g. "T_S T_L" for temperatures only),
# EXTRA (more sample flags, e.g. "--kick-schedule synchronous").
set -euo pipefail
g=${1:-build/bin/granmix}
N=${N:-10000}; TARGET=${TARGET:-0.003}; SEED=${SEED:-1}
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
targets=(--target-error "$TARGET")
if [ -n "${TARGET_KEYS:-}" ]; then
  targets=(); for k in $TARGET_KEYS; do targets+=(--target "$k=$TARGET"); done
fi
echo "N = $N, target $TARGET on ${TARGET_KEYS:-T_S T_L chi_SS chi_LS chi_LL} ${EXTRA:-}; granmix $("$g" --version 2>/dev/null | head -1)"
echo
echo "| branch | phi | production | t0 | T_S err | T_L err | chi_SS err | chi_LS err | chi_LL err | reached | wall s |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for point in fluid:0.05 fluid:0.2 fluid:0.4 fluid:0.6 fluid:0.75 fluid:0.8 s1:0.86 s1:0.88 s1:0.90; do
  branch=${point%%:*}; phi=${point##*:}
  init=(); [ "$branch" = s1 ] && init=(--init s1)
  point_targets=("${targets[@]}")
  # The S1 crystal has (almost) no S-S contacts: chi_SS there is 0 +- a few defects, not a
  # quantity to measure to 0.3 % (the rule counts chi = 0 +- 0 as met, not 0.001 +- 0.0003).
  if [ "$branch" = s1 ] && [ -z "${TARGET_KEYS:-}" ]; then point_targets+=(--target chi_SS=0); fi
  start=$(date +%s.%N)
  "$g" sample --q 0.476 --xs 0.5 --alpha 0.94 --Tb 34.175 --gamma 1 --N "$N" --phi "$phi" "${init[@]}" \
    --equilibrate 2 --time 4 --blocks 8 --max-time 400 "${point_targets[@]}" --seed "$SEED" ${EXTRA:-} --out "$work/$branch-$phi" \
    > /dev/null 2> "$work/err"
  end=$(date +%s.%N)
  /usr/bin/python3 - "$work/$branch-$phi/summary.json" "$branch" "$phi" "$start" "$end" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); t = j["target"]; k = t["keys"]
e = lambda key: f"{100 * k[key]['relative_error']:.2f} %"
print(f"| {sys.argv[2]} | {sys.argv[3]} | {t['production_time']:g} | {t['equilibration_time']:g} | {e('T_S')} | {e('T_L')} | "
      f"{e('chi_SS') if j['chi_SS'] > 0 else '—'} | {e('chi_LS')} | {e('chi_LL')} | {'yes' if t['reached'] else 'NO'} | "
      f"{float(sys.argv[5]) - float(sys.argv[4]):.1f} |")
PY
done
