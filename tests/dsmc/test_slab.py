"""The slab run (granmix.dsmc.slab): equilibrium and heat-conduction profiles, determinism,
checkpoints and resume, input validation."""

import numpy as np
import pytest
from scipy import stats

from granmix.dsmc.segregation import profile_rows, profiles
from granmix.dsmc.slab import SlabConfig, run_slab
from granmix.mixture import Mixture, ParameterError


def _one_species(d=3):
    """Two mechanically identical species: a one-component elastic gas."""
    return Mixture.create(d, 0.5, 1.0, 1.0, alpha=1.0)


def _small(mix, walls=(1.0, 1.0), **kw):
    args = dict(height=5.0, particles=2000, transient=20.0, blocks=10, block_length=10.0,
                bins=10, seed=4)
    args.update(kw)
    return SlabConfig(mix, walls, **args)


def test_equal_wall_temperatures_give_a_uniform_equilibrium_gas():
    """Diffuse walls both at T = 1.2, alpha = 1: the stationary state is the equilibrium,
    uniform density and T = 1.2 in every bin (chi^2 of the bins against the block errors,
    p > 1e-4) and no heat flux."""
    cfg = _small(_one_species(), (1.2, 1.2))
    res = run_slab(cfg)
    rows = profile_rows(res, cfg)
    n = np.array([r["n_1"] + r["n_2"] for r in rows])
    n_err = np.array([np.hypot(r["n_1_error"], r["n_2_error"]) for r in rows])
    t = np.array([r["T"] for r in rows])
    t_err = np.array([r["T_error"] for r in rows])
    q = np.array([r["q_z"] for r in rows])
    q_err = np.array([r["q_z_error"] for r in rows])
    dof = len(rows)
    assert stats.chi2.sf(np.sum(((n - 1.0) / n_err) ** 2), dof) > 1e-4
    assert stats.chi2.sf(np.sum(((t - 1.2) / t_err) ** 2), dof) > 1e-4
    assert stats.chi2.sf(np.sum((q / q_err) ** 2), dof) > 1e-4
    # the test can fail: the same profiles are far from a wrong temperature
    assert stats.chi2.sf(np.sum(((t - 1.25) / t_err) ** 2), dof) < 1e-6


@pytest.mark.parametrize("d", [2, 3])
def test_hot_bottom_plate_conducts_heat_upwards(d):
    """T_bottom = 2 > T_top = 1: T falls with height, q_z > 0 in every bin, the heat flux is
    uniform (elastic gas, steady) and equals the heat the bottom wall gives, P_zz uniform."""
    cfg = _small(_one_species(d), (2.0, 1.0), blocks=10, block_length=20.0)
    res = run_slab(cfg)
    pooled = profiles(res.bins.sum(0), res.samples.sum(), cfg)
    rows = profile_rows(res, cfg)
    t = pooled["T"]
    assert t[0] > t[len(t) // 2] > t[-1]
    assert 1.0 < t[-1] < t[0] < 2.0  # temperature jumps at both walls
    q = pooled["q_z"]
    q_err = np.array([r["q_z_error"] for r in rows])
    assert np.all(q > 4 * q_err)
    q_wall = res.walls[:, 0, :, 1].sum() / (cfg.particles / cfg.height * res.block_time
                                           * res.bins.shape[0])
    q_mean = float(np.mean(q))
    assert abs(q_wall - q_mean) < 0.05 * q_mean
    assert stats.chi2.sf(np.sum(((q - q_mean) / q_err) ** 2), len(q) - 1) > 1e-4
    p = pooled["p_zz"]
    p_err = np.array([r["p_zz_error"] for r in rows])
    assert stats.chi2.sf(np.sum(((p - p.mean()) / p_err) ** 2), len(p) - 1) > 1e-4


def test_gravity_gives_the_barometric_profile_in_equilibrium():
    """Equal wall temperatures and gravity: n(z) ~ exp(-m g z/T) for each species (the
    heavier one falls off faster), T uniform."""
    mix = Mixture.create(3, 0.5, 2.0, 1.0, alpha=1.0)
    cfg = _small(mix, (1.0, 1.0), gravity=0.2, blocks=10, block_length=10.0)
    res = run_slab(cfg)
    pooled = profiles(res.bins.sum(0), res.samples.sum(), cfg)
    z = (np.arange(cfg.nbins) + 0.5) * cfg.height / cfg.nbins
    for key, m in (("n_1", 2.0), ("n_2", 1.0)):
        slope = np.polyfit(z, np.log(pooled[key]), 1)[0]
        assert slope == pytest.approx(-m * 0.2, rel=0.1)


def test_same_seed_same_run_and_resume_gives_the_straight_run(tmp_path):
    cfg = _small(_one_species(2), (1.5, 1.0), transient=10.0, blocks=3, block_length=5.0)
    straight = run_slab(cfg)
    cp = str(tmp_path / "cp.npz")
    calls = []

    def stop_after_two(done, total):
        calls.append(done)
        if len(calls) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_slab(cfg, checkpoint=cp, progress=stop_after_two)
    resumed = run_slab(cfg, checkpoint=cp, resume=True)
    for name in ("bins", "samples", "walls", "loss"):
        np.testing.assert_array_equal(getattr(resumed, name), getattr(straight, name))
    assert (resumed.collisions, resumed.steps) == (straight.collisions, straight.steps)
    # a damaged checkpoint is ignored (the run starts again: the same numbers)
    (tmp_path / "cp.npz").write_bytes(b"not a zip")
    again = run_slab(cfg, checkpoint=cp, resume=True)
    np.testing.assert_array_equal(again.bins, straight.bins)
    # a checkpoint of another configuration is refused
    other = _small(_one_species(2), (1.5, 1.0), transient=10.0, blocks=3, block_length=5.0,
                   seed=5)
    with pytest.raises(ParameterError, match="different run"):
        run_slab(other, checkpoint=cp, resume=True)


@pytest.mark.parametrize("kw, match", [
    (dict(wall_temperatures=(1.0, -1.0)), "wall_temperatures"),
    (dict(height=0.0), "height"),
    (dict(gravity=-1.0), "gravity"),
    (dict(walls="sticky"), "walls"),
    (dict(particles=3), "species"),
    (dict(blocks=0), "blocks"),
    (dict(time_step=float("nan")), "time_step"),
    (dict(cell_width=1e-6), "cells"),
    (dict(thermostat_temperature=-1.0), "thermostat_temperature"),
    (dict(thermostat_temperature=1.0), "alpha_ij < 1"),
])
def test_bad_configurations_are_refused(kw, match):
    args = dict(wall_temperatures=(1.5, 1.0))
    args.update(kw)
    with pytest.raises(ParameterError, match=match):
        SlabConfig(_one_species(), **args)


def _ou_block_means(rng, series, blocks, block_over_tau, steps=40):
    """Block means of unit Ornstein-Uhlenbeck processes (correlation time tau), blocks of
    ``block_over_tau`` tau: the slab's slow concentration mode seen through its blocks."""
    a = np.exp(-block_over_tau / steps)
    x = rng.standard_normal(series)
    out = np.zeros((series, blocks))
    for k in range(blocks * steps):
        x = a * x + np.sqrt(1 - a * a) * rng.standard_normal(series)
        out[:, k // steps] += x / steps
    return out


def test_the_correlation_factor_makes_correlated_block_errors_honest():
    """1000 series of 20 block means of an OU mode with blocks of 1 correlation time (lag-1
    correlation ~ 0.45, the slab's case): the naive standard errors give chi^2/dof = 3.4 for
    the means (true mean 0), the widened ones 1.0-1.25 (Monte Carlo of the docs: 1.14;
    the chi^2/dof of 1000 values has a relative error of about 5 %). Independent blocks are
    widened by less than 15 % on average."""
    from granmix.dsmc.segregation import correlation_factor

    rng = np.random.default_rng(7)
    b = _ou_block_means(rng, 1000, 20, 1.0)
    naive = b.std(1, ddof=1) / np.sqrt(20)
    factors = np.array([correlation_factor(v)["factor"] for v in b])
    z_naive = b.mean(1) / naive
    z_wide = z_naive / factors
    assert np.mean(z_naive ** 2) > 2.5
    assert 0.95 < np.mean(z_wide ** 2) < 1.25
    white = rng.standard_normal((300, 20))
    f_white = np.array([correlation_factor(v)["factor"] for v in white])
    assert np.all(f_white >= 1.0) and np.mean(f_white) < 1.15
    assert correlation_factor(np.arange(20.0))["clipped"]  # a pure drift: not correctable


def test_the_correlation_floor_keeps_unlucky_runs_honest():
    """Block means of an OU mode with blocks of 2 correlation times (the slab's default,
    lag-1 correlation 0.33 by the formula, checked against the simulated series): with the
    measured correlation alone the runs whose estimate came out low are overconfident (their
    chi^2/dof well above 1); with the floor of the slowest mode they are not, and the floor
    never narrows an error bar. The slab's floor is the formula at its block length over
    its diffusion time."""
    from granmix import Mixture
    from granmix.dsmc.segregation import (
        correlation_factor,
        correlation_floor,
        ou_block_correlation,
    )
    from granmix.dsmc.slab import SlabConfig, diffusion_time_estimate

    rng = np.random.default_rng(11)
    b = _ou_block_means(rng, 1500, 20, 2.0)
    r = ou_block_correlation(2.0)
    assert r == pytest.approx(0.3293, abs=1e-4)
    assert ou_block_correlation(1e-9) == pytest.approx(1.0) and ou_block_correlation(50) < 0.02
    naive = b.std(1, ddof=1) / np.sqrt(20)
    plain = [correlation_factor(v) for v in b]
    floored = [correlation_factor(v, r) for v in b]
    z_plain = b.mean(1) / naive / np.array([f["factor"] for f in plain])
    z_floor = b.mean(1) / naive / np.array([f["factor"] for f in floored])
    r_c = np.array([f["lag1_correlation_corrected"] for f in plain])
    assert np.mean(r_c) == pytest.approx(r, abs=0.05)  # the formula is the series' correlation
    low = r_c < 0.05
    assert low.sum() > 50
    assert np.mean(z_plain[low] ** 2) > 1.4
    # 183 of 1500 series are low: 2.32 -> 1.18; all: 1.13 -> 0.87 (a little conservative)
    assert np.mean(z_floor[low] ** 2) < 0.65 * np.mean(z_plain[low] ** 2)
    assert 0.75 < np.mean(z_floor ** 2) < 1.2
    assert all(f["factor"] >= g["factor"] for f, g in zip(floored, plain))
    assert correlation_factor(b[0], 0.95)["clipped"]  # blocks far shorter than the mode
    mix = Mixture.create(3, 0.5, 2.0, 1.0, alpha=0.9)
    cfg = SlabConfig(mix, (3.0, 1.0), height=20.0, particles=4000, thermostat_temperature=2.0)
    assert correlation_floor(cfg) == pytest.approx(
        ou_block_correlation(cfg.block_steps * cfg.dt / diffusion_time_estimate(cfg)))
    assert correlation_floor(cfg) == pytest.approx(0.33, abs=0.01)


def test_the_thermostat_keeps_a_granular_gas_at_its_temperature():
    """Specular walls, alpha = 0.8, m_1/m_2 = 2, white-noise thermostat at T_th = 1: the gas
    stays homogeneous at T = T_th with the HCS temperature ratio gamma (the thermostat's D_i
    balance each species' cooling at the mean density). Tolerances: 4 block errors plus
    0.5 % for the Maxwellian cooling rate behind D_i (the fourth cumulant a_2 ~ -0.01 of the
    driven state changes zeta by -3a_2/16, T by about +0.3 %; measured T = 1.006 +- 0.003).
    The energy balance (thermostat heat = collisional loss) holds within its errors and T
    shows no trend. Without the thermostat the same gas would cool by Haff's law,
    T = 1/(1 + zeta t/2)^2 with zeta = 0.16: T = 0.15 after the transient alone."""
    from granmix.dsmc.measure import block_estimate
    from granmix.dsmc.segregation import steady_state
    from granmix.theory.hcs import homogeneous_cooling_state

    mix = Mixture.create(3, 0.5, 2.0, 1.0, alpha=0.8)
    cfg = SlabConfig(mix, (1.0, 1.0), height=5.0, particles=3000, walls="specular",
                     transient=20.0, blocks=10, block_length=20.0, bins=5, seed=3,
                     thermostat_temperature=1.0)
    res = run_slab(cfg)
    tot = res.bins.sum(1)  # [block, species, column], the whole slab
    n, s2 = tot[..., 0], tot[..., 3]  # mean velocity ~ 0 in a closed box
    ti = cfg.masses * s2 / (3 * n)
    t = block_estimate((cfg.masses * s2).sum(-1) / (3 * n.sum(-1)))
    gamma = block_estimate(ti[:, 0] / ti[:, 1])
    hcs_gamma = float(homogeneous_cooling_state(mix).temperature_ratio)
    assert abs(t.value - 1.0) < 4 * t.error + 0.005, t
    assert abs(gamma.value - hcs_gamma) < 4 * gamma.error + 0.005, (gamma, hcs_gamma)
    assert abs(gamma.value - 1.0) > 10 * gamma.error  # the ratio is resolved, not trivial
    diag = steady_state(res, cfg)
    assert diag["energy_balance"]["p_value"] > 1e-3
    assert diag["energy_balance"]["thermostat_heat"]["value"] > 0
    assert diag["trend_temperature"]["p_value"] > 1e-3
    pooled = profiles(res.bins.sum(0), res.samples.sum(), cfg)
    assert np.all(np.abs(pooled["n_1"] + pooled["n_2"] - 1.0) < 0.03)  # homogeneous


@pytest.mark.parametrize("d, kw, expected", [
    (3, {"thermostat_temperature": 2.0}, (6, 275, 657, 6264.631827916896, 12.80085618183257,
                                          817.3865309121868)),
    (2, {"gravity": 0.1}, (6, 243, 610, 5028.203240544337, 111.70035098373138,
                           463.2171985058566)),
])
def test_the_slab_kernel_version_pins_its_draws(d, kw, expected):
    """Six steps of a small slab (walls 3/1, alpha = 0.8; d = 3 with the thermostat, d = 2
    with gravity) give the collisions, candidates and sums that SLAB_KERNEL_VERSION 3 gives.
    A change of the kernels' draws or of their order makes other runs of the same process:
    it must bump SLAB_KERNEL_VERSION (the shipped runs of Figs. 18-20 name it) and update
    these numbers. A speed-up that leaves every run bit for bit as it was passes unchanged.
    (Six steps: a rounding difference of the platform's exp/log could flip a decision only
    with a probability of order 1e-16 per decision, so the numbers are portable.)"""
    mix = Mixture.create(d, 0.4, 2.0, 1.5, alpha=0.8)
    config = SlabConfig(mix, (3.0, 1.0), height=4.0, particles=300, transient=0.0, blocks=1,
                        block_length=1.0, seed=12, **kw)
    r = run_slab(config)
    steps, collisions, candidates, bins, walls, energy = expected
    assert (r.steps, r.collisions, r.candidates) == (steps, collisions, candidates)
    assert float(r.bins.sum()) == pytest.approx(bins, rel=1e-10)
    assert float(r.walls.sum()) == pytest.approx(walls, rel=1e-10)
    assert r.final_kinetic_energy == pytest.approx(energy, rel=1e-10)


def test_the_trend_test_allows_for_correlated_blocks():
    """A steady run's block series are correlated (OU block means, blocks of 2 correlation
    times: lag-1 correlation 0.33, the slab's default): the naive slope test rejects far more
    than its nominal 1 % of 2000 trend-free series; widened with the residuals' correlation
    and the floor (the steady-state check's test) it rejects about 1 %. A real drift of
    0.3 standard deviations per block is still found in most series (about 96 %). (Measured:
    the naive test rejects 4.9 % at p < 0.01 and 1.0 % at p < 0.001, ten times its nominal
    rate; the widened one 0.75 % and 0.15 %.)"""
    from granmix.dsmc.measure import trend
    from granmix.dsmc.segregation import _trend_p, ou_block_correlation

    rng = np.random.default_rng(5)
    floor = ou_block_correlation(2.0)
    b = _ou_block_means(rng, 2000, 20, 2.0)
    b /= b.std()
    naive = []
    for v in b:
        est = trend([v])
        naive.append(2 * stats.t.sf(abs(est.value / est.error), est.n - 2))
    widened = np.array([_trend_p(v, floor)[1] for v in b])
    assert np.mean(np.array(naive) < 0.01) > 0.03
    assert np.mean(widened < 0.01) < 0.02
    drift = b + 0.3 * np.arange(20)[None, :]
    assert np.mean(np.array([_trend_p(v, floor)[1] for v in drift[:300]]) < 0.01) > 0.8
    factors = np.array([_trend_p(v, floor)[2] for v in b[:300]])
    assert np.all(factors >= np.sqrt((1 + floor) / (1 - floor)) - 1e-12)
