"""Every closed form of Appendix B against its definition, evaluated by exact quadrature."""

import numpy as np
import pytest

from granmix import Mixture
from granmix.quadrature.brackets import reduced_frequencies_by_quadrature
from granmix.theory.collision import collision_frequencies

from ..conftest import assert_close_report, random_mixtures

KEYS = ["nu", "tau_11", "tau_12", "tau_22", "tau_21", "Delta_12", "Delta_21",
        "nu_11", "nu_12", "nu_22", "nu_21", "zeta_1", "zeta_2"]


@pytest.mark.parametrize("seed", [1, 2])
def test_closed_forms_match_definitions(dimension, seed):
    mix = random_mixtures(seed, 6, dimension, alpha_min=0.2, log10_mass=1.5, log10_size=0.8)
    rng = np.random.default_rng(seed + 100)
    # any temperature ratio, not only the HCS one
    gammas = np.exp(rng.uniform(-1.0, 1.0, mix.shape))
    closed = collision_frequencies(mix, gammas).as_dict()
    quad = {k: np.empty(mix.shape) for k in KEYS}
    for i in range(mix.size):
        q = reduced_frequencies_by_quadrature(mix[i], gammas[i])
        for k in KEYS:
            quad[k][i] = q[k]
    for k in KEYS:
        assert_close_report(closed[k], quad[k], rtol=1e-9, atol=1e-12, what=k,
                            inputs=lambda idx: repr(mix[idx[0]]) + f" gamma={gammas[idx[0]]:.6g}")


def test_cross_frequency_quotients_are_consistent():
    mix = random_mixtures(7, 50, 3)
    f = collision_frequencies(mix, 1.3)
    assert np.allclose(f.tau_12, mix.x_2 * f.tau_12_over_x_2)
    assert np.allclose(f.nu_21, mix.x_1 * f.nu_21_over_x_1)


def test_reduced_cooling_rate_of_equal_particles_uses_nu0_of_eq_3_24():
    # consistency with eq. (3.31) requires zeta* = (2/3)(1 - alpha^2) for d = 3 (corrected b13)
    alpha = np.linspace(0.1, 1.0, 10)
    mix = Mixture.create(3, 0.4, 1.0, 1.0, alpha=alpha)
    f = collision_frequencies(mix, 1.0)
    assert np.allclose(f.zeta_1, 2 / 3 * (1 - alpha**2), rtol=1e-13)
    assert np.allclose(f.zeta_2, f.zeta_1)
    assert np.allclose(f.nu, 2 / 3 * (1 + alpha))


def test_exchange_of_species_maps_frequencies():
    mix = random_mixtures(3, 20, 2)
    g = np.exp(np.random.default_rng(0).uniform(-0.5, 0.5, mix.shape))
    f = collision_frequencies(mix, g)
    s = collision_frequencies(mix.swapped(), 1 / g)
    for a, b in [("tau_11", "tau_22"), ("tau_12", "tau_21"), ("Delta_12", "Delta_21"),
                 ("nu_11", "nu_22"), ("nu_12", "nu_21"), ("zeta_1", "zeta_2")]:
        assert np.allclose(getattr(f, a), getattr(s, b), rtol=1e-12)
    assert np.allclose(f.nu, s.nu)
