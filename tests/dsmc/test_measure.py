"""Estimators on synthetic series with known answers."""

import math

import numpy as np
import pytest

from granmix.dsmc import measure
from granmix.dsmc.run import ReplicaResult


def synthetic(D=1.3, tau=0.8, d=3, blocks=5, K=20, ds=0.5, noise=0.0, seed=0, zeta=0.4,
              drift=0.0):
    """Exponential VACF C(s) = (d/2) e^{-s/tau}: <rho^2> = 2 d D (s - tau(1 - e^{-s/tau}))
    and (2/d)<c0.rho> = D (1 - e^{-s/tau}) with D = tau (eq. 3.23 units); Haff's law
    T(s) = T0 e^{-zeta s}, so the physical time is nu_0(0) t = (2/zeta)(e^{zeta s/2} - 1).
    ``drift``: relative change of D per block (a non-stationary run)."""
    rng = np.random.default_rng(seed)
    s = ds * np.arange(1, K + 1)
    msd = d * D * (s - tau * (1 - np.exp(-s / tau)))
    gk = d / 2 * D * (1 - np.exp(-s / tau))
    vacf = d / 2 * np.exp(-s / tau)
    shape = (blocks, K, 2)
    trend = (1 + drift * np.arange(blocks))[:, None, None]

    def bump(x):
        return np.broadcast_to(x[None, :, None], shape) * trend * (
            1 + noise * rng.standard_normal(shape))

    zeros = np.zeros(shape)
    ones = np.ones((blocks, 1))
    return ReplicaResult(
        config={"mixture": {"dimension": d}}, replica=0, species_counts=(10, 30), sample_s=s,
        msd=bump(msd), gk=bump(gk), vacf=bump(vacf), vacf0=np.ones((blocks, 2)) * d / 2,
        temperature=np.ones(shape), a2=zeros, log_temperature=-zeta * s[None, :] * ones,
        time=2 / zeta * np.expm1(zeta * s / 2)[None, :] * ones,
        transient_s=np.zeros(1), transient_temperature=np.ones((1, 2)),
        transient_a2=np.zeros((1, 2)), collisions=0, candidates=0, reduced_time=0.0)


def test_diffusion_estimators_recover_exact_value():
    tau = 0.8
    r = synthetic(D=tau, tau=tau)
    out = measure.diffusion([r], (0, 1))
    # window [L/2, L] = [5, 10]: ballistic corrections ~ e^{-5/0.8}
    assert out["msd"].value == pytest.approx(tau, rel=5e-3)
    assert out["gk"].value == pytest.approx(tau, rel=5e-3)
    assert out["msd"].n == 5


def test_real_time_estimator_equals_reduced_time_estimator_under_haff_law():
    """Eq. (4.1) in physical time with T(t) integrated as Haff's law is the MSD slope in s."""
    for zeta in (1e-9, 0.4, 1.2):
        out = measure.diffusion([synthetic(D=0.8, tau=0.8, zeta=zeta, K=40)], (0, 1))
        assert out["real_time"].value == pytest.approx(out["msd"].value, rel=1e-9)


def test_correlation_time_of_an_exponential_vacf():
    for tau in (0.4, 2.0, 15.0):
        s = 0.5 * np.arange(1, int(20 * tau / 0.5) + 2)
        c = measure.correlation_time(s, np.exp(-s / tau))
        assert c["resolved"] and c["exponential"] == pytest.approx(tau, rel=1e-9)
        assert c["value"] == pytest.approx(tau, rel=0.05)  # trapezoid rule on 0.5 samples
    short = measure.correlation_time(s[:10], np.exp(-s[:10] / 15.0))
    assert not short["resolved"]


def test_window_dependence_and_a_too_early_window_are_flagged():
    """A window at [L/2, L] = [1, 2] with tau = 0.8: the MSD slope still grows inside the
    window (late half > early half) and the window starts 1.25 correlation times in."""
    ok = [synthetic(D=0.8, tau=0.8, K=40, noise=1e-3, seed=k, blocks=6) for k in range(2)]
    est = {"hcs": measure.hcs(ok), "diffusion": measure.diffusion(ok, (0,))}
    assert measure.assess(ok, est) == {"converged": True, "reasons": []}
    bad = [synthetic(D=0.8, tau=0.8, K=4, noise=1e-3, seed=k, blocks=6) for k in range(2)]
    est = {"hcs": measure.hcs(bad), "diffusion": measure.diffusion(bad, (0,))}
    verdict = measure.assess(bad, est)
    assert not verdict["converged"]
    text = " ".join(verdict["reasons"])
    assert "depends on the fitting window" in text and "blocks too short" in text
    few = [synthetic(D=0.8, tau=0.8, K=40, noise=1e-3, blocks=4)]
    est = {"hcs": measure.hcs(few), "diffusion": measure.diffusion(few, (0,))}
    assert "only 4 blocks" in measure.assess(few, est)["reasons"][0]


def test_a_drift_over_the_blocks_is_flagged():
    runs = [synthetic(D=0.8, tau=0.8, K=40, noise=1e-3, seed=k, blocks=8, drift=0.01)
            for k in range(2)]
    est = {"hcs": measure.hcs(runs), "diffusion": measure.diffusion(runs, (0,))}
    tr = est["diffusion"]["trend"]
    assert abs(tr.value - 0.008) < 4 * tr.error and tr.error < 0.002
    assert any("drifts over the blocks" in r for r in measure.assess(runs, est)["reasons"])


def test_relaxation_time_fit():
    from granmix.dsmc.policy import relaxation_time

    rng = np.random.default_rng(1)
    s = 0.5 * np.arange(1, 401)
    for tau in (1.0, 7.0, 30.0):
        y = 21.0 - 20.0 * np.exp(-s / tau) + 0.05 * rng.standard_normal(s.size)
        assert relaxation_time(s, y) == pytest.approx(tau, rel=0.05)
    assert relaxation_time(s, 3.0 + 0.05 * rng.standard_normal(s.size)) is None  # stationary


def test_hcs_cooling_rate_from_log_temperature():
    h = measure.hcs([synthetic()])
    assert h["zeta_star"].value == pytest.approx(0.4)
    assert h["temperature_ratio"].value == 1.0


def test_block_estimate_standard_error():
    v = np.array([1.0, 2.0, 3.0, 4.0])
    e = measure.block_estimate(v)
    assert e.value == 2.5 and e.error == pytest.approx(np.std(v, ddof=1) / 2) and e.n == 4
    assert math.isnan(measure.block_estimate([1.0]).error)


def test_error_bars_cover_the_truth_at_the_nominal_rate():
    """Noisy synthetic blocks: the 2-sigma interval covers the true value ~95% of the time."""
    hits = 0
    trials = 200
    for k in range(trials):
        r = synthetic(D=0.8, tau=0.8, noise=0.05, seed=k, blocks=8)
        est = measure.block_estimate(measure.diffusion_blocks(r, (0,))["gk"])
        hits += abs(est.value - 0.8 * (1 - np.exp(-5 / 0.8) / 1.0) ) < 2 * est.error + 0.004
    assert 0.85 < hits / trials <= 1.0


def test_weighted_mean_is_the_inverse_variance_mean_with_its_chi2():
    """Two measurements 1 ± 1 and 3 ± 2: weights 1 and 1/4, mean 7/5, error 2/sqrt(5),
    chi^2 = (2/5)^2 + (8/5)^2/4; equal errors give the plain mean and error/sqrt(n); bad
    input is refused with a message."""
    mean, err, chi2 = measure.weighted_mean([1.0, 3.0], [1.0, 2.0])
    assert mean == pytest.approx(1.4) and err == pytest.approx(2 / math.sqrt(5))
    assert chi2 == pytest.approx(0.16 + 0.64)
    mean, err, chi2 = measure.weighted_mean([0.2, 0.4, 0.3], [0.1] * 3)
    assert mean == pytest.approx(0.3) and err == pytest.approx(0.1 / math.sqrt(3))
    assert chi2 == pytest.approx(2.0)
    for values, errors in (([], []), ([1.0], [1.0, 2.0]), ([1.0], [0.0]),
                           ([1.0], [math.nan]), ([math.inf], [1.0])):
        with pytest.raises(ValueError, match="weighted_mean"):
            measure.weighted_mean(values, errors)
