#!/usr/bin/env bash
# Chi tables carry their model (docs/fitting.md §1, chi-table format 2):
#  - predict --chi-table takes alpha, T_b, gamma, q, ... from the table's model line;
#  - a model flag that contradicts the table is refused naming both values, unless
#    --override-table-model;
#  - the phi a run printed matches its one-row table (tolerance 1e-9);
#  - chi_ij is the collision route in summary.json and in the table alike, the contact
#    route is chi_ij_contact; a format-1 table (before tables carried their model) is refused.
# Usage: table_model_cli_test.sh GRANMIX
set -u
granmix=$1
failures=0
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

# A run far from predict's defaults (alpha 0.94, T_b 25).
"$granmix" sample --N 400 --phi 0.6 --alpha 0.8 --Tb 34.175 --time 3 --equilibrate 1 --blocks 4 --seed 3 \
  --out "$tmp/run" > "$tmp/summary.json" || { echo "FAIL: sample"; failures=$((failures+1)); }
table="$tmp/run/chi_table.csv"
head -c 40 "$table" | grep -q '^# granmix-chi-table 2 ' || { echo "FAIL: no model line in $table"; failures=$((failures+1)); }
phi=$($py -c "import json; print(repr(json.load(open('$tmp/summary.json'))['phi']))")
# Model from the table: the same T as predict with the run's flags repeated.
"$granmix" predict --chi-table "$table" --phi "$phi" > "$tmp/from_table.json" || { echo "FAIL: predict at the printed phi $phi"; failures=$((failures+1)); }
"$granmix" predict --chi-table "$table" --phi "$phi" --alpha 0.8 --Tb 34.175 > "$tmp/flags.json" || { echo "FAIL: predict with agreeing flags"; failures=$((failures+1)); }
"$granmix" predict --chi-table "$table" --phi 0.6 --override-table-model --Tb 25 > "$tmp/override.json" || { echo "FAIL: --override-table-model"; failures=$((failures+1)); }
expect_error "--Tb = 25 contradicts the chi table $table, made with Tb = 34.175" predict --chi-table "$table" --Tb 25
expect_error "--alpha = 0.94 contradicts the chi table $table, made with alpha = 0.8" predict --chi-table "$table" --alpha 0.94
expect_error "--q = 0.5 contradicts the chi table" predict --chi-table "$table" --q 0.5
expect_error "--additive = 0.738 contradicts the chi table" predict --chi-table "$table" --additive
# A format-1 table: the old header (no psi6 column) without a model line.
printf 'branch,phi,T_S,T_S_err,T_L,T_L_err,T,T_err,chi_SS,chi_SS_err,chi_LS,chi_LS_err,chi_LL,chi_LL_err,chi_SS_contact,chi_SS_contact_err,chi_LS_contact,chi_LS_contact_err,chi_LL_contact,chi_LL_contact_err,Z,Z_err,q4,q4_err,F_S1,F_S1_err\nfluid,0.5,1,0,1,0,1,0,2,0,2,0,2,0,2,0,2,0,2,0,1,0,0,0,0,0\n' > "$tmp/old.csv"
expect_error "a chi table written by granmix before chi-table format 2" predict --chi-table "$tmp/old.csv"
sed 's/^# granmix-chi-table 2 /# granmix-chi-table 1 /' "$table" > "$tmp/v1.csv"
expect_error "chi-table format 1, this granmix reads format 2" predict --chi-table "$tmp/v1.csv"
# A user's table without a model line is used with the flags as given.
printf 'phi,chi_SS,chi_LS,chi_LL\n0.6,2,3,4\n' > "$tmp/user.csv"
"$granmix" predict --chi-table "$tmp/user.csv" --Tb 25 > /dev/null || { echo "FAIL: a user's table"; failures=$((failures+1)); }

$py - "$tmp" <<'PY' || failures=$((failures+1))
import csv, json, sys
tmp = sys.argv[1]
bad = 0
def ok(cond, msg):
    global bad
    print(("ok: " if cond else "FAIL: ") + msg); bad += 0 if cond else 1
s = json.load(open(f"{tmp}/summary.json"))
a, b, o = (json.load(open(f"{tmp}/{n}.json")) for n in ("from_table", "flags", "override"))
ok(a["T"] == b["T"], f"table model = repeated flags: T {a['T']} vs {b['T']}")
ok(a["provenance"]["parameters"]["Tb"] == 34.175 and a["provenance"]["parameters"]["alpha_LL"] == 0.8, "provenance records the table's model")
ok(a["provenance"]["parameters"]["model_from_table"].endswith("chi_table.csv"), "provenance names the table")
ok(o["T"] < a["T"] * 0.9, f"--override-table-model --Tb 25 uses T_b = 25: T {o['T']} vs {a['T']}")
rows = [r for r in csv.DictReader(l for l in open(f"{tmp}/run/chi_table.csv") if not l.startswith("#"))]
ok(len(rows) == 1, "one row")
for p in ("SS", "LS", "LL"):
    ok(float(rows[0][f"chi_{p}"]) == s[f"chi_{p}"], f"chi_{p}: the table's value is the summary's (collision route)")
    ok(float(rows[0][f"chi_{p}_contact"]) == s[f"chi_{p}_contact"], f"chi_{p}_contact: the same in both")
    ok(abs(s[f"chi_{p}"] - s[f"chi_{p}_contact"] - s[f"chi_{p}_route_difference"]) < 1e-9, f"chi_{p}_route_difference = collision - contact")
ok(s["format_version"] == 2 and not any(k.startswith("chi_") and k.endswith("_collision") for k in s), "summary format 2, no chi_*_collision keys")
ok(a["chi_SS"] == s["chi_SS"], "predict uses the collision route")
print(bad, "failed"); sys.exit(1 if bad else 0)
PY
echo "$failures failures"
exit $((failures > 0))
