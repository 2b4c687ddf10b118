"""Modified first Sonine approximation (granmix.modified_sonine, issue 4, item 3)."""

from __future__ import annotations

import numpy as np

from granmix import Mixture, diffusion_coefficients
from granmix.modified_sonine import modified_first_sonine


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
