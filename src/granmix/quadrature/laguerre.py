r"""Collision-bracket matrices in the Sonine (generalized Laguerre) basis, by exact quadrature.

The basis of vector trial/test functions of species i is

.. math:: \boldsymbol\xi_{i,k}(\mathbf V) = L_k^{(d/2)}\!\Big(\frac{m_i V^2}{2T_i}\Big)\,\mathbf V,
          \qquad k = 0, 1, \dots, N-1,

orthogonal with respect to the Maxwellian F_i: :math:`\int F_i\,\xi_{i,k}\cdot\xi_{i,l} =
\delta_{kl} N_k^{(i)}` with
:math:`N_k^{(i)} = \frac{2T_i}{m_i}\frac{\Gamma(k+d/2+1)}{k!\,\Gamma(d/2)}`
(:func:`basis_norms`). For a pair (i, j) the two bracket matrices

.. math::
    K^{\rm self}_{lk} = K_{ij}\big[\xi_{i,k}(\mathbf v_1)\cdot(\xi_{i,l}(\mathbf v_1'')
                        - \xi_{i,l}(\mathbf v_1))\big],\qquad
    K^{\rm partner}_{lk} = K_{ij}\big[\xi_{j,k}(\mathbf v_2)\cdot(\xi_{i,l}(\mathbf v_1'')
                        - \xi_{i,l}(\mathbf v_1))\big]

(:mod:`granmix.quadrature.engine` notation: unit densities) are all one needs for the linearized
operators (3.9)-(3.10) at any Sonine order. All N x N entries come from one pass over the nodes
(a matrix product of the basis values), exact for the polynomial integrands.

With ``cumulant_weights=True`` the same pass also gives the brackets with the extra factor
S2(c_1^2) or S2(c_2^2) (S2(x) = x^2/2 - (d+2)x/2 + d(d+2)/8, c_1^2 = m_i v_1^2/2T_i,
c_2^2 = m_j v_2^2/2T_j) that reference distributions with fourth cumulants,
f^(0) = f_M [1 + a_2 S2(c^2)], bring into the linearized operators (3.9)-(3.10)
(:mod:`granmix.theory.sonine_n`, ``reference="hcs_cumulants"``).

How one pass is made cheap (the bracket matrices of one parameter point at N = 4 take about
1 ms per pair): every dot product of the integrand is a fixed linear combination of five
parameter-free node arrays,

.. math:: |\mathbf G|^2,\ G_1 g,\ g^2,\ \mathbf G\cdot\hat\sigma,\ g u,

because in the engine's scaled variables sqrt(a_i) v_1 = sqrt(w) G + sqrt(1-w) g e_1,
sqrt(a_j) v_2 = sqrt(1-w) G - sqrt(w) g e_1 (w = a_i/(a_i + a_j), a = m/2T) and
sqrt(a_i)(v_1'' - v_1) = -beta g u sigma-hat with beta = mu_ji (1+alpha_ij)/sqrt(1-w). Those
arrays are cached per (d, degree) on the reduced node set
:func:`granmix.quadrature.engine.paired_collision_nodes`; per point only scalar arrays
(c_1^2, c_1''^2, c_2^2 and three dot products) and their Laguerre values are formed, and
``self_`` and ``partner`` are two matrix products. :func:`pair_brackets_reference` is the
original vector-valued evaluation on the full node set, kept as the independent check (tests)
and as the "before" of ``benchmarks/orders.py``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from math import exp, lgamma

import numpy as np

from .engine import collision_nodes, paired_collision_nodes

__all__ = ["laguerre_values", "basis_norms", "sonine_s2", "RadialRule", "radial_rule",
           "PairBrackets", "pair_brackets", "pair_brackets_reference", "pair_bracket_cost"]


def laguerre_values(x: np.ndarray, order: int, alpha: float) -> np.ndarray:
    """L_k^{(alpha)}(x) for k < order, shape ``(order, *x.shape)``, by the three-term recurrence."""
    x = np.asarray(x)
    out = np.empty((order,) + x.shape, dtype=np.result_type(x, float))
    out[0] = 1.0
    if order > 1:
        out[1] = 1.0 + alpha - x
    for k in range(1, order - 1):
        out[k + 1] = ((2 * k + 1 + alpha - x) * out[k] - (k + alpha) * out[k - 1]) / (k + 1)
    return out


def sonine_s2(x, dimension: int):
    """S2(x) = x^2/2 - (d+2) x/2 + d(d+2)/8, the Sonine polynomial of the fourth cumulant."""
    d = dimension
    return (0.5 * x - 0.5 * (d + 2)) * x + d * (d + 2) / 8.0


def basis_norms(order: int, dimension: int, mass: float, temperature: float) -> np.ndarray:
    r"""N_k = \int F \xi_k\cdot\xi_k = (2T/m) Gamma(k + d/2 + 1)/(k! Gamma(d/2))."""
    a = dimension / 2
    return np.array([2 * temperature / mass * exp(lgamma(k + a + 1) - lgamma(k + 1) - lgamma(a))
                     for k in range(order)])


@dataclass(frozen=True)
class RadialRule:
    r"""Exact single-particle moments of the Sonine basis: Gauss-Laguerre in x = c^2 = mV^2/2T.

    For an isotropic polynomial factor q(x),

    .. math:: \int d\mathbf V\,F(\mathbf V)\,V^2 L_l^{(d/2)}(x)\,q(x)
              = \frac{2T}{m}\,\frac{1}{\Gamma(d/2)}\int_0^\infty x^{d/2}e^{-x}L_l(x)q(x)\,dx

    (F the unit-density Maxwellian at T). ``x``, ``weight`` (including 1/Gamma(d/2)) and the
    basis values ``L`` (order x n) are exact for ``deg(L_l L_k q) <= 2n - 1``;
    :meth:`project` gives the vector over l of the integral without the factor 2T/m, and
    :meth:`gram` the matrix with L_l L_k q.
    """

    order: int
    dimension: int
    x: np.ndarray
    weight: np.ndarray
    L: np.ndarray

    def project(self, q) -> np.ndarray:
        return (self.L * self.weight) @ np.broadcast_to(q, self.x.shape)

    def gram(self, q=1.0) -> np.ndarray:
        return (self.L * (self.weight * np.broadcast_to(q, self.x.shape))) @ self.L.T


@lru_cache(maxsize=64)
def radial_rule(order: int, dimension: int, extra_degree: int = 4) -> RadialRule:
    """:class:`RadialRule` exact for factors q of degree <= ``extra_degree`` in x."""
    from scipy.special import roots_genlaguerre

    a = dimension / 2
    n = order + (extra_degree + 1) // 2 + 1
    x, w = roots_genlaguerre(n, a)
    with np.errstate(over="ignore", invalid="ignore"):
        w = w / np.exp(lgamma(a))  # inf beyond d ~ 290: the system is then flagged singular
    L = laguerre_values(x, order, a)
    for arr in (x, w, L):
        arr.setflags(write=False)
    return RadialRule(order, dimension, x, w, L)


@dataclass(frozen=True)
class PairBrackets:
    """The (order x order) matrices ``self_`` (trial on the test particle) and ``partner``.

    With cumulant weights: ``self_w[0]``, ``self_w[1]`` are ``self_`` with the extra factor
    S2(c_1^2) (particle 1, species i), S2(c_2^2) (particle 2, species j) in the integrand,
    ``partner_w`` likewise; otherwise None.
    """

    self_: np.ndarray
    partner: np.ndarray
    self_w: np.ndarray | None = None
    partner_w: np.ndarray | None = None


#: node rule of :func:`pair_brackets` (a function (dimension, degree) -> CollisionNodes)
_NODE_RULE = paired_collision_nodes


@lru_cache(maxsize=64)
def _scalar_nodes(dimension: int, degree: int, rule=paired_collision_nodes):
    """Parameter-free node arrays (|G|^2, G_1 g, g^2, G.sigma, g u, weight) of one rule."""
    nodes = rule(dimension, degree)
    G, g, u, s = nodes.G, nodes.g, nodes.u, nodes.s
    arrays = (np.einsum("ij,ij->i", G, G), G[:, 0] * g, g * g, G[:, 0] * u + G[:, 1] * s,
              g * u, np.asarray(nodes.weight, dtype=float))
    for a in arrays:
        a.setflags(write=False)
    return arrays


def pair_bracket_cost(dimension: int, order: int, cumulant_weights: bool = False
                      ) -> tuple[int, float, float]:
    """(nodes, peak bytes, seconds): the cost of the order-N brackets of one parameter
    point, without building them (the nodes and the peak of one :func:`pair_brackets` call,
    the time of all the calls of one point).

    The node count is that of :func:`granmix.quadrature.engine.paired_collision_nodes` at the
    degree :func:`pair_brackets` asks for, (2N)^2 N 4N^2 = 16 N^5 in d = 3 (the r-rule drops
    out in d = 2). The peak holds about 6N + 30 (10N + 35 with the cumulant weights) float
    arrays of that length: Laguerre values at three velocities, the weighted changes, the node
    arrays. Measured peaks (2 cores, d = 3): 0.55 GB at N = 9, 1.7 GB at N = 11, 4.5 GB at
    N = 13 (this estimate: 0.59, 1.8, 4.8 GB); the time, about 2e-8 s per node and N^2, was
    1.6 s, 5.6 s and 15 s per point (estimate 1.5, 6.2, 20 s).
    """
    d = int(dimension)
    degree = 4 * int(order) - 2 + (4 if cumulant_weights else 0)
    n_h, n = degree // 2 + 1, degree // 4 + 1
    nodes = n_h * n_h * (1 if d == 2 else n) * 4 * n * n
    arrays = (10 * order + 35) if cumulant_weights else (6 * order + 30)
    return nodes, 8.0 * nodes * arrays, 2e-8 * nodes * order * order


def pair_brackets(*, dimension: int, mass_i: float, mass_j: float, temperature_i: float,
                  temperature_j: float, alpha: float, sigma: float, order: int,
                  cumulant_weights: bool = False) -> PairBrackets:
    """Bracket matrices of the pair (i, j) in the Sonine basis (module docstring).

    Exact for the polynomial integrands (degree 4N - 2 in the velocities, 4N + 2 with the
    cumulant weights). The operators they build are eqs. (3.9)-(3.10) of the paper.
    """
    d = int(dimension)
    degree = 4 * order - 2 + (4 if cumulant_weights else 0)
    GG, G1g, gg, Gs, gu, W = _scalar_nodes(d, degree, _NODE_RULE)
    a_i = mass_i / (2.0 * temperature_i)
    a_j = mass_j / (2.0 * temperature_j)
    A = a_i + a_j
    B = a_i * a_j / A
    w = a_i / A
    cw, sw, s1w = np.sqrt(w * (1.0 - w)), np.sqrt(w), np.sqrt(1.0 - w)
    beta = mass_j / (mass_i + mass_j) * (1.0 + alpha) / s1w
    # scaled velocities X1 = sqrt(a_i) v1, X2 = sqrt(a_j) v2, X1'' = X1 - t sigma-hat
    t = beta * gu
    x1 = w * GG + 2.0 * cw * G1g + (1.0 - w) * gg                      # X1^2 = c_1^2
    X1X1pp = x1 - t * (sw * Gs + s1w * gu)                             # X1 . X1''
    x1pp = 2.0 * X1X1pp - x1 + t * t                                   # X1''^2 = c_1''^2
    x2 = (1.0 - w) * GG - 2.0 * cw * G1g + w * gg                      # X2^2 = c_2^2
    X2X1 = cw * (GG - gg) + (1.0 - 2.0 * w) * G1g                      # X2 . X1
    X2X1pp = X2X1 - t * (s1w * Gs - sw * gu)                           # X2 . X1''
    a = d / 2
    L1, Lpp, L2 = (laguerre_values(x, order, a) for x in (x1, x1pp, x2))
    pre = sigma ** (d - 1) / np.sqrt(B)
    # weighted changes of the test function xi_{i,l} (rows l), as dot products with
    # xi_{i,k}(v1) = L_k(c_1^2) X1/sqrt(a_i) and xi_{j,k}(v2) = L_k(c_2^2) X2/sqrt(a_j)
    d_self = Lpp * (W * X1X1pp) - L1 * (W * x1)
    d_partner = Lpp * (W * X2X1pp) - L1 * (W * X2X1)
    if not cumulant_weights:
        self_ = (d_self @ L1.T) * (pre / a_i)
        partner = (d_partner @ L2.T) * (pre / np.sqrt(a_i * a_j))
        return PairBrackets(self_=self_, partner=partner)
    s1, s2 = sonine_s2(x1, d), sonine_s2(x2, d)
    n = order
    self_all = (d_self @ np.concatenate([L1, L1 * s1, L1 * s2]).T) * (pre / a_i)
    partner_all = ((d_partner @ np.concatenate([L2, L2 * s1, L2 * s2]).T)
                   * (pre / np.sqrt(a_i * a_j)))
    return PairBrackets(self_=self_all[:, :n], partner=partner_all[:, :n],
                        self_w=np.stack([self_all[:, n:2 * n], self_all[:, 2 * n:]]),
                        partner_w=np.stack([partner_all[:, n:2 * n], partner_all[:, 2 * n:]]))


def pair_brackets_reference(*, dimension: int, mass_i: float, mass_j: float,
                            temperature_i: float, temperature_j: float, alpha: float,
                            sigma: float, order: int) -> PairBrackets:
    """:func:`pair_brackets` evaluated the original way: velocity vectors on the full node set
    of :func:`granmix.quadrature.engine.collision_nodes` (independent check, and the "before"
    timing of ``benchmarks/orders.py``)."""
    d = int(dimension)
    degree = 4 * order - 2  # test (2l+1) and trial (2k+1) polynomials, l, k < order (tested)
    nodes = collision_nodes(d, degree)
    a_i = mass_i / (2.0 * temperature_i)
    a_j = mass_j / (2.0 * temperature_j)
    A = a_i + a_j
    B = a_i * a_j / A
    G = nodes.G / np.sqrt(A)
    g_len = nodes.g / np.sqrt(B)
    v1 = G.copy()
    v1[:, 0] += (a_j / A) * g_len
    v2 = G.copy()
    v2[:, 0] -= (a_i / A) * g_len
    sig = np.stack([nodes.u, nodes.s, np.zeros_like(nodes.u)], axis=-1)
    impulse = (mass_j / (mass_i + mass_j)) * ((1.0 + alpha) * g_len * nodes.u)[:, None] * sig
    v1pp = v1 - impulse

    def xi(v, a):  # (order, n, 3)
        c2 = a * np.einsum("ij,ij->i", v, v)
        return laguerre_values(c2, order, d / 2)[:, :, None] * v[None, :, :]

    w = nodes.weight * sigma ** (d - 1) / np.sqrt(B)
    delta = (xi(v1pp, a_i) - xi(v1, a_i)) * w[None, :, None]  # test functions, weighted
    flat = delta.reshape(order, -1)
    self_ = flat @ xi(v1, a_i).reshape(order, -1).T
    partner = flat @ xi(v2, a_j).reshape(order, -1).T
    return PairBrackets(self_=self_, partner=partner)
