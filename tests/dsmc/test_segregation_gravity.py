"""Segregation with gravity (granmix.dsmc.segregation.gravity_segregation, docs/segregation_dsmc.md
"Gravity"): the slope of ln(n_1/n_2) and which species rises, the Navier-Stokes prediction
-Lambda d ln T/dz - Lambda_p d ln p/dz, the elastic barometric identity of Lambda_p, and the
summary with and without gravity. Synthetic block sums (no simulation), except where said."""

import math
import warnings

import numpy as np
import pytest

from granmix import Mixture, diffusion_coefficients
from granmix.dsmc import _slab_kernels as SK
from granmix.dsmc import segregation as seg
from granmix.dsmc.slab import SlabConfig, SlabResult

MIX = Mixture.create(3, 0.5, 2.0, 1.0, alpha=1.0)


def _synthetic(slope, gravity=0.04, blocks=20, samples=200, seed=1, t_slope=-0.05,
               p_slope=-0.02):
    """Block sums of a slab of H = 20 with 40 bins whose ln(n_1/n_2) has the given slope in z,
    ln T the slope ``t_slope`` (T = 3 at z = 0) and ln(nT) the slope ``p_slope``; Poisson
    counts per block, velocities at rest with the exact second moments."""
    cfg = SlabConfig(MIX, (3.0, 1.0), height=20.0, particles=40000, gravity=gravity, bins=40,
                     blocks=blocks)
    rng = np.random.default_rng(seed)
    z = seg.bin_centres(cfg)
    t = 3.0 * np.exp(t_slope * z)
    n = np.exp(p_slope * z) / t
    n /= n.mean()
    ratio = np.exp(slope * (z - 10.0))
    ni = np.stack([n * ratio / (1 + ratio), n / (1 + ratio)], -1)  # [bin, species]
    expected = samples * cfg.particles / cfg.nbins * ni
    m = cfg.masses
    bins = np.zeros((blocks, cfg.nbins, 2, SK.NSUM))
    cnt = rng.poisson(np.broadcast_to(expected, (blocks, *expected.shape))).astype(float)
    bins[..., SK.COUNT] = cnt
    bins[..., SK.VZ2] = cnt * t[None, :, None] / m
    bins[..., SK.V2] = 3.0 * cnt * t[None, :, None] / m
    res = SlabResult(config=cfg.as_dict(), species_counts=cfg.species_counts, bins=bins,
                     samples=np.full(blocks, float(samples)),
                     walls=np.zeros((blocks, 2, 2, 2)), loss=np.zeros((blocks, 3)),
                     thermostat=np.zeros((blocks, 2)), block_time=1.0, collisions=1,
                     candidates=2, steps=1, final_kinetic_energy=0.0)
    return res, cfg


THEORY = {"converged": 0.30, "second_sonine": 0.28,
          "pressure_diffusion_factor": {"converged": -0.6667, "second_sonine": -0.6667}}


@pytest.mark.parametrize("slope, rises", [(0.01, "species 1"), (-0.01, "species 2"),
                                          (0.0, "undecided")])
def test_the_slope_of_ln_n1_over_n2_and_which_species_rises(slope, rises):
    res, cfg = _synthetic(slope)
    out = seg.gravity_segregation(res, cfg, (3.0, 17.0), THEORY)
    s = out["slope_ln_n1_over_n2"]
    assert s["error"] > 0 and abs(s["value"] - slope) < 4 * s["error"]
    assert s["error"] < 0.002  # resolved: +-0.01 is more than 3 errors
    assert out["rises"] == rises
    # a run that is not a result decides nothing
    assert seg.gravity_segregation(res, cfg, (3.0, 17.0), THEORY, valid=False)["rises"] == \
        "undecided"


def test_the_prediction_is_minus_lambda_grad_ln_t_minus_lambda_p_grad_ln_p():
    res, cfg = _synthetic(0.0, t_slope=-0.05, p_slope=-0.02)
    out = seg.gravity_segregation(res, cfg, (3.0, 17.0), THEORY)
    grads = out["gradients"]
    assert grads["ln_T"]["value"] == pytest.approx(-0.05, rel=1e-9)  # T has no noise here
    gp = grads["ln_p_zz"]
    assert abs(gp["value"] + 0.02) < 4 * gp["error"]
    pr = out["predicted_slope"]["converged"]
    assert pr["value"] == pytest.approx(-0.30 * grads["ln_T"]["value"]
                                        + 0.6667 * gp["value"], rel=1e-9)
    assert pr["thermal_term"] == pytest.approx(0.015) and pr["pressure_term"] < 0
    assert pr["value"] == pytest.approx(pr["thermal_term"] + pr["pressure_term"])
    assert out["predicted_slope"]["second_sonine"]["Lambda"] == 0.28
    # the paper's criterion: the thermal term alone; here the pressure term does not reverse it
    g0 = out["zero_gravity_criterion"]
    assert g0["predicted_slope"]["value"] == pytest.approx(0.015)
    assert g0["rises"] == "species 1" and g0["paper_regime"] == "BNE"
    assert g0["reversed_by_gravity"] is (pr["value"] < 0)
    # the measured slope (0) against the prediction, in errors of the difference
    diff = out["slope_ln_n1_over_n2"]["value"] - pr["value"]
    assert np.sign(pr["deviation_in_errors"]) == np.sign(diff)
    assert abs(pr["deviation_in_errors"]) > 3  # the slope is 0, the prediction is not
    # the formula itself, broadcast, and eq. (6.1) when the pressure is uniform
    np.testing.assert_allclose(seg.predicted_slope([0.3, -0.3], [-0.5, 1.0], -0.04, -0.02),
                               [0.012 - 0.01, -0.012 + 0.02])
    assert seg.predicted_slope(0.3, -0.5, -0.04, 0.0) == pytest.approx(0.012)
    # elastic and isothermal: the barometric slope (m_2 - m_1) g/T
    m1, m2, x1, g, temp = 2.0, 1.0, 0.5, 0.04, 1.5
    mbar = x1 * m1 + (1 - x1) * m2
    assert seg.predicted_slope(0.3, (m2 - m1) / mbar, 0.0, -mbar * g / temp) == \
        pytest.approx((m2 - m1) * g / temp)


@pytest.mark.parametrize("x1, mu, omega", [(0.5, 2.0, 1.0), (0.2, 4.0, 2.0), (0.7, 0.25, 1.5)])
def test_elastic_pressure_diffusion_factor_is_the_barometric_one(x1, mu, omega):
    """Elastic gases: Lambda_p = D_p*/(x_1 x_2 D*) = (m_2 - m_1)/m_bar in every Sonine order
    (the pressure-diffusion driving force of the Chapman-Enskog theory, x_1 - rho_1/rho =
    x_1 x_2 (m_2 - m_1)/m_bar, enters with D itself), so that an isothermal gas under gravity
    has n_i ~ exp(-m_i g z/T); the converged solution to its grid accuracy (4e-6 here)."""
    mix = Mixture.create(3, x1, mu, omega, alpha=1.0)
    exact = (1.0 - mu) / (x1 * mu + (1.0 - x1))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        for order in (1, 2, 6):
            r = diffusion_coefficients(mix, order=order)
            assert float(r.D_p_star) / (x1 * (1 - x1) * float(r.D_star)) == \
                pytest.approx(exact, rel=1e-12)
        r = diffusion_coefficients(mix, order="converged")
    assert float(r.D_p_star) / (x1 * (1 - x1) * float(r.D_star)) == pytest.approx(exact,
                                                                                  rel=2e-5)
    # and _theory reports it, for the solutions it quotes
    th = seg._theory(mix, x1, [x1], pressure=True)["pressure_diffusion_factor"]
    for key in ("first_sonine", "second_sonine", "order_6"):
        assert th[key] == pytest.approx(exact, rel=1e-12)
    assert th["converged"] == pytest.approx(exact, rel=2e-5)


@pytest.fixture
def fast_theory(monkeypatch):
    """The converged solution replaced by order 6 (seconds a point; structure only)."""
    real = seg.diffusion_coefficients

    def fake(mixture, order=2, **kw):
        return real(mixture, order=6 if order == "converged" else order, **kw)

    monkeypatch.setattr(seg, "diffusion_coefficients", fake)


def test_summary_without_gravity_has_no_gravity_block(fast_theory):
    res, cfg = _synthetic(0.01, gravity=0.0, p_slope=0.0)
    out = seg.summarize(res, cfg)
    assert "gravity" not in out
    assert "pressure_diffusion_factor" not in out["theory"]
    assert out["regime"] in ("BNE", "RBNE", "undecided")
    lam = out["thermal_diffusion_factor"]
    assert "note" not in lam and "is_thermal_diffusion_factor" not in lam
    assert math.isfinite(out["deviation_from_converged_in_errors"])


def test_summary_with_gravity_labels_the_lambda_fit_and_holds_the_gravity_block(fast_theory):
    res, cfg = _synthetic(0.01, gravity=0.04, p_slope=-0.02)
    out = seg.summarize(res, cfg)
    keys = list(out)
    assert keys.index("gravity") == keys.index("regime_convention") + 1
    g = out["gravity"]
    assert g["gravity"] == 0.04 and g["barometric_number"] == pytest.approx(
        0.04 * 20 * 1.5 / 2.0)
    assert set(g["predicted_slope"]) == {"converged", "second_sonine"}
    lp = out["theory"]["pressure_diffusion_factor"]
    assert lp["converged"] == pytest.approx(-1 / 1.5, rel=0.02)  # at the bulk x_1 ~ 0.5
    assert g["predicted_slope"]["converged"]["Lambda_p"] == lp["converged"]
    lam = out["thermal_diffusion_factor"]
    assert lam["is_thermal_diffusion_factor"] is False and "not the thermal" in lam["note"]
    assert out["regime"].startswith("not applicable")
    assert math.isnan(out["deviation_from_converged_in_errors"])


def test_the_gravity_block_of_a_run_without_gravity_on_request(fast_theory):
    """``gravity_block=True`` (the g = 0 row of the gravity table): the block is there, Lambda
    keeps its meaning (no note, the regime and the deviation as without the block)."""
    res, cfg = _synthetic(0.01, gravity=0.0, p_slope=0.0)
    plain = seg.summarize(res, cfg)
    out = seg.summarize(res, cfg, gravity_block=True)
    assert out["gravity"]["gravity"] == 0.0 and out["gravity"]["barometric_number"] == 0.0
    assert out["regime"] == plain["regime"]
    assert out["thermal_diffusion_factor"] == plain["thermal_diffusion_factor"]
    assert out["deviation_from_converged_in_errors"] == \
        plain["deviation_from_converged_in_errors"]
