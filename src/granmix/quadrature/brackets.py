r"""Collision frequencies of Appendices A and B evaluated from their definitions.

This module is the independent reference for the closed forms in
:mod:`granmix.theory.collision`: every quantity is computed by exact quadrature
(:mod:`granmix.quadrature.engine`) of the linearized Boltzmann collision operators
(3.9)-(3.10) between Maxwellians at the partial temperatures, following the definitions

* (a11) :math:`\nu`, (a12)-(a13) :math:`\tau_{ii}, \tau_{ij}`,
* (a23)-(a24) :math:`\lambda_{ii}, \lambda_{ij}` and
  :math:`\Delta_{12}=\lambda_{11}-\delta\gamma\lambda_{12}`,
* (a25)-(a26) :math:`\nu_{ii}, \nu_{ij}`,
* (2.12) the partial cooling rates :math:`\zeta_i`.

Units: T = 1, n = 1, sigma_12 = 1, m_1 = mu_12, m_2 = mu_21 (so m_1 + m_2 = 1); reduced
quantities are divided by the collision frequency nu_0 of eq. (3.24) (and by T where the paper
does so: tau*_ij = tau_ij/(T nu_0), Delta*_ij = T Delta_ij/nu_0). These are pure functions
of one (scalar) parameter point and the temperature ratio gamma = T_1/T_2.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..mixture import Mixture, collision_frequency_nu_0, partial_temperatures
from .engine import collision_integral

__all__ = ["PairGeometry", "pair_geometry", "nu_0", "reduced_frequencies_by_quadrature"]


@dataclass(frozen=True)
class PairGeometry:
    """Masses, diameters, temperatures and restitution of species i, j in reduced units."""

    dimension: int
    x: tuple[float, float]
    mass: tuple[float, float]
    temperature: tuple[float, float]
    sigma: dict[tuple[int, int], float]
    alpha: dict[tuple[int, int], float]


def pair_geometry(mixture: Mixture, temperature_ratio: float) -> PairGeometry:
    """Reduced units of this module for a scalar mixture and gamma = T_1/T_2."""
    if mixture.shape != ():
        raise ValueError("quadrature brackets take one parameter point (a scalar Mixture)")
    x1 = float(mixture.x_1)
    gam = float(temperature_ratio)
    gamma_1, gamma_2 = partial_temperatures(x1, gam)
    s1 = float(mixture.sigma_1_over_sigma_12)
    s2 = float(mixture.sigma_2_over_sigma_12)
    return PairGeometry(
        dimension=int(mixture.dimension),
        x=(x1, 1.0 - x1),
        mass=(float(mixture.mu_12), float(mixture.mu_21)),
        temperature=(gamma_1, gamma_2),
        sigma={(0, 0): s1, (1, 1): s2, (0, 1): 1.0, (1, 0): 1.0},
        alpha={
            (0, 0): float(mixture.alpha_11),
            (1, 1): float(mixture.alpha_22),
            (0, 1): float(mixture.alpha_12),
            (1, 0): float(mixture.alpha_12),
        },
    )


def nu_0(geom: PairGeometry) -> float:
    """Eq. (3.24) in these units: sqrt(pi) n sigma_12^{d-1} sqrt(2T(m_1+m_2)/(m_1 m_2))."""
    m1, m2 = geom.mass
    return float(collision_frequency_nu_0(geom.dimension, 1.0, 1.0, m1, m2, 1.0))


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.einsum("ij,ij->i", a, b)


def _vector_poly(kind: str, mass: float, temperature: float, d: int):
    """Vector test/trial functions of the theory: V, m V, or S(V) of eq. (3.18)."""
    if kind == "V":
        return lambda v: v
    if kind == "mV":
        return lambda v: mass * v
    if kind == "S":
        return lambda v: (0.5 * mass * _dot(v, v) - 0.5 * (d + 2) * temperature)[:, None] * v
    raise ValueError(kind)


def bracket(geom: PairGeometry, i: int, j: int, test: str, trial: str, on: str) -> float:
    r"""Weak-form moment :math:`n_i n_j`-free bracket of J_ij with vector test and trial.

    ``on='i'``: :math:`\int \psi(\mathbf v_1)\cdot J_{ij}[\mathbf v_1|F_i\phi, F_j]`;
    ``on='j'``: :math:`\int \psi(\mathbf v_1)\cdot J_{ij}[\mathbf v_1|F_i, F_j\phi]`, for unit
    densities. ``test`` and ``trial`` name the vector polynomials (``V``, ``mV``, ``S``); the
    S of the trial belongs to the species that carries it.
    """
    d = geom.dimension
    psi = _vector_poly(test, geom.mass[i], geom.temperature[i], d)
    carrier = i if on == "i" else j
    phi = _vector_poly(trial, geom.mass[carrier], geom.temperature[carrier], d)

    def integrand(v1, v2, v1pp, v2pp):
        w = phi(v1) if on == "i" else phi(v2)
        return _dot(w, psi(v1pp) - psi(v1))

    return collision_integral(
        integrand,
        dimension=d,
        mass_i=geom.mass[i],
        mass_j=geom.mass[j],
        temperature_i=geom.temperature[i],
        temperature_j=geom.temperature[j],
        alpha=geom.alpha[(i, j)],
        sigma=geom.sigma[(i, j)],
        degree=8,
    )


def _linear_moment(geom: PairGeometry, i: int, test: str, trial: str, on: str) -> float:
    r"""n_i^{-1}\int\psi\cdot L_i(F_i\phi) (on='i') or n_i^{-1}\int\psi\cdot M_i(F_j\phi) (on='j').

    With L_i X = -(J_ii[f_i,X] + J_ii[X,f_i] + J_ij[X,f_j]) and M_i X = -J_ij[f_i,X]
    (eqs. 3.9-3.10) and n = 1, n_i = x_i.
    """
    j = 1 - i
    x_i, x_j = geom.x
    if i == 1:
        x_i, x_j = x_j, x_i
    if on == "i":
        self_part = bracket(geom, i, i, test, trial, "j") + bracket(geom, i, i, test, trial, "i")
        return -(x_i * self_part + x_j * bracket(geom, i, j, test, trial, "i"))
    return -x_j * bracket(geom, i, j, test, trial, "j")


def _cooling_rate(geom: PairGeometry, i: int) -> float:
    """zeta_i of eq. (2.12): -(1/(d n_i T_i)) sum_j int m_i V^2 J_ij[f_i, f_j] (n = 1)."""
    d = geom.dimension
    j = 1 - i
    m = geom.mass[i]

    def integrand(v1, v2, v1pp, v2pp):
        return m * (_dot(v1pp, v1pp) - _dot(v1, v1))

    total = 0.0
    for partner in (i, j):
        total += geom.x[partner] * collision_integral(
            integrand,
            dimension=d,
            mass_i=geom.mass[i],
            mass_j=geom.mass[partner],
            temperature_i=geom.temperature[i],
            temperature_j=geom.temperature[partner],
            alpha=geom.alpha[(i, partner)],
            sigma=geom.sigma[(i, partner)],
            degree=2,
        )
    return -total / (d * geom.temperature[i])


def reduced_frequencies_by_quadrature(mixture: Mixture,
                                      temperature_ratio: float) -> dict[str, float]:
    r"""All reduced collision frequencies of Appendix B, from their definitions.

    Returns a dict with keys ``nu``, ``tau_11``, ``tau_12``, ``tau_22``, ``tau_21``,
    ``Delta_12``, ``Delta_21``, ``nu_11``, ``nu_12``, ``nu_22``, ``nu_21``, ``zeta_1``,
    ``zeta_2`` (all starred, i.e. reduced by nu_0 of eq. 3.24) and ``lambda_11`` etc.

    ``Delta_21`` is lambda_22 - (x_2 T_2/(x_1 T_1)) lambda_21, the 1 <-> 2 image of
    Delta_12 (finite for every x_1: lambda_21 carries a factor x_1).
    """
    geom = pair_geometry(mixture, temperature_ratio)
    d = geom.dimension
    nu0 = nu_0(geom)
    out: dict[str, float] = {}
    for i in (0, 1):
        a, b = (1, 2) if i == 0 else (2, 1)
        j = 1 - i
        T_i = geom.temperature[i]
        m_i = geom.mass[i]
        norm_v = d * T_i  # (1/(d n_i T_i)) with the n_i already divided out
        norm_s = d * (d + 2) * T_i**3 / (2.0 * m_i)
        # eq. (a11)-(a26). With a_j1 = -(n_i T_i/(n_j T_j)) a_i1, the cross term enters as
        # -delta*gamma*M_i = -(x_i T_i/(x_j T_j)) M_i; M_i carries a factor x_j, which cancels.
        ratio_times_x_j = geom.x[i] * T_i / geom.temperature[j]
        Lv = _linear_moment(geom, i, "mV", "V", "i") / norm_v
        Mv_per_x_j = -bracket(geom, i, j, "mV", "V", "j") / norm_v
        out[f"tau_{a}{a}"] = _linear_moment(geom, i, "mV", "S", "i") / norm_v / nu0
        out[f"tau_{a}{b}"] = _linear_moment(geom, i, "mV", "S", "j") / norm_v / nu0
        lam_ii = _linear_moment(geom, i, "S", "V", "i") / norm_s
        lam_ij_per_x_j = -bracket(geom, i, j, "S", "V", "j") / norm_s
        out[f"lambda_{a}{a}"] = lam_ii / nu0
        out[f"lambda_{a}{b}"] = geom.x[j] * lam_ij_per_x_j / nu0
        out[f"Delta_{a}{b}"] = (lam_ii - ratio_times_x_j * lam_ij_per_x_j) / nu0
        out[f"nu_{a}{a}"] = _linear_moment(geom, i, "S", "S", "i") / norm_s / nu0
        out[f"nu_{a}{b}"] = _linear_moment(geom, i, "S", "S", "j") / norm_s / nu0
        out[f"zeta_{a}"] = _cooling_rate(geom, i) / nu0
        if i == 0:
            out["nu"] = (Lv - ratio_times_x_j * Mv_per_x_j) / nu0
    return out
