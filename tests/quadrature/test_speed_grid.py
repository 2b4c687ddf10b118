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
