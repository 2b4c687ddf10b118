"""Every approximation of the one entry point, through the same properties (hypothesis).

``APPROXIMATIONS`` lists what :func:`granmix.diffusion_coefficients` offers: Sonine orders
1-4 around the Maxwellian reference (1, 2: the closed forms; 3, 4: the order-N Galerkin
solution) and around the HCS with fourth cumulants, and the converged solution. A new
approximation is added here and inherits every test: finite or flagged outputs, the
1 <-> 2 exchange symmetry (D* even, D_p*, D'*, Lambda odd), grid evaluation equal to point
evaluation, and broadcasting of the mixture's parameter arrays.
"""

import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from granmix import Mixture, diffusion_coefficients
from granmix.theory.sonine import (
    FLAG_NEGATIVE_D,
    FLAG_NOT_CONVERGED,
    FLAG_SINGULAR,
    FLAG_UNSTABLE,
    FLAG_UNSTABLE_DIFFUSION,
)

#: (order, reference, hypothesis examples): the examples reflect the cost of one evaluation
#: (closed forms: vectorized, ~1 ms; order N: ~5-15 ms; cumulant reference: ~0.1-0.2 s;
#: the converged solution: ~1-20 s)
APPROXIMATIONS = [(1, "maxwellian", 120), (2, "maxwellian", 120), (3, "maxwellian", 25),
                  (4, "maxwellian", 25), (1, "hcs_cumulants", 8), (2, "hcs_cumulants", 8),
                  (3, "hcs_cumulants", 8), (4, "hcs_cumulants", 8),
                  ("converged", "converged", 1)]
IDS = [f"N{n}-{ref}" for n, ref, _ in APPROXIMATIONS]

alpha = st.floats(0.1, 1.0)
params = st.tuples(st.sampled_from([2, 3]),
                   st.one_of(st.just(0.0), st.just(1.0), st.floats(0.0, 1.0)),
                   st.floats(-2.0, 2.0), st.floats(-0.7, 0.7), alpha, alpha, alpha)
ANY_FLAG = (FLAG_UNSTABLE | FLAG_UNSTABLE_DIFFUSION | FLAG_NEGATIVE_D | FLAG_SINGULAR
            | FLAG_NOT_CONVERGED)
FIELDS = ("D_star", "D_p_star", "D_prime_star", "thermal_diffusion_factor")


def _mixture(p):
    d, x, lm, ls, a11, a22, a12 = p
    return Mixture(d, x, 10.0**lm, 10.0**ls, a11, a22, a12)


def _evaluate(m, order, reference):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        if order == "converged":  # its own HCS is its reference
            return diffusion_coefficients(m, order)
        return diffusion_coefficients(m, order, reference=reference)


def _settings(examples):
    return settings(max_examples=examples, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])


@pytest.mark.parametrize("order, reference, examples", APPROXIMATIONS, ids=IDS)
def test_finite_or_flagged_and_exchange_symmetric(order, reference, examples):
    @_settings(examples)
    @given(params)
    def check(p):
        m = _mixture(p)
        r = _evaluate(m, order, reference)
        assert r.order == order and r.reference == reference
        if r.flags == 0:
            assert all(np.isfinite(getattr(r, k)) for k in FIELDS)
            assert r.D_star > 0
        else:
            assert r.flags & ANY_FLAG
            assert np.isnan(r.thermal_diffusion_factor)
        s = _evaluate(m.swapped(), order, reference)
        if r.flags == 0 and s.flags == 0:
            assert np.isclose(r.D_star, s.D_star, rtol=1e-7)
            for k in FIELDS[1:]:
                assert np.isclose(getattr(r, k), -getattr(s, k), rtol=1e-6, atol=1e-10), k

    check()


@pytest.mark.parametrize("order, reference, examples", APPROXIMATIONS, ids=IDS)
def test_grid_equals_points_and_broadcasts(order, reference, examples):
    @_settings(1 if examples < 4 else max(4, examples // 4))
    @given(params)
    def check(p):
        d, x, lm, ls, a11, a22, a12 = p
        xs = np.array([[0.0], [x]])  # (2, 1) against a (1, 2) mass ratio: a (2, 2) grid
        mus = 10.0 ** np.array([[lm, -lm]])
        grid = Mixture(d, xs, mus, 10.0**ls, a11, a22, a12)
        r = _evaluate(grid, order, reference)
        for k in FIELDS + ("flags",):
            assert np.shape(getattr(r, k)) == (2, 2), k
        for i in range(2):
            for j in range(2):
                q = _evaluate(Mixture(d, xs[i, 0], mus[0, j], 10.0**ls, a11, a22, a12), order,
                              reference)
                assert int(r.flags[i, j]) == int(q.flags)
                for k in FIELDS:
                    a, b = getattr(r, k)[i, j], float(getattr(q, k))
                    assert (np.isnan(a) and np.isnan(b)) or np.isclose(a, b, rtol=1e-10,
                                                                     atol=1e-12), k

    check()


def test_the_list_covers_every_order_up_to_four_with_both_references_and_converged():
    from granmix.theory.sonine_n import REFERENCES

    assert {(n, ref) for n, ref, _ in APPROXIMATIONS} == {
        (n, ref) for n in (1, 2, 3, 4) for ref in REFERENCES} | {("converged", "converged")}
