#!/usr/bin/env bash
# Mutation fuzz of every text input the CLI reads, through the CLI (so the TOML parser, the
# config expansion, the chi-table model line, the readers and the validation all run in the
# process under test): sample and predict configs (TOML), a chi table written by `granmix
# sample` (with its model line) fed to predict and `fit temperature`, a fit table fed to
# `fit chi`, and an extended-XYZ start fed to `sample --init`. Mutations: bit flips,
# truncations, duplicated lines, interesting numbers over a number (nan, inf, 4.9e-324, 2^63,
# 0500, ...). Every case must exit 0, 2 (refused, with a message) or 3 (no solution) within a
# per-case time limit — never a signal, a hang, exit 1 (an unexpected exception) or, on exit 0,
# a non-finite number in the JSON it printed. Then the regression inputs of tests/data/regressions.
# GRANMIX_CLI_FUZZ_CASES (else GRANMIX_FUZZ_CASES) = N cases per input (default 150). Usage: fuzz_inputs_test.sh GRANMIX DATA_DIR
# shellcheck source=scratch.sh
source "$(dirname "$0")/scratch.sh"
data_dir=$(realpath "$2")
"$granmix" sample --N 60 --phi 0.3 --alpha 0.9 --Tb 2 --equilibrate 0.2 --time 0.4 --sample-interval 0.05 --blocks 2 \
  --seed 4 --out run > /dev/null || { echo "FAIL: sample"; exit 1; }
cat > sample.toml <<'TOML'
# a small sample run
q = 0.476
xs = 0.5
alpha = 0.9
Tb = 2
gamma = 1
driving = "langevin"
N = 60
phi = 0.3
aspect = 1
dt = 0.01
time = 0.4
equilibrate = 0.2
sample-interval = 0.05
blocks = 2
seed = 7
TOML
cat > predict.toml <<'TOML'
q = 0.476
xs = 0.5
alpha = 0.94
Tb = 34.175
gamma = 1
phi-range = "0.2:0.7:3"
chi-model = "lens"
solver = "newton"
TOML
cat > fit.csv <<'CSV'
# a small fluid chi table
branch,phi,chi_SS,chi_SS_err,chi_LS,chi_LS_err,chi_LL,chi_LL_err
fluid,0.1,1.10,0.01,1.12,0.01,1.15,0.01
fluid,0.2,1.25,0.01,1.30,0.01,1.36,0.01
fluid,0.3,1.45,0.01,1.55,0.01,1.64,0.01
fluid,0.4,1.75,0.02,1.90,0.02,2.05,0.02
fluid,0.5,2.20,0.02,2.45,0.02,2.70,0.02
fluid,0.6,2.90,0.02,3.35,0.02,3.80,0.02
CSV
/usr/bin/python3 - "$granmix" "$data_dir" <<'PY' || failures=$((failures+1))
import json, math, os, random, re, subprocess, sys
granmix, data_dir = sys.argv[1], sys.argv[2]
cases = int(os.environ.get("GRANMIX_CLI_FUZZ_CASES", os.environ.get("GRANMIX_FUZZ_CASES", "150")))
interesting = ["nan", "inf", "-inf", "0", "-0", "1e308", "-1e308", "4.9e-324", "1e-300", "-1", "2147483648",
               "18446744073709551616", "9223372036854775807", "1e23", "0500", "0x10", "", "1e", "--1"]
number = re.compile(rb"-?[0-9][0-9.eE+-]*")

def mutate(data, k, rng):
    b = bytearray(data)
    kind = k % 4
    if kind == 0:
        for _ in range(rng.randint(1, 3)): b[rng.randrange(len(b))] ^= 1 << rng.randrange(7)
    elif kind == 1:
        b = b[:rng.randrange(len(b))]
    elif kind == 2:
        lines = bytes(b).split(b"\n")
        i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
        lines.insert(i, lines[j]) if rng.random() < 0.5 else lines.__setitem__(slice(i, i + 1), [lines[j]])
        b = bytearray(b"\n".join(lines))
    else:
        spans = [m.span() for m in number.finditer(bytes(b))]
        if spans:
            s, e = rng.choice(spans)
            b[s:e] = rng.choice(interesting).encode()
    return bytes(b)

def finite_json(text):
    def walk(v):
        if isinstance(v, float): return math.isfinite(v)
        if isinstance(v, dict): return all(walk(x) for x in v.values())
        if isinstance(v, list): return all(walk(x) for x in v)
        return v is not None
    try:
        return walk(json.loads(text, parse_constant=lambda c: float(c)))
    except ValueError:
        return True  # not JSON (a CSV or a table): the NaN scan of outputs covers files

def run(args, what, k):
    try:
        p = subprocess.run([granmix, *args], capture_output=True, timeout=60)
    except subprocess.TimeoutExpired:
        print(f"FAIL: {what} case {k}: no exit within 60 s (hang)"); return False
    if p.returncode not in (0, 2, 3):
        print(f"FAIL: {what} case {k}: exit {p.returncode}: {p.stderr.decode(errors='replace')[-300:]}"); return False
    if p.returncode == 2 and b"error" not in p.stderr:
        print(f"FAIL: {what} case {k}: exit 2 without a message"); return False
    if p.returncode == 0 and not finite_json(p.stdout.decode(errors="replace")):
        print(f"FAIL: {what} case {k}: a non-finite number or null in the output"); return False
    return True

targets = [
    ("sample.toml", "m.toml", lambda f: ["sample", "--config", f]),
    ("predict.toml", "m.toml", lambda f: ["predict", "--config", f]),
    ("run/chi_table.csv", "m.csv", lambda f: ["predict", "--chi-table", f]),
    ("fit.csv", "m.csv", lambda f: ["fit", "chi", "--table", f, "--branch", "fluid"]),
    ("run/chi_table.csv", "m.csv", lambda f: ["fit", "temperature", "--table", f, "--free", "alpha"]),
    ("run/final.xyz", "m.xyz", lambda f: ["sample", "--init", f, "--time", "0.2", "--equilibrate", "0.1",
                                          "--sample-interval", "0.05", "--blocks", "2"]),
]
bad = 0
for seed, (source, name, args) in enumerate(targets):
    data = open(source, "rb").read()
    rng = random.Random(1000 + seed)
    for k in range(cases):
        open(name, "wb").write(mutate(data, k, rng))
        if not run(args(name), source, k):
            bad += 1
            keep = os.environ.get("GRANMIX_FUZZ_KEEP")  # a directory to keep failing inputs in
            if keep:
                os.makedirs(keep, exist_ok=True)
                open(os.path.join(keep, f"{os.path.basename(source)}.{k}"), "wb").write(open(name, "rb").read())
    print(f"{source}: {cases} mutations, {bad} failures so far")
# The crash and hang inputs found by earlier fuzzing (tests/data/regressions/README.md).
reg = os.path.join(data_dir, "regressions")
for f in sorted(os.listdir(reg)):
    path = os.path.join(reg, f)
    if f.endswith(".toml"): args = [f.split("-")[0], "--config", path]
    elif f.startswith("init-"): args = ["sample", "--init", path, "--time", "0.2", "--equilibrate", "0.1", "--blocks", "2"]
    else: continue
    p = subprocess.run([granmix, *args], capture_output=True, timeout=60)
    ok = p.returncode == 2 and b"error" in p.stderr
    bad += not ok
    print(("ok: " if ok else f"FAIL (exit {p.returncode}): ") + f + ": " + p.stderr.decode(errors="replace").strip()[-200:])
sys.exit(1 if bad else 0)
PY
[ "$failures" -eq 0 ] && echo "fuzz_inputs: all checks passed"
exit "$failures"
