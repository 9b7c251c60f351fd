#!/usr/bin/python3
"""The theory's error budget (docs/kinetic-theory.md §8a, issue 15).

For each state point the sampler (EDMD) measures T_i, the collision-route chi_ij, the collision
frequencies and the energy lost per collision. The difference between the sampler and plain
`granmix predict` (Maxwellian theory, default chi model) is split into three parts that add up
exactly:

    T_MD - T_Max(chi_model) =  [T_Max(chi_MD) - T_Max(chi_model)]      chi: the contact values
                             + [T_DSMC(chi_MD) - T_Max(chi_MD)]        non-Gaussian velocities
                             + [T_MD - T_DSMC(chi_MD)]                 velocity correlations at contact

T_DSMC(chi_MD) solves the Enskog equation with the sampler's chi and no assumption on the velocity
distribution (docs/dsmc.md); the Sonine theory's estimate of the second part, T_Son - T_Max, is
listed beside it. Parts are in per cent of T_MD, with one standard error from the two runs.

Usage: scripts/error_budget.py [--granmix build/bin/granmix] [--rows all|0,3] [--N 2000] [--time 30]
       [--dsmc-N 5000] [--dsmc-time 30] [--json out.json]
"""
import argparse
import json
import math
import subprocess
import sys

SEED = dict(q="0.476", xs="0.5", Tb="34.175", gamma="1")
ROWS = [  # (alpha, phi, branch)
    (0.94, 0.2, "fluid"), (0.94, 0.5, "fluid"), (0.94, 0.75, "fluid"), (0.94, 0.88, "s1"),
    (0.7, 0.2, "fluid"), (0.7, 0.5, "fluid"), (0.7, 0.75, "fluid"), (0.7, 0.88, "s1"),
]


def run(granmix, *args):
    out = subprocess.run([granmix, *args], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def model_flags(alpha):
    return ["--q", SEED["q"], "--xs", SEED["xs"], "--Tb", SEED["Tb"], "--gamma", SEED["gamma"], "--alpha", str(alpha)]


def budget_row(granmix, alpha, phi, branch, N, time, dsmc_N, dsmc_time, seed=7):
    flags = model_flags(alpha)
    md = run(granmix, "sample", *flags, "--phi", str(phi), "--init", branch, "--N", str(N), "--equilibrate", "10",
             "--time", str(time), "--blocks", "10", "--seed", str(seed))
    chi = f"{md['chi_SS']},{md['chi_LS']},{md['chi_LL']}"
    plain = run(granmix, "predict", *flags, "--phi", str(md["phi"]), "--branch", branch)
    max_md = run(granmix, "predict", *flags, "--phi", str(md["phi"]), "--chi", chi)
    son_md = run(granmix, "predict", *flags, "--phi", str(md["phi"]), "--chi", chi, "--sonine")
    dsmc = run(granmix, "dsmc", *flags, "--phi", str(md["phi"]), "--chi", chi, "--N", str(dsmc_N), "--equilibrate", "10",
               "--time", str(dsmc_time), "--seed", str(seed))
    row = {"alpha": alpha, "phi": md["phi"], "branch": branch, "species": {}}
    for i in ("S", "L"):
        t_md, e_md = md["T_" + i], md["T_" + i + "_err"]
        t_dsmc, e_dsmc = dsmc["T_" + i], dsmc["T_" + i + "_err"]
        t_plain, t_max, t_son = plain["T_" + i], max_md["T_" + i], son_md["T_" + i]
        pct = lambda x: 100.0 * x / t_md
        row["species"][i] = {
            "T_MD": t_md, "T_MD_err": e_md, "T_DSMC": t_dsmc, "T_DSMC_err": e_dsmc,
            "T_predict": t_plain, "T_Max_chi_MD": t_max, "T_Sonine_chi_MD": t_son,
            "total": pct(t_md - t_plain), "total_err": pct(e_md),
            "chi": pct(t_max - t_plain),
            "non_gaussian": pct(t_dsmc - t_max), "non_gaussian_err": pct(e_dsmc),
            "non_gaussian_sonine": pct(t_son - t_max),
            "correlations": pct(t_md - t_dsmc), "correlations_err": pct(math.hypot(e_md, e_dsmc)),
            "a2_MD": md["a2_" + i], "a2_MD_err": md["a2_" + i + "_err"], "a2_DSMC": dsmc["a2_" + i],
            "a2_Sonine": son_md["a2_" + i],
        }
    # The per-collision numbers: sampler against the theory at the sampler's own T and chi (Eq. 38).
    row["collisions"] = {}
    for p in ("SS", "SL", "LS", "LL"):
        row["collisions"][p] = {"frequency_MD": md["collision_frequency"][p]["mean"],
                                "frequency_DSMC": dsmc["collision_frequency"][p]["mean"],
                                "loss_MD": md["energy_loss_per_collision"][p]["mean"],
                                "loss_MD_err": md["energy_loss_per_collision"][p]["error"],
                                "loss_DSMC": dsmc["energy_loss_per_collision"][p]["mean"]}
    row["provenance"] = {"sample": md["provenance"], "dsmc": dsmc["provenance"]}
    return row


def fmt(x, e=None):
    return f"{x:+.2f}" if e is None else f"{x:+.2f} ± {e:.2f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--granmix", default="build/bin/granmix")
    ap.add_argument("--rows", default="all")
    ap.add_argument("--N", type=int, default=2000)
    ap.add_argument("--time", type=float, default=30)
    ap.add_argument("--dsmc-N", type=int, default=5000)
    ap.add_argument("--dsmc-time", type=float, default=30)
    ap.add_argument("--json", default="")
    a = ap.parse_args()
    picks = range(len(ROWS)) if a.rows == "all" else [int(k) for k in a.rows.split(",")]
    rows = [budget_row(a.granmix, *ROWS[k], a.N, a.time, a.dsmc_N, a.dsmc_time) for k in picks]
    print(f"Seed's mixture (q = 0.476, x_S = 0.5, sigma_LS = sqrt(q)), T_b = 34.175, gamma = 1; sampler N = {a.N}, "
          f"{a.time:g} time units after 10 (seed 7); DSMC N = {a.dsmc_N}, {a.dsmc_time:g} after 10. Per cent of T_MD.\n")
    print("| alpha | phi | branch | i | T_MD | MD − predict | = chi | + non-Gaussian (DSMC) | [Sonine] | + correlations |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        for i in ("S", "L"):
            s = r["species"][i]
            print(f"| {r['alpha']} | {r['phi']:.4f} | {r['branch']} | {i} | {s['T_MD']:.3f} ± {s['T_MD_err']:.3f} | "
                  f"{fmt(s['total'], s['total_err'])} | {fmt(s['chi'])} | {fmt(s['non_gaussian'], s['non_gaussian_err'])} | "
                  f"{fmt(s['non_gaussian_sonine'])} | {fmt(s['correlations'], s['correlations_err'])} |")
    print("\n| alpha | phi | pair | omega MD | omega DSMC | loss/collision MD | loss/collision DSMC |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        for p, c in r["collisions"].items():
            print(f"| {r['alpha']} | {r['phi']:.4f} | {p} | {c['frequency_MD']:.4g} | {c['frequency_DSMC']:.4g} | "
                  f"{c['loss_MD']:.4g} ± {c['loss_MD_err']:.2g} | {c['loss_DSMC']:.4g} |")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
