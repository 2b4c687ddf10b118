r"""Reduced collision frequencies and cooling rates in closed form (Appendix B).

All functions are pure numpy and broadcast over arrays of parameters. The closed forms are
those of the paper, eqs. (b1)-(b13), *after* checking each one against its definition by exact
quadrature of the collision operator (:mod:`granmix.quadrature.brackets`, tests in
``tests/theory/test_collision.py``). Corrections to the printed formulas are marked
"corrected from (bN)" and listed in ``docs/errata.md``.

Notation: mu_12 = m_1/(m_1+m_2), mu_21 = m_2/(m_1+m_2), gamma = T_1/T_2,
gamma_i = T_i/T (eq. b14), theta_i = (m_i/gamma_i) sum_j m_j^{-1} (eq. b7), i.e.
theta_1 = 1/(gamma_1 mu_21) and theta_2 = 1/(gamma_2 mu_12), and
beta_12 = mu_12 theta_2 - mu_21 theta_1. Every frequency is reduced by the single collision
frequency nu_0 of eq. (3.24), nu_0 = sqrt(pi) n sigma_12^{d-1} sqrt(2T(m_1+m_2)/(m_1 m_2));
tau*_ij = tau_ij/(T nu_0) and Delta*_ij = T Delta_ij/nu_0 (eq. a32).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import ArrayLike
from scipy.special import gamma as _Gamma

from ..mixture import Mixture, partial_temperatures

__all__ = [
    "MixtureArrays",
    "SpeciesView",
    "auxiliary_polynomials",
    "CollisionFrequencies",
    "partial_temperatures",
    "cooling_rates",
    "collision_frequencies",
]


@dataclass(frozen=True)
class SpeciesView:
    """One species' view of the mixture: (i, j) = (1, 2) or, swapped, (2, 1)."""

    d: np.ndarray
    x_i: np.ndarray
    x_j: np.ndarray
    mu_ij: np.ndarray
    mu_ji: np.ndarray
    theta_i: np.ndarray
    theta_j: np.ndarray
    gamma_i: np.ndarray
    gamma_ij: np.ndarray  # T_i / T_j
    s_i: np.ndarray  # sigma_i / sigma_12
    alpha_ii: np.ndarray
    alpha_ij: np.ndarray


@dataclass(frozen=True)
class MixtureArrays:
    """Plain (possibly complex) arrays of the mixture parameters.

    The closed forms are analytic in x_1 and gamma, so they accept complex arguments; the
    HCS module uses this for exact complex-step derivatives. Build it with :meth:`of`.
    """

    d: np.ndarray
    x_1: np.ndarray
    mu_12: np.ndarray
    mu_21: np.ndarray
    s_1: np.ndarray  # sigma_1 / sigma_12
    s_2: np.ndarray  # sigma_2 / sigma_12
    alpha_11: np.ndarray
    alpha_22: np.ndarray
    alpha_12: np.ndarray

    @classmethod
    def of(cls, mixture: Mixture) -> MixtureArrays:
        return cls(
            mixture.dimension.astype(float),
            mixture.x_1,
            mixture.mu_12,
            mixture.mu_21,
            mixture.sigma_1_over_sigma_12,
            mixture.sigma_2_over_sigma_12,
            mixture.alpha_11,
            mixture.alpha_22,
            mixture.alpha_12,
        )

    def with_x_1(self, x_1: np.ndarray) -> MixtureArrays:
        return MixtureArrays(self.d, x_1, self.mu_12, self.mu_21, self.s_1, self.s_2,
                             self.alpha_11, self.alpha_22, self.alpha_12)


def _as_arrays(mixture: Mixture | MixtureArrays) -> MixtureArrays:
    return mixture if isinstance(mixture, MixtureArrays) else MixtureArrays.of(mixture)


def _views(mixture: Mixture | MixtureArrays,
           temperature_ratio: ArrayLike) -> tuple[SpeciesView, SpeciesView]:
    p = _as_arrays(mixture)
    d = p.d
    x1 = p.x_1
    x2 = 1.0 - x1
    gam = np.asarray(temperature_ratio)
    g1, g2 = partial_temperatures(x1, gam)
    th1 = 1.0 / (g1 * p.mu_21)
    th2 = 1.0 / (g2 * p.mu_12)
    one = SpeciesView(d, x1, x2, p.mu_12, p.mu_21, th1, th2, g1, gam, p.s_1, p.alpha_11, p.alpha_12)
    two = SpeciesView(d, x2, x1, p.mu_21, p.mu_12, th2, th1, g2, 1.0 / gam, p.s_2, p.alpha_22,
                   p.alpha_12)
    return one, two


def _c(d: np.ndarray) -> np.ndarray:
    """pi^{d/2-1}/Gamma(d/2), the prefactor of (b1)-(b6)."""
    return np.pi ** (d / 2 - 1) / _Gamma(d / 2)


def _partial_cooling_rate(s: SpeciesView) -> np.ndarray:
    r"""zeta_i^* of eq. (b13), **corrected**: the printed (b13) is reduced by
    n sigma_12^{d-1} sqrt(2T(m_1+m_2)/(m_1 m_2)), without the sqrt(pi) of nu_0 (3.24);
    here it is divided by sqrt(pi) so that every frequency uses the same nu_0 (for equal
    particles, d = 3: zeta* = (2/3)(1 - alpha^2), as eq. 3.31 requires).
    """
    d = s.d
    pre = np.pi ** ((d - 1) / 2) / (d * _Gamma(d / 2)) / np.sqrt(np.pi)
    self_part = np.sqrt(2.0) * s.x_i * s.s_i ** (d - 1) * s.theta_i ** -0.5 * (1 - s.alpha_ii**2)
    th_sum = s.theta_i + s.theta_j
    cross = (
        4.0
        * s.x_j
        * s.mu_ji
        * np.sqrt(th_sum / (s.theta_i * s.theta_j))
        * (1 + s.alpha_ij)
        * (1 - 0.5 * s.mu_ji * (1 + s.alpha_ij) * th_sum / s.theta_j)
    )
    return pre * (self_part + cross)


def cooling_rates(mixture: Mixture,
                  temperature_ratio: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Reduced partial cooling rates (zeta_1*, zeta_2*) of eq. (b13) (corrected), broadcast."""
    one, two = _views(mixture, temperature_ratio)
    return _partial_cooling_rate(one), _partial_cooling_rate(two)


def auxiliary_polynomials(
        s: SpeciesView) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The auxiliary polynomials A, B, E, F of eqs. (b8)-(b11) for species view ``s``."""
    d = s.d
    a = s.alpha_ij
    t1, t2 = s.theta_i, s.theta_j
    ts = t1 + t2
    m = s.mu_ji
    beta = s.mu_ij * t2 - s.mu_ji * t1
    q = 2 * a**2 - 0.5 * (d + 3) * a + d + 1
    k = (11 + d) * a - 5 * d - 7
    r = 20 + d * (15 - 7 * a) + d**2 * (1 - a) - 28 * a
    A = (
        (d + 2) * (2 * beta + t2)
        + m * ts * ((d + 2) * (1 - a) - k * beta / t1)
        + 3 * (d + 3) * beta**2 / t1
        + 2 * m**2 * q * ts**2 / t1
        - (d + 2) * t2 * ts / t1
    )
    B = (
        (d + 2) * (2 * beta - t1)
        + m * ts * ((d + 2) * (1 - a) + k * beta / t2)
        - 3 * (d + 3) * beta**2 / t2
        - 2 * m**2 * q * ts**2 / t2
        + (d + 2) * ts
    )
    E = (
        2 * m**2 * ts**2 * q * ((d + 2) * t1 + (d + 5) * t2) / t1**2
        - m * ts * (beta * ((d + 2) * t1 + (d + 5) * t2) * k / t1**2 - t2 * r / t1
                    - (d + 2) ** 2 * (1 - a))
        + 3 * (d + 3) * beta**2 * ((d + 2) * t1 + (d + 5) * t2) / t1**2
        + 2 * beta * ((d + 2) ** 2 * t1 + (24 + 11 * d + d**2) * t2) / t1
        + (d + 2) * t2 * ((d + 8) * t1 + (d + 3) * t2) / t1
        - (d + 2) * ts * t2 * ((d + 2) * t1 + (d + 3) * t2) / t1**2
    )
    F = (
        2 * m**2 * ts**2 * q * ((d + 5) * t1 + (d + 2) * t2) / t2**2
        - m * ts * (beta * ((d + 5) * t1 + (d + 2) * t2) * k / t2**2 + t1 * r / t2
                    + (d + 2) ** 2 * (1 - a))
        + 3 * (d + 3) * beta**2 * ((d + 5) * t1 + (d + 2) * t2) / t2**2
        - 2 * beta * ((24 + 11 * d + d**2) * t1 + (d + 2) ** 2 * t2) / t2
        + (d + 2) * t1 * ((d + 3) * t1 + (d + 8) * t2) / t2
        - (d + 2) * ts * ((d + 3) * t1 + (d + 2) * t2) / t2
    )
    return A, B, E, F


@dataclass(frozen=True)
class CollisionFrequencies:
    """Reduced collision frequencies of Appendix B, all broadcast to one shape.

    Fields (all starred quantities, reduced with nu_0 of eq. 3.24):
    ``nu`` (b1), ``tau_11``, ``tau_12`` (b2-b3), ``tau_22``, ``tau_21`` (1<->2 images),
    ``Delta_12``, ``Delta_21`` (b4), ``nu_11``, ``nu_12``, ``nu_22``, ``nu_21`` (b5-b6),
    ``zeta_1``, ``zeta_2`` (b13, corrected). The cross frequencies tau_12, nu_12 (tau_21,
    nu_21) carry an explicit factor x_2 (x_1); ``tau_12_over_x_2`` etc. are the finite
    quotients that the Sonine system uses so that the tracer limits need no 0/0.
    """

    nu: np.ndarray
    tau_11: np.ndarray
    tau_12: np.ndarray
    tau_22: np.ndarray
    tau_21: np.ndarray
    Delta_12: np.ndarray
    Delta_21: np.ndarray
    nu_11: np.ndarray
    nu_12: np.ndarray
    nu_22: np.ndarray
    nu_21: np.ndarray
    zeta_1: np.ndarray
    zeta_2: np.ndarray
    tau_12_over_x_2: np.ndarray
    tau_21_over_x_1: np.ndarray
    nu_12_over_x_2: np.ndarray
    nu_21_over_x_1: np.ndarray

    def as_dict(self) -> dict[str, np.ndarray]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


def _species_frequencies(
        s: SpeciesView) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """tau_ii, tau_ij, Delta_ij, nu_ii, nu_ij of eqs. (b2)-(b6) for one species view."""
    d = s.d
    c = _c(d)
    t1, t2 = s.theta_i, s.theta_j
    ts = t1 + t2
    one_a = 1 + s.alpha_ij
    tau_ii = c / d * s.x_j * one_a * np.sqrt(t2 / ts) / t1**1.5
    tau_ij_per_x_j = -c / d * one_a / s.gamma_ij * np.sqrt(t1 / ts) / t2**1.5
    A, B, E, F = auxiliary_polynomials(s)
    Delta = (
        c * np.sqrt(2.0) / d * s.x_i * s.s_i ** (d - 1) * np.sqrt(s.mu_ji / s.gamma_i)
        * (1 - s.alpha_ii**2)
        + c * 2 / (d * (d + 2)) / s.mu_ji / s.gamma_i**3 * one_a * ts**-0.5 * (t1 * t2) ** -1.5
        * (s.x_j * A - s.gamma_ij * s.x_i * B)
    )
    ratio = (t1 / (t2 * ts)) ** 1.5
    nu_ii = (
        c * 8 / (d * (d + 2)) * s.s_i ** (d - 1) * s.x_i * (2 * t1) ** -0.5 * (1 + s.alpha_ii)
        * ((d - 1) / 2 + 3 / 16 * (d + 8) * (1 - s.alpha_ii))
        + c / (d * (d + 2)) * s.x_j * s.mu_ji * one_a * ratio
        * (E - (d + 2) * ts / t1 * A)
    )
    nu_ij_per_x_j = (
        -c / (d * (d + 2)) * s.mu_ji**2 / s.mu_ij * one_a * ratio * (F + (d + 2) * ts / t2 * B)
    )
    return tau_ii, tau_ij_per_x_j, Delta, nu_ii, nu_ij_per_x_j


def collision_frequencies(mixture: Mixture | MixtureArrays,
                          temperature_ratio: ArrayLike) -> CollisionFrequencies:
    """All reduced collision frequencies (b1)-(b13) at the temperature ratio gamma = T_1/T_2."""
    one, two = _views(mixture, temperature_ratio)
    d = one.d
    th1, th2 = one.theta_i, one.theta_j
    nu = (
        2 * _c(d) / d * (1 + one.alpha_ij) * np.sqrt((th1 + th2) / (th1 * th2))
        * (one.x_j * one.mu_ji + one.x_i * one.mu_ij)
    )
    t11, t12x, D12, n11, n12x = _species_frequencies(one)
    t22, t21x, D21, n22, n21x = _species_frequencies(two)
    return CollisionFrequencies(
        nu=nu,
        tau_11=t11,
        tau_12=one.x_j * t12x,
        tau_22=t22,
        tau_21=two.x_j * t21x,
        Delta_12=D12,
        Delta_21=D21,
        nu_11=n11,
        nu_12=one.x_j * n12x,
        nu_22=n22,
        nu_21=two.x_j * n21x,
        zeta_1=_partial_cooling_rate(one),
        zeta_2=_partial_cooling_rate(two),
        tau_12_over_x_2=t12x,
        tau_21_over_x_1=t21x,
        nu_12_over_x_2=n12x,
        nu_21_over_x_1=n21x,
    )
