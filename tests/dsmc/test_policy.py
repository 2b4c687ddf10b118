"""The run-length policy: a pilot measures the relaxation and correlation times, the plan
follows from them unless the user overrides (issue: DSMC right in every regime, item 2)."""

from functools import cache

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from granmix.dsmc import policy
from granmix.mixture import Mixture, ParameterError

HEAVY = Mixture.create(3, 0.0, 5.0, 0.5, alpha=0.5)


@cache
def heavy_pilot():
    return policy.run_pilot(HEAVY, "tracer", (0,), seed=5, particles=3000)


def test_pilot_measures_the_slow_heavy_tracer():
    """mu = 5 tracer: velocity correlation time ~16-18/nu_0 (D* = gamma tau, D* ~ 330,
    T1/T2 ~ 21) and a temperature that relaxes over several 1/nu_0."""
    p = heavy_pilot()
    tau = p.correlation_time
    assert tau["resolved"] and 13 < tau["value"] < 22, tau
    assert p.relaxation_times["temperature_ratio"] > 2
    assert p.stationary_after >= policy.TRANSIENT_RELAXATIONS * p.relaxation_time - 1e-9
    assert 1.1 < p.zeta_star < 1.2 and not p.notes


def test_plan_follows_the_pilot():
    p = heavy_pilot()
    plan = policy.plan_run(HEAVY, "tracer", (0,), particles=10_000, replicas=2, pilot=p)
    c = plan.choices
    tau = p.correlation_time["value"]
    assert c["block_length"]["source"] == "policy"
    assert c["window"]["start_correlation_times"] >= policy.WINDOW_MARGIN * 10 - 1e-9
    assert c["block_length"]["correlation_times"] == pytest.approx(plan.config.block_length / tau)
    assert c["transient"]["correlation_times"] >= 10 - 1e-9
    assert c["transient"]["relaxation_times"] >= policy.TRANSIENT_RELAXATIONS - 1e-9
    assert plan.config.blocks * 2 >= 10 and plan.config.samples_per_block % 4 == 0
    assert plan.config.time == "scaled"


def test_user_values_override_and_are_recorded():
    p = heavy_pilot()
    plan = policy.plan_run(HEAVY, "tracer", (0,), particles=10_000, pilot=p, block_length=40.0,
                           transient=30.0, blocks=3, sample_interval=0.25)
    c = plan.choices
    assert (plan.config.block_length, plan.config.transient, plan.config.blocks,
            plan.config.sample_interval) == (40.0, 30.0, 3, 0.25)
    assert {c[k]["source"] for k in ("block_length", "transient", "blocks",
                                     "sample_interval")} == {"user"}
    assert c["window"]["start_correlation_times"] < 2  # recorded: far too short


def test_long_blocks_are_sampled_coarser():
    p = heavy_pilot()
    plan = policy.plan_run(HEAVY, "tracer", (0,), particles=10_000, pilot=p,
                           block_length=2000.0)
    assert plan.config.samples_per_block <= policy.MAX_SAMPLES
    assert plan.config.samples_per_block * plan.config.sample_interval == pytest.approx(2000.0)


@pytest.mark.parametrize("kw, message", [
    (dict(block_length=-1.0), r"block_length must be a finite number in \(0, inf\)"),
    (dict(block_length=float("nan")), r"block_length must be a finite number"),
    (dict(transient=-2.0), r"transient must be a finite number in \[0, inf\)"),
    (dict(transient=True), r"transient must be a finite number in \[0, inf\)"),
    (dict(blocks=0), r"blocks must be an integer >= 1"),
    (dict(replicas=1.5), r"replicas must be an integer >= 1"),
    (dict(collisions_per_particle=0.0), r"collisions_per_particle must be a finite number"),
    (dict(time="sideways"), r"time must be one of"),
])
def test_bad_run_length_options_name_the_parameter(kw, message):
    with pytest.raises(ParameterError, match=message):
        policy.plan_run(HEAVY, "tracer", (0,), particles=1000, pilot=heavy_pilot(), **kw)


def test_hcs_plan_without_a_tagged_species():
    mix = Mixture.create(3, 0.5, 4.0, alpha=0.7)
    p = policy.run_pilot(mix, "mixture", None, seed=1, particles=2000)
    assert p.correlation_time is None
    plan = policy.plan_run(mix, "mixture", None, particles=2000, pilot=p)
    assert plan.config.block_length >= policy.HCS_MIN_BLOCK_LENGTH
    assert "correlation_times" not in plan.choices["block_length"]


FIXED_PILOT = policy.Pilot(particles=100, seed=0, relaxation_times={}, relaxation_time=2.0,
                           stationary_after=30.0,
                           correlation_time={"value": 1.3, "integral": 1.3,
                                             "exponential": 1.25, "resolved": True},
                           zeta_star=0.5, reduced_time=60.0, wall_s=0.0)
SELF = Mixture.create(3, 0.5, alpha=0.5)

_numbers = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-5, 10**6),
                     st.booleans(), st.none(), st.text(max_size=3))


@settings(max_examples=150, deadline=None)
@given(block_length=_numbers, transient=_numbers, sample_interval=_numbers, blocks=_numbers,
       collisions_per_particle=_numbers)
def test_any_override_is_planned_or_refused_naming_the_parameter(
        block_length, transient, sample_interval, blocks, collisions_per_particle):
    """Whatever the overrides, plan_run returns a valid plan or raises ParameterError whose
    message names an offending parameter (never another exception)."""
    kw = dict(block_length=block_length, transient=transient, sample_interval=sample_interval,
              blocks=blocks, collisions_per_particle=collisions_per_particle)
    try:
        plan = policy.plan_run(SELF, "mixture", (0, 1), particles=500, pilot=FIXED_PILOT, **kw)
    except ParameterError as exc:
        named = [k for k in kw if str(exc).startswith(k)]
        assert named and kw[named[0]] is not None, str(exc)
        return
    cfg = plan.config
    assert cfg.block_length > 0 and cfg.sample_interval > 0 and cfg.blocks >= 1
    assert cfg.samples_per_block * cfg.sample_interval == pytest.approx(cfg.block_length)
    for name in ("block_length", "transient", "sample_interval", "blocks"):
        assert plan.choices[name]["source"] == ("policy" if kw[name] is None else "user")


def test_a_sample_interval_longer_than_the_block_gives_one_sampled_block():
    """dt >> L: the block becomes 4 samples of dt (it was L = 0 and a ZeroDivisionError)."""
    plan = policy.plan_run(SELF, "mixture", (0, 1), particles=500, pilot=FIXED_PILOT,
                           sample_interval=1e4)
    assert plan.config.block_length == pytest.approx(4e4)
    assert plan.config.samples_per_block == 4


@pytest.mark.parametrize("kw, name", [(dict(sample_interval=1e12), "sample_interval"),
                                      (dict(block_length=1e13), "block_length"),
                                      (dict(blocks=10**9), "blocks"),
                                      (dict(transient=1e12), "transient")])
def test_a_run_beyond_the_collision_limit_is_refused_before_it_starts(kw, name):
    with pytest.raises(ParameterError, match=rf"^{name}: this run would need about .* "
                                             r"collisions .* above the limit of 1e\+12"):
        policy.plan_run(SELF, "mixture", (0, 1), particles=500, pilot=FIXED_PILOT, **kw)
    plan = policy.plan_run(SELF, "mixture", (0, 1), particles=500, pilot=FIXED_PILOT)
    assert 0 < plan.choices["collisions_estimate"] < 1e9


def test_a_user_sample_interval_that_would_sample_without_end_is_refused():
    with pytest.raises(ParameterError, match=r"^sample_interval: a block of .* has 2e\+301 "
                                             r"samples, more than 1e\+05"):
        policy.plan_run(SELF, "mixture", (0, 1), particles=500, pilot=FIXED_PILOT,
                        block_length=20.0, sample_interval=1e-300)


def test_the_pilot_transient_is_capped_at_the_pilot_time_limit(monkeypatch):
    """A species that hardly collides would need s = 20/nu_min: the pilot stops at
    MAX_PILOT_TIME and says so."""
    monkeypatch.setattr(policy, "MAX_PILOT_TIME", 4.0)
    p = policy.run_pilot(SELF, "mixture", (0, 1), seed=1, particles=500)
    assert p.reduced_time < 10 * policy.MAX_PILOT_TIME  # was 20 collisions per particle
    assert any("the pilot stops at s = 4" in note for note in p.notes)
