r"""Exact tabulation of pair collision integrals between Maxwellians at any temperatures.

The HCS with fourth cumulants and the modified first Sonine approximation need collision integrals

.. math:: K_{ij}[\Psi] = \sigma_{ij}^{d-1}\int d\mathbf v_1 d\mathbf v_2 F_i F_j
          \int d\hat\sigma\,\Theta(\hat\sigma\cdot\mathbf g)(\hat\sigma\cdot\mathbf g)\,\Psi

(see :mod:`granmix.quadrature.engine`) for *many* temperature ratios and restitution
coefficients (every point of a curve has its own T_1/T_2). Calling the engine per point and per
integrand is exact but slow, so this module uses the structure of the integral to tabulate it
once per (dimension, m_i, m_j) and then evaluate it, still exactly, for any T_i, T_j, alpha as
a vectorized polynomial.

Structure used (derivation in docs/modified_sonine.md, Sec. "Tables")
---------------------------------------------------------------------
Write :math:`u_i^2 = 2T_i/m_i`, :math:`U^2 = u_i^2 + u_j^2`, :math:`w = u_i^2/U^2\in(0,1)` and
:math:`\lambda = 1+\alpha_{ij}`. In the engine's variables the velocities are
:math:`\mathbf v_1 = (u_iu_j\hat{\mathbf G} + u_i^2\hat{\mathbf g})/U`,
:math:`\mathbf v_2 = (u_iu_j\hat{\mathbf G} - u_j^2\hat{\mathbf g})/U` and the impulse is
:math:`\lambda U(\hat\sigma\cdot\hat{\mathbf g})\hat\sigma` times the mass fractions. Odd powers
of :math:`\hat{\mathbf G}` integrate to zero, so for an integrand :math:`\Psi` homogeneous of
degree k in the velocities, whose coefficients do not depend on the temperatures,

.. math:: K_{ij}[\Psi] = \sigma_{ij}^{d-1}\, U^{k+1} \sum_{l=0}^{L}\sum_{n=0}^{k}
          c_{ln}\,\lambda^l\,T_n(2w-1),

with T_n the Chebyshev polynomials and L the degree of :math:`\Psi` in the post-collisional
velocities. The coefficients c_ln depend only on (d, mu_ij) and are obtained by interpolation
from (k+1)(L+1) exact engine evaluations; the representation is then exact to round-off
(checked against direct engine calls in tests/quadrature/test_pair_tables.py).

Integrands (the ``Template`` names)
-----------------------------------
``test`` is the change of a test function of particle 1 in a collision,
``"V2"``: v1''^2 - v1^2, ``"V4"``: v1''^4 - v1^4, ``"dV.V1"``: (v1''-v1).v1,
``"dV.V2"``: (v1''-v1).v2; it is multiplied by the weight v1^{2p} v2^{2q} that the fourth
cumulants of the reference distributions bring in.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..quadrature.engine import collision_integral

__all__ = ["Template", "PairTable", "pair_table", "TEMPLATES", "linearized_pair_moment"]

#: degree in the velocities and in lambda = 1 + alpha of each test-function change
_TEST_DEGREES = {"V2": (2, 2), "V4": (4, 4), "dV.V1": (2, 1), "dV.V2": (2, 1)}

#: weights v1^{2p} v2^{2q} that a linearized fourth-cumulant correction brings in
WEIGHTS = ((0, 0), (1, 0), (2, 0), (0, 1), (0, 2))


@dataclass(frozen=True)
class Template:
    """One integrand Psi = v1^{2p} v2^{2q} * (change of the test function ``test``)."""

    test: str
    p: int = 0
    q: int = 0

    @property
    def velocity_degree(self) -> int:
        return _TEST_DEGREES[self.test][0] + 2 * (self.p + self.q)

    @property
    def lambda_degree(self) -> int:
        return _TEST_DEGREES[self.test][1]

    def integrand(self):
        test, p, q = self.test, self.p, self.q

        def dot(a, b):
            return np.einsum("ij,ij->i", a, b)

        def psi(v1, v2, v1pp, v2pp):
            if test == "V2":
                change = dot(v1pp, v1pp) - dot(v1, v1)
            elif test == "V4":
                change = dot(v1pp, v1pp) ** 2 - dot(v1, v1) ** 2
            elif test == "dV.V1":
                change = dot(v1pp - v1, v1)
            elif test == "dV.V2":
                change = dot(v1pp - v1, v2)
            else:  # pragma: no cover - guarded by _TEST_DEGREES
                raise ValueError(test)
            weight = dot(v1, v1) ** p * dot(v2, v2) ** q
            return weight * change

        return psi


TEMPLATES = tuple(Template(t, p, q) for t in _TEST_DEGREES for (p, q) in WEIGHTS)


def _chebyshev_nodes(n: int) -> np.ndarray:
    """n Chebyshev points of the first kind mapped to (0, 1)."""
    k = np.arange(n)
    return 0.5 * (1.0 + np.cos((2 * k + 1) * np.pi / (2 * n)))


def _clenshaw(coef: np.ndarray, x):
    """sum_n coef[..., n] T_n(x) by Clenshaw's recurrence (works for complex x)."""
    b1 = 0.0
    b2 = 0.0
    for c in coef[::-1][:-1]:
        b1, b2 = 2.0 * x * b1 - b2 + c, b1
    return x * b1 - b2 + coef[0]


@dataclass(frozen=True)
class PairTable:
    """Exact polynomial representation of K_ij[Psi] for every :data:`TEMPLATES` entry.

    Built by :func:`pair_table` for one (dimension, mass_i, mass_j); ``coefficients[template]``
    is the (L+1, k+1) array c_ln of the module docstring (sigma_ij = 1).
    """

    dimension: int
    mass_i: float
    mass_j: float
    coefficients: dict

    def evaluate(self, template: Template, temperature_i, temperature_j, alpha):
        """K_ij[Psi_template] at (T_i, T_j, alpha) (broadcast arrays, complex allowed)."""
        c = self.coefficients[template]
        s_i = 2.0 * np.asarray(temperature_i) / self.mass_i
        s_j = 2.0 * np.asarray(temperature_j) / self.mass_j
        U2 = s_i + s_j
        x = 2.0 * s_i / U2 - 1.0
        lam = 1.0 + np.asarray(alpha)
        total = 0.0
        for row in c[::-1]:  # Horner in lambda
            total = total * lam + _clenshaw(row, x)
        k = template.velocity_degree
        return U2 ** ((k + 1) / 2.0) * total


@lru_cache(maxsize=32)
def pair_table(dimension: int, mass_i: float, mass_j: float,
               templates: tuple = TEMPLATES) -> PairTable:
    """Tabulate every template for one (dimension, mass_i, mass_j) from exact engine calls.

    For each template: (L+1) values of lambda in [0, 2] times (k+1) Chebyshev points in w;
    interpolation there is exact because K is a polynomial of those degrees (module docstring).
    """
    d = int(dimension)
    coefficients = {}
    for tpl in templates:
        k, L = tpl.velocity_degree, tpl.lambda_degree
        w = _chebyshev_nodes(k + 1)
        lam = 2.0 * _chebyshev_nodes(L + 1)
        psi = tpl.integrand()
        values = np.empty((L + 1, k + 1))
        for a, lv in enumerate(lam):
            for b, wv in enumerate(w):
                # U = 1: u_i^2 = w, u_j^2 = 1 - w  ->  T = m u^2 / 2
                values[a, b] = collision_integral(
                    psi, dimension=d, mass_i=mass_i, mass_j=mass_j,
                    temperature_i=mass_i * wv / 2.0, temperature_j=mass_j * (1.0 - wv) / 2.0,
                    alpha=lv - 1.0, sigma=1.0, degree=k)
        # Chebyshev interpolation in x = 2w - 1 (exact for degree k), then lambda Vandermonde
        cheb = np.polynomial.chebyshev.chebvander(2.0 * w - 1.0, k)  # (k+1, k+1)
        in_w = np.linalg.solve(cheb, values.T).T  # (L+1, k+1): Chebyshev coefficients per lambda
        vander = np.vander(lam, L + 1, increasing=True)
        coefficients[tpl] = np.linalg.solve(vander, in_w)  # (L+1 powers of lambda, k+1)
    return PairTable(d, float(mass_i), float(mass_j), coefficients)


def linearized_pair_moment(tab, test, T_i, T_j, m_i, m_j, alpha, d, *, like=False):
    """Coefficients (of 1, a_{2,i}, a_{2,j}) of K_ij[phi_i phi_j Psi_test], linearized.

    phi = 1 + a_2 S2(m v^2/2T), S2 the second Sonine polynomial: the pair integral of the
    test-function change ``test`` (a :data:`TEMPLATES` name) between two distributions with
    fourth cumulants, to first order in the cumulants, from the exact table ``tab``. For a
    like pair (``like``: one table for unit masses, evaluated at T/m) both particles belong
    to species i, and the caller adds the last two.
    """
    if like:
        Ti_eval, Tj_eval = T_i / m_i, T_j / m_j
    else:
        Ti_eval, Tj_eval = T_i, T_j

    def E(p, q):
        return tab.evaluate(Template(test, p, q), Ti_eval, Tj_eval, alpha)

    base = E(0, 0)
    b_i = m_i / (2.0 * T_i)
    b_j = m_j / (2.0 * T_j)
    c0 = d * (d + 2) / 8.0
    corr_i = 0.5 * b_i**2 * E(2, 0) - 0.5 * (d + 2) * b_i * E(1, 0) + c0 * base
    corr_j = 0.5 * b_j**2 * E(0, 2) - 0.5 * (d + 2) * b_j * E(0, 1) + c0 * base
    return base, corr_i, corr_j
