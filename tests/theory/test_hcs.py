import numpy as np
import pytest
from scipy.optimize import brentq

from granmix import Mixture, cooling_rates, homogeneous_cooling_state, temperature_ratio

from ..conftest import random_mixtures


def test_equal_particles_have_equipartition(dimension):
    mix = Mixture.create(dimension, np.linspace(0, 1, 6), 1.0, 1.0, alpha=0.6)
    hcs = homogeneous_cooling_state(mix)
    assert np.allclose(hcs.temperature_ratio, 1.0, atol=1e-14)
    assert np.allclose(hcs.d_zeta_star, 0.0, atol=1e-13)
    assert np.allclose(hcs.d_x1_gamma_1, 1.0, atol=1e-13)


def test_root_satisfies_the_hcs_condition_over_the_whole_range():
    rng = np.random.default_rng(5)
    n = 20000
    mix = Mixture(rng.choice([2, 3], n), rng.uniform(0, 1, n), 10 ** rng.uniform(-3, 3, n),
                  10 ** rng.uniform(-1, 1, n), rng.uniform(0.05, 1, n), rng.uniform(0.05, 1, n),
                  rng.uniform(0.05, 1, n))
    gam = temperature_ratio(mix)
    assert np.all(np.isfinite(gam)) and np.all(gam > 0)
    z1, z2 = cooling_rates(mix, gam)
    scale = np.maximum(np.abs(z1), np.abs(z2)) + 1e-300
    assert np.max(np.abs(z1 - z2) / scale) < 1e-9


def test_agrees_with_scalar_brentq():
    mix = random_mixtures(11, 10, 3, alpha_min=0.2, log10_mass=2)
    gam = temperature_ratio(mix)
    for i in range(mix.size):
        m = mix[i]
        f = lambda lg, m=m: float(np.subtract(*cooling_rates(m, np.exp(lg))))  # noqa: E731
        ref = np.exp(brentq(f, -30, 30, xtol=1e-15))
        assert gam[i] == pytest.approx(ref, rel=1e-11)


def test_heavier_species_is_hotter():
    # known HCS feature (Garzo & Dufty 1999): the heavier species has the larger temperature
    mix = Mixture.create(3, 0.5, np.array([2.0, 5.0, 10.0]), 1.0, alpha=0.8)
    gam = temperature_ratio(mix)
    assert np.all(gam > 1) and np.all(np.diff(gam) > 0)


def test_swapping_species_inverts_the_temperature_ratio():
    mix = random_mixtures(2, 100, 2, alpha_min=0.1, log10_mass=2)
    assert np.allclose(temperature_ratio(mix.swapped()), 1 / temperature_ratio(mix), rtol=1e-11)


def test_derivatives_against_high_order_finite_differences(dimension):
    mix = random_mixtures(4, 8, dimension, alpha_min=0.3, log10_mass=1.2, x_range=(0.1, 0.9))
    hcs = homogeneous_cooling_state(mix)
    h = 1e-3

    def quantities(x):
        m = Mixture(mix.dimension, x, mix.mass_ratio, mix.diameter_ratio, mix.alpha_11,
                    mix.alpha_22, mix.alpha_12)
        s = homogeneous_cooling_state(m)
        return np.stack([x * s.gamma_1, s.gamma_1**2, s.gamma_2**2, s.zeta_star])

    x = mix.x_1
    # 6th-order central difference
    fd = (quantities(x + 3 * h) - 9 * quantities(x + 2 * h) + 45 * quantities(x + h)
          - 45 * quantities(x - h) + 9 * quantities(x - 2 * h) - quantities(x - 3 * h)) / (60 * h)
    exact = np.stack([hcs.d_x1_gamma_1, hcs.d_gamma_1_squared, hcs.d_gamma_2_squared,
                      hcs.d_zeta_star])
    assert np.allclose(exact, fd, rtol=1e-8, atol=1e-10)


def test_tracer_limits_are_regular():
    mix = Mixture(3, np.array([0.0, 1e-9, 1.0 - 1e-9, 1.0]), 3.0, 1.5, 0.7, 0.8, 0.9)
    h = homogeneous_cooling_state(mix)
    for k, v in h.as_dict().items():
        assert np.all(np.isfinite(v)), k
        assert np.isclose(v[0], v[1], rtol=1e-7, atol=1e-9), k
        assert np.isclose(v[3], v[2], rtol=1e-7, atol=1e-9), k
