r"""Sonine solutions of the mass-flux integral equations (3.5)-(3.7) to any order N.

Each unknown is expanded in N Sonine (generalized Laguerre) polynomials of its own species,

.. math:: \boldsymbol{\mathcal A}_i = f_{i,M}\,\mathbf V\sum_{k<N} a_{i,k}
          L_k^{(d/2)}\!\Big(\frac{m_iV^2}{2T_i}\Big)

(and likewise :math:`\mathbf B_i`, :math:`\mathbf C_i`), and the equations are projected on the
same functions :math:`\boldsymbol\xi_{i,l}` (Galerkin). N = 1 and N = 2 are the paper's first and
second Sonine approximations (the Laguerre coefficient a_{i,1} is -T a_{i,2} of eq. 3.15). The
projection, derived in docs/theory.md (Sec. "Any order"), gives for family F in {A, B, C},
species i, test l:

.. math::
    \sum_k \big[\mathsf L_i\big]_{lk} u^F_{i,k} + \big[\mathsf M_i\big]_{lk} u^F_{j,k}
    - \zeta^*\big[(s_F + l) N_l u^F_{i,l} - (l + d/2) N_{l-1} u^F_{i,l-1}\big]
    + e_F N_l u^F_{i,l} + (\text{couplings}) = (\text{sources}),

with u_{i,k} = x_i a_{i,k}^* (finite in the tracer limits), s_A = 1/2, s_B = s_C = -1/2 (the
T- and p-scaling of each family), e_A = 0, e_B = -2 zeta*, e_C = -zeta*/2, the couplings
-zeta*'(u^B + u^C) N_l (A rows), -zeta* u^C N_l (B rows), +zeta*/2 u^B N_l (C rows), and the
sources -(d/m_1) d(x_1 gamma_1)/dx_1 (A, l = 0), (d ln gamma_i/dx_1) x_i (1 + d/2) N_0
(A, l = 1), -x_1 (1 - mu/(gamma_1 (x_2 + mu x_1))) N_0 (B, l = 0), x_i N_1 (C, l = 1). The
collision matrices L_i, M_i come from exact quadrature (:mod:`granmix.quadrature.laguerre`).
The constraint j_1 = -j_2 ties u_{1,0} = w/gamma_1 and u_{2,0} = -w/gamma_2 with
w = x_1 gamma_1 a_{1,0}^* = -D* (-D_p*, -D'* for B, C); the species-2 l = 0 row is redundant.

Non-Gaussian reference (``reference="hcs_cumulants"``, docs/theory.md, "Non-Gaussian reference
state"): f_{i,M} is replaced by f_i^(0) = f_{i,M}[1 + a_{2,i} S2(c_i^2)] in the trial functions
(as in the modified first Sonine approximation), in the operators (3.9)-(3.10) and in the
sources (3.11)-(3.13), everything linearized in a_{2,1}, a_{2,2}. The norms N_l become the Gram
matrix G_lk = int xi_l . f^(0) xi_k / n_i (N_l u_l -> sum_k G_lk u_k in the cooling terms and
couplings), the constraint reads (m_i/d) sum_k G^(i)_{0k} u_{i,k} = +-w, and the sources get
the a_2-terms of d f^(0)/dx_1, d f^(0)/dV (also through d a_{2,i}/dx_1); gamma, zeta* and the
cumulants come from :func:`granmix.theory.hcs_cumulants.hcs_with_cumulants`.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from ..mixture import Mixture
from ..quadrature.brackets import nu_0, pair_geometry
from ..quadrature.laguerre import pair_bracket_cost, pair_brackets, radial_rule, sonine_s2
from ..resources import check_memory
from .diffusion import DiffusionCoefficients
from .hcs import HomogeneousCoolingState, homogeneous_cooling_state
from .hcs_cumulants import check_quadrature_dimension, hcs_with_cumulants

__all__ = ["sonine_solution", "reference_hcs", "MAX_CONDITION", "REFERENCES"]

#: systems whose (symmetrically normalized) condition number exceeds this are refused
MAX_CONDITION = 1e10

_S = {"A": 0.5, "B": -0.5, "C": -0.5}

#: reference distributions f_i^(0) of the expansion (keyword ``reference`` of sonine_solution)
REFERENCES = ("maxwellian", "hcs_cumulants")


@dataclass(frozen=True)
class _State:
    """HCS data of one point (units n = T = 1): gamma = T_1/T_2, zeta*, d zeta*/dx_1, the
    x_1-derivatives of gamma_i, the fourth cumulants a_{2,i} and their x_1-derivatives."""

    temperature_ratio: float
    zeta: float
    d_zeta: float
    d_gamma: tuple[float, float]
    a2: tuple[float, float]
    d_a2: tuple[float, float]


def _states(h: HomogeneousCoolingState) -> list[_State]:
    """Per-point data of the HCS of the reference (any shape, flattened)."""
    cols = [np.reshape(np.asarray(v, dtype=float), -1) for v in
            (h.temperature_ratio, h.zeta_star, h.d_zeta_star, h.d_gamma_1, h.d_gamma_2,
             h.a2_1, h.a2_2, h.d_a2_1, h.d_a2_2)]
    return [_State(c[0], c[1], c[2], (c[3], c[4]), (c[5], c[6]), (c[7], c[8]))
            for c in zip(*(v.tolist() for v in cols))]


def reference_hcs(mixture: Mixture, reference: str = "maxwellian") -> HomogeneousCoolingState:
    """The HCS of a reference of the Sonine expansion (:data:`REFERENCES`)."""
    if reference == "maxwellian":
        return homogeneous_cooling_state(mixture)
    if reference == "hcs_cumulants":
        return hcs_with_cumulants(mixture)
    raise ValueError(f"reference must be one of {', '.join(map(repr, REFERENCES))}, "
                     f"got {reference!r}")


class _System(NamedTuple):
    """The reduced order-N system of one point and what it was made of.

    ``M`` X' = ``y`` with X = ``transform`` X' (per family) the unknowns
    [w, u_{1,k>=1}, u_{2,k>=1}] of each family; ``scale``: sqrt of the Maxwellian norms of the
    rows (symmetric normalization).
    ``full_M``, ``full_y``: all 2N Galerkin rows per family (species-2 l = 0 included) in the
    2N unknowns u_{i,k} per family, and ``P`` the map u = P X (the constraint j_1 = -j_2).
    """

    M: np.ndarray
    y: np.ndarray
    scale: np.ndarray
    transform: np.ndarray
    full_M: np.ndarray
    full_y: np.ndarray
    P: np.ndarray


def _block_diag3(b: np.ndarray) -> np.ndarray:
    r, c = b.shape
    out = np.zeros((3 * r, 3 * c))
    for f in range(3):
        out[f * r:(f + 1) * r, f * c:(f + 1) * c] = b
    return out


def _point_system(mix: Mixture, state: _State, order: int, reference: str, *,
                  trial_weight: bool = True) -> _System:
    r"""Assemble the order-N Galerkin system of one scalar point (module docstring).

    Every integral is exact quadrature: the collision brackets
    (:func:`granmix.quadrature.laguerre.pair_brackets`, eqs. 3.9-3.10) and the single-particle
    moments (:func:`granmix.quadrature.laguerre.radial_rule`) of the Gram matrices
    :math:`\mathsf G^{(i)}_{lk} = \int \xi_{i,l}\cdot f_i^{(0)}\xi_{i,k}/n_i` and of the
    sources (3.11)-(3.13). With ``reference="hcs_cumulants"`` every reference distribution is
    f_i^(0) = f_{i,M}[1 + a_{2,i} S2(c_i^2)] and every integral is linear in a_{2,1}, a_{2,2}
    (docs/theory.md, "Non-Gaussian reference state").

    ``trial_weight=False`` (cumulant reference only; a check, not a public option) keeps the
    Maxwellian weight of the trial functions, f_{i,M} V L_k, so that a_{2,i} enters only
    through the reference distributions and everything is exactly linear in the cumulants.
    """
    N = order
    cum = reference == "hcs_cumulants"
    geom = pair_geometry(mix, state.temperature_ratio)
    d = geom.dimension
    a = d / 2
    nu0 = nu_0(geom)
    x, g, m = geom.x, geom.temperature, geom.mass
    z, zp = state.zeta, state.d_zeta
    a2 = state.a2 if cum else (0.0, 0.0)
    rule = radial_rule(N, d)
    X = rule.x
    s2 = sonine_s2(X, d)
    s2_minus_slope = s2 - (X - (d + 2) / 2)  # S2 - S2'
    # Gram matrices (Maxwellian part and full) of each species, at T_i = gamma_i
    gram_m = [2 * g[i] / m[i] * rule.gram() for i in (0, 1)]
    gram_f0 = [gram_m[i] + (a2[i] * 2 * g[i] / m[i]) * rule.gram(s2) if cum else gram_m[i]
               for i in (0, 1)]  # int xi_l . f^(0) xi_k / n_i
    gram = gram_f0 if trial_weight else gram_m  # the same with the trial functions' weight
    # linearized collision operators (3.9)-(3.10) in the basis: rows l (test), columns k
    L, Mx = [], []
    for i in (0, 1):
        j = 1 - i
        kw: dict[str, Any] = dict(dimension=d, order=N, cumulant_weights=cum)
        same = pair_brackets(mass_i=m[i], mass_j=m[i], temperature_i=g[i], temperature_j=g[i],
                             alpha=geom.alpha[(i, i)], sigma=geom.sigma[(i, i)], **kw)
        cross = pair_brackets(mass_i=m[i], mass_j=m[j], temperature_i=g[i], temperature_j=g[j],
                              alpha=geom.alpha[(i, j)], sigma=geom.sigma[(i, j)], **kw)
        like = same.partner + same.self_
        c_self, c_partner = cross.self_, cross.partner
        if cum:  # cumulant_weights=True: the weighted brackets are there
            assert same.partner_w is not None and same.self_w is not None
            assert cross.partner_w is not None and cross.self_w is not None
            if trial_weight:
                # J_ii: both particles carry a_{2,i}; J_ij: particle 1 a_{2,i}, particle 2
                # a_{2,j}
                like = like + a2[i] * (same.partner_w.sum(axis=0) + same.self_w.sum(axis=0))
                c_self = c_self + a2[i] * cross.self_w[0] + a2[j] * cross.self_w[1]
                c_partner = c_partner + a2[i] * cross.partner_w[0] + a2[j] * cross.partner_w[1]
            else:  # only the reference distribution (the partner of the trial) carries a_2
                like = like + a2[i] * (same.partner_w[0] + same.self_w[1])
                c_self = c_self + a2[j] * cross.self_w[1]
                c_partner = c_partner + a2[i] * cross.partner_w[0]
        L.append(-(x[i] * like + x[j] * c_self) / nu0)
        Mx.append(-x[i] * c_partner / nu0)

    # full system: per family 2N rows (i, l) and 2N unknowns u_{i,k}, index i*N + l
    n2 = 2 * N
    ls = np.arange(N)
    shift = np.eye(N, k=-1)  # (shift @ G)[l] = G[l-1], zero for l = 0
    full_M = np.zeros((3 * n2, 3 * n2))
    full_y = np.zeros(3 * n2)
    rho = x[0] * m[0] + x[1] * m[1]
    sign = (1.0, -1.0)  # d x_i / d x_1
    for i in (0, 1):
        j = 1 - i
        Gi = gram[i]
        ri = slice(i * N, (i + 1) * N)
        rj = slice(j * N, (j + 1) * N)
        for f, fam in enumerate("ABC"):
            rows = slice(f * n2 + i * N, f * n2 + (i + 1) * N)

            def block(fam_index, sl, rows=rows):
                return (rows, slice(fam_index * n2 + sl.start, fam_index * n2 + sl.stop))

            cooling = (_S[fam] + ls)[:, None] * Gi - (ls + a)[:, None] * (shift @ Gi)
            full_M[block(f, ri)] += L[i] - z * cooling
            full_M[block(f, rj)] += Mx[i]
            if fam == "A":  # -zeta*' (p B + T C) of eq. (3.5)
                full_M[block(1, ri)] += -zp * Gi
                full_M[block(2, ri)] += -zp * Gi
            elif fam == "B":  # -2 zeta of (3.6) and T zeta/p C
                full_M[block(1, ri)] += -2 * z * Gi
                full_M[block(2, ri)] += -z * Gi
            else:  # -zeta/2 of (3.7) and -p zeta/(2T) B
                full_M[block(2, ri)] += -0.5 * z * Gi
                full_M[block(1, ri)] += 0.5 * z * Gi
        # sources (3.11)-(3.13), projected on xi_{i,l} (n = T = p = 1)
        dlng = x[i] * state.d_gamma[i] / g[i]  # x_i d ln gamma_i / d x_1
        da2 = x[i] * state.d_a2[i] if cum else 0.0
        a2i = a2[i]
        pre = 2 * g[i] / m[i]
        src_a = -pre * rule.project((sign[i] - a * dlng) * (1 + a2i * s2)
                                    + dlng * X * (1 + a2i * s2_minus_slope) + da2 * s2)
        src_b = -x[i] * (gram_f0[i][:, 0] - (2 / rho) * rule.project(1 + a2i * s2_minus_slope))
        src_c = x[i] * pre * rule.project((1 + a) * (1 + a2i * s2)
                                          - X * (1 + a2i * s2_minus_slope))
        for f, src in enumerate((src_a, src_b, src_c)):
            full_y[f * n2 + i * N: f * n2 + (i + 1) * N] = src

    # constraint j_1 = -j_2: (m_i/d) sum_k G^(i)_{0k} u_{i,k} = +w (i = 1), -w (i = 2)
    def constraint_map(G):
        P = np.zeros((n2, n2 - 1))
        for i in (0, 1):
            c0 = m[i] / d * G[i][0, 0]
            base = 0 if i == 0 else N - 1  # column of u_{i,1} is base + 1
            P[i * N, 0] = sign[i] / c0
            for k in range(1, N):
                P[i * N + k, base + k] = 1.0
                P[i * N, base + k] = -(m[i] / d) * G[i][0, k] / c0
        return P

    P1 = constraint_map(gram)
    keep = np.array([r for r in range(n2) if r != N])  # drop species-2 l = 0 (redundant)
    P = _block_diag3(P1)
    kept = np.concatenate([f * n2 + keep for f in range(3)])
    M = full_M[kept] @ P
    y = full_y[kept]
    scale = np.sqrt(np.concatenate([np.diag(gram_m[0]), np.diag(gram_m[1])[1:]] * 3))
    if cum and trial_weight:
        # relaxation of the moments: X = Q^{-1} Q_M X', Q = (G P)_rows the retained moments
        # in terms of X (Q_M: a_2 = 0), so that the stability test below sees M Q^{-1}, as
        # for the Maxwellian reference (there Q = Q_M and the transform is the identity)
        def moments(G, Pm):
            Gb = np.zeros((n2, n2))
            Gb[:N, :N], Gb[N:, N:] = G[0], G[1]
            return (Gb @ Pm)[keep]

        Q = moments(gram, P1)
        QM = moments(gram_m, constraint_map(gram_m))
        transform = np.linalg.solve(Q, QM)
        M = M @ _block_diag3(transform)
    else:
        transform = np.eye(n2 - 1)
    return _System(M, y, scale, transform, full_M, full_y, P)


def _solve_point(M, y, scale, x1):
    """Block-triangular solve (b, c first, then a) with stability and conditioning checks.

    Returns (amplitudes (3, n_f), condition, stable_a, stable_bc, singular). The (b, c) rows
    do not involve the a-unknowns; the a rows couple to b, c only through d zeta*/d x_1.
    """
    n_f = M.shape[0] // 3
    with np.errstate(all="ignore"):
        Ms = M / scale[:, None] / scale[None, :]
        ys = y / scale
    if not (np.all(np.isfinite(Ms)) and np.all(np.isfinite(ys))):
        # the brackets overflowed (extreme mass ratios, very high dimensions): no solution in
        # double precision; flagged as singular (and unstable: nothing can be said)
        return np.full((3, n_f), np.nan), np.inf, False, False, True
    A = slice(0, n_f)
    BC = slice(n_f, 3 * n_f)
    out = np.full(3 * n_f, np.nan)
    # the diagonal scaling by sqrt(N_l) is a similarity: eigenvalues are those of Omega
    stable_a = bool(np.all(np.linalg.eigvals(Ms[A, A]).real > 0))
    stable_bc = bool(np.all(np.linalg.eigvals(Ms[BC, BC]).real > 0))
    cond_bc = np.linalg.cond(Ms[BC, BC])
    cond_a = np.linalg.cond(Ms[A, A])
    singular = not (np.isfinite(cond_a) and np.isfinite(cond_bc))
    ok_bc = stable_bc and cond_bc <= MAX_CONDITION
    u_bc = np.linalg.solve(Ms[BC, BC], ys[BC]) if np.isfinite(cond_bc) else np.full(2 * n_f, np.nan)
    if ok_bc:
        out[BC] = u_bc
    if stable_a and cond_a <= MAX_CONDITION and (ok_bc or x1 == 0.0 or x1 == 1.0):
        coupling = Ms[A, BC] @ np.where(np.isfinite(u_bc), u_bc, 0.0)
        if not ok_bc:  # tracer limits: the coupling through d zeta*/dx_1 vanishes there
            coupling = 0.0
        out[A] = np.linalg.solve(Ms[A, A], ys[A] - coupling)
    return (out / scale).reshape(3, n_f), max(cond_a, cond_bc), stable_a, stable_bc, singular


#: below this x_2 the amplitudes are taken from the mixture with the species exchanged (as the
#: closed forms do, :func:`granmix.theory.diffusion._refine_near_pure_species_1`)
_NEAR_PURE = 1e-6


def _from_the_exchanged_mixture(sub: Mixture, order, reference, amps, cond, flags, where):
    """In place: the amplitudes of the points with 0 < x_2 < 1e-6 from the exchanged mixture.

    Near x_1 = 1 the direct solve gives D_p*, D'* = O(x_2) with an absolute error ~ eps, a
    relative error ~ eps/x_2 (0.7 % at x_2 = 1e-14); in the exchanged mixture they are O(x_1')
    and free of that cancellation. Under 1 <-> 2 the layout [w, x_1 a_1k, x_2 a_2k] maps as:
    the A-family (grad x_1 = -grad x_2) keeps w and swaps the species blocks with a sign; the
    B- and C-families change the sign of w and swap the species blocks
    (``tests/theory/test_sonine_n.py`` checks the map at an interior point).
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        r = sonine_solution(sub.swapped(), order, reference=reference)
    a = np.asarray(r.amplitudes).reshape(-1, 3, 2 * order - 1)
    k = order - 1
    mapped = np.empty_like(a)
    for fam, (sign_w, sign_blocks) in enumerate([(1, -1), (-1, 1), (-1, 1)]):
        mapped[:, fam, 0] = sign_w * a[:, fam, 0]
        mapped[:, fam, 1:1 + k] = sign_blocks * a[:, fam, 1 + k:]
        mapped[:, fam, 1 + k:] = sign_blocks * a[:, fam, 1:1 + k]
    amps[where] = mapped
    cond[where] = np.reshape(np.asarray(r.condition), -1)
    flags[where] = np.reshape(r.flags, -1)  # the exchanged system's own flags


#: offsets from x_1 = 0 (1) of the two evaluations that extrapolate Lambda to the end point
_END_OFFSET = 1e-4


def _lambda_at_the_ends(ends: Mixture, order: int, reference: str) -> np.ndarray:
    """Lambda at x_1 = 0 or 1 by Richardson extrapolation of D'*/(x_1 x_2 D*) from the inside.

    f(x) = D'*/(x_1 x_2 D*) is smooth up to the end points (D'* vanishes linearly there), so
    f(end) = 2 f(eps) - f(2 eps) + O(eps^2), eps = 1e-4 from the end: about 1e-8 relative. (The
    closed forms of orders 1 and 2 take this limit analytically; the tests compare the two.)
    """
    x_end = np.asarray(ends.x_1, dtype=float)
    direction = np.where(x_end == 0, 1.0, -1.0)
    values = []
    for k in (1, 2):
        xs = x_end + direction * k * _END_OFFSET
        inner = Mixture(ends.dimension, xs, ends.mass_ratio, ends.diameter_ratio, ends.alpha_11,
                        ends.alpha_22, ends.alpha_12)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            r = sonine_solution(inner, order, reference=reference)
        values.append(r.thermal_diffusion_factor)
    return 2 * values[0] - values[1]


def _check_cost(mixture: Mixture, order: int, reference: str) -> None:
    """Refuse (one line, :class:`granmix.resources.ResourceError`) an order whose brackets
    need more memory than the budget: the peak of one point, at the largest dimension."""
    d = int(np.max(mixture.dimension))
    _, peak, seconds = pair_bracket_cost(d, order, reference != "maxwellian")
    hours = seconds / 3600
    when = f"{hours:.3g} h" if hours >= 1 else f"{seconds:.2g} s"
    check_memory(peak, f"Sonine order N = {order} (d = {d})",
                 f"it would also take about {when} per point; granmix convergence shows how "
                 "the coefficients and the condition number change with N")


def sonine_solution(mixture: Mixture, order: int, *, reference: str = "maxwellian",
                    hcs: HomogeneousCoolingState | None = None) -> DiffusionCoefficients:
    r"""D*, D_p*, D'* and Lambda in the N-th Sonine approximation (quadrature-assembled).

    The order-N method behind :func:`granmix.diffusion_coefficients` (use that): the same
    result type, :class:`~granmix.theory.diffusion.DiffusionCoefficients`, with
    ``amplitudes`` of shape ``(*mixture.shape, 3, 2N-1)`` (for each family A, B, C the unknowns
    [w, x_1 a_{1,1..N-1}*, x_2 a_{2,1..N-1}*] in the Laguerre basis), ``condition`` (the
    larger condition number of the two normalized diagonal blocks), ``hcs`` (the HCS of the
    reference; ``hcs``, if given, is used instead of solving it) and no ``frequencies``.

    Evaluated point by point (each point: 4 pair-bracket matrices by exact quadrature and one
    block-triangular solve). Points are flagged like the closed forms
    (:data:`granmix.theory.diffusion.FLAG_MEANINGS`): unstable (b, c) equations make D_p*, ``D'*``,
    Lambda (and D* for 0 < x_1 < 1) NaN; unstable a-equations make D* NaN; in addition a
    block whose normalized condition number exceeds :data:`MAX_CONDITION` is treated as
    unusable in double precision (flag 2, "numerically singular"). Lambda at x_1 = 0 or 1 is
    the limit from the inside, by Richardson extrapolation (:func:`_lambda_at_the_ends`).

    ``reference`` selects the zeroth-order distributions f_i^(0) of eqs. (3.5)-(3.13):

    * ``"maxwellian"`` (default): f_{i,M} of eq. (3.14), gamma and zeta* of eqs. (b12)-(b13),
      as in the paper; N = 1, 2 are eqs. (3.25)-(3.27) and (a28)-(a31).
    * ``"hcs_cumulants"``: the HCS distributions with their fourth cumulants,
      :math:`f_i^{(0)} = f_{i,M}[1 + a_{2,i}S_2(c_i^2)]`, with gamma, zeta*, a_{2,i} (and their
      x_1-derivatives) from :func:`granmix.theory.hcs_cumulants.hcs_with_cumulants`; the trial
      functions become f_i^(0) V L_k, and the collision operators (3.9)-(3.10), the Gram
      matrices and the sources (3.11)-(3.13) are linearized in a_{2,1}, a_{2,2}
      (docs/theory.md, "Non-Gaussian reference state"). N = 1 is the modified first Sonine
      approximation of :func:`granmix.modified_sonine.modified_first_sonine`.
    """
    from .sonine import FLAG_NEGATIVE_D, FLAG_SINGULAR, FLAG_UNSTABLE, FLAG_UNSTABLE_DIFFUSION

    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 1:
        raise ValueError(f"order must be an integer >= 1, got {order!r}")
    if reference not in REFERENCES:
        raise ValueError(f"reference must be one of {', '.join(map(repr, REFERENCES))}, "
                         f"got {reference!r}")
    check_quadrature_dimension(mixture)
    _check_cost(mixture, int(order), reference)
    shape = mixture.shape
    flat = Mixture(*(np.reshape(v, -1) for v in mixture.as_dict().values()))
    if hcs is None:
        hcs = reference_hcs(mixture, reference)
    states = _states(hcs)
    n = flat.size
    n_f = 2 * order - 1
    amps = np.full((n, 3, n_f), np.nan)
    cond = np.full(n, np.nan)
    flags = np.zeros(n, dtype=np.int64)
    for p in range(n):
        # overflow at extreme parameters ends in a non-finite system, flagged as singular
        with np.errstate(all="ignore"):
            sys_ = _point_system(flat[p], states[p], order, reference)
            scaled, cond[p], st_a, st_bc, sing = _solve_point(sys_.M, sys_.y, sys_.scale,
                                                              float(flat.x_1[p]))
            amps[p] = scaled @ sys_.transform.T
        flags[p] = ((0 if st_bc else FLAG_UNSTABLE) | (0 if st_a else FLAG_UNSTABLE_DIFFUSION)
                    | (FLAG_SINGULAR if (sing or cond[p] > MAX_CONDITION) else 0))
    near = np.nonzero((flat.x_2 > 0) & (flat.x_2 < _NEAR_PURE))[0]
    if near.size:
        _from_the_exchanged_mixture(flat[near], order, reference, amps, cond, flags, near)
    D, Dp, Dq = (-amps[:, f, 0] for f in range(3))
    negative = np.isfinite(D) & ~(D > 0)
    flags |= np.where(negative, FLAG_NEGATIVE_D, 0)
    D = np.where(negative, np.nan, D)
    x1 = flat.x_1
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = np.where((x1 > 0) & (x1 < 1), Dq / (x1 * (1 - x1) * D), np.nan)
    ends = np.nonzero((x1 == 0) | (x1 == 1))[0]
    if ends.size:
        lam[ends] = _lambda_at_the_ends(flat[ends], order, reference)
    if np.any(flags):
        ref = "" if reference == "maxwellian" else f" (reference {reference})"
        warnings.warn(f"{int(np.count_nonzero(flags))} point(s) flagged at Sonine order {order}"
                      f"{ref} (see FLAG_MEANINGS); affected coefficients are NaN", RuntimeWarning,
                      stacklevel=2)
    return DiffusionCoefficients(
        mixture=mixture, order=int(order), D_star=D.reshape(shape), D_p_star=Dp.reshape(shape),
        D_prime_star=Dq.reshape(shape), thermal_diffusion_factor=lam.reshape(shape), sonine={},
        hcs=hcs, frequencies=None, flags=flags.reshape(shape), reference=reference,
        condition=cond.reshape(shape), amplitudes=amps.reshape(shape + (3, n_f)))
