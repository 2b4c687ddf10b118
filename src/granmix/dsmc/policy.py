r"""Run length from measured time scales: a pilot stage, then a plan (docs/dsmc.md, "Run length").

A DSMC measurement is only as good as its run length: the transient must outlast the
relaxation of T_1/T_2 and a_2 from the Maxwellian start (slow for a heavy, hot tracer), and
the fitting window of D* must start many velocity-correlation times into a block (the MSD
slope approaches D* as exp(-S/tau)). Neither time is known before the run, so:

1. :func:`run_pilot` simulates a small system (at most ``PILOT_PARTICLES`` particles per
   scheme unit) from the Maxwellian start. It fits y(s) = y_inf + A exp(-s/tau) to T_1/T_2
   and a_2 of each species and runs until the elapsed time is ``TRANSIENT_RELAXATIONS``
   times the slowest fitted tau; then, for a diffusion measurement, it records the
   velocity autocorrelation of the tagged species until it has decayed below 5 % and
   measures its correlation time (:func:`granmix.dsmc.measure.correlation_time`).
2. :func:`plan_run` turns the pilot into a :class:`~granmix.dsmc.run.RunConfig`: block
   length L = 2 x ``WINDOW_MARGIN`` x ``WINDOW_START`` x tau = 24 tau (the window [L/2, L]
   starts 12 pilot correlation times in, a margin over the 10 that the diagnostics demand of
   the production run's own, re-measured correlation time), a transient of max(15
   relaxation times, 10 correlation times, 20 collisions per particle), at least
   ``MIN_BLOCKS`` blocks in all, a sample interval of 0.5/nu_0 (coarser only beyond 800
   samples per block). Every value the user gives overrides the policy's,
   and the plan records which values came from where, in correlation times.

The diagnostics of the production run (:func:`granmix.dsmc.measure.assess`) re-measure the
correlation time from its own VACF and test the window and stationarity, so a plan that was
wrong, or overridden badly, is reported as "not converged", never as a tight error bar.

``POLICY_VERSION`` numbers this policy; stored DSMC points are keyed by it.
"""

from __future__ import annotations

import math
import os
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field

import numpy as np
from scipy.integrate import trapezoid
from scipy.optimize import curve_fit

from ..mixture import Mixture, ParameterError
from ..resources import check_memory
from . import measure
from .measure import MIN_BLOCKS, WINDOW_START
from .run import (
    RunConfig,
    advance_and_sample,
    block_start_vacf,
    build_system,
    nominal_collision_frequency,
    replica_generator,
    species_counts,
    start_block,
)

__all__ = ["POLICY_VERSION", "Pilot", "Plan", "run_pilot", "plan_run", "relaxation_time",
           "PILOT_PARTICLES", "TRANSIENT_RELAXATIONS"]

#: version of the run-length rules below (part of the key of stored DSMC points)
POLICY_VERSION = 1
#: particles of the pilot system (per species in the tracer scheme, total otherwise)
PILOT_PARTICLES = 20_000
#: spawn key of the pilot's random generator (never a production replica index)
PILOT_REPLICA = 2**31 - 1
#: the window is planned to start WINDOW_MARGIN x WINDOW_START pilot correlation times into a
#: block: the production run re-measures tau (measure.assess demands WINDOW_START of its own),
#: and the pilot's estimate has a few per cent of noise
WINDOW_MARGIN = 1.2
#: transient length in units of the slowest relaxation time of T_1/T_2 and a_2
TRANSIENT_RELAXATIONS = 15.0
#: shortest transient, in nominal collisions per particle of the least-colliding species
MIN_TRANSIENT_COLLISIONS = 20.0
#: shortest block (1/nu_0), and the block length of an HCS-only run in relaxation times
MIN_BLOCK_LENGTH = 10.0
HCS_BLOCK_RELAXATIONS = 10.0
HCS_MIN_BLOCK_LENGTH = 20.0
#: sampling: 0.5/nu_0 unless a block would have more than MAX_SAMPLES samples
SAMPLE_INTERVAL = 0.5
MAX_SAMPLES = 800
#: the most samples per block a user's --sample-interval may ask for
MAX_USER_SAMPLES = 100_000
#: the pilot gives up (and says so) beyond this reduced time
MAX_PILOT_TIME = 20_000.0
#: time="real": zeta* L above this cannot be run in double precision (run.REAL_TIME_FLOOR)
MAX_REAL_TIME_COOLING = 400.0
#: no plan may need more collisions than this (all replicas): ~4 days at COLLISION_RATE, the
#: kernel's rate on 2 cores (docs/dsmc.md, benchmark); a larger one is refused, never started
MAX_COLLISIONS = 1e12
COLLISION_RATE = 3e6


def relaxation_time(s: np.ndarray, y: np.ndarray) -> float | None:
    r"""Relaxation time tau of y(s) -> y_inf, fitted as y_inf + A exp(-s/tau) (least squares).

    Returns None when the data do not resolve a relaxation (the offset A is not 3 standard
    errors from zero, or tau is not determined to 30 %): y is then stationary within its
    noise from the first sample on.
    """
    s = np.asarray(s, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(y)
    s, y = s[ok], y[ok]
    n = s.size
    if n < 8:
        return None
    y_inf = float(y[n // 2:].mean())
    amp = float(y[0] - y_inf)
    if amp == 0.0:
        return None
    head = slice(0, n // 2 + 1)
    tau0 = float(trapezoid(y[head] - y_inf, s[head]) / amp)
    tau0 = min(max(tau0, 0.5 * (s[1] - s[0])), s[-1])

    def model(x, yi, a, tau):
        return yi + a * np.exp(-(x - s[0]) / tau)

    try:
        p, cov = curve_fit(model, s, y, p0=[y_inf, amp, tau0],
                           bounds=([-np.inf, -np.inf, 1e-3], [np.inf, np.inf, 10 * s[-1]]))
    except (RuntimeError, ValueError):
        return None
    err = np.sqrt(np.diag(cov))
    tau = float(p[2])
    if not np.all(np.isfinite(err)) or abs(p[1]) < 3 * err[1] or err[2] > 0.3 * tau:
        return None
    return tau


@dataclass(frozen=True)
class Pilot:
    """What the pilot measured (times in units of 1/nu_0 of eq. 3.24)."""

    particles: int
    seed: int
    relaxation_times: dict
    relaxation_time: float
    stationary_after: float
    correlation_time: dict | None
    zeta_star: float
    reduced_time: float
    wall_s: float
    notes: list = field(default_factory=list)

    def as_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> Pilot:
        return cls(**d)


def _observables(counts: np.ndarray, obs: dict) -> dict[str, float]:
    """T_1/T_2 and a_2 of the present species from one sample."""
    out = {}
    present = counts > 0
    if present.all():
        out["temperature_ratio"] = float(obs["temperature"][0] / obs["temperature"][1])
    for i in range(2):
        if present[i]:
            out[f"a2_{i + 1}"] = float(obs["a2"][i])
    return out


def run_pilot(mixture: Mixture, scheme: str, tagged: Sequence[int] | None, *, seed: int = 0,
              particles: int = PILOT_PARTICLES,
              progress: Callable[[str], None] | None = None) -> Pilot:
    """Measure the relaxation and (for ``tagged`` species) the velocity-correlation time.

    ``particles`` is capped by the caller (use ``min(N, PILOT_PARTICLES)``); the pilot is
    deterministic in ``seed``. See the module docstring for the procedure.
    """
    t0 = _time.perf_counter()
    cfg = RunConfig(mixture, scheme=scheme, particles=int(particles), transient=0.0, blocks=1,
                    block_length=1.0, sample_interval=SAMPLE_INTERVAL, seed=int(seed))
    sysm = build_system(cfg, replica_generator(int(seed), PILOT_REPLICA))
    counts = np.diff(sysm.off)
    nu = nominal_collision_frequency(mixture, scheme)
    s_min = MIN_TRANSIENT_COLLISIONS / float(np.min(nu[counts > 0]))
    notes: list[str] = []
    s_hist: list[float] = []
    y_hist: dict[str, list[float]] = {}
    target = min(s_min, MAX_PILOT_TIME)  # a species that hardly collides: capped, noted
    if s_min > MAX_PILOT_TIME:
        notes.append(f"20 collisions per particle of the least-colliding species take "
                     f"s = {s_min:.3g}; the pilot stops at s = {MAX_PILOT_TIME:g}")
    taus: dict[str, float | None] = {}
    while True:
        while not s_hist or s_hist[-1] < target - 1e-9:
            s_next = min((len(s_hist) + 1) * SAMPLE_INTERVAL, target)
            obs = advance_and_sample(sysm, s_next, True)
            s_hist.append(s_next)
            for k, v in _observables(counts, obs).items():
                y_hist.setdefault(k, []).append(v)
        taus = {k: relaxation_time(np.array(s_hist), np.array(v)) for k, v in y_hist.items()}
        slowest = max([t for t in taus.values() if t is not None], default=0.0)
        need = max(s_min, TRANSIENT_RELAXATIONS * slowest)
        if progress:
            progress(f"pilot transient: s = {s_hist[-1]:.4g}, slowest relaxation "
                     f"{slowest:.3g}/nu_0")
        if s_hist[-1] >= need - 1e-9:
            break
        if s_hist[-1] >= MAX_PILOT_TIME:
            notes.append(f"the relaxation did not settle within s = {MAX_PILOT_TIME:g}")
            break
        target = min(max(need, 1.5 * s_hist[-1]), MAX_PILOT_TIME)
    stationary_after = s_hist[-1]
    # the VACF of the tagged species (and zeta* from the same block)
    start_block(sysm)
    s0 = sysm.reduced_time
    weights = np.zeros(2)
    if tagged is not None:
        weights[list(tagged)] = counts[list(tagged)]
        weights /= weights.sum()
    vacf0 = float(block_start_vacf(sysm) @ weights)
    dt = SAMPLE_INTERVAL / 2
    S_v = max(2 * MIN_BLOCK_LENGTH, 2.0 * slowest)
    lags: list[float] = []
    C: list[float] = []
    logT: list[np.ndarray] = []
    tau = None
    while True:
        while not lags or lags[-1] < S_v - 1e-9:
            lag = (len(lags) + 1) * dt
            obs = advance_and_sample(sysm, s0 + lag, True)
            lags.append(lag)
            logT.append(obs["log_temperature"])
            if tagged is not None:
                C.append(float(obs["vacf"] @ weights) / vacf0)
        if tagged is None:
            break
        tau = measure.correlation_time(np.array(lags), np.array(C))
        if progress:
            progress(f"pilot VACF: lag {lags[-1]:.4g}, correlation time {tau['value']:.3g}/nu_0")
        if tau["resolved"] and lags[-1] >= 5 * tau["value"]:
            break
        if lags[-1] >= MAX_PILOT_TIME:
            notes.append(f"the velocity autocorrelation did not decay within s = "
                         f"{MAX_PILOT_TIME:g}")
            break
        S_v = min(2 * S_v, MAX_PILOT_TIME)
    zeta = -logT[-1] / lags[-1]
    return Pilot(particles=int(particles), seed=int(seed),
                 relaxation_times={k: v for k, v in taus.items()},
                 relaxation_time=float(slowest), stationary_after=float(stationary_after),
                 correlation_time=tau, zeta_star=float(zeta),
                 reduced_time=sysm.reduced_time, wall_s=_time.perf_counter() - t0,
                 notes=notes)


@dataclass(frozen=True)
class Plan:
    """A production run: its :class:`RunConfig`, the pilot it came from, and for each run-
    length parameter its value, its source (``"policy"`` or ``"user"``) and its size in
    correlation/relaxation times (``choices``)."""

    config: RunConfig
    pilot: Pilot | None
    choices: dict

    def as_dict(self) -> dict:
        return {"policy_version": POLICY_VERSION, "choices": self.choices,
                "pilot": None if self.pilot is None else self.pilot.as_dict()}


def _check_positive(name: str, value, integer: bool = False) -> None:
    if value is None:
        return
    if integer:
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise ParameterError(f"{name} must be an integer >= 1, got {value!r}")
        return
    if not (isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value) and value > 0):
        raise ParameterError(f"{name} must be a finite number in (0, inf), got {value!r}")


#: bytes per simulated particle of one replica: its 64-byte row, its block-start velocity
#: (8 d bytes) and a margin for the sampling temporaries (measured: 81 B per particle in
#: d = 3, 2 x 10^6 particles; the estimate 1.25 (64 + 8 d) = 110 B)
def particle_bytes(dimension: int) -> float:
    """Estimated memory of one simulated particle of one replica (bytes)."""
    return 1.25 * (64 + 8 * int(dimension))


def check_particle_memory(mixture: Mixture, scheme: str, particles: int, replicas: int) -> None:
    """Refuse (one line) a run whose particle arrays would not fit in the memory budget: the
    simulated particles of ``scheme`` (twice ``particles`` in the tracer scheme) times the
    replicas that run at once (at most one per core)."""
    rows = sum(species_counts(mixture, scheme, particles))
    at_once = max(1, min(int(replicas), os.cpu_count() or 1))
    need = rows * particle_bytes(int(mixture.dimension)) * at_once
    check_memory(need, f"particles={particles:,} ({rows:,} simulated, {at_once} replica(s) "
                       "at once)", "use fewer --particles (the error bars shrink only as "
                                   "1/sqrt(N)) or fewer --replicas")


def plan_run(mixture: Mixture, scheme: str, tagged: Sequence[int] | None, *, particles: int,
             replicas: int = 2, seed: int = 0, time: str = "scaled",
             block_length: float | None = None, transient: float | None = None,
             sample_interval: float | None = None, blocks: int | None = None,
             collisions_per_particle: float | None = None, pilot: Pilot | None = None,
             pilot_particles: int = PILOT_PARTICLES,
             progress: Callable[[str], None] | None = None) -> Plan:
    """The run length of a measurement from a pilot (run now unless ``pilot`` is given).

    ``tagged``: the species whose diffusion is measured (None: HCS only). ``transient`` is
    in nominal collisions per particle (as in :class:`RunConfig`), ``block_length`` and
    ``sample_interval`` in 1/nu_0, ``blocks`` per replica; each overrides the policy.
    ``collisions_per_particle`` (nominal) asks for more blocks than the policy's minimum.
    """
    _check_positive("block_length", block_length)
    _check_positive("sample_interval", sample_interval)
    _check_positive("collisions_per_particle", collisions_per_particle)
    _check_positive("blocks", blocks, integer=True)
    _check_positive("replicas", replicas, integer=True)
    if transient is not None and not (isinstance(transient, (int, float))
                                      and not isinstance(transient, bool)
                                      and math.isfinite(transient) and transient >= 0):
        raise ParameterError(f"transient must be a finite number in [0, inf), got {transient!r}")
    # validates the mixture, scheme, particles and seed before any simulation
    RunConfig(mixture, scheme=scheme, particles=particles, seed=seed, time=time)
    check_particle_memory(mixture, scheme, int(particles), replicas)
    if pilot is None:
        n_pilot = min(int(particles), int(pilot_particles))
        pilot = run_pilot(mixture, scheme, tagged, seed=seed, particles=n_pilot,
                          progress=progress)
    counts = np.array(species_counts(mixture, scheme, int(particles)))
    nu_min = float(np.min(nominal_collision_frequency(mixture, scheme)[counts > 0]))
    tau_v = None if tagged is None or pilot.correlation_time is None else (
        pilot.correlation_time["value"])
    tau_r = pilot.relaxation_time
    choices: dict = {}
    # block length and window
    if block_length is not None:
        L, src = float(block_length), "user"
    elif tau_v is not None:
        L, src = max(MIN_BLOCK_LENGTH, 2 * WINDOW_MARGIN * WINDOW_START * tau_v), "policy"
    else:
        L, src = max(HCS_MIN_BLOCK_LENGTH, HCS_BLOCK_RELAXATIONS * tau_r), "policy"
    if sample_interval is not None:
        dt, dt_src = float(sample_interval), "user"
        if src == "policy":  # whole multiples of 4 samples, at least one (dt >> L: L = 4 dt)
            L = 4 * dt * max(1, math.ceil(L / (4 * dt) - 1e-9))
    elif src == "user":
        K = max(4, 4 * math.ceil(L / (4 * SAMPLE_INTERVAL) - 1e-9))
        if K > MAX_SAMPLES:
            K = 4 * math.ceil(MAX_SAMPLES / 4)
        dt, dt_src = L / K, "policy"
    else:
        dt = SAMPLE_INTERVAL
        K = 4 * math.ceil(L / (4 * dt) - 1e-9)
        if K > MAX_SAMPLES:
            dt = SAMPLE_INTERVAL * math.ceil(K / MAX_SAMPLES)
            K = 4 * math.ceil(L / (4 * dt) - 1e-9)
        L, dt_src = K * dt, "policy"
    if L / dt > MAX_USER_SAMPLES:
        name = "sample_interval" if dt_src == "user" else "block_length"
        raise ParameterError(
            f"{name}: a block of {L:.4g}/nu_0 sampled every {dt:.4g}/nu_0 has {L / dt:.3g} "
            f"samples, more than {MAX_USER_SAMPLES:.0e} (each costs a pass over every "
            "particle); use a larger --sample-interval or a shorter --block-length")
    choices["block_length"] = {"value": L, "source": src}
    choices["sample_interval"] = {"value": dt, "source": dt_src}
    choices["window"] = {"value": [L / 2, L], "halves_compared": [[L / 2, 3 * L / 4],
                                                                   [3 * L / 4, L]]}
    if tau_v is not None:
        choices["block_length"]["correlation_times"] = L / tau_v
        choices["window"]["start_correlation_times"] = L / 2 / tau_v
    # transient
    if transient is not None:
        tr, tr_src = float(transient), "user"
    else:
        s_t = max(MIN_TRANSIENT_COLLISIONS / nu_min, TRANSIENT_RELAXATIONS * tau_r,
                  WINDOW_START * (tau_v or 0.0))
        tr, tr_src = s_t * nu_min, "policy"
    s_tr = tr / nu_min
    choices["transient"] = {"value": tr, "unit": "nominal collisions per particle",
                            "reduced_time": s_tr, "source": tr_src,
                            "relaxation_times": s_tr / tau_r if tau_r > 0 else None}
    if tau_v is not None:
        choices["transient"]["correlation_times"] = s_tr / tau_v
    # blocks
    if blocks is not None:
        nb, nb_src = int(blocks), "user"
    else:
        nb = math.ceil(MIN_BLOCKS / replicas)
        if collisions_per_particle is not None:
            nb = max(nb, math.ceil(collisions_per_particle / (nu_min * L) - 1e-9))
        nb_src = "policy"
    choices["blocks"] = {"value": nb, "per": "replica", "total": nb * replicas,
                         "source": nb_src}
    choices["replicas"] = replicas
    if time == "real":
        cooling = pilot.zeta_star * L
        choices["real_time_cooling"] = cooling
        if cooling > MAX_REAL_TIME_COOLING:
            raise ParameterError(
                f"time='real': a block of {L:.4g}/nu_0 cools by exp(-{cooling:.0f}) "
                f"(zeta* = {pilot.zeta_star:.3g}), beyond double precision (zeta* L must stay "
                f"below {MAX_REAL_TIME_COOLING:g}); use --block-length below "
                f"{MAX_REAL_TIME_COOLING / pilot.zeta_star:.3g} or the scaled time")
    nu = nominal_collision_frequency(mixture, scheme)
    work = 0.5 * float(np.sum(counts * nu)) * (s_tr + nb * L) * replicas
    choices["collisions_estimate"] = work
    if not work <= MAX_COLLISIONS:
        # name the user's value that made the run this long (the policy's own are bounded)
        if transient is not None and s_tr >= nb * L:
            name = "transient"
        elif block_length is not None or (sample_interval is not None and nb == 1):
            name = "block_length" if block_length is not None else "sample_interval"
        elif blocks is not None or collisions_per_particle is not None:
            name = "blocks" if blocks is not None else "collisions_per_particle"
        elif sample_interval is not None:
            name = "sample_interval"
        else:
            name = "particles"
        raise ParameterError(
            f"{name}: this run would need about {work:.2g} collisions "
            f"({work / COLLISION_RATE / 86400:.3g} days at {COLLISION_RATE:.0e} collisions/s), "
            f"above the limit of {MAX_COLLISIONS:.0e}: shorten --block-length, "
            "--sample-interval, --blocks or --transient, or use fewer --particles or --replicas")
    config = RunConfig(mixture, scheme=scheme, particles=particles, transient=tr, blocks=nb,
                       block_length=L, sample_interval=dt, seed=seed, time=time)
    return Plan(config=config, pilot=pilot, choices=choices)
