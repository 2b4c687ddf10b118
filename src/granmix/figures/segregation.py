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
from .base import FigureSpec, curve, put_curve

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


def compute(quick: bool, **_) -> dict:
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
    return data


def plot_fig10(data, ax=None):
    fig, (a,) = style.new_figure(1, ax)
    for color, x1, tag in zip(style.COLORS, ELASTIC_MOLE_FRACTIONS, "abc"):
        cur = curve(data, f"fig10, x1={x1:g}")
        style.sonine_line(a, cur["diameter_ratio"], cur["Lambda_2"], "second", color,
                          label=f"({tag}) $x_1={x1:g}$")
    cur = curve(data, f"fig10, x1={ELASTIC_MOLE_FRACTIONS[0]:g}")
    style.sonine_line(a, cur["diameter_ratio"], cur["Lambda_1"], "first", "0.4",
                      label=r"$\Lambda[1]$ (all $x_1$)")
    a.set_xlabel(r"$\sigma_1/\sigma_2$")
    a.set_ylabel(r"$\Lambda[2]$")
    a.set_xlim(1, 5)
    a.set_title(r"elastic, $d=3$, $m_1/m_2=(\sigma_1/\sigma_2)^3$")
    a.legend(loc="upper left")
    return fig


def plot_fig11(data, ax=None):
    fig, (a,) = style.new_figure(1, ax)
    for color, case in zip(style.COLORS, RESTITUTION_CASES):
        cur = curve(data, f"fig11, case {case}")
        a11, a22, a12 = RESTITUTION_CASES[case]
        lab = (f"({case}) $\\alpha_{{11}}={a11:g}$, $\\alpha_{{22}}={a22:g}$, "
               f"$\\alpha_{{12}}={a12:g}$")
        style.sonine_line(a, cur["x_1"], cur["Lambda_2"], "second", color, label=lab)
        style.sonine_line(a, cur["x_1"], cur["Lambda_1"], "first", color)
    a.axhline(0, color="0.7", linewidth=0.6, zorder=0)
    a.set_xlabel(r"$x_1$")
    a.set_ylabel(r"$\Lambda$")
    a.set_xlim(0, 1)
    a.set_title(r"$d=3$, $m_1=m_2$, $\sigma_1=\sigma_2$")
    leg = a.legend(loc="upper center", fontsize=6.5)
    a.add_artist(leg)
    style.approximation_legend(a, loc="lower left")
    return fig


def _plot_ratio(data, ax, keys, labels, title):
    fig, (a,) = style.new_figure(1, ax)
    for color, key, lab in zip(style.COLORS, keys, labels):
        cur = curve(data, key)
        style.sonine_line(a, cur["alpha"], cur["Lambda_ratio"], "second", color, label=lab)
    a.axhline(0, color="0.7", linewidth=0.6, zorder=0)
    a.axvspan(0.4, 0.5, color="0.93", zorder=-1, linewidth=0)
    a.set_xlabel(r"$\alpha$")
    a.set_ylabel(r"$\Lambda(\alpha)/\Lambda(1)$")
    a.set_xlim(0.4, 1.0)
    a.set_title(title)
    a.legend(loc="lower right")
    return fig


def plot_fig12(data, ax=None):
    return _plot_ratio(data, ax, [f"fig12, mu={_MU_LABEL[m]}" for m in FIG12_MASS_RATIOS],
                       [f"({t}) $m_1/m_2={_MU_LABEL[m]}$" for t, m in zip("abc",
                                                                           FIG12_MASS_RATIOS)],
                       r"second Sonine, $x_1=0.5$, $\sigma_1/\sigma_2=2$")


def plot_fig13(data, ax=None):
    return _plot_ratio(data, ax, [f"fig13, omega={o:g}" for o in FIG13_DIAMETER_RATIOS],
                       [f"({t}) $\\sigma_1/\\sigma_2={o:g}$" for t, o in zip("abc",
                                                                              FIG13_DIAMETER_RATIOS)],
                       r"second Sonine, $x_1=0.5$, $m_1/m_2=2$")


def _h10(data):
    lo = min(np.nanmin(curve(data, f"fig10, x1={x:g}")["Lambda_2"][1:])
             for x in ELASTIC_MOLE_FRACTIONS)
    hi = max(np.nanmax(np.abs(curve(data, f"fig10, x1={x:g}")["Lambda_1"]))
             for x in ELASTIC_MOLE_FRACTIONS)
    return [("Fig. 10: min Lambda[2] for sigma_1/sigma_2 > 1 | max |Lambda[1]|",
             f"{lo:.4f} | {hi:.1e}", "Lambda[2] > 0 (BNE), Lambda[1] = 0")]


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
    return [(f"Fig. 13: alpha where Lambda changes sign, sigma_1/sigma_2={om:g}",
             f"{sign_change_alpha(2.0, om):.3f}",
             "sign change at high inelasticity for sigma_1/sigma_2 = 5" if om == 5
             else "no sign change mentioned") for om in (3.0, 5.0)]


FIGURES = [
    FigureSpec("fig10_lambda_elastic", 10, "Lambda[2] of elastic equal-density mixtures",
               "Second Sonine thermal diffusion factor of an elastic mixture of hard spheres of "
               "equal mass density (m_1/m_2 = (sigma_1/sigma_2)^3) versus the size ratio for "
               "x_1 = 0.2, 0.5 and 0.8. It is positive (Brazil-nut effect), while the first "
               "Sonine factor (grey dashed) is zero for every elastic dilute mixture.",
               "segregation", plot_fig10, _h10),
    FigureSpec("fig11_lambda_restitution", 11, "Lambda for mixtures differing only in restitution",
               "Thermal diffusion factor versus x_1 for species of equal mass and size that "
               "differ only in their coefficients of restitution; solid second Sonine, dashed "
               "first Sonine. Segregation is caused by inelasticity alone, and Lambda changes "
               "sign at a critical mole fraction (0.5 in case (a), by symmetry).",
               "segregation", plot_fig11, _h11),
    FigureSpec("fig12_lambda_alpha_mass", 12, "Lambda(alpha)/Lambda(1) for three mass ratios",
               "Second Sonine Lambda(alpha)/Lambda(1) versus the common coefficient of "
               "restitution for an equimolar mixture with sigma_1/sigma_2 = 2 and m_1/m_2 = 4, "
               "8 and 1/4. The shaded strip alpha < 0.5 lies outside the paper's range.",
               "segregation", plot_fig12, _h12),
    FigureSpec("fig13_lambda_alpha_size", 13, "Lambda(alpha)/Lambda(1) for three size ratios",
               "Second Sonine Lambda(alpha)/Lambda(1) versus alpha for an equimolar mixture with "
               "m_1/m_2 = 2 and sigma_1/sigma_2 = 1, 3 and 5. For the large size ratios Lambda "
               "changes sign at strong inelasticity (the large particles then sink).",
               "segregation", plot_fig13, _h13),
]
