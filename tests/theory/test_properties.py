"""Property-based tests (hypothesis) over the supported parameter range."""

import warnings

import numpy as np
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from granmix import Mixture, evaluate_both, temperature_ratio
from granmix.theory.sonine import FLAG_NEGATIVE_D, FLAG_UNSTABLE, FLAG_UNSTABLE_DIFFUSION

alpha = st.floats(0.05, 1.0)
log_mass = st.floats(-3.0, 3.0)
log_size = st.floats(-1.0, 1.0)
mole_fraction = st.one_of(st.just(0.0), st.just(1.0), st.floats(0.0, 1.0))
dimension = st.sampled_from([2, 3])

params = st.tuples(dimension, mole_fraction, log_mass, log_size, alpha, alpha, alpha)
SETTINGS = settings(max_examples=300, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


def _mixture(p):
    d, x, lm, ls, a11, a22, a12 = p
    return Mixture(d, x, 10.0**lm, 10.0**ls, a11, a22, a12)


def _both(m):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return evaluate_both(m)


@SETTINGS
@given(params)
def test_outputs_are_finite_or_flagged(p):
    m = _mixture(p)
    assert np.isfinite(temperature_ratio(m)) and temperature_ratio(m) > 0
    for r in _both(m):
        if r.flags == 0:
            for v in (r.D_star, r.D_p_star, r.D_prime_star, r.thermal_diffusion_factor):
                assert np.isfinite(v)
            assert r.D_star > 0
        else:
            assert r.flags & (FLAG_UNSTABLE | FLAG_UNSTABLE_DIFFUSION | FLAG_NEGATIVE_D | 2)
            assert np.isnan(r.thermal_diffusion_factor)


@SETTINGS
@given(params)
# a tracer end (x_1 = 0 against x_1 = 1 swapped) where D_p* and D'* vanish: exactly at x_1 = 0,
# to rounding (2.8e-12, with D* = 14.5) at x_1 = 1
@example((2, 0.0, 0.5022546930472087, -0.625, 1.0, 0.6171875, 0.701171875))
def test_exchange_symmetry(p):
    m = _mixture(p)
    for r, s in zip(_both(m), _both(m.swapped())):
        assert r.flags == s.flags
        if r.flags == 0:
            assert np.isclose(r.D_star, s.D_star, rtol=1e-8)
            # where D_p* and D'* vanish they agree to rounding in the unit of D*
            floor = 1e-12 * max(1.0, abs(float(r.D_star)))
            assert np.isclose(r.D_p_star, -s.D_p_star, rtol=1e-7, atol=floor)
            assert np.isclose(r.D_prime_star, -s.D_prime_star, rtol=1e-7, atol=floor)
            assert np.isclose(r.thermal_diffusion_factor, -s.thermal_diffusion_factor,
                              rtol=1e-6, atol=1e-10)


@SETTINGS
@given(params)
def test_vectorized_equals_pointwise(p):
    """A grid evaluation gives the same numbers as evaluating its points one at a time."""
    d, x, lm, ls, a11, a22, a12 = p
    xs = np.array([0.0, x, 0.5, 1.0])
    grid = Mixture(d, xs, 10.0**lm, 10.0**ls, a11, a22, a12)
    for r_grid, order in zip(_both(grid), (1, 2)):
        for i in range(xs.size):
            r_pt = _both(grid[i])[order - 1]
            for k in ("D_star", "D_p_star", "D_prime_star", "thermal_diffusion_factor"):
                a, b = getattr(r_grid, k)[i], getattr(r_pt, k)
                assert (np.isnan(a) and np.isnan(b)) or np.isclose(a, b, rtol=1e-11, atol=1e-12)
