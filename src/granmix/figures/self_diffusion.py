"""Fig. 1: self-diffusion coefficient D(alpha)/D(1) of hard disks (d = 2) and spheres (d = 3).

Theory: first Sonine eq. (3.31) and second Sonine eq. (3.30) (corrected, see
:func:`granmix.self_diffusion_coefficient`), each divided by its own elastic value.
DSMC: self-diffusion of mechanically equivalent particles in the HCS, through
:mod:`granmix.figures.dsmc_points`. The converged solution (docs/converged.md; the tracer
limit of identical particles, x_1 = 0, which gives the self-diffusion coefficient at any
x_1), through :mod:`granmix.figures.converged_points`, on 10 values of alpha.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..mixture import Mixture
from ..theory.diffusion import self_diffusion_coefficient
from . import style
from .base import FigureSpec, curve, put_curve, value_at
from .converged_points import converged_values
from .dsmc_points import DSMCRequest, describe_run, ratio_series, scale_for

DIMENSIONS = (2, 3)


def dsmc_alphas(quick: bool) -> np.ndarray:
    return np.array([0.2, 0.5, 0.8]) if quick else np.round(np.arange(0.1, 1.0, 0.1), 2)


def compute(quick: bool, dsmc_cache: Path | None = None) -> dict:
    """Theory curves for d = 2, 3 and, where available, DSMC points with error bars."""
    data = compute_sonine(quick)
    compute_converged(quick, dsmc_cache, data)
    scale = scale_for(quick)
    for d in DIMENSIONS:
        reqs = [DSMCRequest("self", d, alpha_11=a, alpha_22=a, alpha_12=a, scale=scale)
                for a in dsmc_alphas(quick)]
        ref = DSMCRequest("self", d, scale=scale)
        val, err = ratio_series(reqs, ref, dsmc_cache)
        put_curve(data, f"d={d}, DSMC", alpha=dsmc_alphas(quick), D_ratio=val, D_ratio_error=err)
    data["dsmc_status"] = np.array(describe_run(scale))
    return data


def compute_sonine(quick: bool, data: dict | None = None) -> dict:
    """The first and second Sonine D(alpha)/D(1) of d = 2, 3 (eqs. 3.31, 3.30 corrected)."""
    data = {} if data is None else data
    alpha = np.linspace(0.1, 1.0, 46 if quick else 181)
    for d in DIMENSIONS:
        for order, approx in ((1, "first"), (2, "second")):
            D = self_diffusion_coefficient(d, alpha, order)
            D1 = self_diffusion_coefficient(d, 1.0, order)
            put_curve(data, f"d={d}, {approx} Sonine", alpha=alpha, D_ratio=D / D1,
                      D_star=D)
    return data


def converged_alphas(quick: bool) -> np.ndarray:
    return np.array([0.5, 1.0]) if quick else np.round(np.linspace(0.1, 1.0, 10), 2)


def compute_converged(quick: bool, cache: Path | None = None, data: dict | None = None) -> dict:
    """The converged self-diffusion D(alpha)/D(1) of d = 2, 3 (x_1 = 0, identical species)."""
    data = {} if data is None else data
    alpha = converged_alphas(quick)
    for d in DIMENSIONS:
        D = converged_values(Mixture.create(d, 0.0, 1.0, 1.0, alpha=alpha), cache)["D_star"]
        D1 = converged_values(Mixture.create(d, 0.0, 1.0, 1.0, alpha=1.0), cache)["D_star"]
        put_curve(data, f"d={d}, converged", alpha=alpha, D_ratio=D / D1, D_star=D)
    return data


def plot(data: dict, ax=None):
    fig, axes = style.new_figure(2, ax)
    for a, d in zip(axes, DIMENSIONS):
        c = style.COLORS[0]
        for approx in ("first", "second"):
            cur = curve(data, f"d={d}, {approx} Sonine")
            style.sonine_line(a, cur["alpha"], cur["D_ratio"], approx, c)
        if f"d={d}, converged:alpha" in data:
            cur = curve(data, f"d={d}, converged")
            style.sonine_line(a, cur["alpha"], cur["D_ratio"], "converged", "0.35")
        cur = curve(data, f"d={d}, DSMC")
        style.dsmc_points(a, cur["alpha"], cur["D_ratio"], cur["D_ratio_error"], c)
        a.set_xlabel(r"$\alpha$")
        a.set_ylabel(r"$D(\alpha)/D(1)$")
        a.set_title("hard disks ($d=2$)" if d == 2 else "hard spheres ($d=3$)")
        a.set_xlim(0.1, 1.0)
        style.approximation_legend(a, ("first", "second", "converged"), dsmc=True,
                                  loc="upper right")
    return fig


def headline(data: dict) -> list:
    rows = []
    for d in DIMENSIONS:
        f = curve(data, f"d={d}, first Sonine")
        s = curve(data, f"d={d}, second Sonine")
        i = int(np.argmin(np.abs(f["alpha"] - 0.1)))
        rows.append((f"Fig. 1, d={d}: D(0.1)/D(1), first | second Sonine",
                     f"{f['D_ratio'][i]:.3f} | {s['D_ratio'][i]:.3f}",
                     "second Sonine below first; closer to DSMC (esp. disks)"))
        c = value_at(data, f"d={d}, converged", "alpha", 0.1, "D_ratio")
        if np.isfinite(c):
            rows.append((f"Fig. 1, d={d}: D(0.1)/D(1), converged", f"{c:.3f}",
                         "(not in the paper)"))
    return rows


FIGURES = [FigureSpec(
    name="fig01_self_diffusion", number=1, title="Self-diffusion versus restitution",
    caption=("Self-diffusion coefficient of mechanically equivalent particles, divided by its "
             "elastic value in the same approximation, versus the common coefficient of "
             "restitution alpha; left hard disks, right hard spheres. Dashed: first Sonine "
             "approximation (eq. 3.31); solid: second Sonine approximation (eq. 3.30 as "
             "corrected in granmix); symbols: granmix DSMC with one-standard-error bars "
             "(normalized by the DSMC elastic value); dash-dot, granmix's converged solution "
             "(beyond the paper)."),
    group="self_diffusion", plot=plot, headline=headline, uses_dsmc=True)]
