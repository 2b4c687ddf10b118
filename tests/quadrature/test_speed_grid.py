"""Weak-form collision tables on the B-spline speed grid (granmix.quadrature.speed_grid)."""

from math import gamma

import numpy as np
import pytest

from granmix.quadrature.engine import sphere_area
from granmix.quadrature.speed_grid import Resolution, SpeedBasis, collision_tables


def _maxwellian(d, m, T=1.0):
    return lambda v: (m / (2 * np.pi * T)) ** (d / 2) * np.exp(-m * v * v / (2 * T))


def _tables(kappa, kappa_other, basis_i, basis_j, res, method):
    """The tables of (i, j): the per-ordered-pair quadrature kernel, or the joint kernel with
    the impact direction integrated exactly (d = 3, what the converged solution uses)."""
    if method == "quadrature":
        return collision_tables(kappa, basis_i, basis_j, res)
    from granmix.quadrature import speed_grid
    return speed_grid._joint_tables(kappa, kappa_other, basis_i, basis_j, res, exact=True)[0]


@pytest.mark.parametrize("d, method", [(2, "quadrature"), (3, "quadrature"), (3, "exact")])
def test_tables_conserve_number_and_give_the_maxwellian_cooling_rate(d, method):
    """One species, unit density, sigma = m = T = 1: sum_k of the isotropic table is the
    number balance (zero for any distribution), and the energy loss of a Maxwellian is the
    closed form zeta = 2 pi^{(d-1)/2} (1 - alpha^2)/(d Gamma(d/2)) sqrt(T/m)."""
    res = Resolution.level(0)
    basis = SpeedBasis(d, np.sqrt(2.0), 7.0, res.intervals, res.outer)
    u = basis.fit(_maxwellian(d, 1.0))
    alpha = 0.5
    kappa = 0.5 * (1 + alpha)
    t = _tables(kappa, kappa, basis, basis, res, method)
    W = np.einsum("abk,a,b->k", t.t0, u, u)  # int psi_k J[f, f]
    assert abs(W.sum()) < 1e-12
    energy = basis.fit(lambda v: v * v)  # v^2 = sum_k e_k psi_k on the grid
    zeta = -(energy @ W) / d
    exact = 2 * np.pi ** ((d - 1) / 2) * (1 - alpha**2) / (d * gamma(d / 2))
    assert zeta == pytest.approx(exact, rel=1e-6)


@pytest.mark.parametrize("method", ["quadrature", "exact"])
def test_elastic_tables_conserve_momentum_and_energy_of_a_pair(method):
    """Elastic unlike pair (m_1 = 1/4, m_2 = 3/4): the energy balance of J_12 + J_21 vanishes
    for any pair of distributions, and so does the momentum balance of a vector perturbation
    (tables t1a of (1,2) against t1b of (2,1))."""
    d = 3
    res = Resolution.level(0)
    m = (0.25, 0.75)
    bases = [SpeedBasis(d, np.sqrt(2 / mi), 7.0, res.intervals, res.outer) for mi in m]
    kappa = {(0, 1): m[1] / sum(m) * 2, (1, 0): m[0] / sum(m) * 2}
    t12 = _tables(kappa[0, 1], kappa[1, 0], bases[0], bases[1], res, method)
    t21 = _tables(kappa[1, 0], kappa[0, 1], bases[1], bases[0], res, method)
    f = [b.fit(_maxwellian(d, mi, T)) for b, mi, T in zip(bases, m, (1.3, 0.8))]
    e = [b.fit(lambda v: v * v) for b in bases]
    gain_1 = m[0] * e[0] @ np.einsum("abk,a,b->k", t12.t0, f[0], f[1])
    gain_2 = m[1] * e[1] @ np.einsum("abk,a,b->k", t21.t0, f[1], f[0])
    assert abs(gain_1) > 1e-2  # the two temperatures differ: energy flows
    assert gain_1 + gain_2 == pytest.approx(0.0, abs=1e-8 * abs(gain_1))
    # momentum: a vector perturbation V h(V) of species 1 (h = its Maxwellian) colliding
    # with species 2; the test function m_i (constant, sum of the B-splines)
    one = [np.ones(b.size) for b in bases]
    p_1 = m[0] * one[0] @ np.einsum("abk,a,b->k", t12.t1a, f[0], f[1])
    p_2 = m[1] * one[1] @ np.einsum("abk,a,b->k", t21.t1b, f[1], f[0])
    assert abs(p_1) > 1e-2
    assert p_1 + p_2 == pytest.approx(0.0, abs=1e-7 * abs(p_1))


def test_resolution_levels_double_every_count_and_refuse_bad_levels():
    a, b = Resolution.level(0), Resolution.level(1)
    assert (b.intervals, b.pair, b.impact, b.azimuth) == (2 * a.intervals, 2 * a.pair,
                                                          2 * a.impact, 2 * a.azimuth)
    for bad in (-1, 1.5, True, "1"):
        with pytest.raises(ValueError, match="resolution level"):
            Resolution.level(bad)


def test_sphere_area():
    assert sphere_area(1) == pytest.approx(2.0)
    assert sphere_area(2) == pytest.approx(2 * np.pi)
    assert sphere_area(3) == pytest.approx(4 * np.pi)


# ------------------------------------------------------------------ joint kernel and cache

from granmix.quadrature import _speed_kernels, speed_grid  # noqa: E402
from granmix.quadrature.speed_grid import (  # noqa: E402
    pair_collision_tables,
    piece_coefficients,
    reduced_pair_tables,
)

_SMALL = Resolution(intervals=6, outer=2, pair=3, impact=3, azimuth=3)


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def _fields(t):
    return (t.t0, t.t1a, t.t1b)


def test_piece_coefficients_are_the_b_splines():
    """The kernel's polynomial pieces equal Cox-de Boor's values (clamped ends included)."""
    for n in (1, 3, 6, 7, 12):
        b = SpeedBasis(3, 1.3, 7.0, n, 4)
        x = np.linspace(0.0, b.v_max * (1 - 1e-12), 503)
        idx, val = _speed_kernels.basis_at(x, b.knots, b.h, n)
        c = piece_coefficients(n)
        y = x / b.h
        j = np.minimum(y.astype(int), n - 1)
        t = y - j
        pieces = sum(c[j, e, :] * t[:, None] ** e for e in range(4))
        assert np.array_equal(j, idx)
        assert np.max(np.abs(pieces - val)) < 1e-14


@pytest.mark.parametrize("d", [2, 3])
def test_joint_kernel_reproduces_the_tables_of_each_ordered_pair(d):
    """One pass over the pair quadrature gives T_ij and T_ji (unlike species, different
    grids and kappas) and, for i = j, T_ii from the node pairs p <= q only: the tables of the
    per-ordered-pair kernel to rounding."""
    bi = SpeedBasis(d, 1.0, 5.0, 6, 2)
    bj = SpeedBasis(d, 0.6, 6.0, 7, 2)
    for kij, kji, b1, b2 in ((0.8, 0.7, bi, bj), (0.75, 0.75, bi, bi)):
        t_ij, t_ji = speed_grid._joint_tables(kij, kji, b1, b2, _SMALL, exact=False)
        ref_ij = collision_tables(kij, b1, b2, _SMALL)
        ref_ji = collision_tables(kji, b2, b1, _SMALL)
        for new, ref in zip(_fields(t_ij) + _fields(t_ji), _fields(ref_ij) + _fields(ref_ji)):
            assert new.shape == ref.shape
            assert _rel(new, ref) < 1e-12
        if b1 is b2:
            assert t_ji is t_ij


@pytest.mark.parametrize("d", [2, 3])
def test_tables_scale_with_the_speeds(d):
    """Speeds scaled by lambda: T0 times lambda^(2d+1), T1a and T1b times lambda^(2d+3)."""
    lam = 1.7
    bi, bj = SpeedBasis(d, 1.0, 5.0, 6, 2), SpeedBasis(d, 0.6, 6.0, 7, 2)
    ci, cj = SpeedBasis(d, lam, 5.0, 6, 2), SpeedBasis(d, lam * 0.6, 6.0, 7, 2)
    a = collision_tables(0.8, bi, bj, _SMALL)
    b = collision_tables(0.8, ci, cj, _SMALL)
    assert _rel(b.t0, lam ** (2 * d + 1) * a.t0) < 1e-13
    assert _rel(b.t1a, lam ** (2 * d + 3) * a.t1a) < 1e-13
    assert _rel(b.t1b, lam ** (2 * d + 3) * a.t1b) < 1e-13
    # the cached path (reduced units, then scaled) gives the tables of the joint kernel on
    # the actual bases (the exact impact integral for d = 3), which scale the same way
    speed_grid.clear_table_cache()
    t_ij, t_ji = pair_collision_tables(0.8, 0.7, ci, cj, _SMALL, weight=2.0)
    ref = speed_grid._joint_tables(0.8, 0.7, ci, cj, _SMALL)
    unscaled = speed_grid._joint_tables(0.8, 0.7, bi, bj, _SMALL)
    for new, r, u in zip(_fields(t_ij) + _fields(t_ji), _fields(ref[0]) + _fields(ref[1]),
                         _fields(unscaled[0]) + _fields(unscaled[1])):
        assert _rel(new, 2.0 * r) < 1e-12
        power = 2 * d + 1 if u is unscaled[0].t0 or u is unscaled[1].t0 else 2 * d + 3
        assert _rel(r, lam ** power * u) < 1e-12


def _brute_sphere_gain(v1, v2, kappa, basis, n):
    """int d sigma Theta(sigma.g)(sigma.g) [psi_k, (v1.v1') psi_k, (v2.v1') psi_k](v1') by a
    product Gauss rule of n x 2n nodes in (sigma.g-hat, azimuth)."""
    g = v1 - v2
    gh = g / np.linalg.norm(g)
    e1 = np.cross(gh, [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(gh, e1)
    xs, ws = np.polynomial.legendre.leggauss(n)
    xf, wf = np.polynomial.legendre.leggauss(2 * n)
    s, phi = np.meshgrid(0.5 * (xs + 1), np.pi * (xf + 1), indexing="ij")
    w = np.outer(0.5 * ws, np.pi * wf)
    sig = (s[..., None] * gh + np.sqrt(1 - s * s)[..., None]
           * (np.cos(phi)[..., None] * e1 + np.sin(phi)[..., None] * e2))
    sg = sig @ g
    vp = v1 - kappa * sg[..., None] * sig
    r = np.linalg.norm(vp, axis=-1).ravel()
    keep = r < basis.v_max
    idx, val = _speed_kernels.basis_at(r[keep], basis.knots, basis.h, basis.intervals)
    out = np.zeros((3, basis.clamped_size))
    for f, factor in enumerate((np.ones_like(r), (vp @ v1).ravel(), (vp @ v2).ravel())):
        wk = (w * sg).ravel()[keep] * factor[keep]
        for q in range(4):
            np.add.at(out[f], idx + q, wk * val[:, q])
    return out


@pytest.mark.parametrize("intervals, v_max, n, tol", [(1, 50.0, 40, 1e-13), (5, 3.0, 600, 1e-8)])
def test_exact_impact_integral_equals_its_quadrature(intervals, v_max, n, tol):
    """The exact impact-direction integral of the d = 3 gain (the sphere of post-collision
    velocities) against a direct product rule over sigma: to rounding where the integrand is
    smooth (one knot interval, no cut-off), to the rule's accuracy across knots."""
    basis = SpeedBasis(3, 1.0, v_max, intervals, 2)
    coef = piece_coefficients(intervals)
    h = basis.h
    for a, b, theta, kappa in ((1.0, 0.7, 1.1, 0.8), (0.5, 1.3, 2.5, 1.6), (1.2, 1.1, 0.2, 0.3)):
        v1 = np.array([0.0, 0.0, a])
        v2 = b * np.array([np.sin(theta), 0.0, np.cos(theta)])
        g = float(np.linalg.norm(v1 - v2))
        dot12 = float(v1 @ v2)
        loc = [np.zeros(basis.clamped_size) for _ in range(3)]
        _speed_kernels._sphere_gain(a * a, dot12, b * b, g, (a * a - dot12) / g, kappa, 1.0,
                                    h, 1.0 / h, intervals, coef, basis.v_max,
                                    _speed_kernels._GAUSS4_X, _speed_kernels._GAUSS4_W,
                                    np.empty(4), *loc)
        ref = _brute_sphere_gain(v1, v2, kappa, basis, n)
        for new, r in zip(loc, ref):
            assert _rel(new, r) < tol


def test_exact_tables_are_the_limit_of_the_impact_quadrature():
    """The joint kernel's exact impact integral against its impact x azimuth rule: the rule
    approaches it as its nodes grow (B-spline kinks make the approach slow)."""
    bi = SpeedBasis(3, 1.0, 5.0, 6, 2)
    bj = SpeedBasis(3, 0.6, 6.0, 7, 2)
    exact = speed_grid._joint_tables(0.8, 0.7, bi, bj, _SMALL, exact=True)
    errors = []
    for n in (6, 24, 96):
        res = Resolution(intervals=6, outer=2, pair=3, impact=n, azimuth=n)
        quad = speed_grid._joint_tables(0.8, 0.7, bi, bj, res, exact=False)
        errors.append(max(_rel(a, b) for a, b in zip(_fields(quad[0]) + _fields(quad[1]),
                                                     _fields(exact[0]) + _fields(exact[1]))))
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-3
    with pytest.raises(ValueError, match="d = 3"):
        speed_grid._joint_tables(0.8, 0.7, SpeedBasis(2, 1.0, 5.0, 6, 2),
                                 SpeedBasis(2, 0.6, 6.0, 7, 2), _SMALL, exact=True)


def test_table_cache_returns_the_same_arrays_and_respects_its_bound(monkeypatch):
    speed_grid.clear_table_cache()
    d = 3
    b1, b2 = SpeedBasis(d, 1.3, 5.0, 6, 2), SpeedBasis(d, 0.9, 6.0, 7, 2)
    first = reduced_pair_tables(0.8, 0.7, b1, b2, _SMALL)
    info = speed_grid.table_cache_info()
    assert (info["entries"], info["misses"], info["hits"]) == (1, 1, 0)
    size = info["bytes"]
    assert size == sum(t.nbytes for tab in first for t in _fields(tab))
    # the same reduced problem at another scale: a hit, the very same (read-only) arrays
    again = reduced_pair_tables(0.8, 0.7, SpeedBasis(d, 2.6, 5.0, 6, 2),
                                SpeedBasis(d, 1.8, 6.0, 7, 2), _SMALL)
    assert speed_grid.table_cache_info()["hits"] == 1
    for a, b in zip(first, again):
        for x, y in zip(_fields(a), _fields(b)):
            assert x is y and not x.flags.writeable
    # the bound: room for one entry of this size only; the least recently used goes
    monkeypatch.setattr(speed_grid, "TABLE_CACHE_BYTES", int(1.5 * size))
    reduced_pair_tables(0.8, 0.6, b1, b2, _SMALL)
    info = speed_grid.table_cache_info()
    assert info["entries"] == 1 and info["bytes"] <= int(1.5 * size)
    reduced_pair_tables(0.8, 0.7, b1, b2, _SMALL)  # evicted: computed again
    assert speed_grid.table_cache_info()["misses"] == 3
    monkeypatch.setattr(speed_grid, "TABLE_CACHE_BYTES", size // 2)  # too big to keep
    reduced_pair_tables(0.9, 0.7, b1, b2, _SMALL)
    info = speed_grid.table_cache_info()
    assert (info["entries"], info["bytes"]) == (0, 0)
    speed_grid.clear_table_cache()
    assert speed_grid.table_cache_info()["entries"] == 0


@pytest.mark.parametrize("d", [2, 3])
def test_basis_at_the_nodes_is_the_design_matrix(d):
    """SpeedBasis.at_nodes (scipy's sparse design matrices and the derivative formula) gives
    the numbers of SpeedBasis.design (dense BSpline evaluation): bit for bit at unit scale,
    where it evaluates them itself, and to rounding at other scales, where it reuses the
    unit-scale values of the same grid. A second basis of the same range and size reuses
    them (the same read-only array)."""
    for scale, c_max, intervals, outer in ((1.0, 6.5, 26, 4), (0.3, 6.5, 26, 4),
                                           (1.0, 13.25, 53, 4), (1.7, 9.75, 39, 8),
                                           (2.9, 40.0, 160, 4)):
        b = SpeedBasis(d, scale, c_max, intervals, outer)
        v = b.nodes[0]
        E, Ed = b.at_nodes
        assert not E.flags.writeable and not Ed.flags.writeable
        if scale == 1.0:
            np.testing.assert_array_equal(E, b.design(v))
            np.testing.assert_array_equal(Ed, b.design(v, 1))
        else:
            # rounding of the local coordinate (v - t_a)/h, up to v_max/h = intervals eps
            np.testing.assert_allclose(E, b.design(v), rtol=0, atol=1e-13)
            np.testing.assert_allclose(Ed * scale, b.design(v, 1) * scale, rtol=0, atol=2e-12)
            again = SpeedBasis(d, 2 * scale, c_max, intervals, outer)
            assert again.at_nodes[0] is E
            np.testing.assert_allclose(again.at_nodes[1] * 2, Ed, rtol=1e-15, atol=0)
