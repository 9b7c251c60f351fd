#!/usr/bin/python3
"""How close can a fluid chi model come to the reference table? (docs/kinetic-theory.md §4a)

The lens model (Eq. 27) builds chi_ij(phi) from the exact first- and second-order coefficients
c_ij, d_ij of Eqs. (26), (28) and a few global numbers. This script measures the best any model
of a wide class could do against tests/data/reference_chi, phi by phi:

    ln chi_ij(phi) = sum_k a_k(phi) D_k(i, j, mixture)

with the a_k free at every phi (any phi-dependence at all, so every smooth model of the class is
worse or equal) and D_k a set of pair descriptors: the exact coefficients c_ij and
e_ij = d_ij - c_ij^2/2, and, in the larger sets, simple mixture numbers (SYH's z_ij, x_i + x_j,
the non-additivity Delta, ...). For each phi the a_k are chosen to minimise the largest excess of
|model - reference| / reference over 3 standard errors of the reference (the test's criterion,
tests/theory/chi_reference_test.cpp) -- a linear programme (scipy's HiGHS). The printed number is
that smallest achievable excess, in per cent: a lower bound for every model of the class.

Reference points: every fluid point of the table (psi6 < 0.1), as the test uses them; with
--equilibrium-only also without the mixtures whose dense points are glassy (q = 0.7 and the
additive q = 0.476 ones at phi >= 0.74, docs/kinetic-theory.md §4a).

Usage: scripts/chi_model_bound.py [--data tests/data/reference_chi] [--equilibrium-only]
       (needs the granmix Python module on PYTHONPATH, e.g. PYTHONPATH=build/python)
"""
import argparse
import glob
import json
import math
import os
import sys

import numpy as np
from scipy.optimize import linprog

import granmix

PAIRS = [("SS", 0, 0), ("LS", 0, 1), ("LL", 1, 1)]
DESCRIPTOR_SETS = {
    "c,e": ["c", "e"],
    "c,e,c^2": ["c", "e", "c2"],
    "c,e,c^2,z,x_i+x_j,Delta": ["c", "e", "c2", "z", "xsum", "delta"],
    "ten descriptors": ["c", "e", "c2", "z", "xsum", "delta", "sigma", "q", "delta*z", "x_i*x_j"],
}


def read_cases(data_dir):
    cases = {}
    for path in sorted(glob.glob(os.path.join(data_dir, "*.csv"))):
        lines = open(path).read().splitlines()
        parameters = json.loads(lines[0].split(" ", 3)[3])["parameters"]
        header = lines[1].split(",")
        key = (parameters["q"], parameters["xs"], parameters["contact_rule"])
        case = cases.setdefault(key, [])
        for line in lines[2:]:
            row = dict(zip(header, line.split(",")))
            if float(row["psi6"]) >= 0.1:  # ordered: not a fluid point (tests/data/README.md)
                continue
            case.append((float(row["phi"]),
                         [float(row["chi_" + p]) for p, _, _ in PAIRS],
                         [float(row["chi_" + p + "_err"]) for p, _, _ in PAIRS]))
    return cases


def descriptors(q, xs, rule):
    rule_enum = granmix.ContactRule.additive if rule == "additive" else granmix.ContactRule.geometric
    mixture = granmix.Mixture(q=q, xs=xs, contact_rule=rule_enum)
    first = granmix.first_order_chi_coefficients(mixture)
    second = granmix.second_order_chi_coefficients(mixture)
    x = [xs, 1 - xs]
    sizes = [q, 1.0]
    m1, m2 = xs * q + (1 - xs), xs * q * q + (1 - xs)
    delta = mixture.contact_distance(0, 1) / ((1 + q) / 2) - 1
    rows = []
    for name, i, j in PAIRS:
        c, d = getattr(first, name), getattr(second, name)
        sigma = mixture.contact_distance(i, j)
        z = sizes[i] * sizes[j] / sigma * m1 / m2
        rows.append({"c": c, "e": d - c * c / 2, "c2": c * c, "z": z, "xsum": x[i] + x[j],
                     "delta": delta, "sigma": sigma, "q": q, "delta*z": delta * z,
                     "x_i*x_j": x[i] * x[j]})
    return rows


def smallest_excess(X, y, s):
    """min over b of max_n (|X b - y|_n - 3 s_n), in log space: a linear programme."""
    n, m = X.shape
    ones = np.ones((n, 1))
    A = np.vstack([np.hstack([X, -ones]), np.hstack([-X, -ones])])
    b = np.concatenate([y + 3 * s, -y + 3 * s])
    result = linprog(np.r_[np.zeros(m), 1.0], A_ub=A, b_ub=b,
                     bounds=[(None, None)] * m + [(0, None)], method="highs")
    if not result.success:
        raise RuntimeError("linear programme failed: " + result.message)
    return math.expm1(result.x[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    here = os.path.dirname(os.path.realpath(__file__))
    parser.add_argument("--data", default=os.path.join(here, "..", "tests", "data", "reference_chi"))
    parser.add_argument("--equilibrium-only", action="store_true")
    args = parser.parse_args()
    cases = read_cases(args.data)
    if not cases:
        sys.exit(f"error: --data = {args.data} holds no reference_chi/*.csv")
    pair_descriptors = {key: descriptors(*key) for key in cases}
    phis = sorted({round(p, 6) for case in cases.values() for p, _, _ in case})
    print("smallest achievable excess over 3 standard errors, per cent (lower bound per phi)")
    print("phi    points  " + "  ".join(f"{name:>24}" for name in DESCRIPTOR_SETS))
    for phi in phis:
        if phi < 0.5 - 1e-9:
            continue
        cells = []
        for names in DESCRIPTOR_SETS.values():
            X, y, s = [], [], []
            for key, case in sorted(cases.items()):
                q, _, rule = key
                if args.equilibrium_only and phi >= 0.74 - 1e-9 and (q == 0.7 or (q == 0.476 and rule == "additive")):
                    continue
                for p, chi, err in case:
                    if abs(p - phi) > 1e-6:
                        continue
                    for k, row in enumerate(pair_descriptors[key]):
                        X.append([1.0] + [row[n] for n in names])
                        y.append(math.log(chi[k]))
                        s.append(err[k] / chi[k])
            cells.append(smallest_excess(np.array(X), np.array(y), np.array(s)))
        print(f"{phi:<6} {len(y):>6}  " + "  ".join(f"{100 * v:>24.1f}" for v in cells))


if __name__ == "__main__":
    main()
