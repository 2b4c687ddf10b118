"""What the converged solution changes in the paper's figures: the tables of docs/figures.md.

Runs the full-mode ``compute`` of the figure groups with converged curves (the converged
values from the shipped store, granmix.figures.converged_points; the Sonine curves are
recomputed, seconds) and prints, figure by figure, the converged value next to the Sonine
ones at the abscissae the paper's conclusions rest on, as markdown tables.

    python tools/converged_figures.py
"""

from __future__ import annotations

import warnings

import numpy as np

from granmix.figures import GROUPS
from granmix.figures.base import curve


def _at(cur, xcol, x, ycol):
    at = np.isclose(cur[xcol], x)
    return float(cur[ycol][at][0]) if np.any(at) else float(np.interp(x, cur[xcol], cur[ycol]))


def _table(header, rows):
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for r in rows:
        print("| " + " | ".join(r) + " |")
    print()


def fig1(data):
    rows = []
    for d in (2, 3):
        for a in (0.1, 0.3, 0.5):
            f = _at(curve(data, f"d={d}, first Sonine"), "alpha", a, "D_ratio")
            s = _at(curve(data, f"d={d}, second Sonine"), "alpha", a, "D_ratio")
            c = _at(curve(data, f"d={d}, converged"), "alpha", a, "D_ratio")
            rows.append((str(d), f"{a:g}", f"{f:.4f}", f"{s:.4f}", f"{c:.4f}",
                         f"{100 * (s / c - 1):+.2f}%"))
    print("Fig. 1, D(alpha)/D(1):")
    _table(("d", "alpha", "first", "second", "converged", "second vs converged"), rows)


def fig10_13(data):
    rows = []
    for x1 in (0.2, 0.5, 0.8):
        cur = curve(data, f"fig10, x1={x1:g}")
        conv = curve(data, f"fig10, x1={x1:g}, converged")
        for om in (2.0, 3.0, 5.0):
            s = _at(cur, "diameter_ratio", om, "Lambda_2")
            c = _at(conv, "diameter_ratio", om, "Lambda")
            rows.append((f"{x1:g}", f"{om:g}", f"{s:.4f}", f"{c:.4f}",
                         f"{100 * (s / c - 1):+.1f}%"))
    print("Fig. 10, elastic Lambda (equal mass density):")
    _table(("x_1", "sigma_1/sigma_2", "Lambda[2]", "converged", "Lambda[2] vs converged"), rows)
    rows = []
    for case in ("a", "b"):
        cur = curve(data, f"fig11, case {case}")
        conv = curve(data, f"fig11, case {case}, converged")
        for x in conv["x_1"]:
            rows.append((case, f"{x:g}", f"{_at(cur, 'x_1', x, 'Lambda_1'):.4f}",
                         f"{_at(cur, 'x_1', x, 'Lambda_2'):.4f}",
                         f"{_at(conv, 'x_1', x, 'Lambda'):.4f}"))
    print("Fig. 11, Lambda versus x_1:")
    _table(("case", "x_1", "Lambda[1]", "Lambda[2]", "converged"), rows)
    xc = curve(data, "fig11, case b, critical x_1")["x_1c"]
    xcc = curve(data, "fig11, converged critical x_1")["x_1c"]
    print(f"Fig. 11 (b): x_1c first {xc[0]:.4f}, second {xc[1]:.4f}, converged {xcc[1]:.4f}\n")
    rows = []
    for key in ("fig12, mu=4", "fig12, mu=8", "fig12, mu=1/4", "fig13, omega=1", "fig13, omega=3",
                "fig13, omega=5"):
        cur = curve(data, key)
        conv = curve(data, f"{key}, converged")
        for a in (0.4, 0.5, 0.8):
            rows.append((key, f"{a:g}", f"{_at(cur, 'alpha', a, 'Lambda_ratio'):.3f}",
                         f"{_at(conv, 'alpha', a, 'Lambda_ratio'):.3f}"))
        rows.append((key, "1", f"Lambda[2](1) = {cur['Lambda_2'][-1]:.4f}",
                     f"Lambda(1) = {conv['Lambda'][-1]:.4f}"))
    print("Figs. 12-13, Lambda(alpha)/Lambda(1):")
    _table(("curve", "alpha", "second Sonine", "converged"), rows)


def fig14_15(data):
    rows = []
    keys = [(f"Fig. 14, x_1 = {x:g}, alpha = 0.8", f"fig14, x1={x:g}") for x in (0.1, 0.5)]
    keys += [(f"Fig. 15, x_1 = 0.7, alpha = {a:g}", f"fig15, alpha={a:g}") for a in (0.9, 0.7, 0.5)]
    for label, key in keys:
        cur = curve(data, f"{key}, converged")
        for om, mc, m2 in zip(cur["diameter_ratio"], cur["mass_ratio"],
                              cur["second_sonine_mass_ratio"]):
            rows.append((label, f"{om:g}", f"{m2:.4f}", f"{mc:.4f}",
                         f"{100 * (mc / m2 - 1):+.1f}%"))
    print("Figs. 14-15, boundary Lambda = 0 (m_1/m_2 at sigma_1/sigma_2):")
    _table(("diagram", "sigma_1/sigma_2", "second Sonine", "converged", "shift"), rows)


def fig17(data):
    rows = []
    for name in ("tracer", "x1=0.5"):
        conv = curve(data, f"{name}, converged")
        for approx in ("first", "second"):
            cur = curve(data, f"{name}, {approx} Sonine")
            for col, pct in (("D_relative_error", True), ("Lambda_error", False)):
                if name == "tracer" and col == "Lambda_error":
                    continue
                z = cur[col] * (100 if pct else 1)
                ok = np.isfinite(z)
                k = int(np.nanargmax(np.abs(z)))
                small = int(np.sum(np.abs(z[ok]) < (1.0 if pct else 0.01)))
                undefined = int(np.sum(~np.isfinite(conv["D_star" if pct else "Lambda"])))
                rows.append((name, approx, col, f"{z[k]:+.2f}{'%' if pct else ''} at "
                             f"m_1/m_2 = {cur['mass_ratio'][k]:.3g}, alpha = "
                             f"{cur['alpha'][k]:.2f}",
                             f"{small} of {int(ok.sum())}", str(undefined)))
    print("Fig. 17, error of the Sonine approximations against the converged solution:")
    _table(("system", "approximation", "quantity", "largest error",
            "cells within 1 % (D) / 0.01 (Lambda)", "cells undefined (converged)"), rows)


def main() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        sd = GROUPS["self_diffusion"]
        fig1(sd.compute_converged(False, data=sd.compute_sonine(False)))
        fig10_13(GROUPS["segregation"].compute(False))
        fig14_15(GROUPS["phase"].compute(False))
        fig17(GROUPS["sonine_error"].compute(False))


if __name__ == "__main__":
    main()
