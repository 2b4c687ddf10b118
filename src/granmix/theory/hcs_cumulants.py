r"""Homogeneous cooling state of the binary mixture with the fourth cumulants a_{2,1}, a_{2,2}.

Sonine theory of the HCS (Garzó & Dufty 1999, PRE 60, 5706; paper ref. GD99a): each species'
scaled distribution is approximated by its first Sonine correction,

.. math:: f_i^{(0)}(\mathbf V) = f_{i,M}(\mathbf V)\,\bigl[1 + a_{2,i}\,S^{(2)}(c_i^2)\bigr],
          \quad c_i^2 = \frac{m_iV^2}{2T_i},\quad
          S^{(2)}(x) = \frac{x^2}{2} - \frac{d+2}{2}x + \frac{d(d+2)}{8},

so that :math:`\langle V^4\rangle_i = d(d+2)(T_i/m_i)^2(1+a_{2,i})`. Three conditions fix
gamma = T_1/T_2, a_{2,1} and a_{2,2}:

* equal cooling rates, zeta_1 = zeta_2 (eq. b12), with
  :math:`\zeta_i = -\frac{1}{dn_iT_i}\sum_j\int m_iV^2J_{ij}[f_i^{(0)},f_j^{(0)}]` (eq. 2.12);
* the fourth-degree moment of each Boltzmann equation in the HCS, where
  :math:`\partial_t\langle V^4\rangle_i = -2\zeta\langle V^4\rangle_i`:

  .. math:: \sum_j\int V^4 J_{ij}[f_i^{(0)},f_j^{(0)}]\,d\mathbf v
            + 2\zeta_i\,n_i d(d+2)\Bigl(\frac{T_i}{m_i}\Bigr)^2(1+a_{2,i}) = 0 .

Every collision integral is linearized in the cumulants (products a_{2,i}a_{2,j},
a_{2,i}^2 dropped, also in zeta_i(1+a_{2,i})), as in GD99 and in the one-component result of
van Noije & Ernst, which this module reproduces (:func:`van_noije_ernst_a2`, tested). For a
given gamma the two moment equations are linear in (a_{2,1}, a_{2,2}); gamma is then the root
of zeta_1* - zeta_2* (safeguarded Newton in ln gamma, started from the Maxwellian gamma of
:func:`granmix.temperature_ratio`). The collision integrals come from exact tables of the
quadrature engine (:mod:`granmix.quadrature.pair_tables`). x_1-derivatives along the HCS
branch (needed by eq. 3.25) are exact complex-step derivatives with implicit differentiation,
as in :mod:`granmix.theory.hcs`. The result is the one HCS type,
:class:`~granmix.theory.hcs.HomogeneousCoolingState`.

Units: n = 1, T = 1, sigma_12 = 1, m_1 = mu_12, m_2 = mu_21 (m_1 + m_2 = 1); reduced rates
are divided by nu_0 of eq. (3.24). Derivation: docs/modified_sonine.md.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from ..mixture import Mixture, ParameterError, collision_frequency_nu_0, partial_temperatures
from ..quadrature.pair_tables import linearized_pair_moment, pair_table
from .hcs import HomogeneousCoolingState
from .hcs import temperature_ratio as maxwellian_temperature_ratio
from .roots import safeguarded_newton

__all__ = ["hcs_with_cumulants", "van_noije_ernst_a2", "MassGroup", "mass_groups",
           "check_quadrature_dimension", "MAX_QUADRATURE_DIMENSION"]

_H = 1e-30  # complex-step size


def van_noije_ernst_a2(dimension, alpha):
    r"""Fourth cumulant of a one-component HCS in the linearized Sonine theory (van Noije & Ernst):

    .. math:: a_2 = \frac{16(1-\alpha)(1-2\alpha^2)}{9+24d-\alpha(41-8d)+30\alpha^2(1-\alpha)}.
    """
    d = np.asarray(dimension, dtype=float)
    a = np.asarray(alpha, dtype=float)
    return 16 * (1 - a) * (1 - 2 * a**2) / (9 + 24 * d - a * (41 - 8 * d) + 30 * a**2 * (1 - a))


@dataclass(frozen=True)
class MassGroup:
    """Points of a mixture grid that share (dimension, mass ratio), in the units above, with
    the exact pair tables of their masses (built once per group, cached)."""

    d: int
    m1: float
    m2: float
    s1: np.ndarray  # sigma_1/sigma_12
    s2: np.ndarray
    alpha_11: np.ndarray
    alpha_22: np.ndarray
    alpha_12: np.ndarray

    @property
    def nu_0(self) -> float:
        """nu_0 of eq. (3.24) in these units (n = T = sigma_12 = 1)."""
        return float(collision_frequency_nu_0(self.d, 1.0, 1.0, self.m1, self.m2, 1.0))

    def tables(self):
        d = self.d
        return (pair_table(d, self.m1, self.m2), pair_table(d, self.m2, self.m1),
                pair_table(d, 1.0, 1.0))


def _species_moments(g: MassGroup, x1, g1, g2):
    """Linear forms in (a_21, a_22): zeta_i (unreduced) and the V^4 collision moments.

    Returns dicts zeta[i] = (const, coef a21, coef a22), v4[i] likewise, i in (1, 2).
    """
    d = g.d
    x2 = 1.0 - x1
    m = {1: g.m1, 2: g.m2}
    T = {1: g1, 2: g2}
    x = {1: x1, 2: x2}
    s = {1: g.s1, 2: g.s2}
    a_like = {1: g.alpha_11, 2: g.alpha_22}
    t12, t21, tlike = g.tables()
    zeta, v4 = {}, {}
    for i, j, tab in ((1, 2, t12), (2, 1, t21)):
        out = {}
        for test in ("V2", "V4"):
            # like collisions (sigma_ii/sigma_12)^{d-1}: both particles carry a_{2,i}
            b, ci, cj = linearized_pair_moment(tlike, test, T[i], T[i], m[i], m[i], a_like[i], d,
                                               like=True)
            like_const = x[i] * s[i] ** (d - 1) * b
            like_self = x[i] * s[i] ** (d - 1) * (ci + cj)
            # cross collisions (sigma_12 = 1)
            b, ci, cj = linearized_pair_moment(tab, test, T[i], T[j], m[i], m[j], g.alpha_12, d)
            const = like_const + x[j] * b
            coef_i = like_self + x[j] * ci
            coef_j = x[j] * cj
            out[test] = (const, coef_i, coef_j) if i == 1 else (const, coef_j, coef_i)
        pre = -m[i] / (d * T[i])
        zeta[i] = tuple(pre * c for c in out["V2"])
        v4[i] = out["V4"]
    return zeta, v4


def _solve_cumulants(g: MassGroup, x1, log_gamma):
    """(a_21, a_22, zeta_1*, zeta_2*) at given x_1 and ln gamma (complex-safe)."""
    d = g.d
    g1, g2 = partial_temperatures(x1, np.exp(log_gamma))
    zeta, v4 = _species_moments(g, x1, g1, g2)
    m = {1: g.m1, 2: g.m2}
    T = {1: g1, 2: g2}
    rows = {}
    for i in (1, 2):
        k = 2.0 * d * (d + 2) * (T[i] / m[i]) ** 2
        z0, z1, z2 = zeta[i]
        # (1 + a_{2,i}) zeta_i linearized: z0 + z0 a_{2,i} + z1 a21 + z2 a22
        c0 = v4[i][0] + k * z0
        c1 = v4[i][1] + k * (z1 + (z0 if i == 1 else 0.0))
        c2 = v4[i][2] + k * (z2 + (z0 if i == 2 else 0.0))
        rows[i] = (c0, c1, c2)
    (r10, r11, r12), (r20, r21, r22) = rows[1], rows[2]
    det = r11 * r22 - r12 * r21
    a21 = (-r10 * r22 + r12 * r20) / det
    a22 = (-r11 * r20 + r21 * r10) / det
    nu0 = g.nu_0
    z1 = (zeta[1][0] + zeta[1][1] * a21 + zeta[1][2] * a22) / nu0
    z2 = (zeta[2][0] + zeta[2][1] * a21 + zeta[2][2] * a22) / nu0
    return a21, a22, z1, z2


def _mismatch(g, x1, log_gamma):
    _, _, z1, z2 = _solve_cumulants(g, x1, log_gamma)
    return z1 - z2


def _root(g: MassGroup, x1, start, *, tol=1e-13, max_iter=100):
    """ln gamma with zeta_1* = zeta_2*: safeguarded Newton (complex-step slope) in a bracket."""
    x = np.array(start, dtype=float)
    lo, hi = x - 0.25, x + 0.25
    for _ in range(60):
        f_lo, f_hi = _mismatch(g, x1, lo), _mismatch(g, x1, hi)
        bad_lo, bad_hi = f_lo > 0, f_hi < 0
        if not (bad_lo.any() or bad_hi.any()):
            break
        lo = np.where(bad_lo, lo - 0.5, lo)
        hi = np.where(bad_hi, hi + 0.5, hi)
    else:
        raise RuntimeError("could not bracket the temperature ratio of the HCS with cumulants")
    full = np.array(x, dtype=complex)

    def f_and_slope(index, xa):
        # the group's tables hold every point: evaluate all, return the active ones
        full[index] = xa + 1j * _H
        fc = np.broadcast_to(_mismatch(g, x1, full), full.shape)[index]
        return fc.real, fc.imag / _H

    return safeguarded_newton(f_and_slope, x, lo=lo, hi=hi, tol=tol, max_iter=max_iter,
                              what="HCS temperature ratio with cumulants")


def mass_groups(mixture: Mixture):
    """Split a mixture grid into points of equal (dimension, mass ratio).

    Yields ``(group, x_1, index)``: the :class:`MassGroup` of those points, their mole
    fractions x_1 and their indices into the flattened grid.
    """
    shape = mixture.shape
    d = np.broadcast_to(mixture.dimension, shape).ravel()
    mu = np.broadcast_to(mixture.mass_ratio, shape).ravel()
    keys = np.stack([d.astype(float), mu], axis=-1)
    uniq, inverse = np.unique(keys, axis=0, return_inverse=True)
    for k, (dd, mm) in enumerate(uniq):
        idx = np.nonzero(inverse.ravel() == k)[0]
        g = MassGroup(
            d=int(dd), m1=float(mm) / (1.0 + float(mm)), m2=1.0 / (1.0 + float(mm)),
            s1=_flat(mixture.sigma_1_over_sigma_12, shape)[idx],
            s2=_flat(mixture.sigma_2_over_sigma_12, shape)[idx],
            alpha_11=_flat(mixture.alpha_11, shape)[idx],
            alpha_22=_flat(mixture.alpha_22, shape)[idx],
            alpha_12=_flat(mixture.alpha_12, shape)[idx],
        )
        yield g, _flat(mixture.x_1, shape)[idx], idx


def _flat(arr, shape):
    return np.broadcast_to(np.asarray(arr, dtype=float), shape).ravel()


#: the Gauss rules of the exact quadrature (weights ~ Gamma(d/2)) overflow beyond d ~ 290,
#: and the reduced coefficients already span 1e100 at d = 200; the closed forms take any d
MAX_QUADRATURE_DIMENSION = 200


def check_quadrature_dimension(mixture: Mixture) -> None:
    """ParameterError if the mixture's dimension is beyond what the exact quadrature of the
    order-N solution and of this module can integrate in double precision."""
    d = int(np.max(mixture.dimension))
    if d > MAX_QUADRATURE_DIMENSION:
        raise ParameterError(
            f"dimension must be <= {MAX_QUADRATURE_DIMENSION} for the order-N solution and "
            f"the HCS-cumulant reference (their Gauss rules overflow beyond), got {d}; the "
            "closed forms (order 1, 2, Maxwellian reference) take any dimension")


def hcs_with_cumulants(mixture: Mixture) -> HomogeneousCoolingState:
    """Solve gamma, a_{2,1}, a_{2,2} of the HCS (linearized Sonine theory) on a mixture grid.

    Returns the one HCS type, :class:`~granmix.theory.hcs.HomogeneousCoolingState`, with the
    cumulants and their x_1-derivatives filled in and ``maxwellian_temperature_ratio`` the
    gamma of eq. (b12) for comparison. Points are grouped by (dimension, mass ratio)
    (:func:`mass_groups`); each group builds (once, cached) the exact collision tables of its
    masses, so a curve of fixed mass ratio costs about a second the first time and
    milliseconds afterwards.
    """
    if not isinstance(mixture, Mixture):
        raise TypeError(f"mixture must be a granmix.Mixture, got {type(mixture).__name__}")
    check_quadrature_dimension(mixture)
    shape = mixture.shape
    n = int(np.prod(shape, dtype=int))
    gamma_m = _flat(maxwellian_temperature_ratio(mixture), shape)
    names = [f.name for f in fields(HomogeneousCoolingState)]
    out = {k: np.empty(n) for k in names}
    for g, x1, idx in mass_groups(mixture):
        log_g = _root(g, x1, np.log(gamma_m[idx]))
        a21, a22, z1, _ = _solve_cumulants(g, x1, log_g)
        # implicit differentiation of the root, then total x_1-derivatives along the branch
        f_x = _mismatch(g, x1 + 1j * _H, log_g).imag / _H
        f_l = _mismatch(g, x1, log_g + 1j * _H).imag / _H
        dlog = -f_x / f_l
        xc = x1 + 1j * _H
        lc = log_g + 1j * _H * dlog
        a21c, a22c, zc, _ = _solve_cumulants(g, xc, lc)
        g1c, g2c = partial_temperatures(xc, np.exp(lc))
        gam = np.exp(log_g)
        out["temperature_ratio"][idx] = gam
        out["gamma_1"][idx], out["gamma_2"][idx] = partial_temperatures(x1, gam)
        out["zeta_star"][idx] = np.real(z1)
        out["dgamma_dx1"][idx] = gam * dlog
        out["d_x1_gamma_1"][idx] = (xc * g1c).imag / _H
        out["d_gamma_1_squared"][idx] = (g1c**2).imag / _H
        out["d_gamma_2_squared"][idx] = (g2c**2).imag / _H
        out["d_zeta_star"][idx] = zc.imag / _H
        out["a2_1"][idx] = np.real(a21)
        out["a2_2"][idx] = np.real(a22)
        out["d_a2_1"][idx] = np.imag(a21c) / _H
        out["d_a2_2"][idx] = np.imag(a22c) / _H
        out["maxwellian_temperature_ratio"][idx] = gamma_m[idx]
        out["d_gamma_1"][idx] = g1c.imag / _H
        out["d_gamma_2"][idx] = g2c.imag / _H
    return HomogeneousCoolingState(**{k: v.reshape(shape) for k, v in out.items()})
