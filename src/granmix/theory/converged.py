r"""The converged solution: the HCS and the diffusion integral equations solved on a speed grid.

``diffusion_coefficients(mixture, order="converged")`` (docs/converged.md). Every distribution
and every Chapman-Enskog unknown is a cubic B-spline expansion in the speed of its species
(:class:`granmix.quadrature.speed_grid.SpeedBasis`), and the equations are projected on the
same B-splines (Galerkin). No polynomial-times-Maxwellian ansatz is made, so the exponential
high-energy tails of the HCS and of the solutions of eqs. (3.5)-(3.7) are followed, and the
answer converges as the grid is refined (:class:`granmix.quadrature.speed_grid.Resolution`).

1. **HCS** (nonlinear; nothing is linearized in a_2). In units n = T = 1 (masses m_i = mu_ij,
   sigma_12 = 1: :func:`granmix.quadrature.brackets.pair_geometry`), f_i^(0) = x_i phi_i with
   int phi_i = 1 solves the scaled stationary Boltzmann equation (eq. 2.1 in the HCS)

   .. math:: \tfrac12\zeta\,\partial_{\mathbf v}\cdot(\mathbf v f_i) = \sum_j J_{ij}[f_i, f_j],

   with sum_i x_i m_i <v^2>_i / d = 1. Weak form on the test functions psi_k:
   -(zeta/2) int v psi_k' phi_i = sum_j x_j sigma_ij^{d-1} T0_ij[phi_i, phi_j]_k. Newton's method
   in (phi_1, phi_2, zeta) from the Maxwellian HCS (eqs. b12-b13); gamma_i = T_i/T, zeta*, and
   a_{2,i} are moments of the solution. The x_1-derivatives of phi_i and zeta (the source of
   eq. 3.11 and d zeta/d x_1 of eq. 3.5) come from implicit differentiation of the same
   residual.
2. **Diffusion** (linear). Each unknown is **V** h(V). The operator -zeta(T d_T + p d_p) of
   eqs. (3.5)-(3.7), with the extra -2 zeta (3.6) and -zeta/2 (3.7), acts on a family that
   scales as T^b at fixed p (b_A = 0, b_B = b_C = -1, beyond the velocity scaling
   T^{-d/2} F(V/sqrt T)) as e_F zeta X + (zeta/2)(V . d_V) X, e_A = d/2, e_B = d/2 - 1,
   e_C = (d + 1)/2. The linearized operators (3.9)-(3.10) are the tables T1a, T1b; the sources
   (3.11)-(3.13) use the converged phi_i and d phi_i/d x_1. B_i and C_i are solved as
   x_i Y_i (finite in the tracer limits); the constraint j_1 = -j_2
   (sum_i m_i int V . X_i = 0) closes each family.
3. D*, D_p*, D'* = -(m_1 nu_0/d) int V . X_1 (eqs. 3.2-3.4, 3.23); Lambda = D'*/(x_1 x_2 D*)
   (eq. 6.3), from species 2's flux (j_1 = -j_2) where x_1 > 1/2, so that both tracer
   limits are taken without a 0/0.

The speed range is chosen a posteriori: the point is solved on a first range and again on
ranges 1.5 times wider until two successive solutions agree to :data:`CUTOFF_TOLERANCE`
(:func:`cutoff_change`), up to :data:`MAX_CUTOFF` thermal speeds (beyond, the point is
flagged :data:`~granmix.theory.sonine.FLAG_NOT_CONVERGED` and its coefficients are NaN). A
heavy, hot tracer needs it: its Chapman-Enskog solution decays much more slowly than its
loss rate suggests (collisions with light particles change its velocity little), and a
range of 7 thermal speeds puts D* of the mu = 5 tracer of Fig. 3 4 % too high.

``benchmarks/converged.py`` wraps the private ``_solve_on_grid`` and ``_Operators`` to count
the speed ranges tried and time the set-up of each solve (tests/test_architecture.py allows
it).
"""

from __future__ import annotations

import dataclasses
import os
import warnings
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import scipy.linalg

from ..mixture import Mixture, hemisphere_factor
from ..quadrature.brackets import nu_0, pair_geometry
from ..quadrature.engine import sphere_area
from ..quadrature.speed_grid import (
    Resolution,
    SpeedBasis,
    cached_tables,
    reduced_pair_tables,
    table_factors,
    table_key,
)
from ..resources import check_memory
from .diffusion import DiffusionCoefficients
from .hcs import HomogeneousCoolingState, homogeneous_cooling_state
from .sonine import (
    FLAG_NEGATIVE_D,
    FLAG_NOT_CONVERGED,
    FLAG_UNSTABLE,
    FLAG_UNSTABLE_DIFFUSION,
)

__all__ = ["converged_solution", "ConvergedPoint", "solve_point", "cutoff_change",
           "hcs_distributions", "DEFAULT_LEVEL", "HCS_TOLERANCE", "CUTOFF_TOLERANCE", "MAX_CUTOFF",
           "SOLVER_VERSION"]

#: bump when a change of the method changes the numbers it returns (beyond rounding): stored
#: converged values (granmix.figures.converged_points) are keyed by it. 2: the impact
#: direction integrated exactly (d = 3), 12 pair-angle nodes at level 0 (were 8, with 9 x 9
#: impact x azimuth nodes), knots at 1/4 of the thermal speed (were 1/3), and the gelsy
#: least-squares solves; the square solves and warm starts that replaced those keep it at 2
#: (all 411 shipped points within 1e-9 relative or 1e-10 absolute, docs/converged.md)
SOLVER_VERSION = 2

#: resolution level of :func:`converged_solution` (:meth:`Resolution.level`); level 1
#: doubles every count of the grid and of the quadratures (docs/converged.md: the table)
DEFAULT_LEVEL = 0
#: Newton's method stops when the change of zeta/nu_0 and the relative change of phi_i are
#: below this
HCS_TOLERANCE = 1e-12
#: a point is accepted when extending every speed range by 1.5 changes each result by less
#: than this (relative; see :func:`cutoff_change`)
CUTOFF_TOLERANCE = 1e-5
#: largest speed range, in thermal speeds of the species (c = v/v_i)
MAX_CUTOFF = 40.0
#: knot spacing in c = v/v_i at level 0 (halved per level)
_BASE_SPACING = 0.25
#: first cut-off: the larger of the Gaussian cut-off and 40 decays of exp(-lambda v)
_C_GAUSS = 6.5
_TAIL_DECADES = 40.0
_GROWTH = 1.5
_E = {"A": 0.0, "B": -1.0, "C": 0.5}  # e_F - d/2


@dataclass
class ConvergedPoint:
    """The speed-grid solution of one scalar point (units n = T = 1 of ``pair_geometry``).

    phi, d_phi: B-spline coefficients of phi_i and of d phi_i/d x_1 in ``bases``; zeta,
    d_zeta: zeta and d zeta/d x_1 (not reduced); gamma: T_i/T; a2: fourth cumulants; the
    reduced coefficients of eq. (3.23); flags (bits of FLAG_MEANINGS); diagnostics:
    Newton iterations and residual, the Galerkin residual of the diffusion systems (relative),
    the relative change of the results when the speed ranges were last widened
    (:func:`cutoff_change`) and the speed range of each species (in thermal speeds).
    """

    bases: tuple[SpeedBasis, SpeedBasis]
    phi: tuple[np.ndarray, np.ndarray]
    d_phi: tuple[np.ndarray, np.ndarray]
    zeta: float
    d_zeta: float
    nu0: float
    gamma: tuple[float, float]
    d_gamma: tuple[float, float]
    a2: tuple[float, float]
    d_a2: tuple[float, float]
    D_star: float
    D_p_star: float
    D_prime_star: float
    thermal_diffusion_factor: float
    flags: int
    hcs_iterations: int
    hcs_residual: float
    diffusion_residual: float
    cutoff_change: float
    cutoff: tuple[float, float]
    #: T_1/T_2 of the Maxwellian HCS (eqs. b12-b13), which places the grids and starts
    #: Newton's method
    maxwellian_temperature_ratio: float = np.nan
    #: (A operator without its constraint row, Gram matrix, zeta, x_1) of a solve whose
    #: stability is not yet judged (:func:`_judge_stability`); None once it is
    stability_input: tuple | None = field(default=None, repr=False, compare=False)

    def distribution(self, species: int, v: np.ndarray) -> np.ndarray:
        """phi_i(v) (normalized to 1; units n = T = 1), zero beyond the grid."""
        return self.bases[species].design(np.asarray(v, dtype=float).ravel()) @ self.phi[species]


def _first_cutoffs(geom, gamma_m, zeta_m) -> list[float]:
    """First cut-off (thermal speeds): Gaussian, or 40 decays of the loss-rate tail
    exp(-lambda_i v), lambda_i = 2 beta_d sum_j x_j sigma_ij^{d-1}/zeta (the balance of the
    drift (zeta/2) v d_v and the loss rate beta_d sum_j n_j sigma_ij^{d-1} v at large v)."""
    d = geom.dimension
    beta = hemisphere_factor(d)
    out = []
    for i in (0, 1):
        scale = np.sqrt(2 * gamma_m[i] / geom.mass[i])
        loss = 2 * beta * sum(geom.x[j] * geom.sigma[(i, j)] ** (d - 1) for j in (0, 1))
        c_tail = _TAIL_DECADES * max(zeta_m, 0.0) / (loss * scale)
        out.append(min(MAX_CUTOFF, max(_C_GAUSS, c_tail)))
    return out


def _bases(geom, gamma_m, cutoffs, level) -> tuple[SpeedBasis, SpeedBasis]:
    res = Resolution.level(level)
    spacing = _BASE_SPACING * Resolution.level(0).intervals / res.intervals
    out = []
    for i in (0, 1):
        scale = float(np.sqrt(2 * gamma_m[i] / geom.mass[i]))
        intervals = int(np.ceil(cutoffs[i] / spacing - 1e-9))
        out.append(SpeedBasis(geom.dimension, scale, intervals * spacing, intervals, res.outer))
    return out[0], out[1]


def _threads() -> int:
    return max(1, min(4, os.cpu_count() or 1))


class _Table:
    """One weak-form table (axes a, b, k: trial on particle 1, trial on particle 2, test) in
    reduced units with its scale factor, and its two contractions with a coefficient vector
    (matrix products on a view; numpy's einsum was 3-6 times slower)."""

    __slots__ = ("t", "w")

    def __init__(self, t: np.ndarray, w: float):
        self.t = t
        self.w = w

    def first(self, u: np.ndarray) -> np.ndarray:
        """sum_a T[a, b, k] u_a as a (k, b) matrix."""
        ka, kb, kk = self.t.shape
        return ((self.w * u) @ self.t.reshape(ka, kb * kk)).reshape(kb, kk).T

    def second(self, u: np.ndarray) -> np.ndarray:
        """sum_b T[a, b, k] u_b as a (k, a) matrix."""
        return np.matmul(self.w * u, self.t).T


@lru_cache(maxsize=32)
def _unit_one_particle(unit: SpeedBasis) -> dict:
    """The one-particle matrices of a basis at unit scale (:attr:`SpeedBasis.unit`;
    read-only), kept for the next basis of the same range and size; a basis of scale s has
    them times s^d (mass, drift) or s^(d+2) (energy, gram1, vderiv1), as v = s c,
    dV = s^d dC and B_a'(v) = B_a'(c)/s."""
    d = unit.dimension
    v, wv = unit.nodes
    E, Ed = unit.at_nodes
    wV = sphere_area(d) * wv  # dV weights
    out = dict(
        mass=E.T @ wV,                                    # int B_a dV
        energy=(v * v * wV) @ E,                          # int v^2 B_a dV
        drift=-0.5 * (Ed * (v * wV)[:, None]).T @ E,      # -1/2 int v psi_k' B_a
        gram1=(E * (v * v * wV / d)[:, None]).T @ E,      # (1/d) int v^2 psi_k B_a
        vderiv1=(E * (v ** 3 * wV / d)[:, None]).T @ Ed,  # (1/d) int v^3 psi_k B_a'
    )
    for a in out.values():
        a.flags.writeable = False
    return out


class _Operators:
    """Tables and one-particle matrices of one point (both species, all ordered pairs)."""

    def __init__(self, geom, bases, level):
        d = geom.dimension
        self.d = d
        self.geom = geom
        self.bases = bases
        res = Resolution.level(level)
        kappa = {(i, j): geom.mass[j] / (geom.mass[i] + geom.mass[j]) * (1 + geom.alpha[(i, j)])
                 for i in (0, 1) for j in (0, 1)}
        # one kernel pass per unordered pair gives both ordered pairs' tables, in reduced units
        # (speeds over species i's scale) and through the table cache; pairs with the same
        # reduced tables (self-diffusion: all three) are computed once
        pairs = [(0, 0), (0, 1), (1, 1)]
        keys = {pair: table_key(kappa[pair], kappa[pair[::-1]], bases[pair[0]], bases[pair[1]],
                                res) for pair in pairs}
        requests = {}
        for (i, j), key in keys.items():
            requests.setdefault(key, (kappa[i, j], kappa[j, i], bases[i], bases[j], res))

        reduced = {key: cached_tables(key) for key in requests}
        missing = [key for key, hit in reduced.items() if hit is None]

        def table(key):
            return reduced_pair_tables(*requests[key])

        if len(missing) == 1:
            reduced[missing[0]] = table(missing[0])
        elif missing:
            with ThreadPoolExecutor(min(_threads(), len(missing))) as pool:  # no GIL held
                reduced.update(zip(missing, pool.map(table, missing)))
        # the reduced tables with the factors of scaled_tables (their scaling, applied to the
        # contractions instead of to new arrays: the collision integrals are linear in them)
        self.tables = {}
        for (i, j) in pairs:
            red = reduced[keys[i, j]]
            for a, b, t in ((i, j, red[0]), (j, i, red[1])):
                if (a, b) not in self.tables:
                    w = geom.sigma[(a, b)] ** (d - 1)
                    w0, w1 = table_factors(bases[i].scale, d, w)
                    self.tables[a, b] = (_Table(t.t0, w0), _Table(t.t1a, w1),
                                         _Table(t.t1b, w1))
        self.one = []
        for b in bases:
            v, wv = b.nodes
            E, Ed = b.at_nodes
            unit = _unit_one_particle(b.unit)
            s_d, s_d2 = b.scale ** d, b.scale ** (d + 2)
            self.one.append(dict(
                v=v, wV=sphere_area(d) * wv, E=E, Ed=Ed,  # wV: the dV weights
                mass=s_d * unit["mass"], energy=s_d2 * unit["energy"],
                drift=s_d * unit["drift"], gram1=s_d2 * unit["gram1"],
                vderiv1=s_d2 * unit["vderiv1"]))

    # ---------------------------------------------------------------- HCS
    def plan(self, system: str, x) -> _SquarePlan:
        """The square solve of a system (:func:`_square_plan`): "hcs" (Newton's steps and
        the x_1-derivative), "bc" or "a"."""
        K0, K1 = self.bases[0].size, self.bases[1].size
        m = self.geom.mass
        tracer = None if (x[0] and x[1]) else (0 if not x[0] else 1)
        heavier = 0 if m[0] * x[0] >= m[1] * x[1] else 1
        return _square_plan(system, K0, K1, heavier, tracer)

    def _contractions(self, u, x, F=None):
        """F_ij = T0_ij contracted with phi_i on its first slot, a (k, b) matrix per ordered
        pair: the residual is built from F_ij @ phi_j and the Jacobian's phi_j-blocks are
        F_ij, so one linearization computes them once. Only the pairs with x_j != 0 (the
        others enter with the factor x_j: a tracer's pairs are left out, exactly), and
        those missing from ``F`` if given."""
        F = {} if F is None else dict(F)
        for i in (0, 1):
            for j in (0, 1):
                if x[j] and (i, j) not in F:
                    F[i, j] = self.tables[i, j][0].first(u[i])
        return F

    def _residual(self, F, u, zeta, x):
        m = self.geom.mass
        out = []
        for i in (0, 1):
            r = zeta * (self.one[i]["drift"] @ u[i])
            for j in (0, 1):
                if x[j]:
                    r = r - x[j] * (F[i, j] @ u[j])
            out.append(r)
        cons = [self.one[0]["mass"] @ u[0] - 1.0, self.one[1]["mass"] @ u[1] - 1.0,
                sum(x[i] * m[i] * (self.one[i]["energy"] @ u[i]) for i in (0, 1)) / self.d - 1.0]
        return np.concatenate(out + [np.array(cons)])

    def hcs_linearization(self, u, zeta, x):
        """(residual, Jacobian, F) at (u, zeta): F of :meth:`_contractions`."""
        F = self._contractions(u, x)
        K = [b.size for b in self.bases]
        J = np.zeros((K[0] + K[1] + 3, K[0] + K[1] + 1))
        off = (0, K[0])
        for i in (0, 1):
            rows = slice(off[i], off[i] + K[i])
            J[rows, off[i]:off[i] + K[i]] += zeta * self.one[i]["drift"]
            J[rows, -1] = self.one[i]["drift"] @ u[i]
            for j in (0, 1):
                if x[j]:
                    J[rows, off[i]:off[i] + K[i]] -= x[j] * self.tables[i, j][0].second(u[j])
                    J[rows, off[j]:off[j] + K[j]] -= x[j] * F[i, j]
        r0 = K[0] + K[1]
        m = self.geom.mass
        J[r0, :K[0]] = self.one[0]["mass"]
        J[r0 + 1, K[0]:-1] = self.one[1]["mass"]
        J[r0 + 2, :K[0]] = x[0] * m[0] * self.one[0]["energy"] / self.d
        J[r0 + 2, K[0]:-1] = x[1] * m[1] * self.one[1]["energy"] / self.d
        return self._residual(F, u, zeta, x), J, F

    def solve_hcs(self, u, zeta, x, zeta_unit, max_iter=30):
        """Newton's method from (u, zeta) (square steps, :func:`_solve_consistent`: the system
        has more rows than unknowns); stops when the relative change is below
        :data:`HCS_TOLERANCE`. The residual is quadratic in (u, zeta), so after the last step
        s it is R + J s to O(|s|^2) (below 1e-24 relative), and the linearization before that
        step is kept for :meth:`hcs_x_derivative` (it differs from the one at the solution by
        O(|s|) < 1e-12 relative): the solution is not linearized again."""
        K0 = self.bases[0].size
        converged = False
        it = 0
        R, J, F = self.hcs_linearization(u, zeta, x)
        plan = self.plan("hcs", x)
        while it < max_iter:
            it += 1
            step = _solve_consistent(J, -R, plan, _size(u, zeta))
            u = (u[0] + step[:K0], u[1] + step[K0:-1])
            zeta = zeta + step[-1]
            change = max(abs(step[-1]) / zeta_unit,
                         np.max(np.abs(step[:K0])) / np.max(np.abs(u[0])),
                         np.max(np.abs(step[K0:-1])) / np.max(np.abs(u[1])))
            if np.isfinite(change) and change < HCS_TOLERANCE:
                converged = True
                R = R + J @ step
                break
            R, J, F = self.hcs_linearization(u, zeta, x)
            if not np.isfinite(change):
                break
        self._at_solution = (u, zeta, J, F)
        return u, zeta, it, float(np.max(np.abs(R))), converged

    def hcs_x_derivative(self, u, zeta, x):
        """d(phi_1, phi_2, zeta)/d x_1 along the HCS (implicit differentiation)."""
        kept = getattr(self, "_at_solution", None)
        if kept is not None and kept[0] is u and kept[1] == zeta:
            J, F = kept[2], kept[3]
        else:
            _, J, F = self.hcs_linearization(u, zeta, x)
        # the residual is linear in (x_1, x_2): its x_1-derivative is a difference (of
        # every pair: the linearization left out those with x_j = 0)
        F = self._contractions(u, (1.0, 1.0), F)
        dR = self._residual(F, u, zeta, (1.0, 0.0)) - self._residual(F, u, zeta, (0.0, 1.0))
        dz = _solve_consistent(J, -dR, self.plan("hcs", x), _size(u, zeta))
        K0 = self.bases[0].size
        return (dz[:K0], dz[K0:-1]), float(dz[-1])

    # ---------------------------------------------------------------- diffusion
    def _collision_blocks(self, u, x):
        """L_i X_i + M_i X_j in the test rows of species i: (diagonal blocks, off-diagonal
        blocks of the unscaled family A, those of the scaled families B, C, whose rows are
        divided by x_i and whose unknowns are Y_i = X_i/x_i; the diagonal blocks are the same
        in both). Terms with a factor x = 0 (a tracer) are left out, exactly."""
        diag, off_a, off_bc = {}, {}, {}
        for i in (0, 1):
            j = 1 - i
            t_ii, t_ij = self.tables[i, i], self.tables[i, j]
            # L_i X = -(x_i J_ii[phi_i, X] + x_i J_ii[X, phi_i] + x_j J_ij[X, phi_j]), (3.9)
            terms = []
            if x[i]:
                terms += [x[i] * t_ii[2].first(u[i]), x[i] * t_ii[1].second(u[i])]
            if x[j]:
                terms.append(x[j] * t_ij[1].second(u[j]))
            diag[i] = -sum(terms[1:], terms[0])
            # M_i X_j = -x_i J_ij[phi_i, X_j], (3.10); scaled: X_j = x_j Y_j, row over x_i
            gain = t_ij[2].first(u[i])  # x_i + x_j = 1: one of the two uses it
            for out, factor in ((off_a, x[i]), (off_bc, x[j])):
                out[i] = -factor * gain if factor else np.zeros((self.bases[i].size,
                                                                 self.bases[j].size))
        return diag, off_a, off_bc

    def _cooling(self, i, e, zeta):
        """e zeta X + (zeta/2)(V . d_V) X for X = V h: (zeta/d) int v^2 psi_k [(e + 1/2) h
        + (v/2) h'] dV."""
        o = self.one[i]
        return zeta * ((e + 0.5) * o["gram1"] + 0.5 * o["vderiv1"])

    def diffusion_systems(self, u, du, zeta, dzeta, x):
        """The (B, C) system and a function giving the A system for given (B, C)."""
        d = self.d
        m = self.geom.mass
        rho = x[0] * m[0] + x[1] * m[1]
        K = [b.size for b in self.bases]
        off = (0, K[0])
        n = K[0] + K[1]
        one = self.one
        phi_n = [one[i]["E"] @ u[i] for i in (0, 1)]
        dphi_n = [one[i]["Ed"] @ u[i] for i in (0, 1)]
        dxphi_n = [one[i]["E"] @ du[i] for i in (0, 1)]
        sign = (1.0, -1.0)

        def project(i, s):  # (1/d) int v^2 psi_k s(v) dV
            o = one[i]
            return o["E"].T @ (o["v"] ** 2 * o["wV"] / d * s)

        def sl(f, i):
            return slice(f * n + off[i], f * n + off[i] + K[i])

        diag, off_a, off_bc = self._collision_blocks(u, x)
        M = np.zeros((2 * n + 2, 2 * n))
        y = np.zeros(2 * n + 2)
        for f, fam in enumerate("BC"):
            for i in (0, 1):
                j = 1 - i
                r = sl(f, i)
                M[r, sl(f, i)] += diag[i] + self._cooling(i, d / 2 + _E[fam], zeta)
                M[r, sl(f, j)] += off_bc[i]
                G = one[i]["gram1"]
                if fam == "B":  # + (T zeta/p) C on the right of (3.6); source (3.12)
                    M[r, sl(1, i)] += -zeta * G
                    src = -(phi_n[i] + dphi_n[i] / (rho * one[i]["v"]))
                else:  # - (p zeta/2T) B on the right of (3.7); source (3.13)
                    M[r, sl(0, i)] += 0.5 * zeta * G
                    src = (1 + d / 2) * phi_n[i] + 0.5 * one[i]["v"] * dphi_n[i]
                y[r] = project(i, src)
                # j_1 = -j_2: sum_i m_i x_i int v^2 h_i dV = 0
                M[2 * n + f, sl(f, i)] = x[i] * m[i] * one[i]["energy"]
        Ma = np.zeros((n + 1, n))
        ya = np.zeros(n + 1)
        for i in (0, 1):
            j = 1 - i
            r = sl(0, i)
            Ma[r, sl(0, i)] += diag[i] + self._cooling(i, d / 2 + _E["A"], zeta)
            Ma[r, sl(0, j)] += off_a[i]
            ya[r] = project(i, -(sign[i] * phi_n[i] + x[i] * dxphi_n[i]))  # source (3.11)
            Ma[n, sl(0, i)] = m[i] * one[i]["energy"]

        def a_system(yb, yc):  # + zeta' (p B + T C) = zeta' x_i (Y_B + Y_C) on the right
            yy = ya.copy()
            for i in (0, 1):
                r = sl(0, i)
                yy[r] += dzeta * x[i] * (one[i]["gram1"] @ (yb[r] + yc[r]))
            return Ma, yy

        gram = np.zeros((n, n))
        for i in (0, 1):
            gram[sl(0, i), sl(0, i)] = one[i]["gram1"]
        return M, y, a_system, gram


def _solve_consistent(M, y, plan: _SquarePlan, size=0.0):
    """Solution of a consistent system M z = y with more rows than unknowns (the
    constraints): the square system without the rows ``plan.drop`` (one per dependency of
    the rows: a conservation law of the collisions), by LU (LAPACK gesv; :class:`_SquarePlan`).

    The dropped rows are checked. The conservation laws hold in the tables only to their
    quadrature (momentum to 1e-7 relative, docs/converged.md) and up to what leaves the speed
    range, so a dropped row is accepted when its residual is below :data:`_DEPENDENCY_TOLERANCE`
    of |row| max(|z|, ``size``) + |y_k| (``size``: the magnitude of the terms behind y, e.g.
    the iterate of a Newton step, whose right-hand side is a residual at rounding level near
    the solution). Where it is not (a choice of rows that leaves the square system singular,
    or a system that is not consistent), the least-squares solution of the whole system is
    returned instead (LAPACK's gelsy, complete orthogonal factorization with column
    pivoting). The square solve is 3-5 times faster than gelsy on these systems (a cached
    point of benchmarks/converged.py spent a quarter of its time in gelsy); the two agree to
    a few 1e-10 in the coefficients (tests/theory/test_converged.py)."""
    z, info = plan.solve(M, y)
    if info == 0 and np.all(np.isfinite(z)):
        rest, y_rest = M[plan.drop], y[plan.drop]
        scale = (np.sqrt(np.einsum("ij,ij->i", rest, rest)) * max(np.max(np.abs(z)), size)
                 + np.abs(y_rest))
        if np.all(np.abs(rest @ z - y_rest) <= _DEPENDENCY_TOLERANCE * scale):
            return z
    return scipy.linalg.lstsq(M, y, lapack_driver="gelsy", check_finite=False)[0]


class _SquarePlan:
    """How a system of ``shape`` is solved square: the rows ``drop`` left out, and, with
    ``first`` = (row mask, column mask) over the whole system, a block whose rows may involve
    only its own columns (a tracer's unknowns enter none of the other species' equations).
    Where that block's other entries are exactly zero it is solved first and the rest after:
    two LU factorizations of the halves, a quarter of the work of one of the whole for equal
    halves. Built once per system and reused (Newton's steps), so that a solve is one
    gather of the matrix and one or two LAPACK calls."""

    __slots__ = ("drop", "kept", "rows", "cols", "inverse", "k")

    def __init__(self, shape: tuple[int, int], drop, first=None):
        keep = np.ones(shape[0], dtype=bool)
        keep[list(drop)] = False
        self.drop = np.asarray(drop, dtype=np.intp)
        kept = np.flatnonzero(keep)
        self.kept = self.rows = kept
        self.cols, self.inverse, self.k = None, None, 0
        if first is not None:
            r1, r2 = kept[first[0][kept]], kept[~first[0][kept]]
            c1, c2 = np.flatnonzero(first[1]), np.flatnonzero(~first[1])
            if r1.size == c1.size and 0 < r1.size < kept.size:
                self.rows = np.concatenate([r1, r2])
                self.cols = np.concatenate([c1, c2])
                self.inverse = np.argsort(self.cols)
                self.k = r1.size
        for a in (self.drop, self.kept, self.rows, self.cols, self.inverse):
            if a is not None:
                a.flags.writeable = False  # plans are shared (_square_plan)

    def solve(self, M, y) -> tuple[np.ndarray, int]:
        """(z, LAPACK info) of the square system M[rows] z = y[rows]."""
        A, b = M[self.rows], y[self.rows]
        k = self.k
        if k:
            A = A[:, self.cols]  # the block first, in rows and columns
            if not np.any(A[:k, k:]):
                _, _, z1, info = _gesv(A[:k, :k], b[:k], overwrite_a=True)
                if info != 0:
                    return z1, info
                _, _, z2, info = _gesv(A[k:, k:], b[k:] - A[k:, :k] @ z1, overwrite_a=True)
                return np.concatenate([z1, z2])[self.inverse], info
            A, b = M[self.kept], y[self.kept]  # not closed: the whole system
        _, _, z, info = _gesv(A, b, overwrite_a=True, overwrite_b=False)
        return z, info


@lru_cache(maxsize=512)
def _square_plan(system: str, K0: int, K1: int, heavier: int,
                 tracer: int | None) -> _SquarePlan:
    """The square solve of a system of the solver with bases of K0 and K1 B-splines (kept,
    as the same sizes recur from solve to solve). ``system``:

    - "hcs" (rows: the weak forms of both species, the two normalizations, the energy;
      columns: phi_1, phi_2, zeta). Dropped: the last weak-form row (the tail B-spline's)
      of each species, which the others and the normalization of phi_i imply (the
      B-splines sum to 1, and the collisions conserve the number of each species: the sum
      of a species' rows vanishes).
    - "bc" (the B and C families, then their constraint rows) and "a" (one family and its
      constraint row). Dropped: one row per family, the last weak-form row of the species
      ``heavier`` (the larger m_i x_i), which the others and the constraint j_1 = -j_2
      imply (the collisions conserve the total momentum, in which the rows of species i
      weigh in proportion to m_i x_i: at x_i = 0 only the other species' rows are
      dependent). The first row would do in exact arithmetic, but the square system
      without it is ill-conditioned (condition 1e10 against 2e5 at x_1 = 1/2,
      m_1/m_2 = 2, elastic: residuals of 2e-7 instead of 1e-11).

    Where species ``tracer`` has x_i = 0, the block of equations that involves only its
    own unknowns is solved first: for "hcs" and "bc" the other species' rows and unknowns
    (the tracer's unknowns enter them with the factor x_i), for "a" the tracer's (the other
    species enters them with that factor: M_i X_j = -x_i J_ij[phi_i, X_j])."""
    n = K0 + K1
    last = (K0 - 1, n - 1)
    first = None
    if tracer is not None:
        h = 1 - tracer  # the other species: the host
        host = np.zeros(n, dtype=bool)
        host[(0, K0)[h]:(0, K0)[h] + (K0, K1)[h]] = True
        first = {"hcs": (np.concatenate([host, [h == 0, h == 1, True]]),
                         np.concatenate([host, [True]])),
                 "bc": (np.concatenate([host, host, [True, True]]),
                        np.concatenate([host, host])),
                 "a": (np.concatenate([~host, [False]]), ~host)}[system]
    if system == "hcs":
        return _SquarePlan((n + 3, n + 1), last, first)
    row = last[heavier]
    if system == "bc":
        return _SquarePlan((2 * n + 2, 2 * n), (row, n + row), first)
    return _SquarePlan((n + 1, n), (row,), first)


#: largest residual of a dropped row, relative (:func:`_solve_consistent`)
_DEPENDENCY_TOLERANCE = 1e-6
_gesv = scipy.linalg.lapack.get_lapack_funcs("gesv", dtype=np.float64)


def _size(u, zeta) -> float:
    """The magnitude of an HCS iterate (u_1, u_2, zeta)."""
    return max(float(np.max(np.abs(u[0]))), float(np.max(np.abs(u[1]))), abs(float(zeta)))


def _solve_normalized(M, y, plan: _SquarePlan):
    """Solution of a consistent system (rows normalized; :func:`_solve_consistent`) and its
    relative residual."""
    rs = np.linalg.norm(M, axis=1)
    rs[rs == 0] = 1.0
    z = _solve_consistent(M / rs[:, None], y / rs, plan)
    scale = max(float(np.max(np.abs(y / rs))), 1e-300)
    return z, float(np.max(np.abs((M @ z - y) / rs))) / scale


def _eigenvalues(a: np.ndarray, split: int) -> np.ndarray:
    """Eigenvalues of the two-species matrix ``a`` (species 1's rows and columns first, ``split``
    of them). Where one off-diagonal block is exactly zero (a tracer: its rows do not couple
    to the other species, or the other species' rows not to it), the matrix is block
    triangular and its eigenvalues are those of the two diagonal blocks, a quarter of the
    work for equal blocks (the dense eigenvalue problem is a quarter of a cached point)."""
    if not (np.any(a[:split, split:]) and np.any(a[split:, :split])):
        return np.concatenate([np.linalg.eigvals(a[:split, :split]),
                               np.linalg.eigvals(a[split:, split:])])
    return np.linalg.eigvals(a)


def _stability(op_a, gram, zeta, split) -> tuple[bool, bool]:
    """Stability of the A and of the (B, C) families from the eigenvalues a of gram^{-1} op_a.

    The (B, C) operator gram2^{-1} M needs no eigenvalues of its own. Its collision blocks
    (scaled by x_i) are similar to the A family's (diag(x_i) conjugation; block triangular,
    with the same diagonal blocks, at x_i = 0), its cooling terms differ from A's by
    (e_F - e_A) zeta gram, and the couplings are -zeta gram and (zeta/2) gram. So
    gram2^{-1} M = [[A - zeta, -zeta], [zeta/2, A + zeta/2]] in blocks that commute with
    A = gram^{-1} op_a, and its eigenvalues are the roots lambda of
    (a - zeta - lambda)(a + zeta/2 - lambda) + zeta^2/2 = 0: lambda = a and a - zeta/2.
    ``split``: the size of species 1's basis (:func:`_eigenvalues`)."""
    # gram is block diagonal (one Gram matrix per species)
    a = np.concatenate([np.linalg.solve(gram[:split, :split], op_a[:split]),
                        np.linalg.solve(gram[split:, split:], op_a[split:])])
    ev = _eigenvalues(a, split)
    return (_stable(ev, (-0.5 * zeta,)),
            _stable(np.concatenate([ev - 0.5 * zeta, ev]), (-0.5 * zeta, -zeta)))


def _stable(ev, momentum_rates) -> bool:
    """All eigenvalues ``ev`` have a positive real part, except the momentum modes
    (eigenvalues near ``momentum_rates``), which the constraint j_1 = -j_2 removes."""
    keep = np.ones(ev.size, dtype=bool)
    for rate in momentum_rates:
        k = np.argmin(np.where(keep, np.abs(ev - rate), np.inf))
        keep[k] = False
    return bool(np.all(ev[keep].real > 0))


def cutoff_change(a: ConvergedPoint, b: ConvergedPoint) -> float:
    """Largest relative change between two solutions of one point: D*, gamma_i, zeta* (over
    nu_0) relative to themselves; D_p*, D'* relative to max(abs(value), 10^-2 D*); Lambda to
    max(abs(value), 0.1); a_{2,i} to max(abs(value), 10^-2). Coefficients that are NaN in both
    (unstable) are skipped."""
    D = abs(b.D_star) if np.isfinite(b.D_star) else 1.0
    pairs = [(a.D_star, b.D_star, D), (a.D_p_star, b.D_p_star, max(abs(b.D_p_star), 1e-2 * D)),
             (a.D_prime_star, b.D_prime_star, max(abs(b.D_prime_star), 1e-2 * D)),
             (a.thermal_diffusion_factor, b.thermal_diffusion_factor,
              max(abs(b.thermal_diffusion_factor), 1e-1)),
             (a.gamma[0], b.gamma[0], b.gamma[0]), (a.gamma[1], b.gamma[1], b.gamma[1]),
             (a.zeta / a.nu0, b.zeta / b.nu0, 1.0),
             (a.a2[0], b.a2[0], max(abs(b.a2[0]), 1e-2)),
             (a.a2[1], b.a2[1], max(abs(b.a2[1]), 1e-2))]
    out = 0.0
    for u, w, scale in pairs:
        if np.isnan(u) and np.isnan(w):
            continue
        change = abs(u - w) / scale
        out = max(out, change if np.isfinite(change) else np.inf)
    return out


def solve_point(mixture: Mixture, level: int = DEFAULT_LEVEL) -> ConvergedPoint:
    """The converged HCS and diffusion coefficients of one scalar point (module docstring)."""
    if mixture.shape != ():
        raise ValueError("solve_point takes one parameter point (a scalar Mixture)")
    Resolution.level(level)  # validates
    d = int(mixture.dimension)
    if d not in (2, 3):
        raise ValueError(f"the converged solution is implemented for d = 2 and 3, got d = {d}")
    h_m = homogeneous_cooling_state(mixture)
    geom = pair_geometry(mixture, float(h_m.temperature_ratio))
    nu = nu_0(geom)
    gamma_m = geom.temperature
    zeta_m = float(h_m.zeta_star) * nu
    cutoffs = _first_cutoffs(geom, gamma_m, zeta_m)
    # Only the accepted solve's stability is judged (an eigenvalue problem per solve was a
    # sixth of a cached point's time). A point flagged in any way is widened again from the
    # same solves, each judged as it comes (a judged solve has NaN coefficients, which the
    # comparisons skip), so that it ends as a fully judged widening would.
    raw: list[ConvergedPoint] = []

    # Each wider range starts Newton's method from the solve before it (fitted): its HCS
    # then converges in 1-2 steps instead of 4-5 (_solve_on_grid).
    def unjudged(k, c):
        p = _solve_on_grid(geom, nu, gamma_m, zeta_m, c, level, judge=False,
                           start=raw[-1] if raw else None)
        raw.append(dataclasses.replace(p))  # untouched copy: the widening sets fields of p
        return p

    verdicts: dict[int, tuple[bool, bool]] = {}

    def judged(k, c):
        if k < len(raw):
            p = raw[k]
            _judge_stability(p, verdicts.get(k))
            return p
        p = _solve_on_grid(geom, nu, gamma_m, zeta_m, c, level, judge=True, start=raw[-1])
        raw.append(p)  # only its HCS starts the next
        return p

    p = _widen(unjudged, cutoffs)
    if not p.flags:
        verdicts[len(raw) - 1] = _judge_stability(p)
    if p.flags:
        p = _widen(judged, cutoffs)
    p.maxwellian_temperature_ratio = float(h_m.temperature_ratio)
    return p


def _widen(solve, cutoffs) -> ConvergedPoint:
    """``solve(k, cutoffs)`` on the first ranges (k = 0) and on ranges 1.5 times wider
    (k = 1, 2, ...) until two successive solutions agree (:func:`cutoff_change`)."""
    k = 0
    p = solve(k, cutoffs)
    while True:
        if max(cutoffs) >= MAX_CUTOFF:
            p.flags |= FLAG_NOT_CONVERGED
            break
        cutoffs = [min(MAX_CUTOFF, c * _GROWTH) for c in cutoffs]
        k += 1
        wider = solve(k, cutoffs)
        change = cutoff_change(p, wider)
        p = wider
        p.cutoff_change = change
        if change <= CUTOFF_TOLERANCE:
            break
    if p.flags & FLAG_NOT_CONVERGED:
        p.D_star = p.D_p_star = p.D_prime_star = p.thermal_diffusion_factor = np.nan
    return p


def _judge_stability(p: ConvergedPoint,
                     verdict: tuple[bool, bool] | None = None) -> tuple[bool, bool]:
    """Flags and NaN of an unstable normal solution (the Sonine tests' counterpart), and of a
    D* that is not positive, from ``p.stability_input`` (in place); ``verdict``: the
    (stable A, stable (B, C)) of this solve if already known. Returns the verdict."""
    if p.stability_input is None:
        raise ValueError("this solve's stability was judged already")
    op_a, gram, zeta, x1 = p.stability_input
    p.stability_input = None
    stable_a, stable_bc = (verdict if verdict is not None
                           else _stability(op_a, gram, zeta, p.bases[0].size))
    if not stable_bc:
        p.flags |= FLAG_UNSTABLE
    if not stable_a:
        p.flags |= FLAG_UNSTABLE_DIFFUSION
    if not stable_bc:
        p.D_p_star = p.D_prime_star = p.thermal_diffusion_factor = np.nan
        if 0 < x1 < 1:
            p.D_star = np.nan
    if not stable_a:
        p.D_star = p.thermal_diffusion_factor = np.nan
    if np.isfinite(p.D_star) and not p.D_star > 0:
        p.flags |= FLAG_NEGATIVE_D
        p.D_star = p.thermal_diffusion_factor = np.nan
    return stable_a, stable_bc


def _solve_on_grid(geom, nu, gamma_m, zeta_m, cutoffs, level,
                   judge: bool = True, start: ConvergedPoint | None = None) -> ConvergedPoint:
    """One solve on the speed ranges ``cutoffs``. Newton's method starts from ``start`` (the
    solve of the narrower ranges, fitted: :func:`_refit`) or, without it, from the
    Maxwellian HCS; with square steps (:func:`_solve_consistent`) the solution does not
    depend on the start beyond rounding (3e-12 relative on 14 points; with the least-squares
    steps of SOLVER_VERSION 2 it moved D* of the mu = 5 tracer of Fig. 3 by 2-3e-9,
    presumably through coefficients that minimum-norm steps hardly move). ``judge``: its
    stability judged (:func:`_judge_stability`), else left for the caller."""
    d = geom.dimension
    x, m = geom.x, geom.mass
    bases = _bases(geom, gamma_m, cutoffs, level)
    K = [b.size for b in bases]
    # the tables of the four ordered pairs (three each, computed and weighted): 2 x 3 x 8 bytes
    check_memory(48 * sum(K[i] ** 2 * K[j] for i in (0, 1) for j in (0, 1)),
                 f"the converged solution at resolution {level} (speed grids of {K[0]} and "
                 f"{K[1]} B-splines)",
                 "each resolution level needs about 8 times the memory of the level below")
    ops = _Operators(geom, bases, level)
    if start is None:
        u0 = tuple(b.fit(lambda v, i=i: (m[i] / (2 * np.pi * gamma_m[i])) ** (d / 2)
                         * np.exp(-m[i] * v * v / (2 * gamma_m[i]))) for i, b in enumerate(bases))
        zeta0 = zeta_m
    else:
        u0 = tuple(_refit(start.bases[i], start.phi[i], b) for i, b in enumerate(bases))
        zeta0 = start.zeta
    u, zeta, iters, res_hcs, ok = ops.solve_hcs(u0, zeta0, x, nu)
    flags = 0 if ok else FLAG_NOT_CONVERGED
    du, dzeta = ops.hcs_x_derivative(u, zeta, x)
    M, y, a_system, gram = ops.diffusion_systems(u, du, zeta, dzeta, x)
    n = gram.shape[0]
    z_bc, res_bc = _solve_normalized(M, y, ops.plan("bc", x))
    yb, yc = z_bc[:n], z_bc[n:]
    Ma, ya = a_system(yb, yc)
    za, res_a = _solve_normalized(Ma, ya, ops.plan("a", x))
    x1, x2 = x
    K0 = bases[0].size

    def moment(i, coef, power):
        o = ops.one[i]
        return float((o["v"] ** power * o["wV"]) @ (o["E"] @ coef))

    gam = tuple(m[i] * moment(i, u[i], 2) / d for i in (0, 1))
    dgam = tuple(m[i] * moment(i, du[i], 2) / d for i in (0, 1))
    a2, da2 = [], []
    for i in (0, 1):
        c4 = (m[i] / (2 * gam[i])) ** 2 * moment(i, u[i], 4)
        dc4 = (m[i] / 2) ** 2 * (moment(i, du[i], 4) / gam[i] ** 2
                                 - 2 * moment(i, u[i], 4) * dgam[i] / gam[i] ** 3)
        a2.append(4 * c4 / (d * (d + 2)) - 1)
        da2.append(4 * dc4 / (d * (d + 2)))
    flux = {fam: (ops.one[0]["energy"] @ z[:K0], ops.one[1]["energy"] @ z[K0:])
            for fam, z in (("A", za), ("B", yb), ("C", yc))}
    unit = m[0] * nu / d
    D = -unit * flux["A"][0]
    if x1 <= 0.5:
        Dp, Dq = (-unit * x1 * flux[f][0] for f in "BC")
        lam = -unit * flux["C"][0] / x2 / D
    else:  # j_2 = -j_1: m_1 x_1 int V.Y_1 = -m_2 x_2 int V.Y_2
        unit2 = m[1] * nu / d
        Dp, Dq = (unit2 * x2 * flux[f][1] for f in "BC")
        lam = unit2 * flux["C"][1] / x1 / D
    p = ConvergedPoint(
        bases=bases, phi=u, d_phi=du, zeta=float(zeta), d_zeta=float(dzeta), nu0=float(nu),
        gamma=gam, d_gamma=dgam, a2=(a2[0], a2[1]), d_a2=(da2[0], da2[1]), D_star=float(D),
        D_p_star=float(Dp), D_prime_star=float(Dq), thermal_diffusion_factor=float(lam),
        flags=flags, hcs_iterations=iters, hcs_residual=res_hcs,
        diffusion_residual=max(res_bc, res_a), cutoff_change=np.nan,
        cutoff=(bases[0].c_max, bases[1].c_max),
        # stability of the normal solution: the operators of the families without their
        # momentum modes, eigenvalues (e_F - (d+1)/2) zeta
        stability_input=(Ma[:n], gram, zeta, x1))
    if judge:
        _judge_stability(p)
    return p


def _refit(old: SpeedBasis, coef: np.ndarray, new: SpeedBasis) -> np.ndarray:
    """The function of ``coef`` in the basis ``old`` fitted in ``new`` (L2, weight v^{d-1}),
    zero beyond old's range. Where new extends old's knots (same spacing: the next speed
    range), the values at new's nodes inside old's range are old's at its own nodes, so
    nothing is evaluated anew."""
    v_old, v_new = old.nodes[0], new.nodes[0]
    if v_new.size >= v_old.size and np.allclose(v_new[:v_old.size], v_old, rtol=1e-12, atol=0):
        values = np.zeros(v_new.size)
        values[:v_old.size] = old.at_nodes[0] @ coef
        return new.fit_values(values)
    return new.fit(lambda v: old.design(np.minimum(v, old.v_max)) @ coef
                   * (v <= old.v_max))


def _hcs_of(points: list[ConvergedPoint], x1, shape, maxwellian) -> HomogeneousCoolingState:
    def col(f):
        return np.array([f(p) for p in points], dtype=float).reshape(shape)

    g1, g2 = col(lambda p: p.gamma[0]), col(lambda p: p.gamma[1])
    dg1, dg2 = col(lambda p: p.d_gamma[0]), col(lambda p: p.d_gamma[1])
    return HomogeneousCoolingState(
        temperature_ratio=g1 / g2,
        gamma_1=g1,
        gamma_2=g2,
        zeta_star=col(lambda p: p.zeta / p.nu0),
        dgamma_dx1=(dg1 * g2 - g1 * dg2) / g2 ** 2,
        d_x1_gamma_1=g1 + x1 * dg1,
        d_gamma_1_squared=2 * g1 * dg1,
        d_gamma_2_squared=2 * g2 * dg2,
        d_zeta_star=col(lambda p: p.d_zeta / p.nu0),
        a2_1=col(lambda p: p.a2[0]),
        a2_2=col(lambda p: p.a2[1]),
        d_a2_1=col(lambda p: p.d_a2[0]),
        d_a2_2=col(lambda p: p.d_a2[1]),
        maxwellian_temperature_ratio=np.broadcast_to(maxwellian, shape).copy(),
        d_gamma_1=dg1,
        d_gamma_2=dg2,
    )


def converged_solution(mixture: Mixture, level: int = DEFAULT_LEVEL, *,
                       progress=None) -> DiffusionCoefficients:
    """``D*, D_p*, D'*``, Lambda and the HCS of the converged solution, any Mixture shape.

    The method behind ``diffusion_coefficients(mixture, order="converged")`` (use that): the
    result type :class:`~granmix.theory.diffusion.DiffusionCoefficients` with ``order``
    ``"converged"``, ``reference`` ``"converged"`` and ``hcs`` the converged HCS (T_1/T_2,
    zeta*, a_{2,i} and their x_1-derivatives; ``maxwellian_temperature_ratio`` for
    comparison). Points are solved one by one (:func:`solve_point`); flags as for the
    Sonine solutions, plus FLAG_NOT_CONVERGED where the grid or Newton's method did not reach
    its tolerance (those coefficients are NaN). ``progress``, if given, is called as
    ``progress(done, total)`` after each point.
    """
    shape = mixture.shape
    flat = Mixture(*(np.reshape(v, -1) for v in mixture.as_dict().values()))
    points = []
    for k in range(flat.size):
        points.append(solve_point(flat[k], level))
        if progress is not None:
            progress(k + 1, flat.size)
    flags = np.array([p.flags for p in points], dtype=np.int64).reshape(shape)
    out = {k: np.array([getattr(p, k) for p in points], dtype=float).reshape(shape)
           for k in ("D_star", "D_p_star", "D_prime_star", "thermal_diffusion_factor")}
    # the Maxwellian HCS of every point, as solve_point found it
    maxwellian = np.array([p.maxwellian_temperature_ratio for p in points]).reshape(shape)
    hcs = _hcs_of(points, np.broadcast_to(mixture.x_1, shape), shape, maxwellian)
    if np.any(flags):
        warnings.warn(f"{int(np.count_nonzero(flags))} point(s) flagged in the converged "
                      "solution (see FLAG_MEANINGS); affected coefficients are NaN",
                      RuntimeWarning, stacklevel=2)
    return DiffusionCoefficients(
        mixture=mixture, order="converged", sonine={}, hcs=hcs, frequencies=None, flags=flags,
        reference="converged", **out)


def hcs_distributions(mixture: Mixture, c_max: float = 6.0, points: int = 241,
                      level: int = DEFAULT_LEVEL) -> dict[str, np.ndarray | float]:
    r"""The converged HCS distributions of one point, each in its species' own thermal speed.

    For species i, c = V/v_i with v_i = sqrt(2 T_i/m_i) (T_i the converged partial
    temperature) and :math:`\varphi_i(c) = v_i^d f_i^{(0)}(V)/n_i`, so that the Maxwellian at
    T_i is :math:`\varphi_M(c) = \pi^{-d/2} e^{-c^2}` for both species. Returns ``c``,
    ``phi_1``, ``phi_2``, ``maxwellian`` (arrays of ``points`` values on [0, c_max]) and the
    scalars ``temperature_ratio``, ``zeta_star``, ``a2_1``, ``a2_2``.
    """
    if mixture.shape != ():
        raise ValueError("hcs_distributions takes one parameter point (a scalar Mixture)")
    p = solve_point(mixture, level)
    d = int(mixture.dimension)
    m = pair_geometry(mixture, p.gamma[0] / p.gamma[1]).mass
    c = np.linspace(0.0, float(c_max), int(points))
    out: dict[str, np.ndarray | float] = {"c": c,
                                          "maxwellian": np.pi ** (-d / 2) * np.exp(-c * c)}
    for i in (0, 1):
        v_i = np.sqrt(2 * p.gamma[i] / m[i])
        out[f"phi_{i + 1}"] = v_i ** d * p.distribution(i, c * v_i)
    out.update(temperature_ratio=p.gamma[0] / p.gamma[1], zeta_star=p.zeta / p.nu0,
               a2_1=p.a2[0], a2_2=p.a2[1])
    return out
