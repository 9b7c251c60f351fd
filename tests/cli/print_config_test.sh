#!/usr/bin/env bash
# `granmix SUB --print-config` prints a TOML template of SUB's flags that `--config` reads
# back: for every subcommand the template parses and is accepted key by key, and for
# predict the template of the defaults gives the same result as no template at all.
# Usage: print_config_test.sh GRANMIX
# shellcheck source=scratch.sh
source "$(dirname "$0")/scratch.sh"
for sub in predict hcs relax sample scan coexist coexist-scan "fit chi" "fit temperature" "fit profile"; do
  name=${sub// /-}
  # shellcheck disable=SC2086
  if ! "$granmix" $sub --print-config > "$name.toml" 2> err.txt; then
    echo "FAIL: granmix $sub --print-config: $(cat err.txt)"; failures=$((failures+1)); continue
  fi
  keys=$(grep -cE '^(# )?[A-Za-z][A-Za-z0-9-]* =' "$name.toml")
  [ "$keys" -ge 3 ] || { echo "FAIL: granmix $sub --print-config has $keys keys"; failures=$((failures+1)); }
  # Every key is one of SUB's flags (else --config says "unknown key"); --help stops before running.
  # shellcheck disable=SC2086
  if "$granmix" $sub --config "$name.toml" --help > /dev/null 2> err.txt; then :; else
    grep -q "unknown key\|TOML" err.txt && { echo "FAIL: granmix $sub --config of its own template: $(cat err.txt)"; failures=$((failures+1)); }
  fi
  if grep -q "unknown key" err.txt; then echo "FAIL: $sub: $(cat err.txt)"; failures=$((failures+1)); fi
  echo "ok: granmix $sub --print-config ($keys keys)"
done
# The defaults' template changes nothing.
"$granmix" predict --phi 0.5 > plain.json || failures=$((failures+1))
"$granmix" predict --config predict.toml --phi 0.5 > templated.json || { echo "FAIL: predict --config template"; failures=$((failures+1)); }
cmp -s plain.json templated.json || { echo "FAIL: predict with its default template differs"; diff plain.json templated.json | head; failures=$((failures+1)); }
# And a changed value in the template is used.
sed 's/^alpha = .*/alpha = 0.8/' predict.toml > changed.toml
"$granmix" predict --config changed.toml --phi 0.5 | grep -q '"alpha_SS": 0.8' || { echo "FAIL: alpha from the template not used"; failures=$((failures+1)); }
# Every subcommand that takes --config says so in its --help.
for sub in predict hcs relax sample scan coexist coexist-scan analyze dsmc "fit chi" "fit temperature" "fit profile"; do
  # shellcheck disable=SC2086
  "$granmix" $sub --help | grep -q -- "--config" || { echo "FAIL: $sub --help does not list --config"; failures=$((failures+1)); }
done
echo "$failures failures"
[ "$failures" -eq 0 ]
