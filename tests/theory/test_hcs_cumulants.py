"""The Sonine HCS with fourth cumulants (granmix.theory.hcs_cumulants)."""

from __future__ import annotations

import numpy as np
import pytest

from granmix import Mixture, collision_frequencies, cooling_rates, homogeneous_cooling_state
from granmix.modified_sonine import modified_collision_frequency
from granmix.theory.hcs_cumulants import (
    _species_moments,
    hcs_with_cumulants,
    mass_groups,
    van_noije_ernst_a2,
)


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
    for g, x1, idx in mass_groups(m):
        zeta, _ = _species_moments(g, x1, h.gamma_1[idx], h.gamma_2[idx])
        np.testing.assert_allclose(zeta[1][0] / g.nu_0, z1[idx], rtol=1e-12)
        np.testing.assert_allclose(zeta[2][0] / g.nu_0, z2[idx], rtol=1e-12)

    assert np.all(h.a2_1 == 0) and np.all(h.a2_2 == 0)  # the one HCS type: zero cumulants
    nu = modified_collision_frequency(m, h, include_cumulants=False)
    np.testing.assert_allclose(nu, f.nu, rtol=1e-12)
