r"""Figs. 2 and 3: tracer diffusion coefficient D/D(1) of an impurity in a granular gas (d = 3).

Theory in the tracer limit x_1 -> 0, where D* decouples from D_p* and D'* (Sec. 3):

.. math:: D^*[1] = \frac{\gamma}{\nu^*-\zeta^*/2},\qquad
          D^*[2] = \gamma\frac{\nu_{11}^*-\tfrac32\zeta^*}
          {(\nu^*-\tfrac12\zeta^*)(\nu_{11}^*-\tfrac32\zeta^*)-\omega_{12}^*\tau_{11}^*}
          \quad\text{(eqs. 3.25 at } x_1=0\text{ and 3.32)},

with omega*_12 = Delta*_12 - zeta*/gamma_1 (a32). :func:`tracer_diffusion` takes them from
:func:`granmix.diffusion_coefficients`, which in the tracer limit flags D* only where the
tracer's own (2x2) equations are unstable, not where the pressure/thermal-diffusion block is
(as it is for a heavy impurity, Fig. 3, mu >~ 2 at alpha = 0.5).

Fig. 2: omega = 1/2, mu = 1/4, alpha_22 = 0.5, versus alpha_12; D(1) = D at alpha_12 = 1
(alpha_22 = 0.5). Fig. 3: omega = 1/2, alpha_22 = alpha_12 = 0.5, versus mu; D(1) = the fully
elastic value at the same mu.

Both figures also carry the converged solution (``order="converged"``, docs/converged.md),
divided by its own value at the reference point, on fewer abscissae (a converged point takes
seconds): it is what the DSMC measures, where the Sonine curves miss it by up to 28 %.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from ..mixture import Mixture
from ..theory.diffusion import diffusion_coefficients
from . import style
from .base import FigureSpec, curve, put_curve, value_at
from .converged_points import converged_values
from .dsmc_points import DSMCRequest, describe_run, ratio_series, scale_for

DIAMETER_RATIO = 0.5
FIG2_MASS_RATIO = 0.25
FIG2_ALPHA_22 = 0.5
FIG3_ALPHA = 0.5


def tracer_diffusion(mixture: Mixture, order: int) -> np.ndarray:
    """Tracer D* (x_1 = 0, eq. 3.32 for order 2) in the first or second Sonine approximation.

    The theory core evaluates the tracer limit exactly and flags D* only where its own
    (tracer) equations are unstable; NaN there.
    """
    if np.any(np.asarray(mixture.mole_fraction) != 0):
        raise ValueError("tracer_diffusion needs mole_fraction = 0 (the tracer limit)")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return diffusion_coefficients(mixture, order).D_star


def tracer_diffusion_converged(mixture: Mixture, cache: Path | None = None) -> np.ndarray:
    """Tracer D* (x_1 = 0) of the converged solution (docs/converged.md); NaN where flagged.
    Through :func:`granmix.figures.converged_points.converged_values` (shipped values, the
    run's ``cache``)."""
    if np.any(np.asarray(mixture.mole_fraction) != 0):
        raise ValueError("tracer_diffusion_converged needs mole_fraction = 0 (the tracer limit)")
    return converged_values(mixture, cache)["D_star"]


def _converged_fig2_alphas(quick):
    return np.array([0.5, 0.75]) if quick else np.linspace(0.5, 1.0, 11)


def _converged_fig3_mass(quick):
    if quick:
        return np.array([0.5, 2.0])
    return np.unique(np.concatenate([np.geomspace(0.2, 6.0, 9), _dsmc_fig3_mass(False)]))


def _dsmc_fig2_alphas(quick):
    return np.array([0.5, 0.75]) if quick else np.round(np.arange(0.5, 1.0, 0.1), 2)


def _dsmc_fig3_mass(quick):
    return np.array([0.5, 2.0]) if quick else np.array([0.25, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0])


def compute(quick: bool, dsmc_cache: Path | None = None) -> dict:
    data: dict = {}
    # Fig. 2
    a12 = np.linspace(0.5, 1.0, 26 if quick else 101)
    mix = Mixture(3, 0.0, FIG2_MASS_RATIO, DIAMETER_RATIO, 1.0, FIG2_ALPHA_22, a12)
    ref = Mixture(3, 0.0, FIG2_MASS_RATIO, DIAMETER_RATIO, 1.0, FIG2_ALPHA_22, 1.0)
    for order, approx in ((1, "first"), (2, "second")):
        D = tracer_diffusion(mix, order)
        put_curve(data, f"fig2, {approx} Sonine", alpha_12=a12,
                  D_ratio=D / tracer_diffusion(ref, order), D_star=D)
    # Fig. 3
    mu = np.geomspace(0.2, 6.0, 40 if quick else 160)
    mix = Mixture.create(3, 0.0, mu, DIAMETER_RATIO, alpha=FIG3_ALPHA)
    el = Mixture.create(3, 0.0, mu, DIAMETER_RATIO, alpha=1.0)
    for order, approx in ((1, "first"), (2, "second")):
        D = tracer_diffusion(mix, order)
        put_curve(data, f"fig3, {approx} Sonine", mass_ratio=mu,
                  D_ratio=D / tracer_diffusion(el, order), D_star=D)
    compute_converged(quick, dsmc_cache, data)
    # DSMC (tracer scheme)
    scale = scale_for(quick)
    reqs = [DSMCRequest("tracer", 3, FIG2_MASS_RATIO, DIAMETER_RATIO, 1.0, FIG2_ALPHA_22,
                        float(a), scale=scale) for a in _dsmc_fig2_alphas(quick)]
    refq = DSMCRequest("tracer", 3, FIG2_MASS_RATIO, DIAMETER_RATIO, 1.0, FIG2_ALPHA_22,
                       1.0, scale=scale)
    v, e = ratio_series(reqs, refq, dsmc_cache)
    put_curve(data, "fig2, DSMC", alpha_12=_dsmc_fig2_alphas(quick), D_ratio=v,
              D_ratio_error=e)
    vals, errs = [], []
    for m in _dsmc_fig3_mass(quick):
        r = DSMCRequest("tracer", 3, float(m), DIAMETER_RATIO, 1.0, FIG3_ALPHA, FIG3_ALPHA,
                        scale=scale)
        el_r = DSMCRequest("tracer", 3, float(m), DIAMETER_RATIO, scale=scale)
        vv, ee = ratio_series([r], el_r, dsmc_cache)
        vals.append(vv[0])
        errs.append(ee[0])
    put_curve(data, "fig3, DSMC", mass_ratio=_dsmc_fig3_mass(quick), D_ratio=vals,
              D_ratio_error=errs)
    data["dsmc_status"] = np.array(describe_run(scale))
    return data


def compute_converged(quick: bool, cache: Path | None = None, data: dict | None = None) -> dict:
    """The converged curves of Figs. 2 and 3, on fewer abscissae, each divided by the
    converged value at its reference point."""
    data = {} if data is None else data
    a12c = _converged_fig2_alphas(quick)
    D = tracer_diffusion_converged(Mixture(3, 0.0, FIG2_MASS_RATIO, DIAMETER_RATIO, 1.0,
                                           FIG2_ALPHA_22, a12c), cache)
    ref = Mixture(3, 0.0, FIG2_MASS_RATIO, DIAMETER_RATIO, 1.0, FIG2_ALPHA_22, 1.0)
    put_curve(data, "fig2, converged", alpha_12=a12c,
              D_ratio=D / tracer_diffusion_converged(ref, cache), D_star=D)
    muc = _converged_fig3_mass(quick)
    D = tracer_diffusion_converged(Mixture.create(3, 0.0, muc, DIAMETER_RATIO, alpha=FIG3_ALPHA),
                                   cache)
    D_el = tracer_diffusion_converged(Mixture.create(3, 0.0, muc, DIAMETER_RATIO, alpha=1.0),
                                      cache)
    put_curve(data, "fig3, converged", mass_ratio=muc, D_ratio=D / D_el, D_star=D)
    return data


def _plot(data, ax, fig_key, xkey, xlabel, ylabel):
    fig, (a,) = style.new_figure(1, ax)
    c = style.COLORS[0]
    for approx in ("first", "second"):
        cur = curve(data, f"{fig_key}, {approx} Sonine")
        style.sonine_line(a, cur[xkey], cur["D_ratio"], approx, c)
    cur = curve(data, f"{fig_key}, converged")
    style.sonine_line(a, cur[xkey], cur["D_ratio"], "converged", "0.35")
    has = f"{fig_key}, DSMC:{xkey}" in data
    if has:
        cur = curve(data, f"{fig_key}, DSMC")
        style.dsmc_points(a, cur[xkey], cur["D_ratio"], cur["D_ratio_error"], c)
    a.set_xlabel(xlabel)
    a.set_ylabel(ylabel)
    return fig, a, has


def plot_fig2(data: dict, ax=None):
    fig, a, has = _plot(data, ax, "fig2", "alpha_12", r"$\alpha_{12}$",
                        r"$D(\alpha_{12})/D(1)$")
    a.set_xlim(0.48, 1.01)
    a.set_title(r"tracer, $d=3$: $\sigma_1/\sigma_2=1/2$, $m_1/m_2=1/4$, $\alpha_{22}=0.5$")
    style.approximation_legend(a, ("first", "second", "converged"), dsmc=has, loc="lower right")
    return fig


def plot_fig3(data: dict, ax=None):
    fig, a, has = _plot(data, ax, "fig3", "mass_ratio", r"$\mu = m_1/m_2$", r"$D/D(1)$")
    a.set_yscale("log")
    a.set_xlim(0, 6)
    a.set_title(r"tracer, $d=3$: $\sigma_1/\sigma_2=1/2$, $\alpha_{22}=\alpha_{12}=0.5$")
    style.approximation_legend(a, ("first", "second", "converged"), dsmc=has, loc="lower right")
    return fig


def relative_difference_at(data: dict, mass_ratio: float) -> float:
    """(D[1]/D[1](1) - D[2]/D[2](1)) / (D[2]/D[2](1)) at ``mass_ratio`` (Fig. 3), exact."""
    mix = Mixture.create(3, 0.0, mass_ratio, DIAMETER_RATIO, alpha=FIG3_ALPHA)
    el = Mixture.create(3, 0.0, mass_ratio, DIAMETER_RATIO, alpha=1.0)
    r1 = tracer_diffusion(mix, 1) / tracer_diffusion(el, 1)
    r2 = tracer_diffusion(mix, 2) / tracer_diffusion(el, 2)
    return float((r1 - r2) / r2)


def headline_fig2(data):
    f, s = curve(data, "fig2, first Sonine"), curve(data, "fig2, second Sonine")
    return [("Fig. 2: D(alpha_12=0.5)/D(1), first | second Sonine",
             f"{f['D_ratio'][0]:.3f} | {s['D_ratio'][0]:.3f}",
             "first Sonine clearly above (overestimates DSMC)")]


def headline_fig3(data):
    rd = relative_difference_at(data, 5.0)
    rows = [("Fig. 3: mu=5, (D[1]/D[1](1) - D[2]/D[2](1))/(D[2]/D[2](1))", f"{100 * rd:+.1f}%",
             "differ by 26%"),
            ("Fig. 3: same, relative to the first Sonine", f"{100 * (1 - 1 / (1 + rd)):+.1f}%",
             "differ by 26%")]
    conv = value_at(data, "fig3, converged", "mass_ratio", 5.0, "D_ratio")
    if np.isfinite(conv):
        second = Mixture.create(3, 0.0, 5.0, DIAMETER_RATIO, alpha=FIG3_ALPHA)
        el = Mixture.create(3, 0.0, 5.0, DIAMETER_RATIO, alpha=1.0)
        r2 = float(tracer_diffusion(second, 2) / tracer_diffusion(el, 2))
        rows.append(("Fig. 3: mu=5, D/D(1): converged | second Sonine",
                     f"{conv:.1f} | {r2:.1f}",
                     "(not in the paper; DSMC: see the figure)"))
    return rows


FIGURES = [
    FigureSpec(
        name="fig02_tracer_alpha12", number=2, title="Tracer diffusion versus alpha_12",
        caption=("Diffusion coefficient of a tracer (x_1 -> 0) of hard spheres half the size "
                 "and a quarter of the mass of the gas particles, in a gas with alpha_22 = 0.5, "
                 "versus the tracer-gas restitution coefficient alpha_12, divided by its value "
                 "at alpha_12 = 1 in the same approximation. Dashed first Sonine, solid second "
                 "Sonine (eq. 3.32), heavy dash-dot the converged solution (docs/converged.md); "
                 "symbols granmix DSMC (tracer scheme) when installed."),
        group="tracer", plot=plot_fig2, headline=headline_fig2, uses_dsmc=True),
    FigureSpec(
        name="fig03_tracer_mass_ratio", number=3, title="Tracer diffusion versus mass ratio",
        caption=("Tracer diffusion coefficient at alpha_22 = alpha_12 = 0.5 divided by its fully "
                 "elastic value at the same mass ratio, versus mu = m_1/m_2, for a tracer half "
                 "the size of the gas particles (logarithmic vertical axis). Heavy tracers are "
                 "much hotter than the gas (T_1/T_2 = 20 at mu = 5) and diffuse much faster; "
                 "the second Sonine solution grows faster than the first beyond mu ~ 4. Heavy "
                 "dash-dot: the converged solution (docs/converged.md), which the DSMC "
                 "follows where both Sonine curves fall below it."),
        group="tracer", plot=plot_fig3, headline=headline_fig3, uses_dsmc=True),
]
