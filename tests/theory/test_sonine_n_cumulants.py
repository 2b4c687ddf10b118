"""Order-N Sonine solutions around the HCS reference with fourth cumulants (issue 5, item 4).

sonine_solution(..., reference="hcs_cumulants") expands A_i, B_i, C_i around
f_i^(0) = f_{i,M}[1 + a_{2,i} S2(c_i^2)], linearized in the cumulants (docs/theory.md,
"Non-Gaussian reference state"). The key check: N = 1 is the modified first Sonine
approximation of granmix.modified_sonine, which shares only the cumulant HCS with it (its
collision integrals come from the Chebyshev tables, the order-N ones from pair_brackets).
"""

import warnings

import numpy as np
import pytest
from scipy.special import gamma as Gamma

from granmix import Mixture
from granmix.modified_sonine import modified_first_sonine
from granmix.quadrature.laguerre import laguerre_values, radial_rule, sonine_s2
from granmix.theory import sonine_n
from granmix.theory.hcs_cumulants import hcs_with_cumulants
from granmix.theory.sonine_n import sonine_solution

from ..conftest import assert_close_report

FIELDS = ("D_star", "D_p_star", "D_prime_star", "thermal_diffusion_factor")


def _quiet(fn, *args, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return fn(*args, **kw)


def _cum(mix, order):
    return _quiet(sonine_solution, mix, order, reference="hcs_cumulants")


def _points(d, n, seed, mass_ratios=(0.5, 3.0)):
    """Random points over a few mass ratios (the cumulant HCS tables are built per ratio)."""
    rng = np.random.default_rng(seed)
    return Mixture(d, rng.uniform(0.05, 0.95, n), rng.choice(mass_ratios, n),
                   10 ** rng.uniform(-0.3, 0.3, n), rng.uniform(0.4, 1, n),
                   rng.uniform(0.4, 1, n), rng.uniform(0.4, 1, n))


def test_order_one_is_the_modified_first_sonine_approximation(dimension):
    mix = _points(dimension, 6, 90 + dimension)
    general = _cum(mix, 1)
    modified = _quiet(modified_first_sonine, mix)
    for k in FIELDS:
        assert_close_report(getattr(general, k), getattr(modified, k), rtol=1e-10, atol=1e-13,
                            what=k)
    assert general.reference == "hcs_cumulants"


def test_order_one_at_the_tracer_ends():
    mix = Mixture(3, np.array([0.0, 1.0]), 3.0, 1.5, 0.7, 0.8, 0.6)
    general, modified = _cum(mix, 1), _quiet(modified_first_sonine, mix)
    for k in ("D_star", "D_p_star", "D_prime_star"):
        assert_close_report(getattr(general, k), getattr(modified, k), rtol=1e-10, atol=1e-13,
                            what=k)
    # Lambda at the ends: Richardson extrapolation here, analytic limit in modified_sonine
    assert_close_report(general.thermal_diffusion_factor, modified.thermal_diffusion_factor,
                        rtol=1e-6, what="Lambda")


@pytest.mark.parametrize("order", [1, 2, 3])
def test_elastic_mixtures_equal_the_maxwellian_engine(order):
    """alpha = 1: the cumulants vanish, so both references give the same solution."""
    mix = Mixture.create(3, np.array([0.2, 0.7]), np.array([3.0, 0.5]), 1.3, alpha=1.0)
    assert np.all(np.abs(hcs_with_cumulants(mix).a2_1) < 1e-13)
    a, b = _cum(mix, order), _quiet(sonine_solution, mix, order)
    for k in FIELDS:
        assert_close_report(getattr(a, k), getattr(b, k), rtol=1e-10, atol=1e-13, what=k)


@pytest.mark.parametrize("order", [2, 3])
def test_cumulant_path_with_zero_cumulants_is_the_maxwellian_system(order):
    """Inelastic points, Maxwellian HCS and a_2 = 0 fed through the cumulant assembly
    (Gram matrices, weighted brackets, sources, moment transform): same solution."""
    mix = _points(3, 3, 7)
    flat = Mixture(*(np.reshape(v, -1) for v in mix.as_dict().values()))
    for p, state in enumerate(sonine_n._states(sonine_n.reference_hcs(flat, "maxwellian"))):
        out = []
        for ref in ("maxwellian", "hcs_cumulants"):
            s = sonine_n._point_system(flat[p], state, order, ref)
            x, *_ = sonine_n._solve_point(s.M, s.y, s.scale, float(flat.x_1[p]))
            out.append(x @ s.transform.T)
        assert np.allclose(out[0], out[1], rtol=1e-11, atol=1e-13)


@pytest.mark.parametrize("order", [1, 2, 3])
def test_exchange_symmetry(order):
    mix = Mixture(3, np.array([0.3, 0.8]), np.array([2.0, 0.5]), np.array([1.4, 0.8]),
                  0.6, 0.8, 0.7)
    r, s = _cum(mix, order), _cum(mix.swapped(), order)
    assert np.allclose(r.D_star, s.D_star, rtol=1e-9)
    assert np.allclose(r.D_p_star, -s.D_p_star, rtol=1e-8, atol=1e-13)
    assert np.allclose(r.D_prime_star, -s.D_prime_star, rtol=1e-8, atol=1e-13)
    assert np.allclose(r.thermal_diffusion_factor, -s.thermal_diffusion_factor, rtol=1e-8)


def test_broadcasting_over_a_grid_equals_pointwise_evaluation():
    mix = Mixture.create(3, np.array([[0.2], [0.6]]), 2.0, 1.0,
                         alpha=np.array([0.6, 0.8, 1.0]))
    grid = _cum(mix, 2)
    assert grid.D_star.shape == (2, 3) and grid.amplitudes.shape == (2, 3, 3, 3)
    for idx in np.ndindex(2, 3):
        point = Mixture(*(np.broadcast_to(v, (2, 3))[idx] for v in mix.as_dict().values()))
        single = _cum(point, 2)
        for k in FIELDS:
            assert float(getattr(single, k)) == pytest.approx(float(getattr(grid, k)[idx]),
                                                              rel=1e-13)


@pytest.mark.parametrize("order", [1, 3])
def test_the_dropped_species_two_row_holds_momentum_conservation(order):
    """The species-2 l = 0 Galerkin rows (not solved) are satisfied by the solution: the
    cumulant-linearized operators, Gram matrices and sources conserve momentum."""
    mix = Mixture(3, 0.3, 2.5, 1.4, 0.6, 0.8, 0.7)
    flat = Mixture(*(np.reshape(v, -1) for v in mix.as_dict().values()))
    state = sonine_n._states(sonine_n.reference_hcs(flat, "hcs_cumulants"))[0]
    s = sonine_n._point_system(mix, state, order, "hcs_cumulants")
    x, *_ = sonine_n._solve_point(s.M, s.y, s.scale, 0.3)
    u = s.P @ (x @ s.transform.T).ravel()
    residual = s.full_M @ u - s.full_y
    assert np.abs(residual).max() < 1e-12 * np.abs(s.full_M @ u).max()


def test_reference_is_validated():
    with pytest.raises(ValueError, match="reference must be one of"):
        sonine_solution(Mixture.create(3, 0.5), 2, reference="gaussian")


@pytest.mark.parametrize("d", [2, 3])
def test_sources_against_direct_velocity_integration(d):
    """The projections of (3.11)-(3.13) with f^(0) = f_M[1 + a_2 S2] (d/dx_1 by finite
    differences along the cumulant HCS, d/dV by a complex step, radial trapezoid rule)."""
    order, x1, mu = 4, 0.3, 2.0
    mix = Mixture(d, x1, mu, 1.2, 0.6, 0.7, 0.65)
    flat = Mixture(*(np.reshape(v, -1) for v in mix.as_dict().values()))
    state = sonine_n._states(sonine_n.reference_hcs(flat, "hcs_cumulants"))[0]
    y = sonine_n._point_system(mix, state, order, "hcs_cumulants").full_y
    h = 1e-5
    hx = hcs_with_cumulants(Mixture(d, np.array([x1 - h, x1, x1 + h]), mu, 1.2, 0.6, 0.7, 0.65))
    m = np.array([mu / (1 + mu), 1 / (1 + mu)])
    rho = x1 * m[0] + (1 - x1) * m[1]
    for i in (0, 1):
        gam = (hx.gamma_1, hx.gamma_2)[i]
        a2 = (hx.a2_1, hx.a2_2)[i]
        xs = np.array([x1 - h, x1, x1 + h]) if i == 0 else 1 - np.array([x1 - h, x1, x1 + h])
        V = np.linspace(0, 12 * np.sqrt(gam[1] / m[i]), 60001)
        area = 2 * np.pi ** (d / 2) / Gamma(d / 2)

        def f0(k, V=V, i=i, gam=gam, xs=xs, a2=a2):
            c2 = m[i] * V**2 / (2 * gam[k])
            return (xs[k] * (m[i] / (2 * np.pi * gam[k])) ** (d / 2) * np.exp(-c2)
                    * (1 + a2[k] * sonine_s2(c2, d)))

        L = laguerre_values(m[i] * V**2 / (2 * gam[1]), order, d / 2)
        f, df_dx = f0(1), (f0(2) - f0(0)) / (2 * h)
        df_dV = f0(1, V + 1e-30j).imag / 1e-30
        radial = area * V ** (d - 1)
        A = -np.trapezoid(L * V**2 * df_dx * radial, V, axis=-1)
        B = -np.trapezoid(L * (V**2 * f + V * df_dV / rho) * radial, V, axis=-1)
        C = np.trapezoid(L * V**2 * (f + 0.5 * (d * f + V * df_dV)) * radial, V, axis=-1)
        n2 = 2 * order
        for fam, direct in enumerate((A, B, C)):
            got = y[fam * n2 + i * order: fam * n2 + (i + 1) * order]
            assert np.allclose(got, direct, rtol=1e-8, atol=1e-9), (i, fam, got, direct)


def test_gram_matrix_of_the_cumulant_reference():
    """G_lk = int xi_l . f^(0) xi_k: the a_2 part couples l, k within two steps and keeps the
    second moment (G_00 unchanged; G_0k = a_2 (N_2 delta_k2 - N_1 delta_k1))."""
    from granmix.quadrature.laguerre import basis_norms

    for d in (2, 3, 5):
        rule = radial_rule(5, d)
        S = rule.gram(sonine_s2(rule.x, d))
        norms = basis_norms(5, d, 2.0, 1.0)  # 2T/m = 1
        assert np.allclose(rule.gram(), np.diag(norms), rtol=1e-13, atol=1e-13)
        assert np.allclose(S, S.T, atol=1e-13)
        assert np.allclose(S[0], [0, -norms[1], norms[2], 0, 0], atol=1e-12)
        assert np.allclose(np.triu(S, 3), 0, atol=1e-11)


def test_both_trial_weights_converge_to_the_same_limit():
    """Trial functions f^(0) V L_k (default, linearized: N = 1 is the modified first Sonine)
    and f_M V L_k (exactly linear in a_2) span the same space as N grows: at N = 6 the two
    self-diffusion coefficients agree to O(a_2^2) although N = 1 differs by 1.5 %."""
    mix = Mixture.create(3, 0.5, 1.0, 1.0, alpha=0.5)
    flat = Mixture(*(np.reshape(v, -1) for v in mix.as_dict().values()))
    state = sonine_n._states(sonine_n.reference_hcs(flat, "hcs_cumulants"))[0]

    def d_star(order, trial_weight):
        s = sonine_n._point_system(mix, state, order, "hcs_cumulants", trial_weight=trial_weight)
        x, *_ = sonine_n._solve_point(s.M, s.y, s.scale, 0.5)
        return -x[0, 0]

    a2 = state.a2[0]
    assert abs(d_star(1, False) / d_star(1, True) - 1) > 0.01
    assert abs(d_star(6, False) / d_star(6, True) - 1) < 2 * a2**2
