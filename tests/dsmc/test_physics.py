"""DSMC against theory: zeta*, a_2, T_1/T_2, self- and tracer diffusion (fixed seeds).

Every run has the run length of the policy (pilot, blocks of 24 correlation times, >= 10
blocks) and must be converged by its own diagnostics. Every tolerance is (number of measured
standard errors) + (stated accuracy of the approximate theory), so each assertion can fail if
the simulation is wrong.
"""

import math
from functools import cache

import numpy as np
import pytest

from granmix.dsmc.reference import (
    cooling_rate_one_component,
    self_diffusion_first_sonine,
    van_noije_ernst_a2,
)
from granmix.mixture import Mixture

from .conftest import measured

Z = 4.0  # standard errors allowed


def _checked(summary):
    assert summary["status"] == "converged", summary["reasons"]
    return summary["estimates"]


@cache
def one_component(d, alpha, particles=20_000):
    mix = Mixture.create(d, 0.5, 1.0, 1.0, alpha=alpha)
    est = _checked(measured("self-diffusion", mix, particles=particles, seed=2024))
    return est["hcs"], est["diffusion"]


@cache
def tracer(d, mass_ratio, diameter_ratio, alpha_22, alpha_12, particles=20_000):
    mix = Mixture.create(d, 0.0, mass_ratio, diameter_ratio, alpha_11=alpha_12,
                         alpha_22=alpha_22, alpha_12=alpha_12)
    est = _checked(measured("tracer-diffusion", mix, particles=particles, seed=77))
    return mix, est["hcs"], est["diffusion"]


def _a2(h):
    return 0.5 * (h["a2_1"].value + h["a2_2"].value), np.hypot(h["a2_1"].error,
                                                                h["a2_2"].error) / 2


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("alpha", [0.5, 0.8])
def test_cooling_rate_matches_sonine_theory(d, alpha):
    zeta_m = math.pi ** (d / 2 - 1) / (d * math.gamma(d / 2)) * (1 - alpha**2)  # Maxwellian
    assert cooling_rate_one_component(d, alpha) == pytest.approx(zeta_m, rel=1e-12)
    h, _ = one_component(d, alpha)
    a2, a2_err = _a2(h)
    z = h["zeta_star"]
    expected = cooling_rate_one_component(d, alpha, a2)  # zeta_M (1 + 3 a2/16)
    tol = Z * np.hypot(z.error, 3 / 16 * cooling_rate_one_component(d, alpha) * a2_err)
    assert abs(z.value - expected) < tol, (z, expected)
    assert z.error < 0.01 * z.value  # the test has resolving power


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("alpha", [0.5, 0.8])
def test_cumulant_a2_matches_sonine_estimate(d, alpha):
    """First Sonine a_2 (van Noije & Ernst) is accurate to ~5e-3 in d = 3 and ~1e-2 in d = 2
    for alpha >= 0.5: it overestimates a_2 of hard disks at alpha = 0.5 (0.0829 against the
    DSMC value 0.0730 +- 0.0003, 24 pooled runs of this size with two kernels)."""
    h, _ = one_component(d, alpha)
    a2, err = _a2(h)
    assert err < 2e-3
    accuracy = 1.2e-2 if d == 2 else 6e-3
    assert abs(a2 - van_noije_ernst_a2(d, alpha)) < accuracy + Z * err
    # sign: a_2 > 0 below alpha = 1/sqrt(2), < 0 above
    assert np.sign(a2) == np.sign(1 / np.sqrt(2) - alpha)


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("alpha", [0.5, 0.8, 1.0])
def test_msd_and_green_kubo_agree(d, alpha):
    _, D = one_component(d, alpha)
    diff = D["msd_minus_gk"]
    assert diff.n == 10
    assert abs(diff.value) < Z * diff.error
    # resolving power: the Green-Kubo noise grows with the window, sqrt(L/tau); with the
    # policy's blocks of 24 correlation times the paired error is 0.5-1.1 % here
    assert diff.error < 0.015 * D["msd"].value
    assert abs(D["msd_lag1_correlation"]) < 0.8  # blocks are close to independent


@pytest.mark.parametrize("d", [2, 3])
def test_elastic_self_diffusion_is_a_few_percent_above_first_sonine(d):
    """Elastic hard spheres/disks: the converged Chapman-Enskog D exceeds D*[1] (eq. 3.31) by
    about 2% (d = 3) and 2.5% (d = 2); the first Sonine value is a lower bound."""
    _, D = one_component(d, 1.0)
    ratio = D["msd"].value / self_diffusion_first_sonine(d, 1.0)
    err = D["msd"].error / self_diffusion_first_sonine(d, 1.0)
    assert 1.0 < ratio + Z * err and ratio - Z * err < 1.04, ratio


def test_self_diffusion_increases_with_inelasticity():
    vals = [one_component(3, a)[1]["msd"] for a in (1.0, 0.8, 0.5)]
    for lo, hi in zip(vals, vals[1:]):
        assert hi.value - lo.value > Z * np.hypot(hi.error, lo.error)


def test_tracer_scheme_with_identical_particles_gives_self_diffusion():
    """A tracer mechanically equal to the gas diffuses like a gas particle and has T_1 = T_2."""
    _, h, Dt = tracer(3, 1.0, 1.0, 0.7, 0.7)
    _, Ds = one_component(3, 0.7)
    for key in ("msd", "gk"):
        assert abs(Dt[key].value - Ds[key].value) < Z * np.hypot(Dt[key].error, Ds[key].error)
    g = h["temperature_ratio"]
    assert abs(g.value - 1) < Z * g.error


# ----------------------------------------------------------------- against granmix.theory
def test_self_diffusion_matches_second_sonine_theory():
    """alpha >= 0.5: the second Sonine D* (eq. 3.30) is accurate to ~2% (paper, Fig. 1)."""
    diffusion = pytest.importorskip("granmix.theory.diffusion")
    for d in (2, 3):
        for alpha in (0.5, 0.8):
            _, D = one_component(d, alpha)
            theory = float(diffusion.diffusion_coefficients(
                Mixture.create(d, 0.5, alpha=alpha), order=2).D_star)
            assert abs(D["msd"].value - theory) < Z * D["msd"].error + 0.02 * theory, \
                (d, alpha, D["msd"], theory)


def test_first_sonine_theory_module_agrees_with_eq_3_31():
    diffusion = pytest.importorskip("granmix.theory.diffusion")
    for d in (2, 3):
        for alpha in (0.5, 0.8, 1.0):
            got = float(diffusion.diffusion_coefficients(
                Mixture.create(d, 0.3, alpha=alpha), order=1).D_star)
            eq_3_31 = 2 * math.gamma(d / 2) / math.pi ** (d / 2 - 1) * d / (1 + alpha) ** 2
            assert got == pytest.approx(eq_3_31, rel=1e-10)
            assert float(self_diffusion_first_sonine(d, alpha)) == pytest.approx(eq_3_31, rel=1e-12)


@pytest.mark.parametrize("scheme", ["mixture", "tracer"])
def test_temperature_ratio_matches_theory(scheme):
    """gamma = T_1/T_2 within the Maxwellian-approximation error (3%) of the theory."""
    hcs_theory = pytest.importorskip("granmix.theory.hcs")
    if scheme == "tracer":
        mix, h, _ = tracer(3, 0.25, 0.5, 0.5, 0.5)  # paper Fig. 3, alpha_12 = 0.5
    else:
        mix = Mixture.create(3, 0.5, 4.0, 1.0, alpha=0.7)
        h = _checked(measured("hcs", mix, particles=20_000, seed=5))["hcs"]
    gamma = float(hcs_theory.homogeneous_cooling_state(mix).temperature_ratio)
    g = h["temperature_ratio"]
    assert abs(gamma - 1) > 0.05  # non-equipartition is actually tested
    assert abs(g.value - gamma) < 0.03 * gamma + Z * g.error, (g, gamma)
    zeta = float(hcs_theory.homogeneous_cooling_state(mix).zeta_star)
    z = h["zeta_star"]
    assert abs(z.value - zeta) < 0.03 * zeta + Z * z.error, (z, zeta)


def test_tracer_diffusion_matches_second_sonine_theory():
    """Paper Fig. 3 (mu = 1/4, omega = 1/2, alpha_22 = alpha_12 = 0.5): the first Sonine D*
    overestimates clearly (~8%), the second agrees (within 4%, the accuracy the paper reports
    for light tracers)."""
    diffusion = pytest.importorskip("granmix.theory.diffusion")
    mix, _, D = tracer(3, 0.25, 0.5, 0.5, 0.5)
    first = float(diffusion.diffusion_coefficients(mix, order=1).D_star)
    second = float(diffusion.diffusion_coefficients(mix, order=2).D_star)
    assert abs(D["msd"].value - D["gk"].value) < Z * D["msd_minus_gk"].error
    assert abs(D["msd"].value - second) < Z * D["msd"].error + 0.04 * second, (D["msd"], second)
    assert D["msd"].value < first - Z * D["msd"].error
    assert abs(D["gk_plateau_drift"].value) < Z * D["gk_plateau_drift"].error + 0.005 * second
