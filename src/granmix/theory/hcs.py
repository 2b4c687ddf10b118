r"""Homogeneous cooling state (HCS) of the dilute binary mixture, Maxwellian approximation.

In the HCS both partial temperatures decay at the same rate, so the temperature ratio
gamma = T_1/T_2 solves (eq. b12)

.. math:: \zeta_1^*(\gamma) = \zeta_2^*(\gamma) = \zeta^*,

with the partial cooling rates of eq. (b13) (corrected normalization, see
:func:`granmix.theory.collision.cooling_rates`). The root is found by a vectorized,
bracketed, safeguarded Newton iteration in ln(gamma) (bisection whenever Newton leaves the
bracket), which converges for every point of mu in [1e-3, 1e3], omega in [0.1, 10],
alpha in [0.05, 1].

The Chapman-Enskog sources need derivatives with respect to x_1 at constant p and T of
x_1 gamma_1, gamma_1^2, gamma_2^2 and zeta*. gamma depends on x_1 through the root condition,
so dgamma/dx_1 = -(d f/d x_1)/(d f/d gamma) (implicit differentiation) and every derivative is
evaluated by the complex-step method (exact to round-off, no finite-difference error).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass, fields

import numpy as np

from ..mixture import Mixture, partial_temperatures
from .collision import MixtureArrays, _partial_cooling_rate, _views
from .roots import safeguarded_newton

__all__ = ["HomogeneousCoolingState", "temperature_ratio", "homogeneous_cooling_state"]

_H = 1e-30  # complex-step size


def _hcs_rates(params: MixtureArrays) -> tuple[np.ndarray, ...]:
    """x_1-free parts (a_1, a_2, b_1, b_2, C_1, C_2) of the reduced HCS condition.

    A_1 = x_1 a_1, A_2 = x_2 a_2, B_1 = x_2 b_1, B_2 = x_1 b_2 (see :func:`_log_temperature_ratio`).
    """
    d = params.d
    one_a = 1 + params.alpha_12
    a1 = np.sqrt(2.0) * params.s_1 ** (d - 1) * (1 - params.alpha_11**2)
    a2 = np.sqrt(2.0) * params.s_2 ** (d - 1) * (1 - params.alpha_22**2)
    return (a1, a2, 4.0 * params.mu_21 * one_a, 4.0 * params.mu_12 * one_a,
            0.5 * params.mu_21 * one_a, 0.5 * params.mu_12 * one_a)


def _hcs_coefficients(
        params: MixtureArrays) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...]]:
    """(A_1, A_2, B_1, B_2, C_1, C_2) of h(r), and their x_1-derivatives (C_i do not depend
    on x_1)."""
    a1, a2, b1, b2, C1, C2 = _hcs_rates(params)
    x1 = params.x_1
    x2 = 1.0 - x1
    return (x1 * a1, x2 * a2, x2 * b1, x1 * b2, C1, C2), (a1, -a2, -b1, b2, C1, C2)


def _h_and_slope(coef: Sequence[np.ndarray],
                 log_r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """h(r) and dh/d(ln r) for r = exp(log_r)."""
    A1, A2, B1, B2, C1, C2 = coef
    r = np.exp(log_r)
    sr, s1r = np.sqrt(r), np.sqrt(1.0 + r)
    bracket = B1 * (1.0 - C1 * (1.0 + r) / r) - B2 * (1.0 - C2 * (1.0 + r))
    h = A1 * sr - A2 + s1r * bracket
    dh_dr = 0.5 * A1 / sr + 0.5 * bracket / s1r + s1r * (B1 * C1 / r**2 + B2 * C2)
    return h, r * dh_dr


def _log_temperature_ratio(params: MixtureArrays, *, tol: float = 1e-12,
                           max_iter: int = 200) -> np.ndarray:
    r"""ln(gamma) of the HCS, solved in the reduced form h(r) = 0.

    Multiplying zeta_1* - zeta_2* of eq. (b13) by the positive factor
    sqrt(1 + x_1(gamma-1)) / (prefactor sqrt(mu_12)) leaves, with
    r = gamma mu_21/mu_12 = (T_1/m_1)/(T_2/m_2),

    .. math:: h(r) = A_1\sqrt r - A_2 + \sqrt{1+r}\,\Big[B_1\Big(1 - C_1\frac{1+r}{r}\Big)
              - B_2\big(1 - C_2(1+r)\big)\Big],

    A_1 = sqrt2 x_1 (sigma_1/sigma_12)^{d-1}(1-alpha_11^2), B_1 = 4 x_2 mu_21 (1+alpha_12),
    C_1 = mu_21(1+alpha_12)/2 and the 1 <-> 2 images. h -> -inf as r -> 0 and +inf as
    r -> inf; Newton in ln r with the analytic slope, safeguarded by the bracket (bisection, or
    a bounded step while the bracket is open).
    """
    shape = np.broadcast_shapes(*(np.shape(getattr(params, f.name)) for f in fields(params)))
    p = MixtureArrays(*(np.broadcast_to(getattr(params, f.name), shape).ravel()
                        for f in fields(params)))
    coef = [np.asarray(c, dtype=float) for c in _hcs_coefficients(p)[0]]
    log_mu = np.log(p.mu_12 / p.mu_21)

    def f_and_slope(index: np.ndarray, log_r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return _h_and_slope([c[index] for c in coef], log_r)

    x = safeguarded_newton(f_and_slope, -log_mu, tol=tol, max_iter=max_iter,
                           what="HCS temperature ratio")  # start at equipartition, gamma = 1
    return (x + log_mu).reshape(shape)


def temperature_ratio(mixture: Mixture) -> np.ndarray:
    """gamma = T_1/T_2 of the HCS, from zeta_1* = zeta_2* (eq. b12), broadcast over the mixture."""
    return np.exp(_log_temperature_ratio(MixtureArrays.of(mixture)))


@dataclass(frozen=True)
class HomogeneousCoolingState:
    """The HCS of a reference distribution: the one HCS type of granmix.

    Every attribute has the mixture's broadcast shape. The Maxwellian reference
    (:func:`homogeneous_cooling_state`, eqs. b12-b14) has zero fourth cumulants; the Sonine HCS
    with fourth cumulants (:func:`granmix.theory.hcs_cumulants.hcs_with_cumulants`) fills
    ``a2_1``, ``a2_2`` and their derivatives.

    Attributes
    ----------
    temperature_ratio : gamma = T_1/T_2.
    gamma_1, gamma_2 : T_i/T (eq. b14).
    zeta_star : zeta* = zeta^(0)/nu_0 = zeta_1* = zeta_2* (nu_0 of eq. 3.24).
    dgamma_dx1 : d gamma/d x_1.
    d_x1_gamma_1 : (d/dx_1)(x_1 gamma_1) at constant p, T (enters D* through eq. 3.25/a31).
    d_gamma_1_squared, d_gamma_2_squared : (d/dx_1) gamma_i^2 (eq. a31).
    d_zeta_star : (d zeta*/d x_1)_{p,T} (eqs. 3.25, a30).
    a2_1, a2_2 : the fourth cumulants of the reference distributions (0 for the Maxwellian).
    d_a2_1, d_a2_2 : their x_1-derivatives along the HCS branch (0 for the Maxwellian).
    maxwellian_temperature_ratio : gamma of eq. (b12) (with a_2 = 0), for comparison; equal to
        ``temperature_ratio`` for the Maxwellian reference (None: the same).

    d_gamma_1, d_gamma_2 : d gamma_i/d x_1 (None: from the squares, d gamma_i^2/(2 gamma_i)).
    """

    temperature_ratio: np.ndarray
    gamma_1: np.ndarray
    gamma_2: np.ndarray
    zeta_star: np.ndarray
    dgamma_dx1: np.ndarray
    d_x1_gamma_1: np.ndarray
    d_gamma_1_squared: np.ndarray
    d_gamma_2_squared: np.ndarray
    d_zeta_star: np.ndarray
    a2_1: np.ndarray | float = 0.0
    a2_2: np.ndarray | float = 0.0
    d_a2_1: np.ndarray | float = 0.0
    d_a2_2: np.ndarray | float = 0.0
    maxwellian_temperature_ratio: np.ndarray | None = None
    d_gamma_1: np.ndarray | None = None
    d_gamma_2: np.ndarray | None = None

    def __post_init__(self) -> None:
        shape = np.shape(self.temperature_ratio)
        for name in ("a2_1", "a2_2", "d_a2_1", "d_a2_2"):
            object.__setattr__(self, name, np.broadcast_to(
                np.asarray(getattr(self, name), dtype=float), shape).copy())
        if self.maxwellian_temperature_ratio is None:
            object.__setattr__(self, "maxwellian_temperature_ratio",
                               np.array(self.temperature_ratio, dtype=float, copy=True))
        with np.errstate(divide="ignore", invalid="ignore"):
            if self.d_gamma_1 is None:
                object.__setattr__(self, "d_gamma_1",
                                   self.d_gamma_1_squared / (2 * self.gamma_1))
            if self.d_gamma_2 is None:
                object.__setattr__(self, "d_gamma_2",
                                   self.d_gamma_2_squared / (2 * self.gamma_2))

    def as_dict(self) -> dict[str, np.ndarray]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


def homogeneous_cooling_state(mixture: Mixture) -> HomogeneousCoolingState:
    """Solve the HCS and return gamma, zeta* and the exact x_1-derivatives the theory needs."""
    params = MixtureArrays.of(mixture)
    log_g = _log_temperature_ratio(params)
    x1 = params.x_1
    # implicit differentiation of h(r; x_1) = 0 (h is zeta_1* - zeta_2* times a positive
    # factor, so it has the same root and, at the root, the same ratio of partial derivatives).
    # h is linear in A_i, B_i, which are linear in x_1: dh/dx_1 is h with their derivatives.
    coef, dcoef = _hcs_coefficients(params)
    log_r = log_g + np.log(params.mu_21 / params.mu_12)
    h_x, _ = _h_and_slope(dcoef, log_r)
    _, h_l = _h_and_slope(coef, log_r)
    with np.errstate(divide="ignore", invalid="ignore"):
        dlog_dx = -h_x / h_l
    if not np.all(np.isfinite(dlog_dx)):
        warnings.warn("d gamma/d x_1 is not finite at some points (degenerate HCS root)",
                      RuntimeWarning, stacklevel=2)
    # total derivatives along the HCS branch, by one complex step in x_1 (exact to O(h^2))
    xc = x1 + 1j * _H
    gc = np.exp(log_g + 1j * _H * dlog_dx)
    g1c, g2c = partial_temperatures(xc, gc)
    one, _ = _views(params.with_x_1(xc), gc)
    zc = _partial_cooling_rate(one)
    gam = np.exp(log_g)
    return HomogeneousCoolingState(
        temperature_ratio=gam,
        gamma_1=g1c.real,
        gamma_2=g2c.real,
        zeta_star=zc.real,
        dgamma_dx1=gam * dlog_dx,
        d_x1_gamma_1=(xc * g1c).imag / _H,
        d_gamma_1_squared=(g1c**2).imag / _H,
        d_gamma_2_squared=(g2c**2).imag / _H,
        d_zeta_star=zc.imag / _H,
    )
