"""The time map (docs/dsmc.md, "Time scaling"): frequent exact renormalization that no
parameter can break, and its independent check, the real-time runs (issue: DSMC right in
every regime, items 1 and 4)."""

from functools import cache

import numpy as np
import pytest

from granmix.dsmc import measure
from granmix.dsmc.policy import Pilot, plan_run, run_pilot
from granmix.dsmc.run import (
    RunConfig,
    advance_and_sample,
    build_system,
    replica_generator,
    run_replica,
    start_block,
)
from granmix.mixture import Mixture, ParameterError

from .conftest import measured

Z = 4.0
HEAVY_TRACER = Mixture.create(3, 0.0, 5.0, 0.5, alpha=0.5)  # Fig. 3, mu = 5


@cache
def _pilot(mixture, scheme, tagged):
    return run_pilot(mixture, scheme, tagged, seed=11, particles=2000)


def _hcs(mixture, scheme, tagged, block_length, blocks, particles=2000, seed=3):
    """HCS values of a run with the policy's transient and the given blocks."""
    plan = plan_run(mixture, scheme, tagged, particles=particles, replicas=1, seed=seed,
                    block_length=block_length, blocks=blocks,
                    pilot=_pilot(mixture, scheme, tagged))
    return measure.hcs([run_replica(plan.config, 0)])


def _assert_same(a, b, keys, resolving, floor=1e-3):
    """Equal within Z combined errors, and the test can see a change of ``resolving``
    (relative) or ``floor`` (absolute, for a_2 near 0)."""
    for key in keys:
        x, y = a[key], b[key]
        err = np.hypot(x.error, y.error)
        assert abs(x.value - y.value) < Z * err, (key, x, y)
        assert err < resolving * abs(y.value) + floor, (key, err)


def test_heavy_tracer_hcs_does_not_depend_on_the_block_length():
    """mu = 5 tracer (T1/T2 ~ 21, zeta* ~ 1.16): blocks of 40 and of 400/nu_0. Before the
    renormalization pass a block of 150 gave T1/T2 = 11 and one of 300 gave a_2 = -0.33."""
    short = _hcs(HEAVY_TRACER, "tracer", (0,), 40.0, 10)
    long = _hcs(HEAVY_TRACER, "tracer", (0,), 400.0, 4, seed=4)
    _assert_same(short, long, ("temperature_ratio", "zeta_star", "a2_1", "a2_2"), 0.02)
    assert 20 < long["temperature_ratio"].value < 23


@pytest.mark.parametrize("d", [2, 3])
def test_strongly_inelastic_self_diffusion_hcs_does_not_depend_on_the_block_length(d):
    """alpha = 0.1: zeta* L ~ 200-260 within a block of 400/nu_0."""
    mix = Mixture.create(d, 0.5, alpha=0.1)
    short = _hcs(mix, "mixture", (0, 1), 40.0, 10)
    long = _hcs(mix, "mixture", (0, 1), 400.0, 3, seed=4)
    _assert_same(short, long, ("zeta_star", "a2_1", "a2_2"), 0.02)


def test_ten_thousand_collisions_per_particle_keep_the_hcs():
    """A mixture (mu = 4) measured after 10^2 and after 10^4 collisions per particle."""
    mix = Mixture.create(3, 0.5, 4.0, alpha=0.7)
    runs = []
    for transient, seed in ((100.0, 1), (10_000.0, 2)):
        cfg = RunConfig(mix, particles=1000, transient=transient, blocks=10, block_length=10.0,
                        sample_interval=0.5, seed=seed)
        runs.append(measure.hcs([run_replica(cfg, 0)]))
    # (the broken rescaling of the previous version gave a_2 = -0.33, T1/T2 off by 60 %)
    _assert_same(runs[0], runs[1], ("temperature_ratio", "zeta_star", "a2_1", "a2_2"), 0.02,
                 floor=0.012)
    assert runs[1]["temperature_ratio"].value > 1.3  # a non-trivial HCS (T1/T2 ~ 1.6)


def test_scaled_passes_keep_t_near_one_real_passes_do_not_rescale():
    mix = Mixture.create(3, 0.5, 2.0, alpha=0.5)
    for rescale in (True, False):
        sysm = build_system(RunConfig(mix, particles=2000), replica_generator(0, 0))
        start_block(sysm)
        for k in range(1, 41):
            obs = advance_and_sample(sysm, 0.5 * k, rescale)
        if rescale:
            assert sysm.temperature() == pytest.approx(1.0, rel=1e-6)
            # T_w = 1 = T_phys lam^2: the scale factors carry all of the cooling
            assert sysm.log_lam == pytest.approx(-0.5 * obs["log_temperature"], abs=1e-6)
        else:
            assert sysm.log_lam == 0.0
            assert sysm.temperature() == pytest.approx(np.exp(obs["log_temperature"]),
                                                       rel=1e-12)
        # the same physical cooling either way: T(20)/T(0) ~ exp(-zeta* 20)
        assert -20 * 0.6 < obs["log_temperature"] < -20 * 0.3


CROSS_CHECKS = {
    "self d=3": ("self-diffusion", (3, 0.5, 1.0, 1.0, 0.5)),
    "tracer mu=2": ("tracer-diffusion", (3, 0.0, 2.0, 0.5, 0.5)),
}


@cache
def _scaled_and_real(case, particles=4000):
    command, (d, x, mu, omega, alpha) = CROSS_CHECKS[case]
    mixture = Mixture.create(d, x, mu, omega, alpha=alpha)
    out = {}
    for time, seed in (("scaled", 21), ("real", 22)):
        s = measured(command, mixture, particles=particles, seed=seed, replicas=2, time=time)
        assert s["status"] == "converged", s["reasons"]
        out[time] = s
    return out


@pytest.mark.parametrize("case", list(CROSS_CHECKS))
def test_real_time_runs_agree_with_scaled_runs(case):
    """Eq. (4.1) in physical time with the measured T(t) (no reduced time, no rescaling
    within a block) against the scaled run's MSD slope in reduced time."""
    runs = _scaled_and_real(case)
    scaled = runs["scaled"]["result"]["D_star"]
    real = runs["real"]["result"]["D_star"]
    assert runs["real"]["result"]["estimator"] == "real_time"
    assert runs["real"]["config"]["time"] == "real"
    err = np.hypot(scaled.error, real.error)
    assert abs(scaled.value - real.value) < Z * err, (scaled, real)
    assert err < 0.01 * scaled.value  # resolving power: 1 %
    # the HCS too
    for key in ("zeta_star", "temperature_ratio"):
        a, b = runs["scaled"]["result"][key], runs["real"]["result"][key]
        assert abs(a.value - b.value) < Z * np.hypot(a.error, b.error) + 1e-12, key


@pytest.mark.parametrize("case", list(CROSS_CHECKS))
def test_real_time_estimator_on_scaled_runs_reproduces_the_time_map(case):
    """In a scaled run the physical time is rebuilt from the scale factors; eq. (4.1) in
    that time must give the reduced-time MSD slope of the same blocks."""
    runs = _scaled_and_real(case)
    D = runs["scaled"]["estimates"]["diffusion"]
    assert D["real_time"].value == pytest.approx(D["msd"].value, rel=2e-3)


def test_real_time_refuses_a_block_beyond_double_precision():
    pilot = Pilot(particles=100, seed=0, relaxation_times={}, relaxation_time=5.0,
                  stationary_after=50.0,
                  correlation_time={"value": 17.0, "integral": 16.0, "exponential": 17.0,
                                    "resolved": True},
                  zeta_star=1.16, reduced_time=100.0, wall_s=0.0)
    with pytest.raises(ParameterError, match=r"time='real': a block of .* beyond double"):
        plan_run(HEAVY_TRACER, "tracer", (0,), particles=1000, time="real", pilot=pilot)
    plan = plan_run(HEAVY_TRACER, "tracer", (0,), particles=1000, time="real", pilot=pilot,
                    block_length=300.0)
    assert plan.choices["real_time_cooling"] == pytest.approx(348.0)
