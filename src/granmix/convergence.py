r"""Convergence of the Sonine expansion: D*, D_p*, D'* and Lambda versus the order N (issue 5).

:func:`convergence_table` evaluates one mixture point at the orders N = 1, 2 from the closed
forms (eqs. 3.25-3.27 and a28-a31, :func:`granmix.diffusion_coefficients`) and at N >= 3 from
the quadrature-assembled Galerkin system (:func:`granmix.theory.sonine_n.sonine_solution`),
whose N = 1, 2 agree with the closed forms to 1e-10 (docs/theory.md, "Any order N").
``condition`` is the normalized condition number of the order-N system of
:mod:`granmix.theory.sonine_n` for every N (also 1 and 2, where the coefficients themselves
come from the closed forms). Lambda at x_1 = 0 or 1 is the tracer limit: analytic for N <= 2,
extrapolated from the inside for N >= 3 (:func:`granmix.theory.sonine_n.sonine_solution`).

With ``reference="hcs_cumulants"`` every order comes from the order-N system around the HCS
reference with fourth cumulants (N = 1 is the modified first Sonine approximation,
:func:`granmix.modified_sonine.modified_first_sonine`).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from .mixture import Mixture
from .theory.diffusion import diffusion_coefficients
from .theory.sonine_n import sonine_solution

__all__ = ["ConvergenceTable", "convergence_table"]


@dataclass(frozen=True)
class ConvergenceTable:
    """Coefficients of one mixture point per Sonine order (1-D arrays aligned with ``orders``).

    ``flags``: bit mask per order as in :data:`granmix.theory.diffusion.FLAG_MEANINGS`
    (flagged coefficients are NaN).
    """

    mixture: Mixture
    orders: np.ndarray
    D_star: np.ndarray
    D_p_star: np.ndarray
    D_prime_star: np.ndarray
    thermal_diffusion_factor: np.ndarray
    condition: np.ndarray
    flags: np.ndarray
    reference: str = "maxwellian"

    def ratio(self, name: str) -> np.ndarray:
        """``name`` (``"D_star"``, ``"D_p_star"``, ...) divided by its first-Sonine value."""
        values = getattr(self, name)
        first = values[list(self.orders).index(1)] if 1 in self.orders else np.nan
        with np.errstate(divide="ignore", invalid="ignore"):
            return values / first

    def to_rows(self) -> list[dict]:
        """One dict per order: order, D_star, D_p_star, D_prime_star, Lambda, D_ratio
        (D*/D*[1]), condition, flags."""
        d_ratio = self.ratio("D_star")
        return [{"order": int(n), "D_star": float(self.D_star[k]),
                 "D_p_star": float(self.D_p_star[k]),
                 "D_prime_star": float(self.D_prime_star[k]),
                 "Lambda": float(self.thermal_diffusion_factor[k]),
                 "D_ratio": float(d_ratio[k]), "condition": float(self.condition[k]),
                 "flags": int(self.flags[k])} for k, n in enumerate(self.orders)]


def convergence_table(mixture: Mixture, orders=range(1, 7), *,
                      reference: str = "maxwellian") -> ConvergenceTable:
    """D*, D_p*, ``D'*``, Lambda and the condition number of one mixture point per Sonine order.

    ``mixture`` must hold a single point (size 1); ``orders``: distinct integers >= 1;
    ``reference``: as in :func:`granmix.theory.sonine_n.sonine_solution`.
    Warnings of flagged points (RuntimeWarning) pass through.

    >>> from granmix import Mixture
    >>> t = convergence_table(Mixture.create(3, 0.5, 1.0, 1.0, alpha=1.0), orders=(1, 2))
    >>> [round(v, 6) for v in t.D_star]   # eq. (3.31) and (3.30) at alpha = 1
    [0.75, 0.762931]
    """
    if not isinstance(mixture, Mixture):
        raise TypeError(f"mixture must be a granmix.Mixture, got {type(mixture).__name__}")
    if mixture.size != 1:
        raise ValueError(f"convergence_table takes one mixture point, got {mixture.size}")
    orders = [int(n) for n in orders]
    if not orders or min(orders) < 1 or len(set(orders)) != len(orders):
        raise ValueError(f"orders must be distinct integers >= 1, got {orders!r}")
    point = Mixture(*(np.reshape(v, -1)[0] for v in mixture.as_dict().values()))
    fields = ("D_star", "D_p_star", "D_prime_star", "thermal_diffusion_factor")
    cols = {f: np.full(len(orders), np.nan) for f in fields + ("condition",)}
    flags = np.zeros(len(orders), dtype=np.int64)
    for k, n in enumerate(orders):
        result = diffusion_coefficients(point, n, reference=reference)
        condition = result.condition
        if condition is None:  # the closed forms assemble no order-N system: take its number
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                condition = sonine_solution(point, n, reference=reference).condition
            assert condition is not None  # the order-N solution always reports it
        for f in fields:
            cols[f][k] = float(np.reshape(getattr(result, f), -1)[0])
        cols["condition"][k] = float(np.reshape(condition, -1)[0])
        flags[k] = int(np.reshape(result.flags, -1)[0])
    return ConvergenceTable(point, np.array(orders), cols["D_star"], cols["D_p_star"],
                            cols["D_prime_star"], cols["thermal_diffusion_factor"],
                            cols["condition"], flags, reference)
