r"""Exact quadrature of collision integrals of the inelastic Boltzmann operator.

Every collision integral of the theory (Appendices A and B of the paper) is a weak-form
moment of the Boltzmann collision operator (2.2) between two Maxwellians at different
temperatures,

.. math::

    K_{ij}[\Psi] = \sigma_{ij}^{d-1}\int d\mathbf v_1\,d\mathbf v_2\,
        F_i(\mathbf v_1) F_j(\mathbf v_2)\int d\hat{\boldsymbol\sigma}\,
        \Theta(\hat{\boldsymbol\sigma}\cdot\mathbf g)(\hat{\boldsymbol\sigma}\cdot\mathbf g)\,
        \Psi(\mathbf v_1, \mathbf v_2, \mathbf v_1'', \mathbf v_2''),

with :math:`F_i(\mathbf v) = (m_i/2\pi T_i)^{d/2} e^{-m_i v^2/2T_i}` (unit density),
:math:`\mathbf g = \mathbf v_1-\mathbf v_2` and the post-collisional velocities of the direct
collision (inverse of eq. 2.3)

.. math::

    \mathbf v_1'' = \mathbf v_1 - \mu_{ji}(1+\alpha_{ij})(\hat{\boldsymbol\sigma}\cdot\mathbf g)
    \hat{\boldsymbol\sigma},\qquad
    \mathbf v_2'' = \mathbf v_2 + \mu_{ij}(1+\alpha_{ij})(\hat{\boldsymbol\sigma}\cdot\mathbf g)
    \hat{\boldsymbol\sigma}.

The weak form :math:`\int d\mathbf v_1\,\psi(\mathbf v_1) J_{ij}[\mathbf v_1|F\phi, G\chi] =
K_{ij}[\phi(\mathbf v_1)\chi(\mathbf v_2)(\psi(\mathbf v_1'')-\psi(\mathbf v_1))]`
turns each bracket into such an integral with a *polynomial* integrand :math:`\Psi`.

How the integral is done exactly
--------------------------------
* The variables :math:`\mathbf G = (a_i\mathbf v_1 + a_j\mathbf v_2)/(a_i+a_j)` and
  :math:`\mathbf g` (with :math:`a_i = m_i/2T_i`) separate the two Gaussians (unit Jacobian).
* The integrand is a rotation-invariant polynomial of :math:`\mathbf G, \mathbf g,
  \hat{\boldsymbol\sigma}`. A joint rotation puts :math:`\mathbf g = g\,\mathbf e_1` and
  :math:`\hat{\boldsymbol\sigma} = u\,\mathbf e_1 + s\,\mathbf e_2` (:math:`s=\sqrt{1-u^2}`);
  the rest of :math:`\mathbf G` perpendicular to that plane enters only through its length
  :math:`r`, carried as a third component. So **any dimension d >= 2** reduces to vectors of
  three components (the third is zero for d = 2).
* :math:`G_1, G_2`: Gauss-Hermite; :math:`r^2`: generalized Gauss-Laguerre with weight
  :math:`t^{(d-4)/2}e^{-t}`; all exact for polynomials.
* :math:`g` and :math:`u` carry the weights :math:`g^{d}e^{-g^2}` and
  :math:`u(1-u^2)^{(d-3)/2}` on half-lines. The integrand is split into its even and odd
  parts by evaluating the polynomial at :math:`\pm g` and :math:`\pm u`; each part is a
  polynomial in :math:`g^2` (:math:`u^2`) against a Laguerre (Jacobi) weight, and is integrated
  exactly by the matching Gauss rule.

So the result is exact (to round-off) whenever the rule sizes cover the polynomial degree of
the integrand, which :func:`collision_integral` chooses from the ``degree`` argument.

All vectors handed to the integrand are arrays of shape ``(n_nodes, 3)``; the integrand must
be built from dot products (it must be rotation invariant), which is the case for every
moment of the theory.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from math import gamma, pi, sqrt

import numpy as np
from scipy.special import roots_genlaguerre, roots_hermite, roots_sh_jacobi

__all__ = ["CollisionNodes", "collision_nodes", "paired_collision_nodes", "collision_integral",
           "sphere_area"]


def sphere_area(dimension: int) -> float:
    """Area of the unit sphere S^{d-1} in R^d, 2 pi^{d/2}/Gamma(d/2) (2 for d = 1)."""
    return 2.0 * pi ** (dimension / 2) / gamma(dimension / 2)


@dataclass(frozen=True)
class CollisionNodes:
    """Quadrature nodes of the reduced collision integral (independent of masses, T, alpha).

    ``G``: (n, 3) scaled centre-of-mass velocity; ``g``: (n,) scaled relative speed (signed,
    the even/odd trick); ``u``: (n,) cosine between sigma-hat and g (signed); ``s``: (n,)
    the sine; ``weight``: (n,) weights including every normalization except the physical
    scales, which :func:`collision_integral` applies.
    """

    dimension: int
    G: np.ndarray
    g: np.ndarray
    u: np.ndarray
    s: np.ndarray
    weight: np.ndarray

    @property
    def size(self) -> int:
        return int(self.weight.size)


def _half_line_rules(alpha_even: float, alpha_odd: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    r"""Signed nodes/weights for :math:`\int_0^\infty x^{2\alpha_e+1} e^{-x^2} P(x)\,dx`.

    Written for x = g with weight g^d e^{-g^2}: even part in t=x^2 has weight t^{(d-1)/2}e^{-t}/2,
    odd part P = x Q(x^2) has weight t^{d/2} e^{-t}/2.
    """
    te, we = roots_genlaguerre(n, alpha_even)
    to, wo = roots_genlaguerre(n, alpha_odd)
    xe, xo = np.sqrt(te), np.sqrt(to)
    nodes = np.concatenate([xe, -xe, xo, -xo])
    weights = np.concatenate([we / 4, we / 4, wo / (4 * xo), -wo / (4 * xo)])
    return nodes, weights


def _cosine_rules(beta: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    r"""Signed nodes/weights for :math:`\int_0^1 u (1-u^2)^\beta P(u)\,du` (exact for
    polynomials)."""
    # even part: (1/2) int_0^1 (1-t)^beta E(t) dt ; weight (1-x)^{p-q} x^{q-1}: q=1, p=beta+1
    te, we = roots_sh_jacobi(n, beta + 1.0, 1.0)
    # odd part P = u O(u^2): (1/2) int_0^1 t^{1/2} (1-t)^beta O(t) dt: q = 3/2, p = beta + 3/2
    to, wo = roots_sh_jacobi(n, beta + 1.5, 1.5)
    ue, uo = np.sqrt(te), np.sqrt(to)
    nodes = np.concatenate([ue, -ue, uo, -uo])
    weights = np.concatenate([we / 4, we / 4, wo / (4 * uo), -wo / (4 * uo)])
    return nodes, weights


@lru_cache(maxsize=64)
def collision_nodes(dimension: int, degree: int = 8) -> CollisionNodes:
    """Nodes and weights exact for integrands of polynomial degree <= ``degree`` in velocity.

    ``degree`` counts the total degree of the integrand in the velocities (G, g), excluding the
    factor sigma-hat . g of the collision rate, which is part of the weight.
    """
    d = int(dimension)
    if d < 2:
        raise ValueError(f"dimension must be an integer >= 2, got {dimension!r}")
    if degree < 0:
        raise ValueError(f"degree must be >= 0, got {degree!r}")
    n_h = degree // 2 + 1  # Gauss-Hermite: exact to degree 2 n - 1
    n_t = degree // 4 + 1  # Laguerre in t = x^2: exact to degree 2 n - 1 in t
    n_u = degree // 4 + 2  # the angle polynomial also carries powers of (sigma.g)

    xh, wh = roots_hermite(n_h)
    wh = wh / sqrt(pi)  # normalized: sum = 1
    g_nodes, g_w = _half_line_rules((d - 1) / 2, d / 2, n_t + 1)
    u_nodes, u_w = _cosine_rules((d - 3) / 2, n_u)

    # perpendicular part of G (d - 2 components), radial in t = r^2 with weight t^{(d-4)/2} e^{-t}
    if d == 2:
        r_nodes, r_w = np.zeros(1), np.ones(1)
    else:
        tr, wr = roots_genlaguerre(n_t + 1, (d - 4) / 2)
        # normalization of the (d-2)-dim Gaussian pi^{-(d-2)/2} e^{-r^2} d^{d-2}G:
        r_nodes, r_w = np.sqrt(tr), wr * sphere_area(d - 2) / 2 / pi ** ((d - 2) / 2)

    # constant factors: normalized d-dim Gaussian in g (pi^{-d/2} |S^{d-1}|),
    # the sigma-hat measure over the sphere orthogonal to g (|S^{d-2}|).
    const = sphere_area(d) / pi ** (d / 2) * sphere_area(d - 1)

    G1, G2, R, gg, uu = np.meshgrid(xh, xh, r_nodes, g_nodes, u_nodes, indexing="ij")
    W = (
        wh[:, None, None, None, None]
        * wh[None, :, None, None, None]
        * r_w[None, None, :, None, None]
        * g_w[None, None, None, :, None]
        * u_w[None, None, None, None, :]
        * const
    )
    return _frozen_nodes(d, np.stack([G1.ravel(), G2.ravel(), R.ravel()], axis=-1),
                         gg.ravel(), uu.ravel(), W.ravel())


def _frozen_nodes(d: int, G: np.ndarray, g: np.ndarray, u: np.ndarray,
                  weight: np.ndarray) -> CollisionNodes:
    """CollisionNodes with s = sqrt(1 - u^2) and read-only arrays (they are cached)."""
    nodes = CollisionNodes(dimension=d, G=G, g=g, u=u,
                           s=np.sqrt(np.clip(1.0 - u * u, 0.0, None)), weight=weight)
    for arr in (nodes.G, nodes.g, nodes.u, nodes.s, nodes.weight):
        arr.setflags(write=False)
    return nodes


@lru_cache(maxsize=64)
def paired_collision_nodes(dimension: int, degree: int) -> CollisionNodes:
    r"""A smaller node set, exact for the same integrands as :func:`collision_nodes`.

    Two reductions, both exact for polynomial integrands of degree <= ``degree`` built from
    dot products of the velocities (every integrand of the theory):

    * *Joint parity.* Every vector of the integral is a combination of **G**, g e_1 and
      (sigma-hat . g) sigma-hat = g u (u e_1 + s e_2), so the reflection
      (G_1, g, u) -> (-G_1, -g, -u) (G_2, r, s fixed) reflects all of them along e_1
      and leaves every dot product unchanged. The signed even/odd rules give the node -x the
      weight +w(x) (even rule) or -w(x) (odd rule), and the Hermite rule in G_1 is symmetric,
      so the pair {(G_1, g, u), (-G_1, -g, -u)} contributes w_g w_u (1 + s_g s_u) P: nodes
      pairing an even g-rule with an odd u-rule (or vice versa) cancel, the others count twice.
      Only g > 0 and those (g, u) combinations are kept: 4x fewer nodes.
    * *Tight rule sizes.* In t = g^2, t = ``|G_perp|^2`` and t = u^2 the integrand has degree
      <= degree/2 (each dot product carries at most two powers of u; s enters as s^2 = 1 - u^2),
      so (degree//4 + 1)-point Gauss rules are exact there (:func:`collision_nodes` keeps one or
      two spare points).

    Exactness against the richer rules of :func:`collision_nodes` is tested
    (tests/quadrature/test_engine.py).
    """
    d = int(dimension)
    if d < 2:
        raise ValueError(f"dimension must be an integer >= 2, got {dimension!r}")
    if degree < 0:
        raise ValueError(f"degree must be >= 0, got {degree!r}")
    n_h = degree // 2 + 1
    n = degree // 4 + 1
    xh, wh = roots_hermite(n_h)
    wh = wh / sqrt(pi)
    # positive g nodes of the even (t^{(d-1)/2} e^{-t}) and odd (t^{d/2} e^{-t}) parts
    te, we = roots_genlaguerre(n, (d - 1) / 2)
    to, wo = roots_genlaguerre(n, d / 2)
    g_even, wg_even = np.sqrt(te), we / 4
    g_odd, wg_odd = np.sqrt(to), wo / (4 * np.sqrt(to))
    # signed u nodes of the even and odd parts (weights of -u: +w even, -w odd)
    beta = (d - 3) / 2
    ue_t, wue = roots_sh_jacobi(n, beta + 1.0, 1.0)
    uo_t, wuo = roots_sh_jacobi(n, beta + 1.5, 1.5)
    ue, uo = np.sqrt(ue_t), np.sqrt(uo_t)
    u_even = np.concatenate([ue, -ue])
    wu_even = np.concatenate([wue / 4, wue / 4])
    u_odd = np.concatenate([uo, -uo])
    wu_odd = np.concatenate([wuo / (4 * uo), -wuo / (4 * uo)])
    # (g, u) pairs of equal parity, weight doubled for the reflected partner
    gu_g = np.concatenate([np.repeat(g_even, u_even.size), np.repeat(g_odd, u_odd.size)])
    gu_u = np.concatenate([np.tile(u_even, g_even.size), np.tile(u_odd, g_odd.size)])
    gu_w = 2.0 * np.concatenate([np.outer(wg_even, wu_even).ravel(),
                                 np.outer(wg_odd, wu_odd).ravel()])
    if d == 2:
        r_nodes, r_w = np.zeros(1), np.ones(1)
    else:
        tr, wr = roots_genlaguerre(n, (d - 4) / 2)
        r_nodes, r_w = np.sqrt(tr), wr * sphere_area(d - 2) / 2 / pi ** ((d - 2) / 2)
    const = sphere_area(d) / pi ** (d / 2) * sphere_area(d - 1)
    G1, G2, R, K = np.meshgrid(xh, xh, r_nodes, np.arange(gu_w.size), indexing="ij")
    W = (wh[:, None, None, None] * wh[None, :, None, None] * r_w[None, None, :, None]
         * gu_w[None, None, None, :] * const)
    return _frozen_nodes(d, np.stack([G1.ravel(), G2.ravel(), R.ravel()], axis=-1),
                         gu_g[K.ravel()], gu_u[K.ravel()], W.ravel())


Integrand = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def collision_integral(
    integrand: Integrand,
    *,
    dimension: int,
    mass_i: float,
    mass_j: float,
    temperature_i: float,
    temperature_j: float,
    alpha: float,
    sigma: float = 1.0,
    degree: int = 8,
) -> float:
    r"""Evaluate :math:`K_{ij}[\Psi]` (module docstring) exactly for a polynomial :math:`\Psi`.

    Parameters
    ----------
    integrand
        ``integrand(v1, v2, v1pp, v2pp) -> array(n)``: the polynomial :math:`\Psi` evaluated
        at pre-collisional (``v1``, ``v2``) and post-collisional (``v1pp``, ``v2pp``)
        velocities, each of shape ``(n, 3)``. The collision-rate factor
        :math:`\hat\sigma\cdot\mathbf g` is *not* part of it.
    dimension
        d >= 2.
    mass_i, mass_j, temperature_i, temperature_j
        Masses and temperatures of the two Maxwellians (unit densities).
    alpha
        Coefficient of restitution of the pair.
    sigma
        Collision diameter sigma_ij (the result scales as sigma^{d-1}).
    degree
        Upper bound of the polynomial degree of ``integrand`` in the velocities.
    """
    nodes = collision_nodes(int(dimension), int(degree))
    a_i = mass_i / (2.0 * temperature_i)
    a_j = mass_j / (2.0 * temperature_j)
    A = a_i + a_j
    B = a_i * a_j / A
    G = nodes.G / sqrt(A)
    g_len = nodes.g / sqrt(B)
    gvec = np.zeros_like(G)
    gvec[:, 0] = g_len
    sig = np.stack([nodes.u, nodes.s, np.zeros_like(nodes.u)], axis=-1)
    v1 = G + (a_j / A) * gvec
    v2 = G - (a_i / A) * gvec
    sg = g_len * nodes.u  # sigma-hat . g (signed polynomial)
    mu_ji = mass_j / (mass_i + mass_j)
    mu_ij = mass_i / (mass_i + mass_j)
    impulse = ((1.0 + alpha) * sg)[:, None] * sig
    v1pp = v1 - mu_ji * impulse
    v2pp = v2 + mu_ij * impulse
    values = np.asarray(integrand(v1, v2, v1pp, v2pp), dtype=float)
    # the weight carries g^d (one power from sigma.g) in scaled units: sigma.g = g_scaled u/sqrt(B)
    return float(sigma ** (dimension - 1) * np.dot(nodes.weight, values) / sqrt(B))
