"""Figs. 14, 15: BNE/RBNE phase diagrams in the (sigma_1/sigma_2, m_1/m_2) plane (Sec. 6).

Boundaries Lambda = 0 from :func:`granmix.segregation_diagram.phase_diagram` (vectorized grid +
marching squares). The converged boundary (issue 13) is located by Brent's method in
m_1/m_2 at a few sigma_1/sigma_2 (:func:`boundary_mass_ratio`), starting from the
second Sonine boundary located the same way, so the shift between them is measured at equal
sigma_1/sigma_2 (1, 1.5, 2, 2.5, 3, 4, 5).

Fig. 14: alpha = 0.8, x_1 = 0.1 (a) and 0.5 (b), first (dashed) and second (solid) Sonine.
Fig. 15: x_1 = 0.7, alpha = 0.9, 0.7, 0.5, second Sonine. BNE (Lambda > 0) lies above each
curve.

:func:`write_phase_diagram` draws the diagram of any fixed d, x_1 and alphas with requested
points marked, and writes its boundary data (``granmix segregation --phase-diagram``).
"""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import brentq

from ..io import atomic_write_text
from ..mixture import Mixture
from ..segregation_diagram import phase_diagram
from ..theory.diffusion import diffusion_coefficients
from . import style
from .base import FigureSpec, curve, image_format, put_curve, save_figure, value_at
from .converged_points import converged_values

DIAMETER_RANGE = (1.0, 5.0)
MASS_RANGE = (0.02, 10.0)
FIG14: dict[str, Any] = {"alpha": 0.8, "mole_fractions": (0.1, 0.5)}
FIG15: dict[str, Any] = {"mole_fraction": 0.7, "alphas": (0.9, 0.7, 0.5)}


def _store(data, key, diagram):
    for k, pts in enumerate(diagram.boundaries):
        put_curve(data, f"{key}, piece {k}", diameter_ratio=pts[:, 0], mass_ratio=pts[:, 1])


def _lambda(order, x1, alpha, omega, mass_ratio, cache):
    mix = Mixture.create(3, x1, mass_ratio, omega, alpha=alpha)
    if order == "converged":
        return float(converged_values(mix, cache)["Lambda"])
    return float(diffusion_coefficients(mix, order).Lambda)


def boundary_mass_ratio(order, mole_fraction: float, alpha: float, diameter_ratio: float,
                        near: float, cache=None) -> float:
    """m_1/m_2 where Lambda (d = 3, common alpha) changes sign at ``diameter_ratio``, nearest
    to ``near``: Brent in log(m_1/m_2) (relative tolerance 10^-3) in a bracket [near/1.25,
    near*1.25], widened by 1.25 up to 8 times (to a factor 6 either side) until Lambda changes
    sign; NaN if it never does
    or Lambda is undefined (flagged) at an end. ``order``: 1, 2 or "converged" (through
    :func:`granmix.figures.converged_points.converged_values`). Lambda is evaluated at
    log(m_1/m_2) rounded to 10^-6, far below the tolerance: the points Brent asks for then
    do not move when the solver's values change by rounding (1e-10), so the stored
    converged values stay the ones a later run asks for."""
    def f(t):  # evaluated on a grid of 1e-6 in log(m_1/m_2): see the docstring
        return _lambda(order, mole_fraction, alpha, diameter_ratio,
                       float(np.exp(round(t, 6))), cache)

    t0, w = round(float(np.log(near)), 6), float(np.log(1.25))
    for k in range(1, 9):
        lo, hi = t0 - k * w, t0 + k * w
        f_lo, f_hi = f(lo), f(hi)
        if not (np.isfinite(f_lo) and np.isfinite(f_hi)):
            return float("nan")
        if f_lo * f_hi < 0:
            return float(np.exp(brentq(f, lo, hi, xtol=1e-3)))
    return float("nan")


def converged_diameter_ratios(quick: bool) -> np.ndarray:
    """Where the converged boundaries of Figs. 14-15 are located (a root takes ~8 points)."""
    return np.array([4.0]) if quick else np.array([1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0])


def _boundary_pair(x1, alpha, omegas, start, cache):
    """Second Sonine and converged boundary m_1/m_2 at each sigma_1/sigma_2 of ``omegas``
    (``start``: the second Sonine boundary key's curve, to seed the brackets)."""
    second, conv = [], []
    for om in omegas:
        guess = float(np.exp(np.interp(om, start["diameter_ratio"], np.log(start["mass_ratio"]))))
        m2 = boundary_mass_ratio(2, x1, alpha, om, guess)
        second.append(m2)
        conv.append(boundary_mass_ratio("converged", x1, alpha, om, m2 if np.isfinite(m2)
                                        else guess, cache))
    return np.array(second), np.array(conv)


def compute_converged(quick: bool, cache=None, data: dict | None = None) -> dict:
    """The converged boundaries Lambda = 0 of Figs. 14-15 at a few sigma_1/sigma_2 (with the
    second Sonine boundary located the same way, for the shift)."""
    if data is None:  # the second Sonine boundaries seed the brackets
        data = {}
        _sonine_boundaries(quick, data)
    om = converged_diameter_ratios(quick)
    curves = [(f"fig14, x1={x1:g}", x1, FIG14["alpha"]) for x1 in FIG14["mole_fractions"]]
    curves += [(f"fig15, alpha={a:g}", FIG15["mole_fraction"], a) for a in FIG15["alphas"]]
    for key, x1, a in curves:
        start = _sorted_piece(data, f"{key}, second Sonine")
        m2, mc = _boundary_pair(x1, a, om, start, cache)
        put_curve(data, f"{key}, converged", diameter_ratio=om, mass_ratio=mc,
                  second_sonine_mass_ratio=m2)
    return data


def _sorted_piece(data, key):
    cur = curve(data, f"{key}, piece 0")
    order = np.argsort(cur["diameter_ratio"])
    return {k: v[order] for k, v in cur.items()}


def compute(quick: bool, dsmc_cache=None, **_) -> dict:
    """The Sonine boundaries of Figs. 14-15 (marching squares on a grid) and the converged
    ones (``dsmc_cache``: the run's cache folder, for the stored converged values)."""
    data: dict = {}
    _sonine_boundaries(quick, data)
    compute_converged(quick, dsmc_cache, data)
    return data


def _sonine_boundaries(quick: bool, data: dict) -> dict:
    res = 160 if quick else 400
    a = FIG14["alpha"]
    for x1 in FIG14["mole_fractions"]:
        diag = phase_diagram(mole_fraction=x1, alpha_11=a, alpha_22=a, alpha_12=a,
                             diameter_ratio_range=DIAMETER_RANGE, mass_ratio_range=MASS_RANGE,
                             resolution=res)
        for order, approx in ((1, "first"), (2, "second")):
            _store(data, f"fig14, x1={x1:g}, {approx} Sonine", diag[order])
    x1 = FIG15["mole_fraction"]
    for a in FIG15["alphas"]:
        diag = phase_diagram(mole_fraction=x1, alpha_11=a, alpha_22=a, alpha_12=a, orders=(2,),
                             diameter_ratio_range=DIAMETER_RANGE, mass_ratio_range=MASS_RANGE,
                             resolution=res)
        _store(data, f"fig15, alpha={a:g}, second Sonine", diag[2])
    return data


def _converged_line(a, data, key, color, label=None):
    if f"{key}, converged:mass_ratio" not in data:
        return
    cur = curve(data, f"{key}, converged")
    ok = np.isfinite(cur["mass_ratio"])
    style.sonine_line(a, cur["diameter_ratio"][ok], cur["mass_ratio"][ok], "converged", color,
                      label=label, marker="o", markersize=3)


def _pieces(data, key):
    k = 0
    while f"{key}, piece {k}:diameter_ratio" in data:
        yield curve(data, f"{key}, piece {k}")
        k += 1


def _axes(a, title, top):
    a.set_xlabel(r"$\sigma_1/\sigma_2$")
    a.set_ylabel(r"$m_1/m_2$")
    a.set_xlim(*DIAMETER_RANGE)
    a.set_ylim(0, top)
    a.set_title(title)
    a.text(0.95, 0.93, "BNE", transform=a.transAxes, ha="right", va="top", fontsize=8)
    a.text(0.95, 0.05, "RBNE", transform=a.transAxes, ha="right", va="bottom", fontsize=8)


def plot_fig14(data, ax=None):
    fig, axes = style.new_figure(2, ax)
    for a, x1, tag in zip(axes, FIG14["mole_fractions"], "ab"):
        for approx in ("first", "second"):
            for cur in _pieces(data, f"fig14, x1={x1:g}, {approx} Sonine"):
                style.sonine_line(a, cur["diameter_ratio"], cur["mass_ratio"], approx,
                                  style.COLORS[0])
        _converged_line(a, data, f"fig14, x1={x1:g}", "0.35")
        _axes(a, f"({tag}) $x_1={x1:g}$, $\\alpha=0.8$", 1.4)
        style.approximation_legend(a, ("first", "second", "converged"), loc="upper center")
    return fig


def plot_fig15(data, ax=None):
    fig, (a,) = style.new_figure(1, ax)
    for color, al in zip(style.COLORS, FIG15["alphas"]):
        for k, cur in enumerate(_pieces(data, f"fig15, alpha={al:g}, second Sonine")):
            style.sonine_line(a, cur["diameter_ratio"], cur["mass_ratio"], "second", color,
                              label=f"$\\alpha={al:g}$" if k == 0 else None)
        _converged_line(a, data, f"fig15, alpha={al:g}", color)
    _axes(a, r"second Sonine (solid), converged (dash-dot, circles), $x_1=0.7$", 3.0)
    a.legend(loc="upper left")
    return fig


def boundary_at(data, key, diameter_ratio):
    """m_1/m_2 of the boundary ``key`` (longest piece) at ``diameter_ratio``."""
    cur = curve(data, f"{key}, piece 0")
    order = np.argsort(cur["diameter_ratio"])
    return float(np.exp(np.interp(diameter_ratio, cur["diameter_ratio"][order],
                                  np.log(cur["mass_ratio"][order]))))


def _shift_row(label, data, key):
    c, s = (value_at(data, f"{key}, converged", "diameter_ratio", 4.0, col)
            for col in ("mass_ratio", "second_sonine_mass_ratio"))
    return (f"{label}: boundary m_1/m_2 at sigma_1/sigma_2=4, converged | second Sonine",
            f"{c:.4f} | {s:.4f} ({100 * (c / s - 1):+.1f}%)", "(not in the paper)")


def _h14(data):
    rows = []
    for x1 in FIG14["mole_fractions"]:
        f = boundary_at(data, f"fig14, x1={x1:g}, first Sonine", 4.0)
        s = boundary_at(data, f"fig14, x1={x1:g}, second Sonine", 4.0)
        rows.append((f"Fig. 14: boundary m_1/m_2 at sigma_1/sigma_2=4, x_1={x1:g}, first | second",
                     f"{f:.3f} | {s:.3f}", "first Sonine overestimates; BNE shrinks as x_1 grows"))
        rows.append(_shift_row(f"Fig. 14, x_1={x1:g}", data, f"fig14, x1={x1:g}"))
    return rows


def _h15(data):
    vals = [boundary_at(data, f"fig15, alpha={a:g}, second Sonine", 4.0) for a in FIG15["alphas"]]
    return [("Fig. 15: boundary m_1/m_2 at sigma_1/sigma_2=4, alpha=0.9 | 0.7 | 0.5",
             " | ".join(f"{v:.3f}" for v in vals),
             "dissipation shrinks BNE; 0.9 and 0.7 similar")] + [
        _shift_row(f"Fig. 15, alpha={a:g}", data, f"fig15, alpha={a:g}") for a in FIG15["alphas"]]


def plot_phase_diagram(diagrams: dict, points=None):
    """A figure of the boundaries Lambda = 0 of ``diagrams`` ({order: PhaseDiagram}, as from
    :func:`granmix.segregation_diagram.phase_diagram`, one set of fixed parameters) in the
    (sigma_1/sigma_2, m_1/m_2) plane, BNE above, RBNE below; ``points``: (k, 2) array of
    (sigma_1/sigma_2, m_1/m_2) to mark. Call inside ``matplotlib.pyplot.rc_context(style.RC)``
    for the figure style."""
    fig, (ax,) = style.new_figure(1)
    any_line = False
    p = next(iter(diagrams.values())).parameters
    for o, dg in diagrams.items():
        lab = "first" if o == 1 else "second"
        for k, pts in enumerate(dg.boundaries):
            style.sonine_line(ax, pts[:, 0], pts[:, 1], lab, style.COLORS[0],
                              label=f"{lab} Sonine" if k == 0 else None)
            any_line = True
    if points is not None:
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        ax.plot(pts[:, 0], pts[:, 1], "k+", ms=6, label="requested point(s)")
    ax.set_xlabel(r"$\sigma_1/\sigma_2$")
    ax.set_ylabel(r"$m_1/m_2$")
    ax.set_yscale("log")
    ax.set_title(f"$d={int(p['dimension'])}$, $x_1={float(p['mole_fraction']):g}$, "
                 f"$\\alpha_{{11}}={float(p['alpha_11']):g}$, "
                 f"$\\alpha_{{22}}={float(p['alpha_22']):g}$, "
                 f"$\\alpha_{{12}}={float(p['alpha_12']):g}$", fontsize=7.5)
    ax.text(0.97, 0.95, "BNE above", transform=ax.transAxes, ha="right", va="top")
    ax.text(0.97, 0.05, "RBNE below", transform=ax.transAxes, ha="right", va="bottom")
    ax.legend(loc="upper left")
    if not any_line:
        style.note(ax, "no boundary Lambda = 0 in this range", loc=(0.03, 0.5))
    return fig


def write_phase_boundaries(diagrams: dict, path) -> Path:
    """Write the boundary points of ``diagrams`` ({order: PhaseDiagram}) to the CSV file
    ``path``: columns order, piece, diameter_ratio, mass_ratio (full precision)."""
    fh = io.StringIO(newline="")
    w = csv.writer(fh)
    w.writerow(["order", "piece", "diameter_ratio", "mass_ratio"])
    for o, dg in diagrams.items():
        for k, pts in enumerate(dg.boundaries):
            for x, y in pts:
                w.writerow([o, k, repr(float(x)), repr(float(y))])
    return atomic_write_text(path, fh.getvalue())


def write_phase_diagram(png, *, dimension: int, mole_fraction: float, alpha_11: float,
                        alpha_22: float, alpha_12: float, orders=(1, 2),
                        diameter_ratio_range=(1.0, 5.0), mass_ratio_range=(0.05, 10.0),
                        resolution: int = 400, points=None) -> tuple[Path, Path]:
    """Compute the BNE/RBNE phase diagram at fixed d, x_1 and alphas
    (:func:`granmix.segregation_diagram.phase_diagram`), draw it to the image ``png``
    (:func:`plot_phase_diagram`, ``points`` marked) and write the boundary data next to it
    with suffix .csv (:func:`write_phase_boundaries`). Returns (image path, CSV path)."""
    import matplotlib.pyplot as plt

    image_format(png)  # an unknown suffix is refused before the computation
    diagrams = phase_diagram(dimension=dimension, orders=orders,
                             diameter_ratio_range=diameter_ratio_range,
                             mass_ratio_range=mass_ratio_range, resolution=resolution,
                             mole_fraction=mole_fraction, alpha_11=alpha_11,
                             alpha_22=alpha_22, alpha_12=alpha_12)
    png = Path(png)
    with plt.rc_context(style.RC):
        fig = plot_phase_diagram(diagrams, points)
        try:
            save_figure(fig, png)
        finally:
            plt.close(fig)
    return png, write_phase_boundaries(diagrams, png.with_suffix(".csv"))


FIGURES = [
    FigureSpec("fig14_phase_alpha08", 14, "BNE/RBNE phase diagram at alpha = 0.8",
               "Boundary Lambda = 0 between the Brazil-nut (above) and reverse Brazil-nut "
               "(below) regimes of hard spheres with alpha = 0.8, for x_1 = 0.1 (a) and 0.5 (b); "
               "dashed first Sonine (m_1/m_2 = T_1/T_2, eq. 6.6), solid second Sonine; dash-dot "
               "with circles, granmix's converged solution at sigma_1/sigma_2 = 1, 1.5, ..., 5 "
               "(beyond the paper).",
               "phase", plot_fig14, _h14),
    FigureSpec("fig15_phase_x07", 15, "BNE/RBNE phase diagram at x_1 = 0.7",
               "Second Sonine boundary Lambda = 0 for hard spheres with x_1 = 0.7 and common "
               "alpha = 0.9, 0.7, 0.5; BNE above each curve. Dissipation raises the boundary, "
               "strongly at alpha = 0.5. Dash-dot with circles: granmix's converged solution at "
               "sigma_1/sigma_2 = 1, 1.5, ..., 5 (beyond the paper).", "phase", plot_fig15, _h15),
]
