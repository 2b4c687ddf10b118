"""Figs. 4-6: D(alpha)/D(1), D_p(alpha)/D_p(1) and ``D'*(alpha)`` of hard spheres (Sec. 5).

x_1 = 0.2, sigma_1 = sigma_2, common alpha, mass ratios mu = 0.5 and 4 (the two values of the
text's statements). Three approximations: first Sonine (eqs. 3.25-3.27), modified first Sonine
(ref. GFM09: ``diffusion_coefficients(order=1, reference="hcs_cumulants")``, equal to
:func:`granmix.modified_sonine.modified_first_sonine`) and second Sonine (eqs. a28-a31); D
and D_p are divided by their elastic values in the same approximation, D'* is shown as it is
(it vanishes at alpha = 1 in both first Sonine approximations).
"""

from __future__ import annotations

import numpy as np

from ..mixture import Mixture
from ..theory.diffusion import diffusion_coefficients, evaluate_both
from . import style
from .base import FigureSpec, curve, put_curve

MOLE_FRACTION = 0.2
MASS_RATIOS = (0.5, 4.0)
APPROX = ("first", "modified", "second")


def compute(quick: bool, **_) -> dict:
    alpha = np.linspace(0.5, 1.0, 26 if quick else 101)
    data: dict = {}
    for mu in MASS_RATIOS:
        mix = Mixture.create(3, MOLE_FRACTION, mu, 1.0, alpha=alpha)
        first, second = evaluate_both(mix)
        mod = diffusion_coefficients(mix, 1, reference="hcs_cumulants")  # modified first
        for approx, r in (("first", first), ("modified", mod), ("second", second)):
            put_curve(data, f"mu={mu:g}, {approx} Sonine", alpha=alpha,
                      D_star=r.D_star, D_ratio=r.D_star / r.D_star[-1],
                      D_p_star=r.D_p_star, D_p_ratio=r.D_p_star / r.D_p_star[-1],
                      D_prime_star=r.D_prime_star)
        put_curve(data, f"mu={mu:g}, HCS cumulants", alpha=alpha, a2_1=mod.hcs.a2_1,
                  a2_2=mod.hcs.a2_2, temperature_ratio=mod.hcs.temperature_ratio,
                  maxwellian_temperature_ratio=mod.hcs.maxwellian_temperature_ratio)
    return data


_QUANTITY = {
    "D": ("D_ratio", r"$D(\alpha)/D(1)$"),
    "D_p": ("D_p_ratio", r"$D_p(\alpha)/D_p(1)$"),
    "D_prime": ("D_prime_star", r"$D'^{*}(\alpha)$"),
}


def plot(data: dict, ax=None, quantity: str = "D"):
    """One of Figs. 4 (``quantity='D'``), 5 (``'D_p'``), 6 (``'D_prime'``)."""
    column, ylabel = _QUANTITY[quantity]
    fig, (a,) = style.new_figure(1, ax)
    for color, mu in zip(style.COLORS, MASS_RATIOS):
        for approx in APPROX:
            cur = curve(data, f"mu={mu:g}, {approx} Sonine")
            style.sonine_line(a, cur["alpha"], cur[column], approx, color,
                              label=f"$\\mu={mu:g}$" if approx == "second" else None)
    a.set_xlabel(r"$\alpha$")
    a.set_ylabel(ylabel)
    a.set_xlim(0.5, 1.0)
    a.set_title(r"$d=3$, $x_1=0.2$, $\sigma_1=\sigma_2$")
    leg = a.legend(loc="upper right" if quantity != "D_prime" else "center right")
    a.add_artist(leg)
    style.approximation_legend(a, APPROX, loc="upper center" if quantity != "D_prime"
                               else "upper right")
    return fig


def _at(data, mu, approx, column, alpha):
    cur = curve(data, f"mu={mu:g}, {approx} Sonine")
    return float(np.interp(alpha, cur["alpha"], cur[column]))


def relative_difference(data, mu, column, alpha=0.5):
    """(first - second)/second of ``column`` at ``alpha`` (the text's convention)."""
    f, s = _at(data, mu, "first", column, alpha), _at(data, mu, "second", column, alpha)
    return (f - s) / s


def headline_D(data):
    return [(f"Fig. 4: D(0.5)/D(1) at mu={mu:g}, first | modified | second",
             " | ".join(f"{_at(data, mu, a, 'D_ratio', 0.5):.3f}" for a in APPROX),
             "monotonic increase; first Sonine slightly above second") for mu in MASS_RATIOS]


def headline_Dp(data):
    return [(f"Fig. 5: (D_p[1]-D_p[2])/D_p[2] at alpha=0.5, mu={mu:g}",
             f"{100 * relative_difference(data, mu, 'D_p_ratio'):.1f}%",
             "about 4%" if mu == 4 else "about 63%") for mu in (4.0, 0.5)]


def headline_Dprime(data):
    rows = []
    for mu in MASS_RATIOS:
        f, m = _at(data, mu, "first", "D_prime_star", 0.5), _at(data, mu, "modified",
                                                                 "D_prime_star", 0.5)
        rows.append((f"Fig. 6: D'*(0.5) at mu={mu:g}, first | modified | second",
                     f"{f:.4f} | {m:.4f} | {_at(data, mu, 'second', 'D_prime_star', 0.5):.4f}",
                     "modified close to first; weak alpha-dependence for mu<1"))
    return rows


_COMMON = ("Hard spheres with x_1 = 0.2 and equal diameters, common coefficient of restitution "
           "alpha, mass ratios mu = 0.5 and 4 (colours). Dashed: first Sonine; dotted: modified "
           "first Sonine (HCS reference distributions with their fourth cumulants, derived in "
           "docs/modified_sonine.md); solid: second Sonine.")

FIGURES = [
    FigureSpec("fig04_D_alpha", 4, "Mutual diffusion versus alpha",
               "Mutual diffusion coefficient divided by its elastic value in each approximation. "
               + _COMMON, "alpha_dependence", lambda data, ax=None: plot(data, ax, "D"),
               headline_D),
    FigureSpec("fig05_Dp_alpha", 5, "Pressure diffusion versus alpha",
               "Pressure diffusion coefficient divided by its elastic value in each "
               "approximation. " + _COMMON, "alpha_dependence",
               lambda data, ax=None: plot(data, ax, "D_p"), headline_Dp),
    FigureSpec("fig06_Dprime_alpha", 6, "Thermal diffusion versus alpha",
               "Reduced thermal diffusion coefficient D'* (eq. 3.23); it vanishes at alpha = 1 "
               "in both first Sonine approximations but not in the second. " + _COMMON,
               "alpha_dependence", lambda data, ax=None: plot(data, ax, "D_prime"),
               headline_Dprime),
]
