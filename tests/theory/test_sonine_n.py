"""Sonine solutions to any order N, assembled from quadrature brackets in the Laguerre basis."""

import warnings

import numpy as np
import pytest

from granmix import Mixture, evaluate_both
from granmix.quadrature.laguerre import basis_norms, laguerre_values
from granmix.theory.sonine_n import sonine_solution

from ..conftest import assert_close_report, random_mixtures


def _quiet(fn, *args):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return fn(*args)


def test_laguerre_basis_is_orthogonal_with_the_stated_norms():
    from scipy.special import roots_genlaguerre

    for d in (2, 3, 5):
        x, w = roots_genlaguerre(30, d / 2)
        L = laguerre_values(x, 6, d / 2)
        gram = (L * w) @ L.T  # int x^{d/2} e^{-x} L_k L_l dx
        from math import gamma
        norms = basis_norms(6, d, mass=2.0, temperature=1.0) / (2 * 1.0 / 2.0) * gamma(d / 2)
        assert np.allclose(gram, np.diag(norms), rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("order", [1, 2])
def test_orders_one_and_two_reproduce_the_closed_forms(dimension, order):
    mix = random_mixtures(81, 6, dimension, alpha_min=0.4)
    closed = _quiet(evaluate_both, mix)[order - 1]
    general = _quiet(sonine_solution, mix, order)
    for k in ("D_star", "D_p_star", "D_prime_star", "thermal_diffusion_factor"):
        assert_close_report(getattr(general, k), getattr(closed, k), rtol=1e-10, atol=1e-13,
                            what=k)


def test_tracer_point_reproduces_eq_3_32_at_order_two():
    mix = Mixture(3, 0.0, 0.25, 0.5, 0.5, 0.5, 0.5)  # paper Fig. 2 case
    assert float(_quiet(sonine_solution, mix, 2).D_star) == pytest.approx(
        float(_quiet(evaluate_both, mix)[1].D_star), rel=1e-12)


def test_exchange_symmetry_at_order_three():
    mix = random_mixtures(82, 4, 3, alpha_min=0.5)
    r = _quiet(sonine_solution, mix, 3)
    s = _quiet(sonine_solution, mix.swapped(), 3)
    assert np.allclose(r.D_star, s.D_star, rtol=1e-9)
    assert np.allclose(r.D_p_star, -s.D_p_star, rtol=1e-8, atol=1e-13)
    assert np.allclose(r.D_prime_star, -s.D_prime_star, rtol=1e-8, atol=1e-13)


def test_elastic_self_diffusion_converges_to_the_hard_sphere_value():
    # the converged Chapman-Enskog self-diffusion of elastic hard spheres is 1.01896 D[1]
    mix = Mixture.create(3, 0.5, 1.0, 1.0, alpha=1.0)
    ratios = [float(sonine_solution(mix, n).D_star) / 0.75 for n in (2, 3, 4, 5)]
    assert ratios[0] == pytest.approx(59 / 58, rel=1e-12)
    assert np.all(np.diff(ratios) > 0) and np.all(np.diff(ratios)[1:] < np.diff(ratios)[:-1])
    assert ratios[-1] == pytest.approx(1.01896, abs=1e-4)


def test_order_is_validated():
    mix = Mixture.create(3, 0.5)
    for bad in (0, -1, 2.5, True):
        with pytest.raises(ValueError, match="order must be an integer >= 1"):
            sonine_solution(mix, bad)


def test_elastic_isotopic_thermal_diffusion_converges_with_the_order():
    # N = 2 is the Chapman-Cowling value (105/118)(m1-m2)/(m1+m2); higher orders raise it by
    # a few percent with shrinking increments
    mix = Mixture.create(3, 0.5, 1.001, 1.0, alpha=1.0)
    ref = 105 / 118 * 0.001 / 2.001
    r = np.array([float(sonine_solution(mix, n).thermal_diffusion_factor) / ref
                  for n in (2, 3, 4, 5)])
    assert r[0] == pytest.approx(1.0, abs=1e-6)
    steps = np.diff(r)
    assert np.all(steps > 0) and np.all(np.diff(steps) < 0)
    assert 1.06 < r[-1] < 1.08


def test_lambda_at_the_tracer_ends_matches_the_analytic_limits():
    mix = Mixture(3, np.array([0.0, 1.0]), 3.0, 1.5, 0.7, 0.8, 0.9)
    for order in (1, 2):
        general = _quiet(sonine_solution, mix, order).thermal_diffusion_factor
        closed = _quiet(evaluate_both, mix)[order - 1].thermal_diffusion_factor
        assert np.allclose(general, closed, rtol=1e-6)
    assert np.all(np.isfinite(_quiet(sonine_solution, mix, 3).thermal_diffusion_factor))


@pytest.mark.parametrize("reference", ["maxwellian", "hcs_cumulants"])
def test_exchange_maps_the_amplitudes_as_the_near_pure_refinement_assumes(reference):
    from granmix.theory.sonine_n import _from_the_exchanged_mixture

    m = Mixture(3, 0.3, 2.0, 1.5, 0.8, 0.7, 0.9)
    direct = sonine_solution(m, 3, reference=reference)
    amps = np.full((1, 3, 5), np.nan)
    cond, flags = np.full(1, np.nan), np.zeros(1, dtype=np.int64)
    flat = Mixture(*(np.reshape(v, -1) for v in m.as_dict().values()))
    _from_the_exchanged_mixture(flat, 3, reference, amps, cond, flags, np.array([0]))
    assert np.allclose(amps[0], direct.amplitudes, rtol=1e-9, atol=1e-14)


def test_near_pure_species_one_has_no_cancellation_in_the_fluxes():
    """0 < x_2 << 1: D_p*, D'* = O(x_2) and Lambda are smooth up to x_1 = 1 (they came with a
    relative error eps/x_2 from the direct solve: Lambda 0.7 % off at x_2 = 1e-14)."""
    xs = 1 - np.array([1e-5, 1e-7, 1e-10, 1e-14])
    r = sonine_solution(Mixture(3, xs, 2.0, 1.5, 0.8, 0.7, 0.9), 3)
    end = sonine_solution(Mixture(3, 1.0, 2.0, 1.5, 0.8, 0.7, 0.9), 3)
    x2 = 1 - xs
    assert np.allclose(r.thermal_diffusion_factor, end.thermal_diffusion_factor, rtol=1e-5)
    assert np.allclose(r.D_prime_star / x2, r.D_prime_star[0] / x2[0], rtol=1e-4)
    assert np.allclose(r.D_p_star / x2, r.D_p_star[0] / x2[0], rtol=1e-4)


def test_extreme_parameters_are_flagged_or_refused_never_an_exception():
    """Brackets that overflow (mu = 1e-300) give a non-finite system: flagged singular, NaN;
    a dimension beyond the Gauss rules' range is refused naming it."""
    from granmix import ParameterError
    from granmix.theory.sonine import FLAG_SINGULAR

    r = _quiet(sonine_solution, Mixture(3, 0.5, 1e-300, 1.0, 1.0, 1.0, 1.0), 3)
    assert int(r.flags) & FLAG_SINGULAR and np.isnan(r.D_star)
    with pytest.raises(ParameterError, match=r"dimension must be <= 200 .* got 1000"):
        sonine_solution(Mixture(1000, 0.5), 3)
    assert np.isfinite(_quiet(sonine_solution, Mixture(200, 0.5, alpha_12=0.5), 3).D_star)
