"""The converged solution (granmix.theory.converged): limits, symmetry, and the project's DSMC."""

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

import granmix
from granmix import Mixture, diffusion_coefficients
from granmix.theory.converged import solve_point
from granmix.theory.diffusion import FLAG_MEANINGS
from granmix.theory.sonine import FLAG_UNSTABLE

REFERENCE = Path(granmix.__file__).parent / "figures" / "dsmc_reference"


def _quiet(fn, *args, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return fn(*args, **kw)


def _shipped(**request) -> dict:
    """The shipped full-scale DSMC point whose request has these values."""
    for f in REFERENCE.glob("*.json"):
        rec = json.loads(f.read_text())
        if all(rec["request"].get(k) == v for k, v in request.items()):
            return rec
    raise LookupError(request)


@pytest.mark.parametrize("args, order", [
    ((2, 0.5, 2.0, 1.0, 1.0, 1.0, 1.0), 12),  # elastic mixture, d = 2
    ((3, 0.5, 1.01, 1.0, 1.0, 1.0, 1.0), 10),  # isotopic: Chapman-Cowling's Lambda
])
def test_elastic_limit_equals_the_converged_order_n_solution(args, order):
    """In the elastic limit the Sonine series converges; its order-10/12 values (changing by
    < 2e-6 relative from N - 2 to N) equal the converged solution to 1e-5."""
    m = Mixture(*args)
    c = diffusion_coefficients(m, order="converged")
    s = _quiet(diffusion_coefficients, m, order=order)
    assert float(c.D_star) == pytest.approx(float(s.D_star), rel=1e-5)
    assert float(c.Lambda) == pytest.approx(float(s.Lambda), rel=1e-5)
    assert float(c.hcs.temperature_ratio) == pytest.approx(1.0, abs=1e-6)  # level-0 quadrature


def test_species_exchange_symmetry():
    """D* is symmetric, D_p* and D'* antisymmetric under 1 <-> 2 (eq. 3.23 and j_1 = -j_2);
    gamma inverts. The grids exchange with the species, so this holds to round-off."""
    m = Mixture(3, 0.3, 2.0, 1.5, 0.8, 0.7, 0.9)
    a = diffusion_coefficients(m, order="converged")
    b = diffusion_coefficients(m.swapped(), order="converged")
    assert float(b.D_star) == pytest.approx(float(a.D_star), rel=1e-8)
    assert float(b.D_p_star) == pytest.approx(-float(a.D_p_star), rel=1e-8)
    assert float(b.D_prime_star) == pytest.approx(-float(a.D_prime_star), rel=1e-8)
    assert float(b.hcs.temperature_ratio) == pytest.approx(1 / float(a.hcs.temperature_ratio),
                                                           rel=1e-9)


def test_tracer_limit_is_the_limit_of_the_mixture():
    """x_1 = 0 is solved directly (B, C as x_i Y_i, Lambda from a finite ratio); a mixture at
    x_1 = 1e-7 gives the same D*, Lambda and HCS."""
    m = Mixture(3, np.array([0.0, 1e-7]), 3.0, 0.7, 0.9, 0.7, 0.8)
    r = diffusion_coefficients(m, order="converged")
    assert r.D_star[1] == pytest.approx(r.D_star[0], rel=1e-6)
    assert r.Lambda[1] == pytest.approx(r.Lambda[0], rel=1e-5)
    assert r.hcs.temperature_ratio[1] == pytest.approx(r.hcs.temperature_ratio[0], rel=1e-6)
    assert r.hcs.a2_1[1] == pytest.approx(r.hcs.a2_1[0], rel=1e-5)


@pytest.mark.parametrize("request_, what", [
    # self-diffusion, d = 2, alpha = 0.5
    (dict(kind="self", dimension=2, alpha_12=0.5), ("D",)),
    # Fig. 2, alpha_12 = 1: the Maxwellian T1/T2 (1.975) is 4 % below DSMC
    (dict(kind="tracer", mass_ratio=0.25, alpha_12=1.0, alpha_22=0.5), ("D", "T", "a2")),
    # Fig. 3, the heavy hot tracer mu = 5: second Sonine is 28 % low
    (dict(kind="tracer", mass_ratio=5.0, alpha_12=0.5, alpha_22=0.5), ("D", "T", "a2")),
])
def test_agrees_with_the_shipped_dsmc_points(request_, what):
    """Within 3 combined standard errors plus 0.3 % (issue 13's criterion: statistical error
    plus 0.3 %), D*, T1/T2 and a_2,1 of the tracer."""
    rec = _shipped(scale="full", **request_)
    r = rec["request"]
    m = Mixture(r["dimension"], 0.0, r["mass_ratio"], r["diameter_ratio"], r["alpha_11"],
                r["alpha_22"], r["alpha_12"])
    p = solve_point(m)

    def close(theory, value, error, rel=3e-3):
        assert abs(theory - value) <= 3 * error + rel * abs(value), (theory, value, error)

    if "D" in what:
        close(p.D_star, rec["value"], rec["error"])
    if "T" in what:
        t = rec["temperature_ratio"]
        close(p.gamma[0] / p.gamma[1], t["value"], t["error"])
    if "a2" in what:
        a = rec["a2_1"]
        close(p.a2[0], a["value"], a["error"], rel=0.0)


def test_heavy_tracer_needs_a_wide_speed_range_and_flags_unstable_bc_as_sonine_does():
    """The mu = 5 tracer's Chapman-Enskog solution has a slow tail: the accepted range is far
    beyond the Gaussian cut-off; D_p*, D'* have no stable normal solution (Sonine says so)."""
    m = Mixture(3, 0.0, 5.0, 0.5, 1.0, 0.5, 0.5)
    p = solve_point(m)
    assert p.cutoff[0] > 10
    assert p.cutoff_change <= 1e-5
    assert p.flags & FLAG_UNSTABLE
    assert np.isnan(p.D_p_star) and np.isfinite(p.D_star)
    s = _quiet(diffusion_coefficients, m, order=2)
    assert int(s.flags) & FLAG_UNSTABLE


def test_entry_point_arguments():
    m = Mixture(3, 0.5, 2.0, 1.0, 0.9, 0.9, 0.9)
    with pytest.raises(ValueError, match="converged"):
        diffusion_coefficients(m, order="converged", reference="hcs_cumulants")
    with pytest.raises(ValueError, match="resolution"):
        diffusion_coefficients(m, order=2, resolution=1)
    with pytest.raises(ValueError, match="order"):
        diffusion_coefficients(m, order="exact")
    with pytest.raises(ValueError, match="d = 2 and 3"):
        diffusion_coefficients(Mixture(4, 0.5, 2.0, 1.0, 0.9, 0.9, 0.9), order="converged")
    assert any("converged" in text for text in FLAG_MEANINGS.values())
