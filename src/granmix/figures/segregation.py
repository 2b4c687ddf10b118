"""Figs. 10-13: the thermal diffusion factor Lambda (eq. 6.3) of hard spheres (Sec. 6).

* Fig. 10: Lambda[2] of elastic mixtures of equal mass density (m_1/m_2 = (sigma_1/sigma_2)^3)
  versus sigma_1/sigma_2 for x_1 = 0.2, 0.5, 0.8 (Lambda[1] = 0 identically there).
* Fig. 11: Lambda[1] and Lambda[2] versus x_1 for mixtures differing only in restitution:
  (a) alpha_11 = alpha_22 = 0.5, alpha_12 = 0.9; (b) alpha_11 = 0.8, alpha_22 = 0.9,
  alpha_12 = 0.7; the critical mole fraction x_1c where Lambda changes sign.
* Figs. 12, 13: second Sonine Lambda(alpha)/Lambda(1) versus the common alpha for x_1 = 0.5,
  (12) sigma_1/sigma_2 = 2 and m_1/m_2 = 4, 8, 1/4; (13) m_1/m_2 = 2 and sigma_1/sigma_2 = 1, 3, 5.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from ..mixture import Mixture
from ..theory.diffusion import diffusion_coefficients, evaluate_both
from . import style
from .base import FigureSpec, curve, put_curve, value_at
from .converged_points import converged_values

ELASTIC_MOLE_FRACTIONS = (0.2, 0.5, 0.8)
RESTITUTION_CASES = {"a": (0.5, 0.5, 0.9), "b": (0.8, 0.9, 0.7)}
FIG12_MASS_RATIOS = (4.0, 8.0, 0.25)
FIG13_DIAMETER_RATIOS = (1.0, 3.0, 5.0)
_MU_LABEL = {4.0: "4", 8.0: "8", 0.25: "1/4"}


def critical_mole_fraction(case: str, order: int) -> float:
    """x_1c with Lambda(x_1c) = 0 for restitution case ``'a'`` or ``'b'`` (Fig. 11), by Brent."""
    a11, a22, a12 = RESTITUTION_CASES[case]

    def lam(x):
        return float(diffusion_coefficients(Mixture(3, x, 1.0, 1.0, a11, a22, a12), order).Lambda)
    return brentq(lam, 0.05, 0.95, xtol=1e-12)


def sign_change_alpha(mass_ratio: float, diameter_ratio: float, lo=0.3, hi=0.99) -> float:
    """Largest alpha in [lo, hi] where second Sonine Lambda (x_1 = 0.5) changes sign (Fig. 13)."""
    al = np.linspace(lo, hi, 300)
    lam = diffusion_coefficients(Mixture.create(3, 0.5, mass_ratio, diameter_ratio, alpha=al),
                                 2).Lambda
    s = np.nonzero(np.diff(np.sign(lam)) != 0)[0]
    if s.size == 0:
        return float("nan")
    i = s[-1]

    def f(a):
        return float(diffusion_coefficients(
            Mixture.create(3, 0.5, mass_ratio, diameter_ratio, alpha=a), 2).Lambda)
    return brentq(f, al[i], al[i + 1], xtol=1e-12)


def compute(quick: bool, dsmc_cache=None, **_) -> dict:
    """Theory curves of Figs. 10-13 (``dsmc_cache``: the run's cache folder, for the stored
    converged values)."""
    n = 41 if quick else 201
    data: dict = {}
    # Fig. 10
    omega = np.linspace(1.0, 5.0, n)
    for x1 in ELASTIC_MOLE_FRACTIONS:
        first, second = evaluate_both(Mixture.create(3, x1, omega**3, omega, alpha=1.0))
        put_curve(data, f"fig10, x1={x1:g}", diameter_ratio=omega, mass_ratio=omega**3,
                  Lambda_2=second.Lambda, Lambda_1=first.Lambda)
    # Fig. 11
    x1s = np.linspace(0.0, 1.0, n)
    for case, (a11, a22, a12) in RESTITUTION_CASES.items():
        first, second = evaluate_both(Mixture(3, x1s, 1.0, 1.0, a11, a22, a12))
        put_curve(data, f"fig11, case {case}", x_1=x1s, Lambda_1=first.Lambda,
                  Lambda_2=second.Lambda)
        put_curve(data, f"fig11, case {case}, critical x_1", order=[1, 2],
                  x_1c=[critical_mole_fraction(case, 1), critical_mole_fraction(case, 2)])
    # Figs. 12, 13
    alpha = np.linspace(0.4, 1.0, n)
    for mu in FIG12_MASS_RATIOS:
        lam = diffusion_coefficients(Mixture.create(3, 0.5, mu, 2.0, alpha=alpha), 2).Lambda
        put_curve(data, f"fig12, mu={_MU_LABEL[mu]}", alpha=alpha, Lambda_ratio=lam / lam[-1],
                  Lambda_2=lam)
    for om in FIG13_DIAMETER_RATIOS:
        lam = diffusion_coefficients(Mixture.create(3, 0.5, 2.0, om, alpha=alpha), 2).Lambda
        put_curve(data, f"fig13, omega={om:g}", alpha=alpha, Lambda_ratio=lam / lam[-1],
                  Lambda_2=lam)
    compute_converged(quick, dsmc_cache, data)
    return data


def critical_mole_fraction_converged(case: str, cache=None) -> float:
    """x_1c of the converged solution for restitution case ``'b'`` (Fig. 11), by Brent in a
    bracket of +-0.05 around the second Sonine x_1c (x_1 to 10^-4). Case ``'a'`` is 0.5 by
    the exchange symmetry of its two species."""
    if case == "a":
        return 0.5
    a11, a22, a12 = RESTITUTION_CASES[case]

    def lam(x):  # x_1 rounded to 1e-6 (see granmix.figures.phase.boundary_mass_ratio)
        return float(converged_values(Mixture(3, round(x, 6), 1.0, 1.0, a11, a22, a12),
                                      cache)["Lambda"])
    x2 = round(critical_mole_fraction(case, 2), 6)
    return brentq(lam, x2 - 0.05, x2 + 0.05, xtol=1e-4)


def converged_abscissae(quick: bool) -> dict[str, np.ndarray]:
    """Where the converged curves of Figs. 10-13 are evaluated (a point takes seconds)."""
    if quick:
        return {"omega": np.array([2.0, 4.0]), "x_1": np.array([0.2, 0.8]),
                "alpha": np.array([0.5, 1.0])}
    return {"omega": np.array([1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0]),
            "x_1": np.round(np.linspace(0.0, 1.0, 6), 2),
            "alpha": np.round(np.linspace(0.4, 1.0, 7), 2)}


def compute_converged(quick: bool, cache=None, data: dict | None = None) -> dict:
    """The converged Lambda of Figs. 10-13 (Lambda(alpha)/Lambda(1) for Figs. 12-13), and in
    the full run the converged x_1c of Fig. 11 (b)."""
    data = {} if data is None else data
    ab = converged_abscissae(quick)
    om = ab["omega"]
    for x1 in ELASTIC_MOLE_FRACTIONS:
        v = converged_values(Mixture.create(3, x1, om**3, om, alpha=1.0), cache)
        put_curve(data, f"fig10, x1={x1:g}, converged", diameter_ratio=om, mass_ratio=om**3,
                  Lambda=v["Lambda"])
    for case, (a11, a22, a12) in RESTITUTION_CASES.items():
        v = converged_values(Mixture(3, ab["x_1"], 1.0, 1.0, a11, a22, a12), cache)
        put_curve(data, f"fig11, case {case}, converged", x_1=ab["x_1"], Lambda=v["Lambda"])
    if not quick:
        put_curve(data, "fig11, converged critical x_1", case=[0, 1],
                  x_1c=[critical_mole_fraction_converged(c, cache) for c in "ab"])
    al = ab["alpha"]
    if al[-1] != 1.0:
        raise ValueError("the converged abscissae of Figs. 12-13 must end at alpha = 1")
    for key, mixes in (("fig12, mu", [(mu, 2.0) for mu in FIG12_MASS_RATIOS]),
                       ("fig13, omega", [(2.0, o) for o in FIG13_DIAMETER_RATIOS])):
        for mu, o in mixes:
            lam = converged_values(Mixture.create(3, 0.5, mu, o, alpha=al), cache)["Lambda"]
            tag = _MU_LABEL[mu] if key == "fig12, mu" else f"{o:g}"
            put_curve(data, f"{key}={tag}, converged", alpha=al, Lambda_ratio=lam / lam[-1],
                      Lambda=lam)
    return data


def plot_fig10(data, ax=None):
    fig, (a,) = style.new_figure(1, ax)
    for color, x1, tag in zip(style.COLORS, ELASTIC_MOLE_FRACTIONS, "abc"):
        cur = curve(data, f"fig10, x1={x1:g}")
        style.sonine_line(a, cur["diameter_ratio"], cur["Lambda_2"], "second", color,
                          label=f"({tag}) $x_1={x1:g}$")
        _converged(a, data, f"fig10, x1={x1:g}", "diameter_ratio", "Lambda", color)
    cur = curve(data, f"fig10, x1={ELASTIC_MOLE_FRACTIONS[0]:g}")
    style.sonine_line(a, cur["diameter_ratio"], cur["Lambda_1"], "first", "0.4",
                      label=r"$\Lambda[1]$ (all $x_1$)")
    a.set_xlabel(r"$\sigma_1/\sigma_2$")
    a.set_ylabel(r"$\Lambda[2]$")
    a.set_xlim(1, 5)
    a.set_title(r"elastic, $d=3$, $m_1/m_2=(\sigma_1/\sigma_2)^3$")
    leg = a.legend(loc="upper left")
    a.add_artist(leg)
    style.approximation_legend(a, ("second", "converged"), loc="lower right")
    return fig


def _converged(a, data, key, xcol, ycol, color):
    """The converged curve ``key`` (dash-dot with circles at its points), if computed."""
    if f"{key}, converged:{xcol}" in data:
        cur = curve(data, f"{key}, converged")
        style.sonine_line(a, cur[xcol], cur[ycol], "converged", color, marker="o",
                          markersize=2.5)


def plot_fig11(data, ax=None):
    fig, (a,) = style.new_figure(1, ax)
    for color, case in zip(style.COLORS, RESTITUTION_CASES):
        cur = curve(data, f"fig11, case {case}")
        a11, a22, a12 = RESTITUTION_CASES[case]
        lab = (f"({case}) $\\alpha_{{11}}={a11:g}$, $\\alpha_{{22}}={a22:g}$, "
               f"$\\alpha_{{12}}={a12:g}$")
        style.sonine_line(a, cur["x_1"], cur["Lambda_2"], "second", color, label=lab)
        style.sonine_line(a, cur["x_1"], cur["Lambda_1"], "first", color)
        _converged(a, data, f"fig11, case {case}", "x_1", "Lambda", color)
    a.axhline(0, color="0.7", linewidth=0.6, zorder=0)
    a.set_xlabel(r"$x_1$")
    a.set_ylabel(r"$\Lambda$")
    a.set_xlim(0, 1)
    a.set_title(r"$d=3$, $m_1=m_2$, $\sigma_1=\sigma_2$")
    leg = a.legend(loc="upper center", fontsize=6.5)
    a.add_artist(leg)
    style.approximation_legend(a, ("first", "second", "converged"), loc="lower right")
    return fig


def _plot_ratio(data, ax, keys, labels, title):
    fig, (a,) = style.new_figure(1, ax)
    for color, key, lab in zip(style.COLORS, keys, labels):
        cur = curve(data, key)
        style.sonine_line(a, cur["alpha"], cur["Lambda_ratio"], "second", color, label=lab)
        _converged(a, data, key, "alpha", "Lambda_ratio", color)
    a.axhline(0, color="0.7", linewidth=0.6, zorder=0)
    a.axvspan(0.4, 0.5, color="0.93", zorder=-1, linewidth=0)
    a.set_xlabel(r"$\alpha$")
    a.set_ylabel(r"$\Lambda(\alpha)/\Lambda(1)$")
    a.set_xlim(0.4, 1.0)
    a.set_title(title)
    leg = a.legend(loc="lower right")
    a.add_artist(leg)
    style.approximation_legend(a, ("second", "converged"), loc="lower left")
    return fig


def plot_fig12(data, ax=None):
    return _plot_ratio(data, ax, [f"fig12, mu={_MU_LABEL[m]}" for m in FIG12_MASS_RATIOS],
                       [f"({t}) $m_1/m_2={_MU_LABEL[m]}$" for t, m in zip("abc",
                                                                           FIG12_MASS_RATIOS)],
                       r"$x_1=0.5$, $\sigma_1/\sigma_2=2$")


def plot_fig13(data, ax=None):
    return _plot_ratio(data, ax, [f"fig13, omega={o:g}" for o in FIG13_DIAMETER_RATIOS],
                       [f"({t}) $\\sigma_1/\\sigma_2={o:g}$" for t, o in zip("abc",
                                                                              FIG13_DIAMETER_RATIOS)],
                       r"$x_1=0.5$, $m_1/m_2=2$")


def _h10(data):
    lo = min(np.nanmin(curve(data, f"fig10, x1={x:g}")["Lambda_2"][1:])
             for x in ELASTIC_MOLE_FRACTIONS)
    hi = max(np.nanmax(np.abs(curve(data, f"fig10, x1={x:g}")["Lambda_1"]))
             for x in ELASTIC_MOLE_FRACTIONS)
    rows = [("Fig. 10: min Lambda[2] for sigma_1/sigma_2 > 1 | max |Lambda[1]|",
             f"{lo:.4f} | {hi:.1e}", "Lambda[2] > 0 (BNE), Lambda[1] = 0")]
    for x in ELASTIC_MOLE_FRACTIONS:
        c = value_at(data, f"fig10, x1={x:g}, converged", "diameter_ratio", 5.0, "Lambda")
        s2 = float(np.interp(5.0, *(curve(data, f"fig10, x1={x:g}")[k]
                                    for k in ("diameter_ratio", "Lambda_2"))))
        if np.isfinite(c):
            rows.append((f"Fig. 10: Lambda at sigma_1/sigma_2=5, x_1={x:g}, converged | second",
                         f"{c:.4f} | {s2:.4f}", "(not in the paper)"))
    return rows


def _h11(data):
    rows = []
    for case in RESTITUTION_CASES:
        xc = curve(data, f"fig11, case {case}, critical x_1")["x_1c"]
        rows.append((f"Fig. 11 ({case}): x_1c, first | second Sonine", f"{xc[0]:.4f} | {xc[1]:.4f}",
                     "0.5 by symmetry" if case == "a" else "practically equal"))
    cur = curve(data, "fig11, case b")
    r = cur["Lambda_2"][0] / cur["Lambda_1"][0]
    rows.append(("Fig. 11 (b): Lambda[2]/Lambda[1] at x_1 -> 0", f"{r:.2f}",
                 "differences of about 800%"))
    if "fig11, converged critical x_1:x_1c" in data:
        xc = curve(data, "fig11, converged critical x_1")["x_1c"]
        rows.append(("Fig. 11 (b): x_1c of the converged solution", f"{xc[1]:.4f}",
                     "(not in the paper)"))
    c = value_at(data, "fig11, case b, converged", "x_1", 0.0, "Lambda")
    if np.isfinite(c):
        rows.append(("Fig. 11 (b): Lambda at x_1 -> 0, converged | second Sonine",
                     f"{c:.4f} | {cur['Lambda_2'][0]:.4f}", "(not in the paper)"))
    return rows


def _h12(data):
    rows = []
    for mu in FIG12_MASS_RATIOS:
        cur = curve(data, f"fig12, mu={_MU_LABEL[mu]}")
        sel = cur["alpha"] >= 0.5
        rows.append(("Fig. 12: max |Lambda(alpha)/Lambda(1)|, alpha in [0.5,1], "
                     f"mu={_MU_LABEL[mu]}",
                     f"{np.nanmax(np.abs(cur['Lambda_ratio'][sel])):.3f}",
                     "|Lambda(alpha)| < |Lambda(1)|"))
    return rows


def _h13(data):
    rows = [(f"Fig. 13: alpha where Lambda changes sign, sigma_1/sigma_2={om:g}",
             f"{sign_change_alpha(2.0, om):.3f}",
             "sign change at high inelasticity for sigma_1/sigma_2 = 5" if om == 5
             else "no sign change mentioned") for om in (3.0, 5.0)]
    for om in (3.0, 5.0):
        c = value_at(data, f"fig13, omega={om:g}, converged", "alpha", 0.5, "Lambda_ratio")
        if np.isfinite(c):
            s2 = float(np.interp(0.5, *(curve(data, f"fig13, omega={om:g}")[k]
                                        for k in ("alpha", "Lambda_ratio"))))
            rows.append((f"Fig. 13: Lambda(0.5)/Lambda(1), sigma_1/sigma_2={om:g}, converged | "
                         "second", f"{c:.3f} | {s2:.3f}", "(not in the paper)"))
    return rows


FIGURES = [
    FigureSpec("fig10_lambda_elastic", 10, "Lambda[2] of elastic equal-density mixtures",
               "Second Sonine thermal diffusion factor of an elastic mixture of hard spheres of "
               "equal mass density (m_1/m_2 = (sigma_1/sigma_2)^3) versus the size ratio for "
               "x_1 = 0.2, 0.5 and 0.8. It is positive (Brazil-nut effect), while the first "
               "Sonine factor (grey dashed) is zero for every elastic dilute mixture. The dash-dot "
               "curves with circles are granmix's converged solution (beyond the paper).",
               "segregation", plot_fig10, _h10),
    FigureSpec("fig11_lambda_restitution", 11, "Lambda for mixtures differing only in restitution",
               "Thermal diffusion factor versus x_1 for species of equal mass and size that "
               "differ only in their coefficients of restitution; solid second Sonine, dashed "
               "first Sonine. Segregation is caused by inelasticity alone, and Lambda changes "
               "sign at a critical mole fraction (0.5 in case (a), by symmetry). Dash-dot with "
               "circles: granmix's converged solution (beyond the paper).",
               "segregation", plot_fig11, _h11),
    FigureSpec("fig12_lambda_alpha_mass", 12, "Lambda(alpha)/Lambda(1) for three mass ratios",
               "Second Sonine Lambda(alpha)/Lambda(1) versus the common coefficient of "
               "restitution for an equimolar mixture with sigma_1/sigma_2 = 2 and m_1/m_2 = 4, "
               "8 and 1/4; dash-dot with circles, granmix's converged solution (beyond the "
               "paper). The shaded strip alpha < 0.5 lies outside the paper's range.",
               "segregation", plot_fig12, _h12),
    FigureSpec("fig13_lambda_alpha_size", 13, "Lambda(alpha)/Lambda(1) for three size ratios",
               "Second Sonine Lambda(alpha)/Lambda(1) versus alpha for an equimolar mixture with "
               "m_1/m_2 = 2 and sigma_1/sigma_2 = 1, 3 and 5. For the large size ratios Lambda "
               "changes sign at strong inelasticity (the large particles then sink). Dash-dot with "
               "circles: granmix's converged solution (beyond the paper).",
               "segregation", plot_fig13, _h13),
]
