"""Modified first Sonine approximation and HCS cumulants (issue 4, item 3)."""

from __future__ import annotations

import numpy as np
import pytest

from granmix import (
    Mixture,
    collision_frequencies,
    cooling_rates,
    diffusion_coefficients,
    homogeneous_cooling_state,
)
from granmix.modified_sonine import (
    hcs_with_cumulants,
    modified_collision_frequency,
    modified_first_sonine,
    van_noije_ernst_a2,
)
from granmix.modified_sonine.cumulants import _group, _groups, _species_moments
from granmix.modified_sonine.tables import TEMPLATES, pair_table
from granmix.quadrature.engine import collision_integral


@pytest.mark.parametrize("d", [2, 3])
def test_tables_reproduce_direct_engine_calls(d):
    """The polynomial tables are exact: compare with the engine at random T_i, T_j, alpha."""
    rng = np.random.default_rng(d)
    m_i, m_j = 0.35, 0.65
    tab = pair_table(d, m_i, m_j)
    bad = []
    for tpl in TEMPLATES:
        T_i, T_j, a = rng.uniform(0.1, 3.0), rng.uniform(0.1, 3.0), rng.uniform(0.05, 1.0)
        exact = collision_integral(tpl.integrand(), dimension=d, mass_i=m_i, mass_j=m_j,
                                   temperature_i=T_i, temperature_j=T_j, alpha=a,
                                   degree=tpl.velocity_degree)
        got = tab.evaluate(tpl, T_i, T_j, a)
        if abs(got - exact) > 1e-10 * abs(exact):
            bad.append((tpl, T_i, T_j, a, got, exact))
    assert not bad, bad


@pytest.mark.parametrize("d", [2, 3])
def test_one_component_limit_is_van_noije_ernst(d):
    """Mechanically equivalent species: a_2,1 = a_2,2 = van Noije-Ernst a_2, gamma = 1."""
    alpha = np.linspace(0.2, 1.0, 9)
    h = hcs_with_cumulants(Mixture.create(d, 0.3, 1.0, 1.0, alpha=alpha))
    expected = van_noije_ernst_a2(d, alpha)
    np.testing.assert_allclose(h.a2_1, expected, atol=1e-13)
    np.testing.assert_allclose(h.a2_2, expected, atol=1e-13)
    np.testing.assert_allclose(h.temperature_ratio, 1.0, atol=1e-13)
    # d = 3, alpha = 0.8: a_2 = 16*0.2*(1-1.28)/(9+72-0.8*17+30*0.64*0.2) (hand value)
    if d == 3:
        assert van_noije_ernst_a2(3, 0.8) == pytest.approx(-0.896 / 71.24, rel=1e-12)


def test_zero_cumulants_reproduce_maxwellian_frequencies():
    """With a_2 = 0 at the Maxwellian gamma: zeta_i* = (b13, corrected) and nu* = (b1)."""
    m = Mixture(3, np.array([0.0, 0.2, 0.7, 1.0]), np.array([4.0, 0.5, 3.0, 0.2]),
                np.array([1.0, 2.0, 0.5, 1.0]), 0.7, 0.8, 0.6)
    h = homogeneous_cooling_state(m)
    f = collision_frequencies(m, h.temperature_ratio)
    z1, z2 = cooling_rates(m, h.temperature_ratio)
    for d, mu, idx in _groups(m):
        g, x1 = _group(m, d, mu, idx)
        zeta, _ = _species_moments(g, x1, h.gamma_1[idx], h.gamma_2[idx])
        np.testing.assert_allclose(zeta[1][0] / g.nu_0, z1[idx], rtol=1e-12)
        np.testing.assert_allclose(zeta[2][0] / g.nu_0, z2[idx], rtol=1e-12)

    class _MaxwellHCS:  # the Maxwellian HCS with zero cumulants
        gamma_1, gamma_2 = h.gamma_1, h.gamma_2
        a2_1 = a2_2 = np.zeros(4)

    nu = modified_collision_frequency(m, _MaxwellHCS, include_cumulants=False)
    np.testing.assert_allclose(nu, f.nu, rtol=1e-12)


def test_elastic_limit_equals_standard_first_sonine():
    """alpha = 1: a_2 = 0, so the modified and standard first Sonine results coincide."""
    m = Mixture.create(3, np.array([0.2, 0.5, 0.8]), np.array([4.0, 0.5, 2.0]), 1.5, alpha=1.0)
    mod = modified_first_sonine(m)
    std = diffusion_coefficients(m, 1)
    np.testing.assert_allclose(mod.hcs.a2_1, 0, atol=1e-13)
    np.testing.assert_allclose(mod.D_star, std.D_star, rtol=1e-12)


def test_species_exchange_symmetry():
    """D* symmetric, D_p*, D'* antisymmetric; cumulants exchange (paper after eq. 3.24.2)."""
    m = Mixture(3, np.array([0.2, 0.6]), np.array([3.0, 0.4]), np.array([1.5, 0.8]),
                0.6, 0.8, 0.7)
    a, b = modified_first_sonine(m), modified_first_sonine(m.swapped())
    np.testing.assert_allclose(a.D_star, b.D_star, rtol=1e-10)
    np.testing.assert_allclose(a.D_p_star, -b.D_p_star, rtol=1e-10)
    np.testing.assert_allclose(a.D_prime_star, -b.D_prime_star, rtol=1e-10)
    np.testing.assert_allclose(a.hcs.a2_1, b.hcs.a2_2, rtol=1e-10)


def test_tracer_limit_is_approached_smoothly():
    x = np.array([0.0, 1e-4, 1e-3])
    r = modified_first_sonine(Mixture.create(3, x, 0.5, 1.0, alpha=0.6))
    assert np.all(np.isfinite(r.D_star))
    assert abs(r.D_star[1] - r.D_star[0]) < 1e-3 * r.D_star[0]
    assert abs(r.D_star[2] - r.D_star[0]) > abs(r.D_star[1] - r.D_star[0])


def test_cumulant_corrections_are_small_but_nonzero_at_alpha_05():
    """Sec. 5: 'differences between the standard and modified first Sonine approximations
    are quite small in the region of collisional dissipation considered.'"""
    al = np.linspace(0.5, 1.0, 11)
    for mu in (0.5, 4.0):
        m = Mixture.create(3, 0.2, mu, 1.0, alpha=al)
        mod, std = modified_first_sonine(m), diffusion_coefficients(m, 1)
        rel = np.abs(mod.D_star / mod.D_star[-1] / (std.D_star / std.D_star[-1]) - 1)
        assert 1e-4 < rel.max() < 0.03
