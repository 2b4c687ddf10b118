"""First and second Sonine solutions: limits, symmetries and agreement with the definitions."""

import warnings

import numpy as np
import pytest

from granmix import (
    Mixture,
    diffusion_coefficients,
    evaluate_both,
    homogeneous_cooling_state,
    self_diffusion_coefficient,
)
from granmix.quadrature.brackets import reduced_frequencies_by_quadrature
from granmix.theory.collision import CollisionFrequencies, collision_frequencies
from granmix.theory.sonine import (
    first_sonine,
    hurwitz_stable,
    second_sonine_system,
    solve_second_sonine,
)

from ..conftest import assert_close_report, random_mixtures


def test_first_sonine_equals_truncated_second_sonine_system(dimension):
    mix = random_mixtures(21, 200, dimension)
    hcs = homogeneous_cooling_state(mix)
    f = collision_frequencies(mix, hcs.temperature_ratio)
    M, y = second_sonine_system(mix.mass_ratio, mix.x_1, hcs, f)
    U = np.linalg.solve(M[:, :3, :3], y[:, :3, None])[..., 0]  # second-Sonine amplitudes zero
    d, dp, dprime, _, stable_a, stable_bc = first_sonine(mix.mass_ratio, mix.x_1, hcs, f)
    ok = stable_a & stable_bc
    assert ok.mean() > 0.9
    assert np.allclose(-U[ok, 0], d[ok], rtol=1e-12)
    assert np.allclose(-U[ok, 1], dp[ok], rtol=1e-12, atol=1e-15)
    assert np.allclose(-U[ok, 2], dprime[ok], rtol=1e-12, atol=1e-15)


def test_block_solver_matches_dense_solve(dimension):
    mix = random_mixtures(22, 300, dimension, alpha_min=0.1, log10_mass=2)
    hcs = homogeneous_cooling_state(mix)
    f = collision_frequencies(mix, hcs.temperature_ratio)
    M, y = second_sonine_system(mix.mass_ratio, mix.x_1, hcs, f)
    U, singular = solve_second_sonine(M, y, hcs)
    ref = np.linalg.solve(M, y[..., None])[..., 0]
    assert not singular.any()
    assert np.allclose(U, ref, rtol=1e-9, atol=1e-12)


def test_second_sonine_from_quadrature_definitions(dimension):
    """The whole 9x9 system assembled from collision integrals evaluated by quadrature."""
    mix = random_mixtures(23, 5, dimension, alpha_min=0.4)
    hcs = homogeneous_cooling_state(mix)
    closed = diffusion_coefficients(mix, 2)
    fields = {k: np.empty(mix.shape) for k in CollisionFrequencies.__dataclass_fields__}
    for i in range(mix.size):
        q = reduced_frequencies_by_quadrature(mix[i], hcs.temperature_ratio[i])
        for k in fields:
            if k.endswith("_over_x_2"):
                fields[k][i] = q[k[: -len("_over_x_2")]] / mix.x_2[i]
            elif k.endswith("_over_x_1"):
                fields[k][i] = q[k[: -len("_over_x_1")]] / mix.x_1[i]
            else:
                fields[k][i] = q[k]
    f = CollisionFrequencies(**fields)
    M, y = second_sonine_system(mix.mass_ratio, mix.x_1, hcs, f)
    U = np.linalg.solve(M, y[..., None])[..., 0]
    assert_close_report(-U[:, 0], closed.D_star, rtol=1e-9, what="D*")
    assert_close_report(-U[:, 1], closed.D_p_star, rtol=1e-8, atol=1e-12, what="D_p*")
    assert_close_report(-U[:, 2], closed.D_prime_star, rtol=1e-8, atol=1e-12, what="D'*")


@pytest.mark.parametrize("alpha", [1.0, 0.9, 0.7, 0.5, 0.3])
def test_equal_particles_self_diffusion(dimension, alpha):
    x1 = np.linspace(0.0, 1.0, 7)
    mix = Mixture.create(dimension, x1, 1.0, 1.0, alpha=alpha)
    r1, r2 = evaluate_both(mix)
    for r in (r1, r2):
        assert np.allclose(r.D_p_star, 0.0, atol=1e-14)
        assert np.allclose(r.D_prime_star, 0.0, atol=1e-14)
        assert np.allclose(r.thermal_diffusion_factor, 0.0, atol=1e-12)
        assert np.ptp(r.D_star) < 1e-12 * np.max(r.D_star)  # independent of x_1
    assert np.allclose(r1.D_star, self_diffusion_coefficient(dimension, alpha, 1), rtol=1e-13)
    assert np.allclose(r2.D_star, self_diffusion_coefficient(dimension, alpha, 2), rtol=1e-12)


def test_self_diffusion_closed_forms():
    # eq. (3.31): D*[1] = 3/(1+alpha)^2 for d = 3, 2/(1+alpha)^2 * (2 Gamma(1)/pi^0) for d = 2
    assert self_diffusion_coefficient(3, 1.0, 1) == pytest.approx(0.75)
    assert self_diffusion_coefficient(2, 1.0, 1) == pytest.approx(1.0)
    # corrected eq. (3.30) in the elastic limit: 59/58 (d = 3) and 43/42 (d = 2), not 0.34
    assert self_diffusion_coefficient(3, 1.0, 2) / 0.75 == pytest.approx(59 / 58, rel=1e-15)
    assert self_diffusion_coefficient(2, 1.0, 2) / 1.0 == pytest.approx(43 / 42, rel=1e-15)


def test_printed_eq_3_30_is_wrong_by_a_factor_d():
    a, d = 1.0, 3.0
    printed = (1 + a) / d * (12 * a**2 + 3 * (2 * d - 3) * a + 8 + 10 * d) / (
        12 * a**3 + (6 * d - 5) * a**2 + (16 * d + 1) * a + 10 * d + 12)
    assert printed == pytest.approx(0.339, abs=1e-3)
    assert self_diffusion_coefficient(3, a, 2) / self_diffusion_coefficient(3, a, 1) == \
        pytest.approx(printed * d)


def test_tracer_limit_is_exact_and_continuous(dimension):
    base = random_mixtures(31, 6, dimension, log10_mass=0.5)
    for i in range(base.size):
        m = base[i]
        x = np.array([0.0, 1e-7, 1e-5])
        mix = Mixture(m.dimension, x, m.mass_ratio, m.diameter_ratio, m.alpha_11, m.alpha_22,
                      m.alpha_12)
        for r in evaluate_both(mix):
            for v in (r.D_star, r.thermal_diffusion_factor):
                assert np.all(np.isfinite(v))
                assert v[0] == pytest.approx(v[1], rel=1e-5)
            assert r.D_p_star[0] == 0.0 and r.D_prime_star[0] == 0.0
            # D_p*, D'* vanish linearly with x_1
            assert r.D_prime_star[2] / r.D_prime_star[1] == pytest.approx(100, rel=1e-3)


def test_tracer_limit_matches_eq_3_32(dimension):
    mix = random_mixtures(32, 40, dimension, x_range=(0.0, 0.0))
    hcs = homogeneous_cooling_state(mix)
    f = collision_frequencies(mix, hcs.temperature_ratio)
    z = hcs.zeta_star
    omega_12 = f.Delta_12 - z / hcs.gamma_1
    expected = hcs.temperature_ratio * (f.nu_11 - 1.5 * z) / (
        (f.nu - 0.5 * z) * (f.nu_11 - 1.5 * z) - omega_12 * f.tau_11)
    r2 = diffusion_coefficients(mix, 2)
    ok = r2.flags == 0
    assert np.allclose(r2.D_star[ok], expected[ok], rtol=1e-12)


def test_species_exchange_symmetry(dimension):
    mix = random_mixtures(41, 300, dimension, alpha_min=0.1, log10_mass=2, x_range=(0, 1))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        direct = evaluate_both(mix)
        swapped = evaluate_both(mix.swapped())
    for r, s in zip(direct, swapped):
        assert np.array_equal(r.flags, s.flags)
        ok = r.flags == 0
        assert np.allclose(r.D_star[ok], s.D_star[ok], rtol=1e-9)
        assert np.allclose(r.D_p_star[ok], -s.D_p_star[ok], rtol=1e-8, atol=1e-14)
        assert np.allclose(r.D_prime_star[ok], -s.D_prime_star[ok], rtol=1e-8, atol=1e-14)
        assert np.allclose(r.thermal_diffusion_factor[ok], -s.thermal_diffusion_factor[ok],
                           rtol=1e-7, atol=1e-12)


def test_sonine_amplitudes_under_species_exchange():
    # A_i respond to grad x_1 = -grad x_2 (odd), B_i and C_i to grad p, grad T (even)
    mix = random_mixtures(43, 50, 3, x_range=(0, 1))
    r, s = diffusion_coefficients(mix, 2), diffusion_coefficients(mix.swapped(), 2)
    ok = r.flags == 0
    for k1, k2, sign in [("x_1_a_12_star", "x_2_a_22_star", -1),
                         ("x_1_b_12_star", "x_2_b_22_star", 1),
                         ("x_1_c_12_star", "x_2_c_22_star", 1)]:
        assert np.allclose(r.sonine[k1][ok], sign * s.sonine[k2][ok], rtol=1e-8, atol=1e-13)
        assert np.allclose(r.sonine[k2][ok], sign * s.sonine[k1][ok], rtol=1e-8, atol=1e-13)


def test_near_pure_species_uses_the_exchanged_mixture_consistently():
    x = np.array([1 - 1e-5, 1 - 1e-7, 1 - 1e-9])
    mix = Mixture(3, x, 3.0, 1.5, 0.6, 0.8, 0.7)
    r = diffusion_coefficients(mix, 2)
    lim = diffusion_coefficients(Mixture(3, 1.0, 3.0, 1.5, 0.6, 0.8, 0.7), 2)
    assert np.allclose(r.thermal_diffusion_factor, lim.thermal_diffusion_factor, rtol=1e-4)
    assert np.all(np.diff(r.D_prime_star / mix.x_2) != 0)
    assert np.allclose(r.D_prime_star / mix.x_2, r.D_prime_star[-1] / mix.x_2[-1], rtol=1e-4)


@pytest.mark.parametrize("d, lorentz", [(2, 11 / 10), (3, 13 / 12)])
def test_elastic_lorentz_gas_limit(d, lorentz):
    """Light tracer among heavy scatterers: analytic Galerkin value of D[2]/D[1].

    For the hard-sphere Lorentz gas the collision operator is multiplicative (rate ~ v), and
    the two-term Galerkin solution gives D[2]/D[1] = (M00 M11)/(M00 M11 - M01^2) with
    Maxwell moments M_lk = <v^3 phi_l phi_k>: 13/12 for d = 3 and 11/10 for d = 2.
    """
    mix = Mixture.create(d, 0.0, 1e-8, np.array([0.3, 1.0, 3.0]), alpha=1.0)
    r1, r2 = evaluate_both(mix)
    assert np.allclose(r2.D_star / r1.D_star, lorentz, rtol=1e-6)


def test_elastic_rayleigh_gas_limit():
    # heavy (Brownian) tracer: the Sonine expansion converges at first order
    mix = Mixture.create(3, 0.0, 1e8, 1.0, alpha=1.0)
    r1, r2 = evaluate_both(mix)
    assert float(r2.D_star / r1.D_star) == pytest.approx(1.0, abs=1e-6)


def test_elastic_thermal_diffusion_first_vs_second_sonine(dimension):
    mix = random_mixtures(51, 100, dimension, alpha_min=1.0)  # all alpha = 1
    r1, r2 = evaluate_both(mix)
    assert np.allclose(r1.D_prime_star, 0.0, atol=1e-14)
    assert np.allclose(r1.thermal_diffusion_factor, 0.0, atol=1e-12)
    # elastic pressure diffusion is the classical barodiffusion, x1(gamma_1 - mu/(x2+mu x1))/nu*
    nu = r1.frequencies.nu
    x1, x2, mu = mix.x_1, mix.x_2, mix.mass_ratio
    assert np.allclose(r1.D_p_star, x1 * (1 - mu / (x2 + mu * x1)) / nu, rtol=1e-12)
    assert np.all(np.abs(r2.thermal_diffusion_factor) > 1e-6)


def test_elastic_equal_density_spheres_segregate_upwards():
    # Sec. 6: equal mass density elastic hard spheres have Lambda[2] > 0 (BNE) for sigma1 > sigma2
    omega = np.linspace(1.1, 4.0, 12)
    mix = Mixture.create(3, np.array([[0.2], [0.5], [0.8]]), omega**3, omega, alpha=1.0)
    r2 = diffusion_coefficients(mix, 2)
    assert np.all(r2.thermal_diffusion_factor > 0)


def test_hurwitz_criterion_matches_eigenvalues():
    rng = np.random.default_rng(3)
    for n in (2, 3, 6, 9):
        A = rng.normal(size=(3000, n, n)) + rng.uniform(-1, 4, size=(3000, 1, 1)) * np.eye(n)
        expected = np.all(np.linalg.eigvals(A).real > 0, axis=-1)
        assert np.array_equal(hurwitz_stable(A), expected)


def test_heavy_tracer_with_unstable_pressure_diffusion_keeps_its_diffusion_coefficient():
    # mu = 9, alpha ~ 0.5-0.9: at x_1 = 0 nu* < zeta* (b, c equations unstable) but the tracer
    # D* (eq. 3.32, needs only the a-equations) exists; at x_1 > 0 D* couples to D_p*.
    mix = Mixture(3, np.array([0.0, 0.01]), 9.06441, 0.840217, 0.927834, 0.704385, 0.526427)
    from granmix.theory.sonine import FLAG_UNSTABLE

    with pytest.warns(RuntimeWarning, match="pressure/thermal"):
        for r in evaluate_both(mix):
            assert np.all(r.flags & FLAG_UNSTABLE)
            assert np.isfinite(r.D_star[0]) and r.D_star[0] > 0
            assert np.isnan(r.D_star[1])
            assert np.all(np.isnan(r.D_p_star)) and np.all(np.isnan(r.thermal_diffusion_factor))


def test_flagged_points_are_nan_with_warning():
    from granmix.theory.sonine import (
        FLAG_NEGATIVE_D,
        FLAG_SINGULAR,
        FLAG_UNSTABLE,
        FLAG_UNSTABLE_DIFFUSION,
    )

    # strong dissipation and large mass disparity reach outside the domain of the normal solution
    mix = random_mixtures(71, 3000, 3, alpha_min=0.05, log10_mass=3, x_range=(0, 1))
    with pytest.warns(RuntimeWarning, match="affected coefficients set to NaN"):
        results = evaluate_both(mix)
    for r in results:
        f = r.flags
        assert np.any(f != 0) and np.mean(f != 0) < 0.2
        bc = (f & (FLAG_UNSTABLE | FLAG_SINGULAR)) != 0
        assert np.all(np.isnan(r.D_p_star[bc])) and np.all(np.isnan(r.D_prime_star[bc]))
        d_bad = (f & (FLAG_UNSTABLE_DIFFUSION | FLAG_NEGATIVE_D | FLAG_SINGULAR)) != 0
        assert np.all(np.isnan(r.D_star[d_bad]))
        ok = f == 0
        for v in (r.D_star, r.D_p_star, r.D_prime_star, r.thermal_diffusion_factor):
            assert np.all(np.isfinite(v[ok]))
        assert np.all(r.D_star[ok] > 0)


def test_order_is_validated_and_any_order_is_one_call():
    """One entry point for every order (issue 11): N >= 3 (and the cumulant reference) is the
    order-N solution; bad orders and references are refused naming the parameter. (Before,
    order=3 raised "order must be 1 or 2" while `granmix coefficients --order 3` worked.)"""
    from granmix.theory.sonine_n import sonine_solution

    mix = Mixture.create(3, 0.3, 2.0, 1.5, alpha=0.7)
    r = diffusion_coefficients(mix, order=3)
    ref = sonine_solution(mix, 3)
    assert r.order == 3 and r.reference == "maxwellian" and r.frequencies is None
    for k in ("D_star", "D_p_star", "D_prime_star", "thermal_diffusion_factor", "condition"):
        assert np.array_equal(getattr(r, k), getattr(ref, k)), k
    for bad in (0, -1, 2.5, True, "2"):
        with pytest.raises(ValueError, match="order must be an integer >= 1"):
            diffusion_coefficients(mix, order=bad)
    with pytest.raises(ValueError, match="reference must be one of"):
        diffusion_coefficients(mix, order=2, reference="gaussian")


def test_spectrum_structure_used_by_the_stability_test(dimension):
    """eig(Omega) = eig(K_a) (twice) + eig(K_a - zeta*/2), Omega similar to the regular matrix."""
    from granmix.theory.sonine import second_sonine_stable

    mix = random_mixtures(61, 200, dimension, alpha_min=0.05, log10_mass=2.5, x_range=(0, 1))
    hcs = homogeneous_cooling_state(mix)
    f = collision_frequencies(mix, hcs.temperature_ratio)
    M, _ = second_sonine_system(mix.mass_ratio, mix.x_1, hcs, f)
    P = M.copy()
    P[:, :3, :] *= hcs.gamma_1[:, None, None]  # similarity to the paper's Omega
    ev = np.linalg.eigvals(P)
    Ka = P[:, [0, 3, 4]][:, :, [0, 3, 4]]
    ka = np.linalg.eigvals(Ka)
    expected = np.concatenate([ka, ka, ka - 0.5 * hcs.zeta_star[:, None]], axis=1)
    for e, x in zip(ev, expected):  # equal as multisets (each value found in the other set)
        dist = np.abs(e[:, None] - x[None, :])
        assert dist.min(axis=0).max() < 1e-7 * (1 + np.abs(x).max())
        assert dist.min(axis=1).max() < 1e-7 * (1 + np.abs(x).max())
    stable = np.all(ev.real > 0, axis=1)
    stable_a, stable_bc = second_sonine_stable(M, hcs)
    assert np.array_equal(stable_bc, stable)
    assert np.array_equal(stable_a, np.all(ka.real > 0, axis=1))
    assert 0 < stable.mean() < 1  # the sample covers both regimes


def test_result_converts_to_a_table_and_exposes_paper_coefficients():
    mix = Mixture.create(3, np.array([[0.0], [0.3]]), np.array([2.0, 4.0]), alpha=0.8)
    r = diffusion_coefficients(mix, 2)
    table = r.to_table()
    n = mix.size
    for key in ("mole_fraction", "D_star", "D_p_star", "D_prime_star", "thermal_diffusion_factor",
                "temperature_ratio", "zeta_star", "nu_star", "tau_12_star", "x_1_a_12_star",
                "flags"):
        assert table[key].shape == (n,), key
    assert np.allclose(table["D_star"], r.D_star.ravel())
    a12 = r.sonine_coefficient("a_12")
    assert np.all(np.isinf(a12[0]) | np.isnan(a12[0]))  # x_1 = 0: a_12* itself diverges
    assert np.allclose(a12[1] * 0.3, r.sonine["x_1_a_12_star"][1])
    with pytest.raises(KeyError, match="unknown Sonine coefficient"):
        r.sonine_coefficient("q_12")


def test_block_by_block_evaluation_equals_one_block(monkeypatch):
    import granmix.theory.diffusion as diffusion_module

    mix = random_mixtures(91, 3000, 3, alpha_min=0.05, log10_mass=2.5, x_range=(0, 1))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        whole = diffusion_coefficients(mix, 2)
        monkeypatch.setattr(diffusion_module, "CHUNK", 257)
        blocks = diffusion_coefficients(mix, 2)
    for k in ("D_star", "D_p_star", "D_prime_star", "thermal_diffusion_factor", "flags"):
        assert np.array_equal(getattr(whole, k), getattr(blocks, k), equal_nan=True), k
    for k in whole.sonine:
        assert np.array_equal(whole.sonine[k], blocks.sonine[k], equal_nan=True), k
    assert np.array_equal(whole.hcs.d_zeta_star, blocks.hcs.d_zeta_star)
    assert np.array_equal(whole.frequencies.nu_11, blocks.frequencies.nu_11)


@pytest.mark.parametrize("x1", [0.1, 0.5, 0.9])
def test_elastic_isotopic_thermal_diffusion_is_the_chapman_cowling_value(x1):
    """Rigid elastic spheres of nearly equal mass: alpha_T = (105/118)(m1 - m2)/(m1 + m2).

    The classical Chapman-Cowling result (first non-vanishing approximation, which needs the
    second Sonine polynomial); Lambda of eq. (6.3) is the thermal diffusion factor alpha_T.
    """
    mu = 1.0 + 1e-4
    lam = float(diffusion_coefficients(Mixture.create(3, x1, mu, 1.0, alpha=1.0), 2).Lambda)
    assert lam == pytest.approx(105 / 118 * (mu - 1) / (mu + 1), rel=2e-5)
