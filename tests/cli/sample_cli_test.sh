#!/usr/bin/env bash
# `granmix sample`: bad input exits non-zero naming the flag; a small run writes
# its outputs, its chi table feeds `granmix predict`, and --resume continues a
# checkpointed run to the same result. Usage: sample_cli_test.sh GRANMIX
# shellcheck source=scratch.sh
source "$(dirname "$0")/scratch.sh"

s=(sample --time 0.2 --equilibrate 0 --sample-interval 0.05 --blocks 2)
expect_error "--phi = 0.9 is outside the allowed range [0.001, 0.82] for --init fluid" "${s[@]}" --N 200 --phi 0.9
expect_error "--phi = 0.97 is outside the allowed range" "${s[@]}" --N 200 --phi 0.97 --init s1
expect_error "--N = 1 is outside the allowed range a decimal integer in [2, 100000000]" "${s[@]}" --N 1 --phi 0.3
expect_error "--alpha = 1.5 is outside the allowed range (0, 1]" "${s[@]}" --N 200 --phi 0.3 --alpha 1.5
expect_error "--Tb = 0" "${s[@]}" --N 200 --phi 0.3 --Tb 0
expect_error "--dt = 0 is outside the allowed range [1e-6, inf)" "${s[@]}" --N 200 --phi 0.3 --dt 0
expect_error "--init = crystal" "${s[@]}" --N 200 --phi 0.3 --init crystal
expect_error "--xs = 0.3 is outside the allowed range {0.5} for --init s1" "${s[@]}" --N 200 --phi 0.8 --init s1 --xs 0.3
# x_S = 0 or 1 is one component: the absent species' numbers are left out, not reported as 0;
# an x_S that rounds a species away (x_S N < 1/2) asked for a mixture and is refused.
expect_error "--xs = 0.001 is outside the allowed range {0, 1} (one component) or [0.0025, 0.9975) for N = 200: round(x_S N) leaves no small disk" "${s[@]}" --N 200 --phi 0.3 --xs 0.001
expect_error "--xs = 0.999 is outside the allowed range {0, 1} (one component) or [0.0025, 0.9975) for N = 200: round(x_S N) leaves no large disk" "${s[@]}" --N 200 --phi 0.3 --xs 0.999
expect_error "--xs = 0.99999 is outside the allowed range {0, 1} (one component) or [2.5e-05, 0.999975) for N = 20000" dsmc --xs 0.99999 --chi 1,1,1
expect_error "--xs = 0 is outside the allowed range (0, 1) for a scan" scan --xs 0 --phi 0.3 --N 200 --out "$tmp/one.csv"
"$granmix" "${s[@]}" --N 200 --phi 0.3 --xs 0.005 > "$tmp/tracer.json" || { echo "FAIL: a one-tracer run (N_S = 1)"; failures=$((failures+1)); }
grep -q '"N_S": 1,' "$tmp/tracer.json" || { echo "FAIL: the tracer run has N_S = 1"; failures=$((failures+1)); }
"$granmix" "${s[@]}" --N 200 --phi 0.3 --xs 0 --out "$tmp/one" > "$tmp/one.json" 2> "$tmp/one.err" || { echo "FAIL: a one-component run"; failures=$((failures+1)); }
/usr/bin/python3 - "$tmp/one.json" <<'PY' || { echo "FAIL: the one-component summary"; failures=$((failures+1)); }
import json, sys
j = json.load(open(sys.argv[1]))
absent = [k for k in j if k.startswith(("T_S", "chi_SS", "chi_LS", "a2_S", "kurtosis_S"))]
ok = (j["absent_species"] == "S" and not absent and "T_L" in j and "chi_LL" in j and
      set(j["collision_frequency"]) == {"LL"} and "T_S" not in j["timeseries"])
print("" if ok else f"one-component summary: absent keys {absent}, {j.get('absent_species')}")
sys.exit(0 if ok else 1)
PY
[ ! -e "$tmp/one/chi_table.csv" ] && grep -q "no chi_table.csv" "$tmp/one.err" || { echo "FAIL: a one-component run wrote a chi table"; failures=$((failures+1)); }
"$granmix" "${s[@]}" --N 200 --phi 0.5 --init s1 > "$tmp/melt.json" 2> "$tmp/melt.err" || { echo "FAIL: s1 start at 0.5"; failures=$((failures+1)); }
grep -q "warning: the S1 start melted" "$tmp/melt.err" && grep -q '"melted_warning"' "$tmp/melt.json" ||
  { echo "FAIL: no melted warning for an S1 start at phi = 0.5"; failures=$((failures+1)); }
expect_error "--format = xml" "${s[@]}" --N 200 --phi 0.3 --format xml
expect_error "--blocks" "${s[@]}" --N 200 --phi 0.3 --blocks 1
printf 'phi = 0.3\nN = 200\ntemperature = 3\n' > "$tmp/bad.toml"
expect_error "temperature" sample --config "$tmp/bad.toml"
# An overlapping input file.
printf '2\nLattice="10 0 0 0 10 0 0 0 1" Properties=species:S:1:pos:R:3\nL 1 1 0\nL 1.5 1 0\n' > "$tmp/overlap.xyz"
expect_error "overlap" "${s[@]}" --init "$tmp/overlap.xyz"
expect_error "--resume" sample --resume "$tmp/nothing-here"

# A small good run from a TOML file with the same keys as the flags.
printf 'N = 300\nphi = 0.5\nalpha = 0.94\nTb = 25\ntime = 2\nequilibrate = 0.5\nseed = 4\nblocks = 4\n' > "$tmp/run.toml"
out=$("$granmix" sample --config "$tmp/run.toml" --out "$tmp/run" --validate) || { echo "FAIL: sample from TOML"; failures=$((failures+1)); }
for key in T_S T_S_err T_L T_L_err T T_err chi_SS chi_SS_err chi_LS chi_LL chi_SS_contact chi_LS_contact_err \
           chi_LL_contact chi_LL_route_difference Z Z_err q4 q6 psi6 F_S1 F_S1_err phi N collisions \
           collisions_per_second seed git_revision format_version; do
  grep -q "\"$key\"" <<<"$out" || { echo "FAIL: summary lacks $key"; failures=$((failures+1)); }
done
# The old key of the collision route is gone (format 2: chi_ij is the collision route).
if grep -q 'chi_[SL][SL]_collision"' <<<"$out"; then echo "FAIL: summary still has chi_*_collision keys"; failures=$((failures+1)); fi
if grep -Eqiw 'nan|inf' <<<"$out"; then echo "FAIL: NaN in the summary"; failures=$((failures+1)); fi
for f in summary.json run.json timeseries.csv profiles.csv chi_table.csv final.xyz; do
  [ -s "$tmp/run/$f" ] || { echo "FAIL: missing $tmp/run/$f"; failures=$((failures+1)); }
done
# The chi table feeds predict (at the table's own phi when --phi is not given).
pred=$("$granmix" predict --chi-table "$tmp/run/chi_table.csv" --branch fluid --format csv) \
  || { echo "FAIL: predict from the sample's chi table"; failures=$((failures+1)); }
[ "$(grep -vc '^#' <<<"$pred")" -eq 2 ] || { echo "FAIL: predict should print one row: $pred"; failures=$((failures+1)); }
# The final snapshot is a valid start.
"$granmix" "${s[@]}" --init "$tmp/run/final.xyz" >/dev/null || { echo "FAIL: restart from final.xyz"; failures=$((failures+1)); }

# Checkpoint + resume: a run restarted from its last checkpoint ends with the same summary.
common=(sample --N 300 --phi 0.5 --time 2 --equilibrate 0.5 --seed 9 --blocks 4 --checkpoint-every 0.5)
"$granmix" "${common[@]}" --out "$tmp/full" > "$tmp/full.json" || failures=$((failures+1))
# The last checkpoint of that run is at t = 2.0 (the run ends at 2.5): without its summary.json
# (as if killed while writing the results) resuming it redoes the last 0.5 time units and must
# land on the same numbers. With summary.json the run is finished: resume prints it, reruns nothing.
"$granmix" sample --resume "$tmp/full" 2>&1 >/dev/null | grep -q "has finished; nothing to resume" ||
  { echo "FAIL: a finished run with its last checkpoint was not reported finished"; failures=$((failures+1)); }
rm "$tmp/full/summary.json"
"$granmix" sample --resume "$tmp/full" > "$tmp/resumed.json" || { echo "FAIL: --resume"; failures=$((failures+1)); }
strip() { grep -v -e collisions_per_second -e production_wall_seconds "$1"; }
if ! diff <(strip "$tmp/full.json") <(strip "$tmp/resumed.json") >/dev/null; then
  echo "FAIL: resuming a finished run changed the result"; failures=$((failures+1))
fi

# --init FILE: the run's record is the file's system (N, x_S, phi), not the flags' defaults, so the
# chi table's model line gives predict the file's x_S, and a checkpointed run resumes.
"$granmix" sample --xs 0.3 --phi 0.4 --N 300 --time 0.5 --equilibrate 0.2 --blocks 2 --out x3 > /dev/null 2>&1 ||
  { echo "FAIL: the x_S = 0.3 run"; failures=$((failures+1)); }
"$granmix" sample --init x3/final.xyz --time 1 --equilibrate 0.2 --blocks 2 --checkpoint-every 0.5 --out x3b > /dev/null 2>&1 ||
  { echo "FAIL: --init x3/final.xyz"; failures=$((failures+1)); }
/usr/bin/python3 -c "
import json, sys
p = json.load(open('x3b/run.json'))['provenance']['parameters']
line = open('x3b/chi_table.csv').readline()
t = json.loads(line.split(' ', 3)[3])['parameters']
sys.exit(0 if (p['N'], p['xs'], t['N'], t['xs']) == (300, 0.3, 300, 0.3) and abs(p['phi_requested'] - 0.4) < 1e-9 else 1)" ||
  { echo "FAIL: --init FILE recorded the flags' N / x_S, not the file's: $(head -c 400 x3b/run.json)"; failures=$((failures+1)); }
expect_error "--xs = 0.5 is outside the allowed range {0.3}: the small fraction of --init x3/final.xyz" \
  sample --init x3/final.xyz --xs 0.5 --time 0.2 --equilibrate 0 --blocks 2
rm -f x3b/summary.json
"$granmix" sample --resume x3b > /dev/null 2>&1 || { echo "FAIL: resuming an --init FILE run"; failures=$((failures+1)); }

# Values that were accepted and then ignored (or recorded as given) are refused.
expect_error "--a-x = -1 is outside the allowed range [0, inf)" sample --init slab --a-x -1 --N 200 --time 0.2 --equilibrate 0
expect_error "--trajectory-every = -1 is outside the allowed range [0, inf)" sample --N 200 --time 0.2 --trajectory t.xyz --trajectory-every -1
expect_error "--max-time = -1 is outside the allowed range [0, inf)" sample --N 200 --time 0.2 --max-time -1
expect_error "--checkpoint-every = 5 is outside the allowed range (needs --out DIR)" dsmc --checkpoint-every 5

# The kick schedule (docs/sampler.md §3): a bad name is refused naming the flag and the choices;
# the record carries it; a synchronous run resumes to the same result; run.json and the
# checkpoint must agree on it.
expect_error "--kick-schedule = global is outside the allowed range staggered or synchronous" "${s[@]}" --N 200 --phi 0.3 --kick-schedule global
sync=(sample --N 300 --phi 0.5 --time 2 --equilibrate 0.5 --seed 9 --blocks 4 --checkpoint-every 0.5 --kick-schedule synchronous)
"$granmix" "${sync[@]}" --out "$tmp/sync" > "$tmp/sync.json" || { echo "FAIL: a synchronous run"; failures=$((failures+1)); }
grep -q '"kick_schedule": "synchronous"' "$tmp/sync/run.json" || { echo "FAIL: run.json lacks kick_schedule"; failures=$((failures+1)); }
grep -q '"kick_schedule": "staggered"' "$tmp/full/run.json" || { echo "FAIL: the default run's record lacks kick_schedule"; failures=$((failures+1)); }
if diff <(strip "$tmp/full.json") <(strip "$tmp/sync.json") >/dev/null; then
  echo "FAIL: the synchronous run gave the staggered run's result (the flag was ignored)"; failures=$((failures+1))
fi
rm "$tmp/sync/summary.json"
"$granmix" sample --resume "$tmp/sync" > "$tmp/sync_resumed.json" || { echo "FAIL: --resume a synchronous run"; failures=$((failures+1)); }
diff <(strip "$tmp/sync.json") <(strip "$tmp/sync_resumed.json") >/dev/null ||
  { echo "FAIL: resuming a synchronous run changed the result"; failures=$((failures+1)); }
sed -i 's/"kick_schedule": "synchronous"/"kick_schedule": "staggered"/' "$tmp/sync/run.json"
rm -f "$tmp/sync/summary.json"
expect_error "kick_schedule = synchronous in the checkpoint, staggered in run.json" sample --resume "$tmp/sync"

echo "$failures failures"
[ "$failures" -eq 0 ]
