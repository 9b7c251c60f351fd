#!/usr/bin/env python3
"""Scans every file granmix wrote during one CLI test (the paths its GRANMIX_OUTPUT_LOG hook
listed, core/src/files.cpp) for a non-finite number or a null: JSON is parsed and walked
(NaN, Infinity, -Infinity and null are refused anywhere), CSV / TOML / text files are split
into tokens (nan, inf, infinity, null, none in any case are refused). Binary files
(checkpoints, GSD, HDF5) are skipped: their readers check every float on read.
Usage: scan_outputs.py LOG  -> exit 1 naming each offending file and where."""
import json, os, re, sys

BAD_TOKEN = re.compile(r"(?<![A-Za-z_])[-+]?(nan|inf|infinity|null|none)(?![A-Za-z_])", re.IGNORECASE)
TEXT = (".json", ".csv", ".txt", ".toml", ".tsv", ".dat", ".xyz")


def walk(value, where, problems):
    if value is None:
        problems.append(f"{where}: null")
    elif isinstance(value, float) and (value != value or value in (float("inf"), float("-inf"))):
        problems.append(f"{where}: {value}")
    elif isinstance(value, dict):
        for k, v in value.items():
            walk(v, f"{where}/{k}", problems)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            walk(v, f"{where}/{i}", problems)


def scan(path):
    problems = []
    if not path.endswith(TEXT) and not path.endswith(".json.tmp"):
        return problems
    text = open(path, encoding="utf-8", errors="replace").read()
    if path.endswith(".json"):
        try:
            walk(json.loads(text), "", problems)
            return problems
        except ValueError as e:
            return [f"not valid JSON ({e})"]
    for n, line in enumerate(text.splitlines(), 1):
        if path.endswith(".xyz") and line.lstrip().startswith(("Lattice", "#")):
            continue  # the XYZ comment line holds words like "pbc", not numbers
        m = BAD_TOKEN.search(line)
        if m:
            problems.append(f"line {n}: '{m.group(0)}' in: {line[:120]}")
    return problems


def main():
    log = sys.argv[1]
    if not os.path.exists(log):
        return 0
    paths = sorted(set(l.strip() for l in open(log) if l.strip()))
    bad = 0
    for p in paths:
        if not os.path.isfile(p):
            continue  # removed or replaced by the test itself
        for problem in scan(p)[:5]:
            print(f"FAIL: output {p}: {problem}")
            bad += 1
    print(f"output scan: {len(paths)} files granmix wrote, {bad} problems")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
