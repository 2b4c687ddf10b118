r"""Collision integrals on a speed grid: cubic B-splines of speed and their weak-form tables.

The converged solution (:mod:`granmix.theory.converged`, docs/converged.md) represents every
isotropic function of species i (the HCS distribution phi_i) and every scalar factor h of a
vector function **V** h(V) (the Chapman-Enskog unknowns of eqs. 3.5-3.7) as a combination of
cubic B-splines B_a(v) of the speed on [0, v_max,i], uniform knots, clamped at both ends
(:class:`SpeedBasis`). Unlike a Sonine (polynomial times Maxwellian) basis, it follows any
smooth shape, the exponential high-energy tails of the HCS and of the Chapman-Enskog
solutions included, and it converges as the knots are refined.

All collision integrals are the weak-form tables of :mod:`granmix.quadrature._speed_kernels`
(T0 for J_ij[phi_i, phi_j] against isotropic test functions; T1a, T1b for the linearized
operator acting on a vector perturbation of particle 1 or of particle 2), by product Gauss
quadrature of the pre-collision pair (speeds v_1, v_2, their relative angle). For d = 3 the
impact direction is integrated exactly: the post-collision velocity lies on a sphere on which
the hard-sphere measure is uniform, which leaves a one-dimensional integral of a piecewise
polynomial (``_speed_kernels._sphere_gain``); for d = 2, and in the reference kernel
:func:`collision_tables`, by a Gauss rule. Every quadrature is refined together with the
knots (:class:`Resolution`), so that "doubling the resolution" refines everything at once.

``benchmarks/converged.py`` wraps the private ``_joint_tables`` to time the kernel's share of
a point (tests/test_architecture.py allows it).
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import astuple, dataclass
from fractions import Fraction
from functools import cache, cached_property, lru_cache
from math import pi

import numpy as np
from scipy.interpolate import BSpline
from scipy.linalg import cho_factor, cho_solve

from . import _speed_kernels
from .engine import sphere_area

__all__ = ["Resolution", "SpeedBasis", "unit_basis", "CollisionTables", "collision_tables",
           "pair_collision_tables", "reduced_pair_tables", "cached_tables", "scaled_tables",
           "table_key", "table_factors", "piece_coefficients", "TABLE_CACHE_BYTES",
           "clear_table_cache", "table_cache_info"]


@dataclass(frozen=True)
class Resolution:
    """Discretization of the converged solution; ``level`` doubles everything per step.

    intervals: knot intervals of each species' B-spline basis; outer: Gauss points per knot
    interval for the speed integrals; pair, impact, azimuth: Gauss points for the relative
    angle of the pair, the impact parameter and the azimuth of the impact direction (the last
    two unused by the d = 3 tables of the converged solution, which integrate the impact
    direction exactly).
    """

    intervals: int
    outer: int
    pair: int
    impact: int
    azimuth: int

    @classmethod
    def level(cls, level: int) -> Resolution:
        """Level 0 (the default of the converged solution): knots at 1/4 of the thermal speed
        (``theory.converged._BASE_SPACING``), 12 pair-angle nodes (48 for d = 2) and 12 x 12
        impact x azimuth nodes; each level doubles every count. For d = 3 the impact
        direction is integrated exactly (``_speed_kernels._sphere_gain``), so the impact and
        azimuth counts serve the d = 2 impact rule and the quadrature reference kernel only.

        Chosen by measurement, one rule refined at a time (docs/converged.md, "How the
        quadrature was chosen"). At x_1 = 0.5, m_1/m_2 = 2, sigma_1/sigma_2 = 5, alpha = 0.5 the
        earlier 8 pair x 9 x 9 impact nodes left D_p* and Lambda 2.7e-4 and 1.0e-4 off through
        the pair angle and 1.6e-4 and 6e-5 through the impact rule; with the exact impact
        integral, 12 -> 24 pair nodes changes them by 1.5e-6 and 9e-7. The knots at 1/3 of
        the thermal speed then still left D_p* 1.8e-4 off (level 0 -> 1); at 1/4 it is
        2.8e-6."""
        if isinstance(level, bool) or not isinstance(level, (int, np.integer)) or level < 0:
            raise ValueError(f"resolution level must be an integer >= 0, got {level!r}")
        f = 2 ** int(level)
        return cls(intervals=24 * f, outer=4, pair=12 * f, impact=12 * f, azimuth=12 * f)


def _merge_first_two(a: np.ndarray, axis: int) -> np.ndarray:
    """Sum entries 0 and 1 along ``axis``: from the clamped B-splines to the even basis."""
    a = np.moveaxis(a, axis, 0)
    return np.moveaxis(np.concatenate([a[:1] + a[1:2], a[2:]]), 0, axis)


@dataclass(frozen=True)
class SpeedBasis:
    """Cubic B-splines on uniform clamped knots of speed v in [0, v_max], made even.

    The first two clamped B-splines enter only as their sum, so that every function of the
    basis has zero slope at v = 0: a distribution of the velocity is a smooth even function of
    the speed, and without this the coefficient of the first B-spline, whose weight v^{d-1}
    vanishes at 0, would be left almost free (a spurious dip of phi at v = 0). ``size`` is
    the number of these basis functions (``intervals + 2``).

    ``scale`` is the thermal speed of the species used to place the grid (v = scale * c);
    ``c_max`` the cut-off in that unit. Outer quadrature: ``outer`` Gauss points per knot
    interval, weights including the radial measure v^{d-1} dv (times the area of the unit
    sphere in d dimensions gives dV).
    """

    dimension: int
    scale: float
    c_max: float
    intervals: int
    outer: int

    @property
    def v_max(self) -> float:
        return self.scale * self.c_max

    @property
    def h(self) -> float:
        return self.v_max / self.intervals

    @property
    def size(self) -> int:
        """Basis functions (the first two clamped B-splines merged)."""
        return self.intervals + 2

    @property
    def clamped_size(self) -> int:
        """Clamped B-splines on the knots (the kernel's indices)."""
        return self.intervals + 3

    @cached_property
    def knots(self) -> np.ndarray:
        inner = np.linspace(0.0, self.v_max, self.intervals + 1)
        return np.concatenate([[0.0] * 3, inner, [self.v_max] * 3])

    @cached_property
    def nodes(self) -> tuple[np.ndarray, np.ndarray]:
        """Outer Gauss nodes v_p and weights w_p v_p^{d-1} (radial measure)."""
        x, w = _gauss_legendre(self.outer)
        left = np.arange(self.intervals) * self.h
        v = (left[:, None] + 0.5 * self.h * (x[None, :] + 1)).ravel()
        wv = np.tile(0.5 * self.h * w, self.intervals) * v ** (self.dimension - 1)
        return v, wv

    @cached_property
    def sparse_values(self) -> tuple[np.ndarray, np.ndarray]:
        """(first index, 4 values) of the clamped B-splines at the outer nodes."""
        return _speed_kernels.basis_at(self.nodes[0], self.knots, self.h, self.intervals)

    def design(self, v: np.ndarray, derivative: int = 0) -> np.ndarray:
        """Dense matrix B_a^{(derivative)}(v) (rows: v, columns: a); zero beyond v_max."""
        v = np.asarray(v, dtype=float)
        inside = (v >= 0) & (v <= self.v_max)
        out = np.zeros((v.size, self.clamped_size))
        coef = np.eye(self.clamped_size)
        spline = BSpline(self.knots, coef, 3, extrapolate=False)
        if derivative:
            spline = spline.derivative(derivative)
        vals = spline(np.clip(v[inside], 0.0, self.v_max))
        out[inside] = np.nan_to_num(vals)
        return _merge_first_two(out, 1)

    @property
    def unit(self) -> SpeedBasis:
        """The same grid at unit scale (:func:`unit_basis`: one object per range and size,
        whose cached values every basis of that range and size reuses)."""
        if self.scale == 1.0:
            return self
        return unit_basis(self.dimension, float(self.c_max), self.intervals, self.outer)

    @cached_property
    def at_nodes(self) -> tuple[np.ndarray, np.ndarray]:
        """B_a(v_p) and B_a'(v_p) at the outer nodes (dense, read-only): those of the same
        grid at unit scale (:attr:`unit`), the slopes divided by ``scale``. They equal
        :meth:`design` to rounding (tested): the B-splines of uniform knots depend on
        v/scale only."""
        if self.scale == 1.0:
            return _values_at_nodes(self.nodes[0], self.knots)
        E, Ed = self.unit.at_nodes
        slope = Ed / self.scale
        slope.flags.writeable = False
        return E, slope

    @cached_property
    def fit_factor(self):
        """Cholesky factor of the L2 Gram matrix int B_a B_b v^{d-1} dv."""
        E, w = self.at_nodes[0], self.nodes[1]
        return cho_factor(E.T @ (w[:, None] * E))

    def integrate(self, values: np.ndarray) -> np.ndarray:
        """int F(V) dV of an isotropic F given at the outer nodes (last axis)."""
        return sphere_area(self.dimension) * (values @ self.nodes[1])

    def fit(self, function) -> np.ndarray:
        """B-spline coefficients of the L2 projection (weight v^{d-1}) of ``function(v)``."""
        return self.fit_values(function(self.nodes[0]))

    def fit_values(self, values: np.ndarray) -> np.ndarray:
        """B-spline coefficients of the L2 projection (weight v^{d-1}) of the function with
        ``values`` at the outer nodes. The Gram matrix int B_a B_b v^{d-1} dv is scale^d times
        that of the grid at unit scale (:attr:`unit`), whose Cholesky factor is computed once
        per range and size."""
        E, w = self.at_nodes[0], self.nodes[1]
        return cho_solve(self.unit.fit_factor, E.T @ (w * values)) / self.scale ** self.dimension


@cache
def _gauss_legendre(points: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [-1, 1] (read-only; numpy's leggauss once)."""
    x, w = np.polynomial.legendre.leggauss(points)
    x.flags.writeable = w.flags.writeable = False
    return x, w


def _values_at_nodes(v: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """B_a(v) and B_a'(v) of the even basis on the clamped knots t (read-only), from scipy's
    sparse design matrices, 2-3 times faster than :meth:`SpeedBasis.design` and the same
    numbers bit for bit (tested): B_a' = 3 B_{a-1,2}/(t_{a+3} - t_a)
    - 3 B_{a,2}/(t_{a+4} - t_{a+1}) in the quadratic B-splines of the inner knots, the
    coefficients and the order of the sum being those of scipy's ``BSpline.derivative``. The
    points v are inside (0, v_max)."""
    cubic = BSpline.design_matrix(v, t, 3).toarray()
    quad = BSpline.design_matrix(v, t[1:-1], 2).toarray()
    terms = quad * ((np.ones(1) * 3) / (t[4:-1] - t[1:-4]))[None, :]
    slope = np.zeros_like(cubic)
    slope[:, 1:] += terms
    slope[:, :-1] -= terms
    out = _merge_first_two(cubic, 1), _merge_first_two(slope, 1)
    for a in out:
        a.flags.writeable = False
    return out


@lru_cache(maxsize=32)
def unit_basis(dimension: int, c_max: float, intervals: int, outer: int) -> SpeedBasis:
    """The basis of a range and size at unit scale, one object kept per grid so that its
    cached values (:attr:`SpeedBasis.at_nodes`, :attr:`SpeedBasis.fit_factor`, and the
    converged solution's one-particle matrices) serve every basis of that range and size:
    each solve of the converged solution builds new bases, at scales that change from point
    to point. At most 32 are kept, about 2 MB each at the largest range of level 0."""
    return SpeedBasis(dimension, 1.0, c_max, intervals, outer)


@dataclass(frozen=True)
class CollisionTables:
    """Weak-form tables of J_ij for one ordered pair (arrays (K_i, K_j, K_i): trial on
    particle 1, trial on particle 2, test), in units of sigma_ij = 1 (multiply by
    sigma_ij^{d-1}) and unit densities: t0 (isotropic), t1a (vector perturbation of
    particle 1), t1b (vector perturbation of particle 2), as in :mod:`._speed_kernels`."""

    t0: np.ndarray
    t1a: np.ndarray
    t1b: np.ndarray


#: d = 2 has no azimuth (two impact sides), so its pair angle, where the integrand is least
#: smooth (g = |v_1 - v_2| at theta = 0), gets this many times more nodes at the same cost
_PAIR_FACTOR_2D = 4


def _angular_rules(d: int, res: Resolution):
    x, w = np.polynomial.legendre.leggauss(res.pair * (_PAIR_FACTOR_2D if d == 2 else 1))
    pair_x, pair_w = 0.5 * (x + 1), 0.5 * w
    xs, ws = np.polynomial.legendre.leggauss(res.impact)
    if d == 3:
        s = 0.5 * (xs + 1)
        sig_s, sig_c, sig_w = s, np.sqrt(1 - s * s), 0.5 * ws
        xf, wf = np.polynomial.legendre.leggauss(res.azimuth)
        phi_c = np.cos(0.5 * pi * (xf + 1))
        phi_w = 2 * (0.5 * pi * wf)  # [0, pi], twice (the azimuth is symmetric)
    else:
        chi = 0.25 * pi * (xs + 1)
        sig_s, sig_c, sig_w = np.cos(chi), np.sin(chi), 0.25 * pi * ws
        phi_c, phi_w = np.array([1.0, -1.0]), np.array([1.0, 1.0])
    return pair_x, pair_w, sig_s, sig_c, sig_w, phi_c, phi_w


def collision_tables(kappa: float, basis_i: SpeedBasis, basis_j: SpeedBasis,
                     resolution: Resolution) -> CollisionTables:
    """The three weak-form tables of J_ij (kappa = mu_ji (1 + alpha_ij)) on the two bases."""
    d = basis_i.dimension
    if d not in (2, 3) or basis_j.dimension != d:
        raise ValueError(f"the speed-grid tables are implemented for d = 2 and 3, got {d}")
    v1, w1 = basis_i.nodes
    v2, w2 = basis_j.nodes
    idx1, val1 = basis_i.sparse_values
    idx2, val2 = basis_j.sparse_values
    rules = _angular_rules(d, resolution)
    tables = _speed_kernels.pair_tables(
        d, float(kappa), v1, w1, idx1, val1, basis_i.clamped_size, v2, w2, idx2, val2,
        basis_j.clamped_size, basis_i.knots, basis_i.h, basis_i.intervals, *rules)
    factor = sphere_area(d) * sphere_area(d - 1)
    even = []
    for t in tables:  # to the even bases: merge the first two indices of every axis
        for axis in range(3):
            t = _merge_first_two(t, axis)
        even.append(t * factor)
    return CollisionTables(*even)


# ------------------------------------------------------------------ both ordered pairs at once


def _exact_bspline(knots, i, k, x):
    """B-spline i of degree k on ``knots`` at x (Fractions, Cox-de Boor, 0/0 = 0)."""
    if k == 0:
        return Fraction(1) if knots[i] <= x < knots[i + 1] else Fraction(0)
    out = Fraction(0)
    if knots[i + k] != knots[i]:
        out += (x - knots[i]) / (knots[i + k] - knots[i]) * _exact_bspline(knots, i, k - 1, x)
    if knots[i + k + 1] != knots[i + 1]:
        out += ((knots[i + k + 1] - x) / (knots[i + k + 1] - knots[i + 1])
                * _exact_bspline(knots, i + 1, k - 1, x))
    return out


def _exact_pieces(knots, j):
    """Coefficients [e, r] of t^e (t = x - j) of B-spline j + r on knot interval j, exactly
    (interpolation at four interior points, solved in Fractions), rounded once."""
    ts = [Fraction(r, 5) for r in (1, 2, 3, 4)]
    out = []
    for r in range(4):
        rows = [[t ** e for e in range(4)] + [_exact_bspline(knots, j + r, 3, j + t)]
                for t in ts]
        for c in range(4):  # Gauss-Jordan on the Vandermonde system
            piv = next(k for k in range(c, 4) if rows[k][c] != 0)
            rows[c], rows[piv] = rows[piv], rows[c]
            rows[c] = [e / rows[c][c] for e in rows[c]]
            for k in range(4):
                if k != c and rows[k][c] != 0:
                    rows[k] = [a - rows[k][c] * b for a, b in zip(rows[k], rows[c])]
        out.append([float(rows[e][4]) for e in range(4)])
    return [list(c) for c in zip(*out)]


@cache
def piece_coefficients(intervals: int) -> np.ndarray:
    """Polynomial pieces of the clamped cubic B-splines on ``intervals`` uniform knot
    intervals, (intervals, 4, 4): ``[j, e, r]`` is the coefficient of t^e, t = x/h - j, of
    B-spline j + r on interval j. Exact rationals rounded once; independent of the spacing h.
    Used by the kernel instead of Cox-de Boor's recursion (no division)."""
    n = int(intervals)
    knots = [Fraction(0)] * 3 + [Fraction(k) for k in range(n + 1)] + [Fraction(n)] * 3
    out = np.empty((n, 4, 4))
    if n >= 7:  # intervals 3 .. n - 4 are interior: all the same uniform pieces
        for j in (0, 1, 2, 3, n - 3, n - 2, n - 1):
            out[j] = _exact_pieces(knots, j)
        out[4:n - 3] = out[3]
    else:
        for j in range(n):
            out[j] = _exact_pieces(knots, j)
    out.setflags(write=False)
    return out


def _kernel_basis(basis: SpeedBasis):
    v, w = basis.nodes
    idx, val = basis.sparse_values
    return (v, w, idx, val, basis.clamped_size, basis.h, basis.intervals,
            piece_coefficients(basis.intervals))


def _even(tables, d):
    factor = sphere_area(d) * sphere_area(d - 1)
    even = []
    for t in tables:  # to the even bases: merge the first two indices of every axis
        for axis in range(3):
            t = _merge_first_two(t, axis)
        t = t * factor
        t.setflags(write=False)
        even.append(t)
    return CollisionTables(*even)


def _joint_tables(kappa_ij: float, kappa_ji: float, basis_i: SpeedBasis, basis_j: SpeedBasis,
                  resolution: Resolution, exact: bool | None = None
                  ) -> tuple[CollisionTables, CollisionTables]:
    """Both ordered pairs' tables, one kernel pass. ``exact`` (default: d = 3): the impact
    direction integrated exactly (d = 3 only); False: by the impact x azimuth rule, as
    :func:`collision_tables` (the reference the tests compare with)."""
    d = basis_i.dimension
    if d not in (2, 3) or basis_j.dimension != d:
        raise ValueError(f"the speed-grid tables are implemented for d = 2 and 3, got {d}")
    if exact is None:
        exact = d == 3
    if exact and d != 3:
        raise ValueError("the exact impact-direction integral is implemented for d = 3")
    same = basis_i == basis_j and kappa_ij == kappa_ji
    raw = _speed_kernels.joint_pair_tables(
        d, same, bool(exact), float(kappa_ij), float(kappa_ji), *_kernel_basis(basis_i),
        *_kernel_basis(basis_j), *_angular_rules(d, resolution))
    t_ij = _even(raw[:3], d)
    return t_ij, (t_ij if same else _even(raw[3:], d))


#: bound of the in-memory cache of collision tables (bytes; least recently used entries go
#: first). 0 switches the cache off. :func:`clear_table_cache` empties it.
TABLE_CACHE_BYTES = 256 * 2**20

_cache: OrderedDict = OrderedDict()
_cache_lock = threading.Lock()
_cache_state = {"bytes": 0, "hits": 0, "misses": 0}


def clear_table_cache() -> None:
    """Empty the table cache (and reset its counters)."""
    with _cache_lock:
        _cache.clear()
        _cache_state.update(bytes=0, hits=0, misses=0)


def table_cache_info() -> dict:
    """entries, bytes, hits, misses of the table cache, and its bound ``limit``."""
    with _cache_lock:
        return dict(entries=len(_cache), limit=TABLE_CACHE_BYTES, **_cache_state)


def _nbytes(pair) -> int:
    """Bytes of the arrays of a cache entry (a set of tables returned twice counts once)."""
    return sum(t.nbytes for tables in {id(o): o for o in pair}.values()
               for t in (tables.t0, tables.t1a, tables.t1b))


def table_key(kappa_ij: float, kappa_ji: float, basis_i: SpeedBasis, basis_j: SpeedBasis,
              resolution: Resolution) -> tuple:
    """The cache key of a pair's tables in reduced units (speeds over basis_i's scale):
    exact floats of everything the reduced tables depend on."""
    return (basis_i.dimension, float(kappa_ij), float(kappa_ji),
            float(basis_j.scale / basis_i.scale), float(basis_i.c_max), basis_i.intervals,
            float(basis_j.c_max), basis_j.intervals, basis_i.outer, basis_j.outer,
            astuple(resolution))


def cached_tables(key: tuple) -> tuple[CollisionTables, CollisionTables] | None:
    """The cache entry of ``key`` (:func:`table_key`; counted as a hit), or None."""
    with _cache_lock:
        hit = _cache.get(key)
        if hit is not None:
            _cache.move_to_end(key)
            _cache_state["hits"] += 1
        return hit


def reduced_pair_tables(kappa_ij: float, kappa_ji: float, basis_i: SpeedBasis,
                        basis_j: SpeedBasis, resolution: Resolution
                        ) -> tuple[CollisionTables, CollisionTables]:
    """The tables of (i, j) and (j, i) in reduced units: both bases scaled by 1/basis_i.scale
    (species i's grid in units of its own scale, species j's at the ratio of the scales).
    From the cache when they are there (read-only arrays, the same objects each time), else
    computed (one kernel pass for both ordered pairs) and stored. :func:`scaled_tables`
    gives the tables of the actual bases."""
    key = table_key(kappa_ij, kappa_ji, basis_i, basis_j, resolution)
    hit = cached_tables(key)
    if hit is not None:
        return hit
    with _cache_lock:
        _cache_state["misses"] += 1
    d = basis_i.dimension
    ri = SpeedBasis(d, 1.0, basis_i.c_max, basis_i.intervals, basis_i.outer)
    rj = SpeedBasis(d, key[3], basis_j.c_max, basis_j.intervals, basis_j.outer)
    out = _joint_tables(kappa_ij, kappa_ji, ri, rj, resolution)
    size = _nbytes(out)
    limit = TABLE_CACHE_BYTES
    with _cache_lock:
        if size <= limit and key not in _cache:
            _cache[key] = out
            _cache_state["bytes"] += size
        while _cache_state["bytes"] > limit and _cache:
            _cache_state["bytes"] -= _nbytes(_cache.popitem(last=False)[1])
    return out


def scaled_tables(reduced: CollisionTables, scale: float, dimension: int,
                  weight: float = 1.0) -> CollisionTables:
    """``weight`` times the tables of bases ``scale`` times the reduced ones: velocities
    scaled by lambda multiply T0 by lambda^(2d+1) and T1a, T1b by lambda^(2d+3) (the two
    speed measures, sigma . g, and the v.v' of the vector tables). New arrays."""
    w0, w1 = table_factors(scale, dimension, weight)
    return CollisionTables(w0 * reduced.t0, w1 * reduced.t1a, w1 * reduced.t1b)


def table_factors(scale: float, dimension: int, weight: float = 1.0) -> tuple[float, float]:
    """The factors of :func:`scaled_tables`: (of T0, of T1a and T1b)."""
    d = dimension
    return weight * scale ** (2 * d + 1), weight * scale ** (2 * d + 3)


def pair_collision_tables(kappa_ij: float, kappa_ji: float, basis_i: SpeedBasis,
                          basis_j: SpeedBasis, resolution: Resolution, weight: float = 1.0
                          ) -> tuple[CollisionTables, CollisionTables]:
    """The tables of J_ij and J_ji (kappa_ij = mu_ji (1 + alpha_ij), kappa_ji = mu_ij
    (1 + alpha_ij)), times ``weight``, through the cache (:func:`reduced_pair_tables`). For
    i = j pass the same basis twice and kappa_ij = kappa_ji: the one table set is returned
    twice. The same values as :func:`collision_tables` of each ordered pair, to rounding."""
    red = reduced_pair_tables(kappa_ij, kappa_ji, basis_i, basis_j, resolution)
    d = basis_i.dimension
    t_ij = scaled_tables(red[0], basis_i.scale, d, weight)
    t_ji = t_ij if red[1] is red[0] else scaled_tables(red[1], basis_i.scale, d, weight)
    return t_ij, t_ji
