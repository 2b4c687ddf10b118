r"""Fig. 16 (beyond the paper): convergence of the Sonine expansion with the order N (issue 5).

D[N]/D[1] (and D_p[N]/D_p[1], D'[N]/D'[1] for the mixtures) versus N at alpha = 0.5 for the
paper's cases: self-diffusion d = 2 and 3 (Fig. 1), the tracer of Fig. 2 at alpha_12 = 0.5
(x_1 = 0, mu = 1/4, omega = 1/2, alpha_22 = 0.5) and the x_1 = 0.2 mixtures mu = 4 and 0.5 of
Figs. 4-6. N = 1, 2 are the closed forms, N >= 3 the order-N Galerkin solution
(:func:`granmix.convergence.convergence_table`). DSMC (self-diffusion and tracer) comes from the
cached adapter :mod:`granmix.figures.dsmc_points` and is divided by the same D*[1].
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ..convergence import convergence_table
from ..mixture import Mixture
from . import style
from .base import FigureSpec, curve, put_curve
from .dsmc_points import DSMCRequest, describe_run, measure_diffusion, scale_for

ALPHA = 0.5

#: case label -> (mixture, DSMC request fields or None); the DSMC run length is added later
CASES: dict[str, tuple[Mixture, dict[str, Any] | None]] = {
    "self d=2": (Mixture.create(2, 0.5, 1.0, 1.0, alpha=ALPHA),
                 dict(kind="self", dimension=2, alpha_11=ALPHA, alpha_22=ALPHA, alpha_12=ALPHA)),
    "self d=3": (Mixture.create(3, 0.5, 1.0, 1.0, alpha=ALPHA),
                 dict(kind="self", dimension=3, alpha_11=ALPHA, alpha_22=ALPHA, alpha_12=ALPHA)),
    "tracer Fig. 2": (Mixture(3, 0.0, 0.25, 0.5, 1.0, ALPHA, ALPHA),
                      dict(kind="tracer", dimension=3, mass_ratio=0.25, diameter_ratio=0.5,
                           alpha_11=1.0, alpha_22=ALPHA, alpha_12=ALPHA)),
    "x1=0.2 mu=4": (Mixture.create(3, 0.2, 4.0, 1.0, alpha=ALPHA), None),
    "x1=0.2 mu=0.5": (Mixture.create(3, 0.2, 0.5, 1.0, alpha=ALPHA), None),
}
DSMC_CASES = [k for k, (_, req) in CASES.items() if req is not None]
MIXTURE_CASES = [k for k, (_, req) in CASES.items() if req is None]
_LABELS = {"self d=2": "self-diffusion, $d=2$", "self d=3": "self-diffusion, $d=3$",
           "tracer Fig. 2": r"tracer (Fig. 2), $\alpha_{12}=0.5$"}


def max_order(quick: bool) -> int:
    return 4 if quick else 6


def compute(quick: bool, dsmc_cache: Path | None = None) -> dict:
    """Sonine sequences N = 1..max_order(quick) of every case and the DSMC values."""
    orders = np.arange(1, max_order(quick) + 1)
    scale = scale_for(quick)
    data: dict = {}
    for case, (mix, req) in CASES.items():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # flagged orders are NaN in the plot
            t = convergence_table(mix, orders)
        cols = dict(order=orders, D_star=t.D_star, D_ratio=t.ratio("D_star"))
        if req is None:
            cols.update(D_p_star=t.D_p_star, D_p_ratio=t.ratio("D_p_star"),
                        D_prime_star=t.D_prime_star, D_prime_ratio=t.ratio("D_prime_star"))
        put_curve(data, f"{case}, Sonine", **cols, condition=t.condition)
        if req is not None:
            p = measure_diffusion(DSMCRequest(**req, scale=scale), dsmc_cache)
            first = t.D_star[0]
            put_curve(data, f"{case}, DSMC", D_star=[p.value], D_star_error=[p.error],
                      D_ratio=[p.value / first], D_ratio_error=[p.error / first])
    data["dsmc_status"] = np.array(describe_run(scale))
    return data


_QUANTITIES = (("D_ratio", "o", "-", "$D$"), ("D_p_ratio", "s", "--", "$D_p$"),
               ("D_prime_ratio", "^", ":", "$D'$"))


def plot(data: dict, ax=None):
    fig, (left, right) = style.new_figure(2, ax)
    n_max = 1
    for color, case in zip(style.COLORS, DSMC_CASES):
        cur = curve(data, f"{case}, Sonine")
        n_max = max(n_max, int(cur["order"].max()))
        left.plot(cur["order"], cur["D_ratio"], "o-", color=color, ms=3.5, lw=1.1,
                  label=_LABELS[case])
        dsmc = curve(data, f"{case}, DSMC")
        v, e = float(dsmc["D_ratio"][0]), float(dsmc["D_ratio_error"][0])
        if np.isfinite(v):
            left.axhspan(v - e, v + e, color=color, alpha=0.18, lw=0)
            left.axhline(v, color=color, lw=0.6, ls=(0, (2, 2)))
            style.dsmc_points(left, [n_max + 0.5], [v], [e], color)
    left.set_xticks(range(1, n_max + 1))
    left.set_xlim(0.7, n_max + 0.8)
    left.set_xlabel("Sonine order $N$")
    left.set_ylabel(r"$D[N]/D[1]$")
    left.set_title(r"$\alpha=0.5$; band and $\circ$: DSMC $\pm$1 s.e.")
    left.legend(loc="upper right")
    for color, case in zip(style.COLORS[3:], MIXTURE_CASES):
        cur = curve(data, f"{case}, Sonine")
        mu = case.split("mu=")[1]
        for key, marker, ls, name in _QUANTITIES:
            right.plot(cur["order"], cur[key], marker=marker, ls=ls, color=color, ms=3.5,
                       lw=1.0, mfc="white" if key != "D_ratio" else color,
                       label=f"{name}, $\\mu={mu}$")
    right.axhline(1.0, color="0.6", lw=0.5)
    right.set_xticks(range(1, n_max + 1))
    right.set_xlabel("Sonine order $N$")
    right.set_ylabel(r"$X[N]/X[1]$,  $X = D, D_p, D'$")
    right.set_title(r"$d=3$, $x_1=0.2$, $\alpha=0.5$ (no DSMC)")
    right.legend(loc="upper right", bbox_to_anchor=(1.0, 0.89), ncol=2, fontsize=6)
    return fig


def _gap(value: float, reference: float) -> float:
    return 100.0 * (value - reference) / reference


def headline(data: dict) -> list:
    """For each DSMC case: D*[2] and the highest orders against DSMC (does N >= 3 close the gap?);
    for the mixtures: the spread of the last two orders."""
    rows = []
    for case in DSMC_CASES:
        s, m = curve(data, f"{case}, Sonine"), curve(data, f"{case}, DSMC")
        dsmc, err = float(m["D_star"][0]), float(m["D_star_error"][0])
        D, n = s["D_star"], s["order"].astype(int)
        high = 0.5 * (D[-1] + D[-2])  # the sequence oscillates: mean of the last two orders
        g2, gn, gh = _gap(D[1], dsmc), _gap(D[-1], dsmc), _gap(high, dsmc)
        two_se = 200 * err / dsmc
        verdict = ("not resolved (N=2 and N>=3 both within 2 s.e. of DSMC)"
                   if abs(g2) <= two_se and abs(gh) <= two_se
                   else "yes, closer than N=2" if abs(gh) < abs(g2) else "no, not closer")
        rows.append((f"Fig. 16, {case}, alpha=0.5: D*[1], [2], [3..{n[-1]}] | DSMC",
                     f"{D[0]:.4f}, {D[1]:.4f}, " + ", ".join(f"{v:.4f}" for v in D[2:])
                     + f" | {dsmc:.4f} ± {err:.4f}",
                     f"beyond the paper: does N ≥ 3 close the gap to DSMC? {verdict}: "
                     f"N=2 {g2:+.2f}%, N={n[-1]} {gn:+.2f}%, mean of N={n[-2]},{n[-1]} "
                     f"{gh:+.2f}% (DSMC 1 s.e. {100 * err / dsmc:.2f}%)"))
    for case in MIXTURE_CASES:
        s = curve(data, f"{case}, Sonine")
        n = s["order"].astype(int)
        spread = {k: abs(s[k][-1] - s[k][-2]) / abs(s[k][-1]) * 100
                  for k in ("D_star", "D_p_star", "D_prime_star")}
        rows.append((f"Fig. 16, {case}, alpha=0.5: D[N]/D[1], N=1..{n[-1]}",
                     ", ".join(f"{v:.4f}" for v in s["D_ratio"]),
                     f"beyond the paper (no DSMC): change from N={n[-2]} to {n[-1]}: D "
                     f"{spread['D_star']:.2f}%, D_p {spread['D_p_star']:.2f}%, "
                     f"D' {spread['D_prime_star']:.2f}%"))
    return rows


FIGURES = [FigureSpec(
    name="fig16_sonine_convergence", number=16,
    title="Convergence of the Sonine expansion (beyond the paper)",
    caption=("Beyond the paper: the diffusion coefficients in the N-th Sonine approximation "
             "divided by the first Sonine value, versus N (N = 1, 2 the paper's closed forms, "
             "N ≥ 3 granmix's order-N Galerkin solution), all at alpha = 0.5. Left: "
             "self-diffusion of hard disks and spheres and the tracer of Fig. 2 (alpha_12 = "
             "0.5); the shaded band and the open circle at the right are granmix DSMC with one "
             "standard error, divided by the same first Sonine value. Right: D, D_p and D' of "
             "the x1 = 0.2 hard-sphere mixtures of Figs. 4-6 (mu = 4 and 0.5), no DSMC."),
    group="convergence", plot=plot, headline=headline, uses_dsmc=True)]
