"""Weak-form collision tables on the B-spline speed grid (granmix.quadrature.speed_grid)."""

from math import gamma

import numpy as np
import pytest

from granmix.quadrature.engine import sphere_area
from granmix.quadrature.speed_grid import Resolution, SpeedBasis, collision_tables


def _maxwellian(d, m, T=1.0):
    return lambda v: (m / (2 * np.pi * T)) ** (d / 2) * np.exp(-m * v * v / (2 * T))


@pytest.mark.parametrize("d", [2, 3])
def test_tables_conserve_number_and_give_the_maxwellian_cooling_rate(d):
    """One species, unit density, sigma = m = T = 1: sum_k of the isotropic table is the
    number balance (zero for any distribution), and the energy loss of a Maxwellian is the
    closed form zeta = 2 pi^{(d-1)/2} (1 - alpha^2)/(d Gamma(d/2)) sqrt(T/m)."""
    res = Resolution.level(0)
    basis = SpeedBasis(d, np.sqrt(2.0), 7.0, res.intervals, res.outer)
    u = basis.fit(_maxwellian(d, 1.0))
    alpha = 0.5
    t = collision_tables(0.5 * (1 + alpha), basis, basis, res)
    W = np.einsum("abk,a,b->k", t.t0, u, u)  # int psi_k J[f, f]
    assert abs(W.sum()) < 1e-12
    energy = basis.fit(lambda v: v * v)  # v^2 = sum_k e_k psi_k on the grid
    zeta = -(energy @ W) / d
    exact = 2 * np.pi ** ((d - 1) / 2) * (1 - alpha**2) / (d * gamma(d / 2))
    assert zeta == pytest.approx(exact, rel=1e-6)


def test_elastic_tables_conserve_momentum_and_energy_of_a_pair():
    """Elastic unlike pair (m_1 = 1/4, m_2 = 3/4): the energy balance of J_12 + J_21 vanishes
    for any pair of distributions, and so does the momentum balance of a vector perturbation
    (tables t1a of (1,2) against t1b of (2,1))."""
    d = 3
    res = Resolution.level(0)
    m = (0.25, 0.75)
    bases = [SpeedBasis(d, np.sqrt(2 / mi), 7.0, res.intervals, res.outer) for mi in m]
    kappa = {(0, 1): m[1] / sum(m) * 2, (1, 0): m[0] / sum(m) * 2}
    t12 = collision_tables(kappa[0, 1], bases[0], bases[1], res)
    t21 = collision_tables(kappa[1, 0], bases[1], bases[0], res)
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
        t_ij, t_ji = speed_grid._joint_tables(kij, kji, b1, b2, _SMALL)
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
    # the cached path (reduced units, then scaled) gives the same tables
    speed_grid.clear_table_cache()
    t_ij, t_ji = pair_collision_tables(0.8, 0.7, ci, cj, _SMALL, weight=2.0)
    ref_ji = collision_tables(0.7, cj, ci, _SMALL)
    for new, ref in zip(_fields(t_ij) + _fields(t_ji), _fields(b) + _fields(ref_ji)):
        assert _rel(new, 2.0 * ref) < 1e-12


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
