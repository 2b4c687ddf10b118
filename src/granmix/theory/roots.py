"""Vectorized safeguarded Newton iteration for one scalar root per point.

Used for the HCS temperature ratio (:mod:`granmix.theory.hcs`) and its cumulant-corrected
variant (:mod:`granmix.theory.hcs_cumulants`). Each point keeps a bracket [lo, hi] with
f(lo) < 0 < f(hi), updated from the sign of f at every iterate; a Newton step that leaves the
bracket is replaced by bisection (finite bracket) or by a bounded step towards the root (open
bracket). A point is finished when its Newton step is below ``tol``; that step is taken as it is
(the safeguard never moves a converged iterate), or when the bracket has shrunk below ``tol``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["safeguarded_newton"]


def safeguarded_newton(
    f_and_slope: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]],
    x0: np.ndarray,
    *,
    lo: np.ndarray | None = None,
    hi: np.ndarray | None = None,
    max_step: float = 4.0,
    tol: float = 1e-12,
    max_iter: int = 200,
    what: str = "root",
) -> np.ndarray:
    """Root of an increasing-through-zero function, independently for every point.

    ``f_and_slope(index, x)`` returns f and df/dx at the points ``index`` (an integer array
    into ``x0``) for the iterates ``x``. ``lo``/``hi`` are optional initial bracket ends
    (default open: -inf/+inf). Steps are clipped to ``max_step``.
    """
    x = np.array(x0, dtype=float).ravel()
    n = x.size
    lo = np.full(n, -np.inf) if lo is None else np.array(lo, dtype=float).ravel()
    hi = np.full(n, np.inf) if hi is None else np.array(hi, dtype=float).ravel()
    active = np.arange(n)
    for _ in range(max_iter):
        if active.size == 0:
            return x
        xa = x[active]
        f, slope = f_and_slope(active, xa)
        neg = f < 0
        lo[active] = np.where(neg, xa, lo[active])
        hi[active] = np.where(neg, hi[active], xa)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = -f / slope
        step = np.clip(np.where(np.isfinite(step), step, np.where(neg, max_step, -max_step)),
                       -max_step, max_step)
        done = (f == 0) | (np.abs(step) <= tol * (1.0 + np.abs(xa)))
        new = xa + step
        la, ha = lo[active], hi[active]
        outside = ~done & ((new <= la) | (new >= ha))
        bounded = np.isfinite(la) & np.isfinite(ha)
        new = np.where(outside & bounded, 0.5 * (la + ha), new)
        new = np.where(outside & ~bounded, np.where(neg, xa + max_step, xa - max_step), new)
        done |= bounded & (ha - la <= tol * (1.0 + np.abs(xa)))
        x[active] = np.where(f == 0, xa, new)
        active = active[~done]
    if active.size:
        raise RuntimeError(f"{what} did not converge at {active.size} point(s)")
    return x
