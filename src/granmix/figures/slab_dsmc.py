"""Figs. 18-20: the slab DSMC of thermal-diffusion segregation against the theory (issue 12).

Beyond the paper, whose Sec. 6 ends by announcing DSMC of the segregation it predicts: a
binary mixture between a hot (bottom) and a cold plate, with the white-noise thermostat that
keeps the bulk in a Navier-Stokes state (docs/segregation_dsmc.md).

* Fig. 18: the profiles x_1(z) and T(z) of one BNE and one RBNE mixture of the Fig. 14 map.
* Fig. 19: the DSMC Lambda against the first and second Sonine approximations and the
  converged solution, as a function of alpha (a) and of x_1 (b), at m_1/m_2 = 2,
  sigma_1 = sigma_2.
* Fig. 20: the DSMC BNE/RBNE map of Fig. 14 (alpha = 0.8; x_1 = 0.1 and 0.5) over the
  theory's boundaries Lambda = 0.

The slab runs take minutes each (a map of 36 points is 15-25 min on 2 cores), so the figures
read the shipped runs ``slab_reference.json`` (next to this module) in both the quick and the
full mode; ``tools/slab_reference.py`` writes that file from the run folders of
``granmix dsmc segregation-map``, each of which records its whole configuration (slab
settings, seeds, kernel version: the run policy of these points), and
docs/segregation_dsmc.md gives the commands. The theory at the DSMC points is the map's: Lambda
of each approximation at the run's bulk x_1 (the undriven gas of the paper: the theory has no
thermostat).
"""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path

import numpy as np

from ..mixture import Mixture
from ..segregation_diagram import phase_diagram
from ..theory.diffusion import diffusion_coefficients
from . import phase, style
from .base import FigureSpec, curve, put_curve

#: the shipped runs (tools/slab_reference.py writes it)
SHIPPED_FILE = Path(__file__).with_name("slab_reference.json")
#: the maps of Fig. 20 (keys of the shipped file) and their mole fractions
MAPS = {"x1=0.1": 0.1, "x1=0.5": 0.5}
#: the lines of Fig. 19 and their abscissa
LINES = {"alpha": "alpha_12", "x1": "mole_fraction"}
APPROX = (("first_sonine", "first"), ("second_sonine", "second"), ("converged", "converged"))


@cache
def shipped() -> dict:
    """The shipped slab runs (maps, lines and profiles; read once)."""
    return json.loads(SHIPPED_FILE.read_text())


def _rows(points, key):
    return np.array([np.nan if p.get(key) is None else float(p[key]) for p in points])


def _put_points(data, name, points):
    regime = {"BNE": 1.0, "RBNE": -1.0}
    put_curve(data, name, mole_fraction=_rows(points, "mole_fraction"),
              mass_ratio=_rows(points, "mass_ratio"),
              diameter_ratio=_rows(points, "diameter_ratio"),
              alpha_12=_rows(points, "alpha_12"), Lambda=_rows(points, "Lambda"),
              Lambda_error=_rows(points, "Lambda_error"),
              mole_fraction_bulk=_rows(points, "mole_fraction_bulk"),
              # 1 BNE, -1 RBNE, 0 undecided, NaN not a result
              regime=[regime.get(p["regime"], 0.0) if p["status"] == "steady" else np.nan
                      for p in points],
              **{f"Lambda_{k}": _rows(points, f"Lambda_{k}") for k, _ in APPROX})


def compute(quick: bool, dsmc_cache=None, **_) -> dict:
    """The shipped runs as curves, the Sonine curves of Fig. 19 and the boundaries of Fig. 20
    (``dsmc_cache``: the run's cache folder, for the converged boundary's stored values)."""
    ref = shipped()
    data: dict = {}
    for label, prof in ref["profiles"].items():
        put_curve(data, f"profiles {label}",
                  **{k: prof[k] for k in ("z", "x_1", "x_1_error", "T", "T_error")})
        put_curve(data, f"profiles {label}, window", z=prof["window"])
    for line, axis in LINES.items():
        points = ref["lines"][line]["points"]
        _put_points(data, f"line {line}, DSMC", points)
        p0 = points[0]
        if axis == "alpha_12":
            x = np.linspace(0.55, 1.0, 19 if quick else 46)
            mix = Mixture.create(3, p0["mole_fraction"], p0["mass_ratio"],
                                 p0["diameter_ratio"], alpha=x)
        else:
            x = np.linspace(0.02, 0.98, 25 if quick else 49)
            mix = Mixture.create(3, x, p0["mass_ratio"], p0["diameter_ratio"],
                                 alpha=p0["alpha_12"])
        for order, approx in ((1, "first"), (2, "second")):
            put_curve(data, f"line {line}, {approx} Sonine", x=x,
                      Lambda=diffusion_coefficients(mix, order).Lambda)
    om = phase.converged_diameter_ratios(quick)
    for name, x1 in MAPS.items():
        _put_points(data, f"map {name}, DSMC", ref["maps"][name]["points"])
        a = phase.FIG14["alpha"]
        diag = phase_diagram(mole_fraction=x1, alpha_11=a, alpha_22=a, alpha_12=a,
                             diameter_ratio_range=phase.DIAMETER_RANGE,
                             mass_ratio_range=phase.MASS_RANGE, resolution=160 if quick else 400)
        for order, approx in ((1, "first"), (2, "second")):
            phase._store(data, f"map {name}, {approx} Sonine", diag[order])
        start = phase._sorted_piece(data, f"map {name}, second Sonine")
        _, mc = phase._boundary_pair(x1, a, om, start, dsmc_cache)
        put_curve(data, f"map {name}, converged", diameter_ratio=om, mass_ratio=mc)
    data["dsmc_status"] = np.array(
        f"shipped slab runs (slab kernel version {ref['slab_kernel_version']}, "
        f"{ref['runs']} runs), read in the quick and the full mode")
    return data


# ------------------------------------------------------------------------------ Fig. 18
def plot_fig18(data, ax=None):
    fig, axes = style.new_figure(2, ax)
    for a, label, tag in zip(axes, ("BNE", "RBNE"), "ab"):
        cur = curve(data, f"profiles {label}")
        lo, hi = curve(data, f"profiles {label}, window")["z"]
        a.axvspan(lo, hi, color="0.93", zorder=0)
        a.errorbar(cur["z"], cur["x_1"], yerr=cur["x_1_error"], fmt="o", ms=2.5,
                   color=style.COLORS[0], elinewidth=0.7, label="$x_1$")
        a.set_xlabel(r"$z/\lambda$")
        a.set_ylabel("$x_1$", color=style.COLORS[0])
        t = a.twinx()
        t.errorbar(cur["z"], cur["T"], yerr=cur["T_error"], fmt="s", ms=2.2,
                   color=style.COLORS[1], elinewidth=0.7)
        t.set_ylabel("$T$", color=style.COLORS[1])
        meta = shipped()["profiles"][label]
        a.set_title(f"({tag}) {label}: $m_1/m_2={meta['mass_ratio']:g}$, "
                    f"$\\sigma_1/\\sigma_2={meta['diameter_ratio']:g}$", fontsize=8)
        style.note(a, f"$\\Lambda={meta['Lambda']:.3f}\\pm{meta['Lambda_error']:.3f}$ "
                      "(fit window shaded)", loc=(0.28, 0.04))
    return fig


def _h18(data):
    rows = []
    for label in ("BNE", "RBNE"):
        m = shipped()["profiles"][label]
        rows.append((f"Fig. 18 ({label}): DSMC Lambda | converged at the bulk x_1, "
                     f"m_1/m_2={m['mass_ratio']:g}, sigma_1/sigma_2={m['diameter_ratio']:g}",
                     f"{m['Lambda']:.3f} +- {m['Lambda_error']:.3f} | "
                     f"{m['Lambda_converged']:.3f}", "(beyond the paper)"))
    return rows


# ------------------------------------------------------------------------------ Fig. 19
def plot_fig19(data, ax=None):
    fig, axes = style.new_figure(2, ax)
    for a, line, xlabel, tag in zip(axes, LINES, (r"$\alpha$", "$x_1$"), "ab"):
        for approx in ("first", "second"):
            cur = curve(data, f"line {line}, {approx} Sonine")
            style.sonine_line(a, cur["x"], cur["Lambda"], approx, style.COLORS[0])
        pts = curve(data, f"line {line}, DSMC")
        x = pts[LINES[line]] if line == "alpha" else pts["mole_fraction_bulk"]
        style.sonine_line(a, x, pts["Lambda_converged"], "converged", "0.35", marker="o",
                          markersize=3)
        style.dsmc_points(a, x, pts["Lambda"], pts["Lambda_error"], style.COLORS[1])
        a.axhline(0.0, color="0.6", linewidth=0.6)
        a.set_xlabel(xlabel)
        a.set_ylabel(r"$\Lambda$")
        p0 = shipped()["lines"][line]["points"][0]
        fixed = (f"$x_1={p0['mole_fraction']:g}$" if line == "alpha"
                 else f"$\\alpha={p0['alpha_12']:g}$")
        a.set_title(f"({tag}) $m_1/m_2={p0['mass_ratio']:g}$, {fixed}", fontsize=8)
        style.approximation_legend(a, ("first", "second", "converged"), dsmc=True,
                                   loc="best")
    return fig


def _h19(data):
    rows = []
    for line in LINES:
        pts = curve(data, f"line {line}, DSMC")
        dev = (pts["Lambda"] - pts["Lambda_converged"]) / pts["Lambda_error"]
        rows.append((f"Fig. 19 ({line}): DSMC Lambda against the converged one, in errors "
                     "(range over the points)",
                     f"{np.nanmin(dev):+.1f} ... {np.nanmax(dev):+.1f}",
                     "(beyond the paper; the theory has no thermostat)"))
    return rows


# ------------------------------------------------------------------------------ Fig. 20
_MARKERS = {1.0: ("^", "BNE"), -1.0: ("v", "RBNE"), 0.0: ("o", "undecided")}


def plot_fig20(data, ax=None):
    fig, axes = style.new_figure(2, ax)
    for a, (name, x1), tag in zip(axes, MAPS.items(), "ab"):
        for approx in ("first", "second"):
            for cur in phase._pieces(data, f"map {name}, {approx} Sonine"):
                style.sonine_line(a, cur["diameter_ratio"], cur["mass_ratio"], approx,
                                  style.COLORS[0])
        phase._converged_line(a, data, f"map {name}", "0.35")
        pts = curve(data, f"map {name}, DSMC")
        for value, (marker, label) in _MARKERS.items():
            sel = pts["regime"] == value
            filled = value != 0.0
            a.plot(pts["diameter_ratio"][sel], pts["mass_ratio"][sel], marker, ms=4,
                   color=style.COLORS[1], mfc=style.COLORS[1] if filled else "white",
                   linestyle="none", label=f"DSMC {label}")
        bad = ~np.isfinite(pts["regime"])
        a.plot(pts["diameter_ratio"][bad], pts["mass_ratio"][bad], "x", ms=4, color="0.4",
               linestyle="none", label="not a result")
        phase._axes(a, f"({tag}) DSMC map, $x_1={x1:g}$, $\\alpha=0.8$", 2.3)
        a.set_xlim(phase.DIAMETER_RANGE[0], phase.DIAMETER_RANGE[1] + 0.25)  # edge markers
        a.legend(loc="upper left", fontsize=6, ncol=2)
    return fig


def _h20(data):
    rows = []
    for name in MAPS:
        agree = shipped()["maps"][name]["sign_agreement"]
        parts = [f"{approx} {agree[key]['agree']}/{agree[key]['decided']}"
                 for key, approx in APPROX]
        rows.append((f"Fig. 20 ({name}): decided DSMC points whose sign each approximation "
                     "gives", ", ".join(parts), "(beyond the paper)"))
    return rows


FIGURES = [
    FigureSpec("fig18_slab_profiles", 18, "Slab DSMC: profiles of a BNE and an RBNE mixture",
               "Time-averaged profiles of the mole fraction x_1 (circles, left axis) and the "
               "temperature T (squares, right axis) between a hot bottom plate (T = 3) and a "
               "cold top plate (T = 1), H = 20 mean free paths, white-noise thermostat at "
               "T = 2, alpha = 0.8, x_1 = 0.5, d = 3; one-standard-error bars from 20 blocks. "
               "The shaded window, 3 local mean free paths from each plate, is where Lambda "
               "is fitted (eq. 6.1). (a) the heavier species rises to the cold plate (BNE); "
               "(b) it sinks to the hot one (RBNE). Beyond the paper (issue 12).",
               "slab_dsmc", plot_fig18, _h18, uses_dsmc=True),
    FigureSpec("fig19_slab_lambda", 19, "Slab DSMC Lambda against the theory",
               "Thermal diffusion factor Lambda from slab DSMC (open circles, one standard "
               "error) against the first (dashed) and second (solid) Sonine approximations "
               "and the converged solution (dash-dot with circles, at each run's bulk x_1), "
               "for m_1/m_2 = 2, sigma_1 = sigma_2, d = 3: (a) against a common alpha at "
               "x_1 = 0.5, (b) against x_1 at alpha = 0.9. The slab is driven by the "
               "white-noise thermostat, the theory is the paper's undriven one. Beyond the "
               "paper (issue 12).", "slab_dsmc", plot_fig19, _h19, uses_dsmc=True),
    FigureSpec("fig20_slab_map", 20, "Slab DSMC BNE/RBNE map over the Fig. 14 boundaries",
               "The regime of each slab DSMC run (triangles up: BNE, Lambda beyond 2 errors "
               "above 0; down: RBNE; open circles: undecided; crosses: not a result by the "
               "run's own diagnostics) on a 6 x 6 grid of the (sigma_1/sigma_2, m_1/m_2) plane "
               "of Fig. 14 (alpha = 0.8, x_1 = 0.1 (a) and 0.5 (b)), over the boundaries "
               "Lambda = 0 of the first (dashed) and second (solid) Sonine approximations and "
               "of the converged solution (dash-dot). Beyond the paper (issue 12).",
               "slab_dsmc", plot_fig20, _h20, uses_dsmc=True),
]
