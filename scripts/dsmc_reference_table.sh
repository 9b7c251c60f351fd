#!/usr/bin/env bash
# Makes the DSMC-vs-theory table of docs/dsmc.md §5: for each mixture, `granmix dsmc`
# (Boltzmann, chi = 1) beside `granmix predict --sonine` and the Maxwellian `predict`,
# at gamma = 1, T_b = 25, phi = 0.1. Usage: scripts/dsmc_reference_table.sh [path/to/granmix] [N] [time]
set -euo pipefail
GRANMIX=${1:-build/bin/granmix}
N=${2:-20000}
TIME=${3:-100}
PY=/usr/bin/python3
rows=(
  "seed, alpha 0.94|--alpha 0.94"
  "seed, alpha 0.85|--alpha 0.85"
  "mass ratio 4|--q 0.5 --mass-ratio 0.25 --alpha 0.8"
  "mass ratio 10|--xs 0.3 --mass-ratio 0.1 --alpha 0.9"
  "additive, q 0.6|--q 0.6 --xs 0.6 --additive --alpha 0.7"
  "seed, alpha 0.5|--alpha 0.5"
)
echo "| mixture | DSMC T_S | DSMC T_L | Sonine T_S | Sonine T_L | Maxwell T_S | Maxwell T_L | DSMC a2_S | DSMC a2_L | Sonine a2_S | Sonine a2_L |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for row in "${rows[@]}"; do
  name=${row%%|*}
  flags=${row#*|}
  # shellcheck disable=SC2086
  d=$("$GRANMIX" dsmc --phi 0.1 --chi 1,1,1 --N "$N" --time "$TIME" $flags)
  # shellcheck disable=SC2086
  s=$("$GRANMIX" predict --phi 0.1 --chi 1,1,1 --sonine $flags)
  "$PY" - "$name" "$d" "$s" <<'PYEOF'
import json, sys
name, d, s = sys.argv[1], json.loads(sys.argv[2]), json.loads(sys.argv[3])
f = lambda key, k=4: f"{d[key]:.{k}f}({d[key + '_err']:.{k}f})"
print(f"| {name} | {f('T_S')} | {f('T_L')} | {s['T_S']:.4f} | {s['T_L']:.4f} | {s['maxwellian']['T_S']:.4f} | "
      f"{s['maxwellian']['T_L']:.4f} | {f('a2_S', 4)} | {f('a2_L', 4)} | {s['a2_S']:.4f} | {s['a2_L']:.4f} |")
PYEOF
done
echo
echo "| cooling, seed geometry | DSMC T_S/T_L | Sonine | Maxwell | DSMC a2_S | DSMC a2_L | Sonine a2_S | Sonine a2_L |"
echo "|---|---|---|---|---|---|---|---|"
for alpha in 0.9 0.75 0.6; do
  d=$("$GRANMIX" dsmc --cooling --alpha "$alpha" --phi 0.1 --chi 1,1,1 --N "$N" --equilibrate 30 --time $((3 * TIME)))
  s=$("$GRANMIX" hcs --alpha "$alpha" --phi 0.1 --chi 1,1,1 --sonine)
  "$PY" - "$alpha" "$d" "$s" <<'PYEOF'
import json, sys
alpha, d, s = sys.argv[1], json.loads(sys.argv[2]), json.loads(sys.argv[3])
f = lambda key: f"{d[key]:.4f}({d[key + '_err']:.4f})"
print(f"| alpha = {alpha} | {f('T_ratio')} | {s['T_ratio']:.4f} | {s['maxwellian']['T_ratio']:.4f} | {f('a2_S')} | "
      f"{f('a2_L')} | {s['a2_S']:.4f} | {s['a2_L']:.4f} |")
PYEOF
done
