"""The quantitative statements of Secs. 4-6 of the paper as regression tests.

Each test quotes its source sentence. Where granmix (with the corrected formulas of
docs/errata.md) gives a different number, the test asserts granmix's value and
docs/figures.md ("Where granmix differs from the text") explains the difference.
"""

from __future__ import annotations

import numpy as np
import pytest

from granmix import Mixture, diffusion_coefficients, evaluate_both, self_diffusion_coefficient
from granmix.figures import alpha_dependence, phase, segregation, tracer
from granmix.figures.base import curve
from granmix.theory.segregation import first_sonine_criterion

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")


# ---------------------------------------------------------------- Sec. 4
@pytest.mark.parametrize("d", [2, 3])
def test_fig1_second_sonine_below_first_for_inelastic_self_diffusion(d):
    # "It is quite apparent that the first Sonine approximation performs well for not strong
    # values of dissipation, but the agreement ... improves ... when the second Sonine
    # approximation is considered (especially for hard disks)."  Theory part: the two ratios
    # agree near alpha = 1 and separate at strong dissipation, more for disks.
    a = np.linspace(0.1, 0.99, 40)
    r1 = self_diffusion_coefficient(d, a, 1) / self_diffusion_coefficient(d, 1.0, 1)
    r2 = self_diffusion_coefficient(d, a, 2) / self_diffusion_coefficient(d, 1.0, 2)
    assert np.all(r2 < r1)
    assert abs(r1[-1] / r2[-1] - 1) < 0.002
    gap = r1[0] / r2[0] - 1
    assert gap == pytest.approx({2: 0.1587, 3: 0.1150}[d], abs=2e-3)


def test_fig1_disks_separate_more_than_spheres():
    # "(especially for hard disks)": the first/second gap at alpha = 0.1 is larger for d = 2.
    gaps = [self_diffusion_coefficient(d, 0.1, 1) / self_diffusion_coefficient(d, 1.0, 1)
            / (self_diffusion_coefficient(d, 0.1, 2) / self_diffusion_coefficient(d, 1.0, 2))
            for d in (2, 3)]
    assert gaps[0] > gaps[1] > 1


def test_fig2_first_sonine_above_second():
    # "We observe that the first Sonine approximation clearly overestimates the simulation
    # results while the second Sonine approximation to D(alpha_12) exhibits good agreement."
    # Theory part: first Sonine D(alpha_12)/D(1) lies above the second for alpha_12 < 1.
    a12 = np.linspace(0.5, 0.95, 10)
    m = Mixture(3, 0.0, 0.25, 0.5, 1.0, 0.5, a12)
    ref = Mixture(3, 0.0, 0.25, 0.5, 1.0, 0.5, 1.0)
    r1 = tracer.tracer_diffusion(m, 1) / tracer.tracer_diffusion(ref, 1)
    r2 = tracer.tracer_diffusion(m, 2) / tracer.tracer_diffusion(ref, 2)
    assert np.all(r1 > r2)
    assert r1[0] / r2[0] - 1 == pytest.approx(0.0717, abs=2e-3)


def test_fig3_first_and_second_sonine_at_mu_5():
    # "Thus, for instance when mu=5, the first Sonine approximation to the ratio D/D(1)
    # differs by 26% from the second Sonine approximation."
    # granmix: D[1]/D[1](1) = 83.5 and D[2]/D[2](1) = 106.1 at mu = 5, i.e. 21.3% below the
    # second Sonine value (27.0% relative to the first Sonine value). See docs/figures.md.
    rd = tracer.relative_difference_at({}, 5.0)
    assert rd == pytest.approx(-0.2127, abs=2e-3)
    assert 1 / (1 + rd) - 1 == pytest.approx(0.270, abs=3e-3)


def test_fig3_disagreement_grows_for_heavy_impurities():
    # "the disagreement between both approaches turns out to be significant when the impurity
    # is heavier than the gas particles."
    small = abs(tracer.relative_difference_at({}, 0.25))
    heavy = abs(tracer.relative_difference_at({}, 5.0))
    assert heavy > small


# ---------------------------------------------------------------- Sec. 5
@pytest.fixture(scope="module")
def alpha_data():
    return alpha_dependence.compute(True)


def test_fig4_monotonic_increase_and_first_above_second(alpha_data):
    # "the three approaches show a monotonic increase of D with decreasing alpha in all cases
    # ... both first Sonine solutions overestimate slightly the predictions of the second".
    for mu in alpha_dependence.MASS_RATIOS:
        second = curve(alpha_data, f"mu={mu:g}, second Sonine")["D_ratio"]
        for approx in alpha_dependence.APPROX:
            r = curve(alpha_data, f"mu={mu:g}, {approx} Sonine")["D_ratio"]
            assert np.all(np.diff(r) < 0)  # alpha increases along the array
            if approx != "second":
                assert np.all(r[:-1] > second[:-1])
                assert np.max(r / second - 1) < 0.09


def test_fig5_dp_trend_reverses_for_light_defect_species(alpha_data):
    # "when the defect species is lighter than the excess component, ... the first Sonine
    # approximation (D_p increases with decreasing alpha) differs from ... the second Sonine
    # solution (D_p decreases with decreasing alpha)."
    f = curve(alpha_data, "mu=0.5, first Sonine")["D_p_ratio"]
    s = curve(alpha_data, "mu=0.5, second Sonine")["D_p_ratio"]
    assert np.all(np.diff(f) < 0) and f[0] > 1
    # second Sonine: below 1 and decreasing with decreasing alpha down to alpha ~ 0.52 (a flat
    # minimum 0.897 at alpha = 0.52; granmix value)
    assert np.all(np.diff(s[1:]) > 0) and np.all(s[:-1] < 1)
    assert s.min() == pytest.approx(0.8973, abs=1e-3)


@pytest.mark.parametrize("mu, paper, ours", [(4.0, 0.04, 0.0421), (0.5, 0.63, 0.638)])
def test_fig5_dp_first_vs_second_at_alpha_05(alpha_data, mu, paper, ours):
    # "In fact, at alpha=0.5, the discrepancies between the first and second Sonine
    # approximations are about 4 % for mu=4 while they are about 63 % for mu=0.5."
    rd = alpha_dependence.relative_difference(alpha_data, mu, "D_p_ratio", 0.5)
    assert rd == pytest.approx(ours, abs=2e-3)
    assert rd == pytest.approx(paper, abs=0.01)


def test_fig6_dprime_first_sonine_vanishes_elastic_second_does_not(alpha_data):
    # "Note that, in the elastic limit, the first Sonine approximation to D'* vanishes while
    # the second Sonine approximation is in general different from zero."
    for mu in alpha_dependence.MASS_RATIOS:
        assert curve(alpha_data, f"mu={mu:g}, first Sonine")["D_prime_star"][-1] == 0
        assert abs(curve(alpha_data, f"mu={mu:g}, modified Sonine")["D_prime_star"][-1]) < 1e-14
        assert abs(curve(alpha_data, f"mu={mu:g}, second Sonine")["D_prime_star"][-1]) > 0.02


def test_fig6_dprime_weak_for_light_clear_increase_for_heavy(alpha_data):
    # "the dependence of D'* on the coefficient of restitution ... is very weak when mu<1 ...
    # while the coefficient increases clearly with dissipation in the opposite case (mu>1)."
    # "We observe that both Sonine results tend to approach each other as the dissipation
    # increases."
    light = curve(alpha_data, "mu=0.5, second Sonine")["D_prime_star"]
    heavy_f = curve(alpha_data, "mu=4, first Sonine")["D_prime_star"]
    heavy_s = curve(alpha_data, "mu=4, second Sonine")["D_prime_star"]
    assert np.ptp(light) < 0.005
    assert heavy_s[0] > 4 * heavy_s[-1] and np.all(np.diff(heavy_s) < 0)
    gap = np.abs(heavy_s - heavy_f)
    assert gap[0] < 0.4 * gap[-1]


def test_fig6_modified_close_to_standard_first_sonine(alpha_data):
    # "It must be noticed that the differences between the standard and modified first Sonine
    # approximations are quite small in the region of collisional dissipation considered."
    for mu in alpha_dependence.MASS_RATIOS:
        for col in ("D_ratio", "D_p_ratio", "D_prime_star"):
            f = curve(alpha_data, f"mu={mu:g}, first Sonine")[col][:-1]
            m = curve(alpha_data, f"mu={mu:g}, modified Sonine")[col][:-1]
            assert np.max(np.abs(m / f - 1)) < 0.05


@pytest.mark.parametrize("mu", [4.0, 1 / 3])
def test_figs7_9_monotonicity_in_x1(mu):
    # "While the ratio D[2]/D[1] has a non monotonic dependence of x_1, the corresponding
    # ratios for the pressure and thermal diffusion coefficients exhibit a monotonic
    # dependence with x_1."
    x = np.linspace(0.02, 0.98, 49)
    first, second = evaluate_both(Mixture.create(3, x, mu, 1.0, alpha=0.8))
    rd = second.D_star / first.D_star
    i = int(np.argmin(rd))
    assert 0 < i < x.size - 1  # an interior minimum: non-monotonic
    for r in (second.D_p_star / first.D_p_star, second.D_prime_star / first.D_prime_star):
        s = np.sign(np.diff(r))
        assert np.all(s == s[0])


def test_fig9_size_of_the_dprime_difference():
    # "we observe for instance up to a 500% difference for D' in Fig. 9".
    # granmix: D'[2]/D'[1] is 5.97 (about 500%) at x_1 = 0.7 for mu = 4 and 6.63 at x_1 = 0.2
    # for mu = 1/3, and grows to 11.1 (x_1 -> 1, mu = 4) and 9.4 (x_1 -> 0, mu = 1/3) at the
    # ends of the
    # x_1 range (docs/figures.md).
    ends = {}
    for mu, x, inner in ((4.0, [0.7, 1.0], 5.97), (1 / 3, [0.2, 0.0], 6.63)):
        first, second = evaluate_both(Mixture.create(3, np.array(x), mu, 1.0, alpha=0.8))
        r = (second.Lambda * second.D_star) / (first.Lambda * first.D_star)
        assert r[0] == pytest.approx(inner, abs=0.02)
        ends[mu] = r[1]
    assert ends[4.0] == pytest.approx(11.1, abs=0.1)
    assert ends[1 / 3] == pytest.approx(9.4, abs=0.1)


# ---------------------------------------------------------------- Sec. 6
def test_lambda_first_sonine_vanishes_for_elastic_collisions():
    # "In the elastic limit (alpha_ij=1), zeta*=0 and so, Lambda[1]=0 in the first Sonine
    # approximation."
    m = Mixture.create(3, np.linspace(0, 1, 11)[:, None], np.array([0.3, 2.0, 8.0]), 2.0,
                       alpha=1.0)
    first = diffusion_coefficients(m, 1)
    np.testing.assert_allclose(first.Lambda, 0.0, atol=1e-14)


def test_fig10_elastic_equal_density_mixtures_are_bne_at_second_sonine():
    # "In this case, Lambda[2] is always positive and so, the larger particles tend to move
    # towards the cold plate (BNE)." ... "the results show that Lambda[2] != 0 even for
    # elastic collisions" while Lambda[1] = 0.
    om = np.linspace(1.05, 5.0, 40)
    for x1 in (0.2, 0.5, 0.8):
        first, second = evaluate_both(Mixture.create(3, x1, om**3, om, alpha=1.0))
        assert np.all(second.Lambda > 0)
        np.testing.assert_allclose(first.Lambda, 0.0, atol=1e-14)


def test_eq_6_6_first_sonine_boundary_is_mass_ratio_equals_temperature_ratio():
    # "the solution to Eq. (6.5) is simply m_1/m_2 = T_1/T_2" (eq. 6.6).
    diag = phase.phase_diagram(mole_fraction=0.5, alpha_11=0.8, alpha_22=0.8, alpha_12=0.8,
                               orders=(1,), resolution=200)[1]
    pts = diag.boundaries[0]
    crit = first_sonine_criterion(Mixture.create(3, 0.5, pts[:, 1], pts[:, 0], alpha=0.8))
    assert np.max(np.abs(crit / pts[:, 1])) < 2e-3


def test_fig11_case_a_critical_mole_fraction_is_one_half():
    # "In the case (a), x_{1,c}=0.5 due to symmetry considerations."
    for order in (1, 2):
        assert segregation.critical_mole_fraction("a", order) == pytest.approx(0.5, abs=1e-10)


def test_fig11_critical_mole_fraction_practically_equal_in_both_approximations():
    # "Although the form of Lambda differs in the first and second Sonine approximations, the
    # value x_{1,c} for each mixture is (practically) the same in both Sonine predictions."
    x1 = segregation.critical_mole_fraction("b", 1)
    x2 = segregation.critical_mole_fraction("b", 2)
    assert x1 == pytest.approx(0.68085, abs=1e-4)
    assert x2 == pytest.approx(0.68252, abs=1e-4)
    assert abs(x1 - x2) < 0.005


def test_fig11_size_of_difference_in_tracer_limit():
    # "the first and second Sonine approximation have differences of about 800% (note the
    # tracer limit x_1 -> 0 for the alpha_11=0.8 curves."
    # granmix: Lambda[2]/Lambda[1] = 6.35 at x_1 -> 0 in case (b), a 535% difference
    # (docs/figures.md).
    first, second = evaluate_both(Mixture(3, 0.0, 1.0, 1.0, 0.8, 0.9, 0.7))
    ratio = float(second.Lambda / first.Lambda)
    assert ratio == pytest.approx(6.35, abs=0.02)


def test_fig12_inelasticity_conceals_thermal_diffusion():
    # "It is apparent that thermal diffusion is partly concealed by inelasticity since
    # |Lambda(alpha)|<|Lambda(1)|."  granmix: true at strong dissipation, but for
    # m_1/m_2 = 4 (8) the ratio exceeds 1 slightly, up to 1.031 (1.005), at alpha ~ 0.85-0.9
    # (docs/figures.md).
    al = np.linspace(0.5, 1.0, 101)
    maxima = {}
    for mu in (4.0, 8.0, 0.25):
        lam = diffusion_coefficients(Mixture.create(3, 0.5, mu, 2.0, alpha=al), 2).Lambda
        r = lam / lam[-1]
        assert np.all(np.abs(r[al <= 0.7]) < 1)
        maxima[mu] = np.max(np.abs(r[:-1]))
    assert maxima[4.0] == pytest.approx(1.031, abs=2e-3)
    assert maxima[8.0] == pytest.approx(1.005, abs=2e-3)
    assert maxima[0.25] < 1


def test_fig12_non_monotonic_mass_ratio_dependence():
    # "while the magnitude of the ratio Lambda(alpha)/Lambda(1) decreases with increasing the
    # mass ratio at moderate inelasticity (say for instance, alpha >~ 0.9), the opposite
    # happens at smaller values of the coefficient of restitution."
    def ratio(mu, a):
        lam = diffusion_coefficients(Mixture.create(3, 0.5, mu, 2.0, alpha=np.array([a, 1.0])),
                                     2).Lambda
        return abs(lam[0] / lam[1])
    assert ratio(8.0, 0.9) < ratio(4.0, 0.9)
    assert ratio(8.0, 0.6) > ratio(4.0, 0.6)


def test_fig13_size_ratio_5_changes_sign_at_strong_inelasticity():
    # "in the case sigma_1/sigma_2=5, we also observe that there is a change of the sign of
    # Lambda for high inelasticity."  (Task: "for sigma_1/sigma_2 = 5, m_1/m_2 = 2, x_1 = 0.5
    # Lambda changes sign at strong inelasticity.")  granmix: at alpha = 0.5110; for
    # sigma_1/sigma_2 = 3 the sign changes too, at alpha = 0.4471, below the paper's range
    # alpha >= 0.5.
    a5 = segregation.sign_change_alpha(2.0, 5.0)
    assert a5 == pytest.approx(0.5110, abs=1e-3)
    lam = diffusion_coefficients(Mixture.create(3, 0.5, 2.0, 5.0, alpha=np.array([0.5, 1.0])),
                                 2).Lambda
    assert lam[0] < 0 < lam[1]
    assert segregation.sign_change_alpha(2.0, 3.0) == pytest.approx(0.4471, abs=1e-3)
    assert np.isnan(segregation.sign_change_alpha(2.0, 1.0))


@pytest.fixture(scope="module")
def phase_data():
    return phase.compute(True)


def test_fig14_first_sonine_boundary_above_second(phase_data):
    # "Although the first Sonine approximation shows the same trends of the phase diagram, it
    # clearly overestimates the predictions of the second Sonine approximation, specially at
    # large size ratios and small mass ratios."
    for x1 in (0.1, 0.5):
        gaps = [phase.boundary_at(phase_data, f"fig14, x1={x1:g}, first Sonine", w)
                - phase.boundary_at(phase_data, f"fig14, x1={x1:g}, second Sonine", w)
                for w in (1.5, 3.0, 4.5)]
        assert gaps[0] > 0 and gaps[0] < gaps[1] < gaps[2]


def test_fig14_bne_region_shrinks_with_x1_and_two_paths(phase_data):
    # "we observe that the BNE region is reduced as x_1 increases." ... "the transition from
    # BNE to RBNE may occur following two paths: i) along constant mass ratio m_1/m_2 with
    # decreasing diameter ratio, and ii) along constant diameter ratio with decreasing mass
    # ratio."  The boundary rises with x_1 and falls monotonically with sigma_1/sigma_2.
    w = np.linspace(1.2, 4.8, 10)
    b01 = [phase.boundary_at(phase_data, "fig14, x1=0.1, second Sonine", v) for v in w]
    b05 = [phase.boundary_at(phase_data, "fig14, x1=0.5, second Sonine", v) for v in w]
    assert np.all(np.array(b05) > np.array(b01))
    assert np.all(np.diff(b01) < 0) and np.all(np.diff(b05) < 0)


def test_fig15_dissipation_reduces_bne_region(phase_data):
    # "The results show that the main effect of collisional dissipation is to reduce the size
    # of the BNE region." ... "the lines ... for alpha=0.9 and 0.7 are quite similar".
    b = {a: phase.boundary_at(phase_data, f"fig15, alpha={a:g}, second Sonine", 4.0)
         for a in (0.9, 0.7, 0.5)}
    assert b[0.9] < b[0.7] < b[0.5]
    assert b[0.7] - b[0.9] < 0.25 < b[0.5] - b[0.7]
