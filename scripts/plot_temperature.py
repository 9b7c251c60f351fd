#!/usr/bin/python3
"""Draws the seed paper's kinetic-theory figure from `granmix fit temperature` output.

Usage: plot_temperature.py FIT.json OUT.png

Writes OUT.png (300 dpi) and, beside it, OUT.svg and OUT.pdf. Panels: (a) phi_j chi_ij vs phi on
both branches (phi_j = area fraction of species j), with the table's error bars; (b) measured T
(points with error bars) and predicted T(phi) (the theory with fitted chi_ij(phi): line and
uncertainty band, drawn over the points), coexistence region shaded if given; (c) relative error
(T_measured - T_theory) / T_theory at the measured chi_ij, with the measured T's error bars.
Temperatures in units of epsilon (sigma_L = m_L = 1).
"""
import os
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(path, out):
    fit = json.load(open(path))
    params = fit["provenance"]["parameters"]
    q, xs = params["q"], params["xs"]
    # phi_j = phi * x_j sigma_j^2 / sum_k x_k sigma_k^2
    second = xs * q * q + (1 - xs)
    share = {"S": xs * q * q / second, "L": (1 - xs) / second}
    colors = {"fluid": "tab:blue", "s1": "tab:red"}
    fig, axes = plt.subplots(1, 3, figsize=(13, 4), constrained_layout=True)
    ax = axes[0]
    # The four products of docs Eq. 14: phi_S chi_SS and phi_L chi_LS in T_S, phi_S chi_LS and phi_L chi_LL in T_L.
    pairs = [("chi_SS", "S", "o"), ("chi_LS", "L", "D"), ("chi_LS", "S", "s"), ("chi_LL", "L", "^")]
    for branch in ("fluid", "s1"):
        pts = sorted((p for p in fit["points"] if p["branch"] == branch), key=lambda p: p["phi"])
        for key, j, marker in pairs:
            ax.errorbar([p["phi"] for p in pts], [p["phi"] * share[j] * p[key] for p in pts],
                        yerr=[p["phi"] * share[j] * p.get(key + "_err", 0.0) for p in pts], marker=marker, ms=4,
                        capsize=2, color=colors[branch], linestyle="-", label=f"{branch}: $\\phi_{j}\\chi_{{{key[4:]}}}$")
    ax.set_xlabel(r"$\phi$")
    ax.set_ylabel(r"$\phi_j \chi_{ij}$ (dimensionless)")
    ax.legend(fontsize=7, ncol=2)
    ax.set_title("(a) contact values")
    ax = axes[1]
    for branch in ("fluid", "s1"):
        curve = fit.get("curves", {}).get(branch, {}).get("curve", [])
        if curve:
            x = [c["phi"] for c in curve]
            y = [c["T"] for c in curve]
            e = [c["T_err"] for c in curve]
            # the theory over the markers (zorder), its band under them
            ax.plot(x, y, color=colors[branch], lw=1.5, zorder=4, label=f"theory, {branch}")
            ax.fill_between(x, [a - b for a, b in zip(y, e)], [a + b for a, b in zip(y, e)], color=colors[branch],
                            alpha=0.25, zorder=1)
        pts = [p for p in fit["points"] if p["branch"] == branch]
        ax.errorbar([p["phi"] for p in pts], [p["T"] for p in pts], yerr=[p["T_err"] for p in pts], fmt="o", ms=4,
                    capsize=2, color=colors[branch], mfc="white", zorder=2, label=f"EDMD, {branch}")
    if "coexistence" in fit:
        c = fit["coexistence"]
        for a in axes[1:]:
            a.axvspan(c["phi_liq"], c["phi_sol"], color="grey", alpha=0.2, lw=0)
    ax.set_xlabel(r"$\phi$")
    ax.set_ylabel(r"$T/\varepsilon$")
    ax.legend(fontsize=8)
    ax.set_title("(b) temperature")
    ax = axes[2]
    for branch in ("fluid", "s1"):
        pts = [p for p in fit["points"] if p["branch"] == branch]
        ax.errorbar([p["phi"] for p in pts], [p["relative_error"] for p in pts],
                    yerr=[p.get("relative_error_err", 0.0) for p in pts], fmt="o", ms=4, capsize=2,
                    color=colors[branch], label=branch)
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xlabel(r"$\phi$")
    ax.set_ylabel(r"$(T_\mathrm{measured} - T_\mathrm{theory})/T_\mathrm{theory}$")
    ax.legend(fontsize=8)
    ax.set_title("(c) relative error")
    fig.suptitle(f"granmix {fit['provenance']['version']} ({fit['provenance']['git_revision'][:12]}): "
                 f"q = {q}, x_S = {xs}, alpha = {params['alpha_LS']}, T_b = {params['Tb']}", fontsize=9)
    fig.savefig(out, dpi=300)
    stem = os.path.splitext(out)[0]
    for ext in (".svg", ".pdf"):
        fig.savefig(stem + ext)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
