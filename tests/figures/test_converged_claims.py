"""What the converged solution changes in the paper's conclusions (issue 13, item 6;
docs/figures.md, "What the converged solution changes"), from the shipped converged values
(granmix.figures.converged_points; no point is solved here) and the Sonine theory."""

from __future__ import annotations

import numpy as np
import pytest

from granmix import Mixture, diffusion_coefficients
from granmix.figures import converged_points as cp
from granmix.figures import phase, segregation, self_diffusion, sonine_error
from granmix.figures.base import curve

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")


@pytest.fixture(autouse=True)
def shipped_only(monkeypatch):
    def refuse(point, level):
        raise AssertionError(f"not shipped: {point.as_dict()}")
    monkeypatch.setattr(cp, "_solve", refuse)


@pytest.fixture(scope="module")
def seg():
    return segregation.compute_converged(False)


def _at(cur, col, x, y):
    return float(cur[y][np.isclose(cur[col], x)][0])


@pytest.mark.parametrize("d, second_gap", [(2, -0.0609), (3, -0.0403)])
def test_fig1_second_sonine_underestimates_self_diffusion_at_strong_dissipation(d, second_gap):
    # Fig. 1: the converged D(0.1)/D(1) lies between first and second Sonine, 6 % (disks)
    # and 4 % (spheres) above the second: the second Sonine improves on the first, as the
    # paper says, but does not reach the DSMC, which the converged curve does
    cur = curve(self_diffusion.compute_converged(False), f"d={d}, converged")
    conv = _at(cur, "alpha", 0.1, "D_ratio")
    from granmix import self_diffusion_coefficient as sd

    second = float(sd(d, 0.1, 2) / sd(d, 1.0, 2))
    first = float(sd(d, 0.1, 1) / sd(d, 1.0, 1))
    assert second < conv < first
    assert second / conv - 1 == pytest.approx(second_gap, abs=2e-3)


def test_fig10_second_sonine_lambda_is_15_to_22_percent_low_for_large_spheres(seg):
    # Fig. 10: BNE (Lambda > 0) stands, but Lambda[2] is 9-22 % below the converged value,
    # the more so the larger (and heavier) species 1
    for x1, lo, hi in ((0.2, -0.18, -0.08), (0.5, -0.22, -0.12), (0.8, -0.23, -0.14)):
        cur = curve(seg, f"fig10, x1={x1:g}, converged")
        for om in (2.0, 3.0, 5.0):
            conv = _at(cur, "diameter_ratio", om, "Lambda")
            second = float(diffusion_coefficients(
                Mixture.create(3, x1, om ** 3, om, alpha=1.0), 2).Lambda)
            assert conv > 0 and lo < second / conv - 1 < hi


def test_fig10_converged_elastic_lambda_is_the_limit_of_the_sonine_orders(seg):
    # the elastic Sonine sequence converges to the converged value (order 10: 1.9330)
    conv = _at(curve(seg, "fig10, x1=0.2, converged"), "diameter_ratio", 5.0, "Lambda")
    lam10 = float(diffusion_coefficients(Mixture.create(3, 0.2, 125.0, 5.0, alpha=1.0),
                                          10).Lambda)
    assert lam10 == pytest.approx(conv, rel=3e-3)


def test_fig11_critical_mole_fraction_moves_little(seg):
    # Fig. 11 (b): x_1c = 0.6825 (second Sonine) becomes 0.677; Lambda within 0.006
    xc = curve(seg, "fig11, converged critical x_1")["x_1c"]
    assert xc[0] == 0.5
    assert xc[1] == pytest.approx(0.6766, abs=1e-3)
    for case in "ab":
        cur = curve(seg, f"fig11, case {case}, converged")
        a11, a22, a12 = segregation.RESTITUTION_CASES[case]
        second = diffusion_coefficients(Mixture(3, cur["x_1"], 1.0, 1.0, a11, a22, a12),
                                        2).Lambda
        assert np.max(np.abs(cur["Lambda"] - second)) < 0.006


def test_fig12_inelasticity_conceals_thermal_diffusion_in_the_converged_solution(seg):
    # Fig. 12, "|Lambda(alpha)| < |Lambda(1)|": violated by the second Sonine for m1/m2 = 4
    # (1.03 at alpha ~ 0.86), it holds for the converged solution at every alpha < 1
    for mu in ("4", "8", "1/4"):
        cur = curve(seg, f"fig12, mu={mu}, converged")
        assert np.all(np.abs(cur["Lambda_ratio"][:-1]) < 1)


def test_fig13_no_sign_change_in_the_converged_solution(seg):
    # Fig. 13: the second Sonine Lambda changes sign at alpha = 0.511 (sigma1/sigma2 = 5) and
    # 0.447 (3): the Sonine orders diverge there (N = 1..4 at alpha = 0.5, sigma1/sigma2 = 5:
    # 1.23, -0.02, 3.56, -0.31); the converged Lambda stays positive down to alpha = 0.4
    for om in (3.0, 5.0):
        cur = curve(seg, f"fig13, omega={om:g}, converged")
        assert np.all(cur["Lambda"] > 0)
        assert np.isfinite(segregation.sign_change_alpha(2.0, om))
    m = Mixture.create(3, 0.5, 2.0, 5.0, alpha=0.5)
    seq = [float(diffusion_coefficients(m, n).Lambda) for n in (1, 2, 3, 4)]
    assert seq[0] > 0 > seq[1] and seq[2] > 0 > seq[3] and abs(seq[2]) > abs(seq[0])


def test_fig17_heavy_tracer_is_where_the_sonine_expansion_fails():
    data = sonine_error.compute(False)
    for approx, worst in (("first", -62.0), ("second", 147.5)):
        cur = curve(data, f"tracer, {approx} Sonine")
        k = int(np.nanargmax(np.abs(cur["D_relative_error"])))
        assert cur["mass_ratio"][k] == pytest.approx(10.0)
        assert cur["alpha"][k] == pytest.approx(0.5)
        assert 100 * cur["D_relative_error"][k] == pytest.approx(worst, abs=1.0)
    # at x_1 = 0.5 the second Sonine D* is within 1.1 % everywhere on the grid
    cur = curve(data, "x1=0.5, second Sonine")
    assert np.nanmax(np.abs(cur["D_relative_error"])) < 0.011


@pytest.fixture(scope="module")
def boundaries():
    return phase.compute_converged(False)


def test_fig14_converged_boundary_is_close_to_the_second_sonine(boundaries):
    # Fig. 14 (alpha = 0.8): the converged boundary lies 0-3 % above the second Sonine one
    for x1 in (0.1, 0.5):
        cur = curve(boundaries, f"fig14, x1={x1:g}, converged")
        shift = cur["mass_ratio"] / cur["second_sonine_mass_ratio"] - 1
        assert np.all(np.isfinite(shift)) and np.all(-1e-3 < shift) and np.all(shift < 0.03)


def test_fig15_the_strong_rise_at_alpha_05_is_an_artefact_of_the_sonine_divergence(boundaries):
    # Fig. 15: the second Sonine boundary at alpha = 0.5 rises to m1/m2 = 2.58 at
    # sigma1/sigma2 = 5; the converged one stays below 0.9, and at alpha = 0.7 below the
    # second Sonine one by > 10 % for sigma1/sigma2 >= 4
    c5 = curve(boundaries, "fig15, alpha=0.5, converged")
    at = c5["diameter_ratio"] >= 2.5
    assert np.all(c5["second_sonine_mass_ratio"][c5["diameter_ratio"] == 5.0] > 2.5)
    assert np.all(c5["mass_ratio"][at] < 0.9)
    c7 = curve(boundaries, "fig15, alpha=0.7, converged")
    big = c7["diameter_ratio"] >= 4
    assert np.all(c7["mass_ratio"][big] < 0.9 * c7["second_sonine_mass_ratio"][big])
    # the Sonine orders alternate with growing amplitude there
    m = Mixture.create(3, 0.7, 1.5, 4.0, alpha=0.5)
    seq = [float(diffusion_coefficients(m, n).Lambda) for n in (1, 2, 3, 4)]
    assert seq[0] > 0 > seq[1] and seq[2] > seq[0] and seq[3] < seq[1]
