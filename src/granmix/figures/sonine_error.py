r"""Fig. 17 (beyond the paper): how wrong the Sonine approximations are, over (m_1/m_2, alpha).

Issue 13, item 6: the error of the first and second Sonine approximations against the
converged solution (docs/converged.md) for hard spheres (d = 3) of equal size, common
restitution alpha, on a grid of mass ratio and alpha:

* top row, the tracer limit x_1 = 0: relative error of D*, D*[N]/D*_conv - 1;
* middle row, x_1 = 0.5: relative error of D*;
* bottom row, x_1 = 0.5: the error of the thermal diffusion factor, Lambda[N] - Lambda_conv
  (absolute: Lambda changes sign, and it is the sign that decides BNE/RBNE).

Converged values through :mod:`granmix.figures.converged_points` (shipped). Cells where the
converged solution or the Sonine solution is flagged (no stable normal solution, D* <= 0,
grid not converged) are grey and counted in the note of the panel.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..mixture import Mixture
from ..theory.diffusion import diffusion_coefficients
from . import style
from .base import FigureSpec, curve, put_curve
from .converged_points import converged_values

SYSTEMS = (("tracer", 0.0), ("x1=0.5", 0.5))
ORDERS = ((1, "first"), (2, "second"))


def grid(quick: bool) -> tuple[np.ndarray, np.ndarray]:
    """(mass ratios, alphas) of the maps."""
    if quick:
        return np.array([0.5, 2.0]), np.array([0.5, 1.0])
    return np.round(np.geomspace(0.1, 10.0, 5), 6), np.round(np.linspace(0.5, 1.0, 6), 2)


def _mixtures(x1, mu, al):
    M, A = np.meshgrid(mu, al, indexing="ij")
    return Mixture.create(3, x1, M, 1.0, alpha=A), M, A


def compute_converged(quick: bool, cache=None, data: dict | None = None) -> dict:
    """The converged D* and Lambda on the grid of each system (flattened, mass ratio
    slowest)."""
    data = {} if data is None else data
    mu, al = grid(quick)
    for name, x1 in SYSTEMS:
        mix, M, A = _mixtures(x1, mu, al)
        v = converged_values(mix, cache)
        put_curve(data, f"{name}, converged", mass_ratio=M, alpha=A, D_star=v["D_star"],
                  Lambda=v["Lambda"], flags=v["flags"])
    return data


def compute(quick: bool, dsmc_cache=None, **_) -> dict:
    """First and second Sonine on the grid and their errors against the converged values
    (``dsmc_cache``: the run's cache folder, for the stored converged values)."""
    data = compute_converged(quick, dsmc_cache)
    mu, al = grid(quick)
    for name, x1 in SYSTEMS:
        mix, M, A = _mixtures(x1, mu, al)
        conv = curve(data, f"{name}, converged")
        for order, approx in ORDERS:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                r = diffusion_coefficients(mix, order)
            D, lam = np.ravel(r.D_star), np.ravel(r.Lambda)
            put_curve(data, f"{name}, {approx} Sonine", mass_ratio=M, alpha=A, D_star=D,
                      D_relative_error=D / conv["D_star"] - 1,
                      Lambda=lam, Lambda_error=lam - conv["Lambda"])
    data["grid_shape"] = np.array(f"{mu.size}x{al.size}")
    return data


def _shape(data):
    n, m = (int(k) for k in str(np.asarray(data["grid_shape"]).item()).split("x"))
    return n, m


def _panel(a, data, key, column, percent, cmap_limit):
    from matplotlib.colors import SymLogNorm

    n, m = _shape(data)
    cur = curve(data, key)
    mu = cur["mass_ratio"].reshape(n, m)[:, 0]
    al = cur["alpha"].reshape(n, m)[0]
    z = cur[column].reshape(n, m) * (100.0 if percent else 1.0)
    bad = ~np.isfinite(z)
    lin = 1.0 if percent else 0.01
    norm = SymLogNorm(linthresh=lin, vmin=-cmap_limit, vmax=cmap_limit, base=10)
    a.set_facecolor("0.8")
    mesh = a.pcolormesh(_edges(mu, log=True), _edges(al, log=False),
                        np.ma.masked_invalid(z).T, cmap="RdBu_r", norm=norm, shading="flat")
    for i in range(n):
        for j in range(m):
            if not bad[i, j]:
                txt = f"{z[i, j]:.0f}" if abs(z[i, j]) >= 10 else f"{z[i, j]:.1f}" if percent \
                    else f"{z[i, j]:.2f}"
                a.text(mu[i], al[j], txt, ha="center", va="center", fontsize=4.5,
                       color="k" if abs(z[i, j]) < 0.3 * cmap_limit else "w")
    a.set_xscale("log")
    if np.any(bad):
        style.note(a, f"{int(bad.sum())} flagged (grey)", loc=(0.02, 0.02))
    return mesh


def _edges(x, log):
    t = np.log(x) if log else np.asarray(x, dtype=float)
    if t.size == 1:
        e = np.array([t[0] - 0.5, t[0] + 0.5])
    else:
        mid = 0.5 * (t[1:] + t[:-1])
        e = np.concatenate([[2 * t[0] - mid[0]], mid, [2 * t[-1] - mid[-1]]])
    return np.exp(e) if log else e


def plot(data: dict, ax=None):
    import matplotlib.pyplot as plt

    if ax is not None:
        raise ValueError("Fig. 17 draws its own 3 x 2 grid of panels; ax is not supported")
    with plt.rc_context(style.RC):
        fig, axes = plt.subplots(3, 2, figsize=(7.0, 7.4), layout="constrained",
                                 sharex=True, sharey=True)
    rows = (("tracer", "D_relative_error", True, 200.0,
             r"tracer $x_1\to0$: $D^*[N]/D^*_{\rm conv}-1$ (%)"),
            ("x1=0.5", "D_relative_error", True, 200.0,
             r"$x_1=0.5$: $D^*[N]/D^*_{\rm conv}-1$ (%)"),
            ("x1=0.5", "Lambda_error", False, 1.0,
             r"$x_1=0.5$: $\Lambda[N]-\Lambda_{\rm conv}$"))
    for r, (name, col, pct, lim, title) in enumerate(rows):
        for c, (_, approx) in enumerate(ORDERS):
            a = axes[r][c]
            mesh = _panel(a, data, f"{name}, {approx} Sonine", col, pct, lim)
            a.set_title(f"{approx} Sonine, {title}", fontsize=7)
            if r == 2:
                a.set_xlabel(r"$m_1/m_2$")
            if c == 0:
                a.set_ylabel(r"$\alpha$")
        fig.colorbar(mesh, ax=axes[r], shrink=0.9, pad=0.01)
    return fig


def _worst(data, name, approx, column, percent):
    cur = curve(data, f"{name}, {approx} Sonine")
    z = cur[column] * (100.0 if percent else 1.0)
    if not np.any(np.isfinite(z)):
        return "no finite value"
    k = int(np.nanargmax(np.abs(z)))
    unit = "%" if percent else ""
    return (f"{z[k]:+.1f}{unit} at m_1/m_2={cur['mass_ratio'][k]:.3g}, "
            f"alpha={cur['alpha'][k]:.2f}")


def headline(data: dict) -> list:
    rows = []
    for name, col, pct in (("tracer", "D_relative_error", True),
                           ("x1=0.5", "D_relative_error", True),
                           ("x1=0.5", "Lambda_error", False)):
        what = "D* relative error" if col == "D_relative_error" else "Lambda error"
        for _, approx in ORDERS:
            rows.append((f"Fig. 17 ({name}): largest {what}, {approx} Sonine",
                         _worst(data, name, approx, col, pct), "(not in the paper)"))
    return rows


FIGURES = [FigureSpec(
    name="fig17_sonine_error_map", number=17,
    title="Error of the Sonine approximations against the converged solution (beyond the paper)",
    caption=("Beyond the paper: the error of the first (left) and second (right) Sonine "
             "approximations against granmix's converged solution, for hard spheres of equal "
             "size with a common coefficient of restitution, over the mass ratio and alpha. "
             "Top: relative error of the tracer diffusion coefficient (%); middle: relative "
             "error of D* at x_1 = 0.5 (%); bottom: the error of the thermal diffusion factor "
             "Lambda at x_1 = 0.5 (absolute). Numbers in the cells; grey cells are flagged "
             "(no stable normal solution or not converged)."),
    group="sonine_error", plot=plot, headline=headline)]
