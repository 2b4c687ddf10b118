r"""One DSMC replica as a pure function: (parameters, seed, run length) -> raw measurements.

A replica (:func:`run_replica`) starts from Maxwellians at a common temperature, runs a
transient of ``transient`` nominal collisions per particle to reach the homogeneous cooling
state (HCS), then ``blocks`` measurement blocks of reduced length ``block_length`` each
(reduced time s = int nu_0 dt, nu_0 of eq. 3.24). Within a block the state is sampled every
``sample_interval``; at every sample the per-species temperature ratio T_i/T, the fourth
moment (cumulant a_2), the mean-square displacement since the block start, the Green-Kubo
integral <c(0).rho(S)>, the velocity autocorrelation <c(0).c(S)>, ln T(S)/T(0) and the
physical time are recorded. Estimates with error bars are computed from these series by
:mod:`granmix.dsmc.measure`; how long a run must be is decided by
:mod:`granmix.dsmc.policy`.

Time scaling (docs/dsmc.md, "Time scaling"): hard spheres have no time scale of their own, so
multiplying every velocity by lambda and dividing the clock by lambda is an exact change of
units. With ``time="scaled"`` (the default) the velocities are rescaled to T = 1 and the
round-off drift of the centre of mass is removed at least every ``RENORMALIZE_INTERVAL``
(0.5/nu_0), in the same pass as the measurement; positions stay in physical units, the clock
restarts at every renormalization and the product of the scale factors is kept, so the
physical time and ln T are exact. Nothing then depends on the block length: round-off cannot
grow. With ``time="real"`` the blocks run without velocity rescaling (free cooling in real
time, only the centre-of-mass drift is removed), as far as double precision allows; this is
the independent check of the time map (:func:`granmix.dsmc.measure.diffusion`, the real-time
estimator of eq. 4.1 with the measured T(t)).

Reduced units used for the measurements (per species i, mixture temperature T):

* c = V sqrt(m_i/(2T))                       (velocity in units of v_th,i = sqrt(2T/m_i)),
* rho = (nu_0/v_th,i) Delta r = sqrt(pi) n sigma_12^{d-1} sqrt(m_i (m_1+m_2)/(m_1 m_2)) Delta r.

nu_0/v_th,i does not depend on T, so rho is a fixed multiple of the physical displacement and
d rho/ds = c exactly. With these, eq. (3.23) for self-diffusion (m_1 = m_2) and for the tracer
limit (x_1 -> 0) reads (see docs/dsmc.md for the derivation)

.. math:: D^* = \frac1d\,\frac{d\langle\rho^2\rangle}{ds}
              = \frac2d\int_0^\infty \langle c(0)\cdot c(s)\rangle\,ds
              = \lim_{S\to\infty}\frac2d\,\langle c(0)\cdot\rho(S)\rangle .

Simulation units: n = 1 (total density; the gas density n_2 in the tracer scheme),
sigma_12 = 1, m_2 = 1, m_1 = mass_ratio.

Checkpoints are written atomically at block boundaries; a resumed replica reproduces the
straight run bit for bit, because at a block boundary the whole state is the velocities,
the kernel's counter-based random state (four integers) and the results so far (positions,
clocks and scale factors restart at a block start).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from scipy.special import gammaln

from ..io import atomic_write_npz
from ..mixture import Mixture, ParameterError, collision_frequency_nu_0, hemisphere_factor
from . import _kernels as K

__all__ = ["RunConfig", "ReplicaResult", "run_replica", "nominal_collision_frequency",
           "SCHEMES", "TIME_MODES", "RENORMALIZE_INTERVAL", "replica_generator"]

SCHEMES = ("mixture", "tracer")
TIME_MODES = ("scaled", "real")
#: longest reduced time between two renormalizations (rescale to T = 1, remove the centre-of-
#: mass drift); at most a factor exp(zeta* / 4) of round-off growth in between
RENORMALIZE_INTERVAL = 0.5
#: a real-time block stops (with an error) once T has fallen by this factor: below it the
#: fourth moments and squared speeds approach the underflow of double precision
REAL_TIME_FLOOR = 1e-200


@dataclass(frozen=True)
class RunConfig:
    """Everything a replica depends on (besides its seed and replica index).

    Parameters
    ----------
    mixture
        A scalar :class:`~granmix.mixture.Mixture` (dimension 2 or 3).
    scheme
        ``"mixture"``: full binary mixture, N_1 = round(x_1 N), N_2 = N - N_1 simulated
        particles with all three collision classes. ``"tracer"``: the paper's tracer scheme
        (Sec. 4): N tracer and N gas particles, 1-1 collisions ignored, a 1-2 collision
        changes only the tracer velocity; x_1 must be 0.
    particles
        N as described for ``scheme``.
    transient
        Nominal collisions per particle (:func:`nominal_collision_frequency`) discarded before
        the measurements.
    blocks, block_length, sample_interval
        Number and reduced length (in units of 1/nu_0) of the measurement blocks and the
        sampling interval inside a block.
    seed
        Root seed; replica k uses ``SeedSequence(seed).spawn(k + 1)[k]``.
    time
        ``"scaled"``: frequent exact renormalization (module docstring); ``"real"``: the
        measurement blocks run in real time, without rescaling (the cross-check of the time
        map; ``zeta* block_length`` must stay below about 450, see ``REAL_TIME_FLOOR``).
    """

    mixture: Mixture
    scheme: str = "mixture"
    particles: int = 100_000
    transient: float = 10.0
    blocks: int = 10
    block_length: float = 10.0
    sample_interval: float = 0.5
    seed: int = 0
    time: str = "scaled"

    def __post_init__(self) -> None:
        m = self.mixture
        if not isinstance(m, Mixture):
            raise ParameterError(f"mixture must be a granmix Mixture, got {type(m).__name__}")
        if m.shape != ():
            raise ParameterError(f"DSMC needs a scalar mixture, got parameter shape {m.shape}")
        if int(m.dimension) not in (2, 3):
            raise ParameterError(
                "dimension must be 2 or 3 for DSMC (hard disks or spheres), got "
                f"{int(m.dimension)}")
        if self.scheme not in SCHEMES:
            raise ParameterError(f"scheme must be one of {SCHEMES}, got {self.scheme!r}")
        if self.time not in TIME_MODES:
            raise ParameterError(f"time must be one of {TIME_MODES}, got {self.time!r}")
        if self.scheme == "tracer" and float(m.mole_fraction) != 0.0:
            raise ParameterError(
                "the tracer scheme is the limit mole_fraction -> 0; got mole_fraction="
                f"{float(m.mole_fraction):g}")
        if isinstance(self.particles, bool) or not isinstance(self.particles, (int, np.integer)):
            raise ParameterError(f"particles must be an integer, got {self.particles!r}")
        n1, n2 = species_counts(m, self.scheme, int(self.particles))
        for name, ni, xi in (("1", n1, float(m.x_1)), ("2", n2, float(m.x_2))):
            if (xi > 0 or self.scheme == "tracer") and ni < 2:
                raise ParameterError(
                    f"particles={self.particles} gives {ni} simulated particles of species "
                    f"{name}; need at least 2")
        if isinstance(self.blocks, bool) or not isinstance(self.blocks, (int, np.integer)) \
                or self.blocks < 1:
            raise ParameterError(f"blocks must be an integer >= 1, got {self.blocks!r}")
        for name in ("transient", "block_length", "sample_interval"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v)) or v < 0 or \
                    (name != "transient" and v <= 0):
                rng = "[0, inf)" if name == "transient" else "(0, inf)"
                raise ParameterError(f"{name} must be a finite number in {rng}, got {v!r}")
        k = self.block_length / self.sample_interval
        if abs(k - round(k)) > 1e-9 or round(k) < 2:
            raise ParameterError(
                "block_length must be an integer multiple (>= 2) of sample_interval, got "
                f"block_length={self.block_length:g}, sample_interval={self.sample_interval:g}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) \
                or self.seed < 0:
            raise ParameterError(f"seed must be a non-negative integer, got {self.seed!r}")

    @property
    def samples_per_block(self) -> int:
        return int(round(self.block_length / self.sample_interval))

    def as_dict(self) -> dict:
        d = asdict(self)
        d["mixture"] = {k: v.item() for k, v in self.mixture.as_dict().items()}
        return d

    def fingerprint(self) -> str:
        """Hash of the configuration: a checkpoint is only resumed by the same configuration."""
        text = json.dumps(self.as_dict(), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def species_counts(mixture: Mixture, scheme: str, particles: int) -> tuple[int, int]:
    """Simulated particle numbers (N_1, N_2) for ``scheme`` (see :class:`RunConfig`)."""
    if scheme == "tracer":
        return particles, particles
    n1 = int(round(float(mixture.x_1) * particles))
    return n1, particles - n1


def _sigmas(m: Mixture) -> np.ndarray:
    """Diameters sigma_ij in units of sigma_12, as a 2x2 matrix."""
    s1 = float(m.sigma_1_over_sigma_12)
    s2 = float(m.sigma_2_over_sigma_12)
    return np.array([[s1, 1.0], [1.0, s2]])


def nominal_collision_frequency(mixture: Mixture, scheme: str = "mixture") -> np.ndarray:
    r"""Collision frequency per particle of each species, reduced by nu_0, for Maxwellians at
    T_1 = T_2.

    .. math:: \nu_i/\nu_0 = \sum_j n_j\sigma_{ij}^{d-1}\beta_d\langle|g_{ij}|\rangle/\nu_0,\quad
              \langle|g_{ij}|\rangle=\sqrt{2T(1/m_i+1/m_j)}\,\Gamma(\tfrac{d+1}2)/\Gamma(\tfrac d2)

    with nu_0 of eq. (3.24). In the tracer scheme species 1 collides only with the gas (n_2 = n).
    Used to convert "collisions per particle" into reduced time; equal particles give 2 (d=3)
    and 1 (d=2).
    """
    d = int(mixture.dimension)
    m1, m2 = float(mixture.mass_ratio), 1.0
    masses = (m1, m2)
    sig = _sigmas(mixture)
    x = (0.0, 1.0) if scheme == "tracer" else (float(mixture.x_1), float(mixture.x_2))
    nu0 = float(collision_frequency_nu_0(d, 1.0, 1.0, m1, m2, 1.0))  # n = sigma_12 = T = 1
    ratio = math.exp(gammaln((d + 1) / 2) - gammaln(d / 2))
    out = np.zeros(2)
    for i in range(2):
        for j in range(2):
            g = math.sqrt(2.0 * (1.0 / masses[i] + 1.0 / masses[j])) * ratio
            out[i] += x[j] * sig[i, j] ** (d - 1) * hemisphere_factor(d) * g
    return out / nu0


def replica_generator(seed: int, replica: int) -> np.random.Generator:
    """The replica's generator: child ``replica`` of ``SeedSequence(seed).spawn`` (built
    directly from its spawn key, so a large index costs nothing)."""
    child = np.random.SeedSequence(seed, spawn_key=(int(replica),))
    return np.random.Generator(np.random.PCG64(child))


@dataclass
class _System:
    """Mutable simulation state of one replica (internal)."""

    d: int
    off: np.ndarray
    masses: np.ndarray
    P: np.ndarray
    C0: np.ndarray
    cls_i: np.ndarray
    cls_j: np.ndarray
    cls_K: np.ndarray
    cls_alpha: np.ndarray
    cls_update_b: np.ndarray
    cls_heat: np.ndarray
    temp_species: tuple[int, ...]
    s_coeff: float
    rho_factor: np.ndarray
    rng_state: np.ndarray  # uint64 [key1, key2, candidate counter, impulse counter]
    vmax: np.ndarray = field(default_factory=lambda: np.zeros(2))
    clock: np.ndarray = field(default_factory=lambda: np.zeros(3))
    counts: np.ndarray = field(default_factory=lambda: np.zeros(2, dtype=np.int64))
    # the time map since the block start (docs/dsmc.md, "Time scaling"): simulation velocities
    # are exp(log_lam) times the physical ones (physical units: those of the block start; the
    # logarithm, because the product of the scale factors grows like exp(zeta* s/2)), t_phys
    # is the physical time elapsed before the current clock segment (inf beyond the range of
    # double precision, in runs far longer than a real-time run could be), shift the
    # centre-of-mass velocity measured at the last pass (removed at the next one), kin0 the
    # energy at the block start
    log_lam: float = 0.0
    t_phys: float = 0.0
    shift: np.ndarray = field(default_factory=lambda: np.zeros(3))
    kin0: float = 1.0

    @property
    def reduced_time(self) -> float:
        """s = int nu_0 dt since the start of the replica."""
        return float(self.clock[K.S])

    @property
    def n_temp(self) -> int:
        return int(sum(self.off[i + 1] - self.off[i] for i in self.temp_species))

    def temperature(self, kin: float | None = None) -> float:
        """Mixture temperature T_w = sum m w^2/(d N_T) in simulation units (eq. 2.5)."""
        return (self.clock[K.KIN] if kin is None else kin) / (self.d * self.n_temp)

    def c_factor(self) -> np.ndarray:
        return np.sqrt(self.masses / (2.0 * self.temperature()))

    def exact_kin(self) -> float:
        tot = 0.0
        for i in self.temp_species:
            w = self.P[self.off[i]:self.off[i + 1], :self.d]
            tot += self.masses[i] * float(np.einsum("ij,ij->", w, w))
        return tot

    def refresh_bounds(self) -> None:
        """Exact speed bounds and temperature-defining energy from the stored velocities."""
        for i in range(2):
            w = self.P[self.off[i]:self.off[i + 1], :self.d]
            self.vmax[i] = math.sqrt(float(np.max(np.einsum("ij,ij->i", w, w)))) * (1 + 1e-12) \
                if w.shape[0] else 0.0
        self.clock[K.KIN] = self.exact_kin()


def particle_rows(n: int) -> np.ndarray:
    """Zeroed (n, ROW) float64 array whose rows start on 64-byte boundaries.

    One row is one cache line only if the array is aligned: numpy aligns large blocks to 16
    bytes, and a row straddling two lines costs the kernel an extra cache miss per touch
    (2.54e6 against 3.57e6 collisions/s at N = 4e6, measured with ``benchmarks/dsmc.py``).
    """
    buf = np.zeros(n * K.ROW + 8)
    start = (-buf.ctypes.data % 64) // buf.itemsize
    return buf[start:start + n * K.ROW].reshape(n, K.ROW)


def build_system(config: RunConfig, rng: np.random.Generator) -> _System:
    """Particles at Maxwellians with T_1 = T_2 = 1 (zero mean velocity per species)."""
    m = config.mixture
    d = int(m.dimension)
    n1, n2 = species_counts(m, config.scheme, int(config.particles))
    off = np.array([0, n1, n1 + n2], dtype=np.int64)
    masses = np.array([float(m.mass_ratio), 1.0])
    N = n1 + n2
    P = particle_rows(N)
    C0 = np.zeros((N, d))
    for i, ni in enumerate((n1, n2)):
        if ni:
            w = rng.standard_normal((ni, d)) / math.sqrt(masses[i])
            w -= w.mean(axis=0)
            P[off[i]:off[i + 1], :d] = w
    sig = _sigmas(m)
    alpha = np.array([[float(m.alpha_11), float(m.alpha_12)],
                      [float(m.alpha_12), float(m.alpha_22)]])
    beta = hemisphere_factor(d)
    classes = []  # (i, j, K_c, alpha, update_b, heat)
    if config.scheme == "mixture":
        k_pair = 1.0 / N  # n/N with n = 1
        for i, j in ((0, 0), (0, 1), (1, 1)):
            ni, nj = off[i + 1] - off[i], off[j + 1] - off[j]
            pairs = ni * (ni - 1) / 2 if i == j else ni * nj
            if pairs > 0:
                classes.append((i, j, k_pair * sig[i, j] ** (d - 1) * beta * pairs, alpha[i, j],
                                1, 1))
        temp_species = (0, 1) if n1 else (1,)
    else:
        k_pair = 1.0 / n2  # n_2/N_2 with n_2 = 1
        classes.append((0, 1, k_pair * sig[0, 1] ** (d - 1) * beta * n1 * n2, alpha[0, 1], 0, 0))
        classes.append((1, 1, k_pair * sig[1, 1] ** (d - 1) * beta * n2 * (n2 - 1) / 2,
                        alpha[1, 1], 1, 1))
        temp_species = (1,)
    cls = list(zip(*classes))
    n_temp = int(sum(off[i + 1] - off[i] for i in temp_species))
    # nu_0 of eq. (3.24) at T = kin/(d N_T): nu_0 = s_coeff sqrt(kin); rho = (nu_0/v_th,i) r
    # with v_th,i = sqrt(2T/m_i) at T = 1 (n = sigma_12 = 1)
    s_coeff = float(collision_frequency_nu_0(d, 1.0, 1.0 / (d * n_temp), masses[0], masses[1],
                                             1.0))
    rho_factor = (collision_frequency_nu_0(d, 1.0, 1.0, masses[0], masses[1], 1.0)
                  / np.sqrt(2.0 / np.asarray(masses)))
    sysm = _System(
        d=d, off=off, masses=masses, P=P, C0=C0,
        cls_i=np.array(cls[0], dtype=np.int64), cls_j=np.array(cls[1], dtype=np.int64),
        cls_K=np.array(cls[2], dtype=float), cls_alpha=np.array(cls[3], dtype=float),
        cls_update_b=np.array(cls[4], dtype=np.int64), cls_heat=np.array(cls[5], dtype=np.int64),
        temp_species=temp_species, s_coeff=s_coeff, rho_factor=rho_factor,
        # the kernel's two random streams, keyed from the replica's generator
        rng_state=np.concatenate([rng.integers(0, 2**64, size=2, dtype=np.uint64),
                                  np.zeros(2, dtype=np.uint64)]),
    )
    sysm.refresh_bounds()
    return sysm


#: tier threshold in units of the species' r.m.s. velocity component (see :func:`speed_cut`)
CUT_SIGMAS = 3.5
#: particles per species that estimate the r.m.s. velocity for the threshold
CUT_SAMPLE = 4096


def speed_cut(sysm: _System) -> np.ndarray:
    """Tier thresholds v^cut_i = CUT_SIGMAS * sqrt(<w^2>_i / d) of the collision kernel.

    <w^2>_i is estimated from an evenly strided subset of at most CUT_SAMPLE particles of
    species i (particle order carries no information on velocities). The value only sets the
    efficiency of the kernel, never its result (see ``_kernels.collide_until``): about 1 % of
    the particles of a 3-d Maxwellian are faster than 3.5 sigma. With the batched kernel,
    d = 3, alpha = 0.5, N = 4e6 (AMD EPYC VM), 3.4-3.6 sigma gave the most collisions per
    second (3.7e6/s; 3.3e6/s at 3 sigma, 2.5e6/s at 2.6, 3.4e6/s at 4.5); in d = 2 3.0 and 3.5
    sigma are equal (3.45e6/s). Fewer fast particles mean more candidates (3.6 instead of 3.4
    per collision) but fewer fast-cell candidates, which the batched kernel re-evaluates.
    """
    cut = np.zeros(2)
    for i in range(2):
        n = int(sysm.off[i + 1] - sysm.off[i])
        if n:
            stride = max(1, n // CUT_SAMPLE)
            w = sysm.P[sysm.off[i]:sysm.off[i + 1]:stride, :sysm.d]
            cut[i] = CUT_SIGMAS * math.sqrt(float(np.einsum("ij,ij->", w, w)) / (w.size))
    return cut


def advance(sysm: _System, s_target: float, max_collisions: int = 2**62) -> bool:
    """Run the exact collision process until reduced time ``s_target`` (or a collision budget)."""
    reached = K.collide_until(
        sysm.P, sysm.d, sysm.off, sysm.masses, sysm.cls_i, sysm.cls_j, sysm.cls_K,
        sysm.cls_alpha, sysm.cls_update_b, sysm.cls_heat, sysm.vmax, speed_cut(sysm),
        sysm.clock, sysm.s_coeff, float(s_target), int(max_collisions), sysm.rng_state,
        sysm.counts)
    return bool(reached)


def sample(sysm: _System, rescale: bool = False) -> dict[str, np.ndarray]:
    """Measure at the current time and renormalize, in one pass (``_kernels.sample_pass``).

    The measurement uses the velocities as they are. Then every position is streamed to now,
    the clock restarts at zero, the centre-of-mass velocity of the previous pass is removed
    (a Galilean shift: the collision process depends on relative velocities only) and, with
    ``rescale=True``, the velocities are rescaled to T = 1. The time map of the block
    (``log_lam``, ``t_phys``) is updated, the energy and speed bounds are set exactly from the new
    velocities. Returns per species: ``temperature`` (T_i/T), ``a2``, ``msd`` (<rho^2>),
    ``gk`` (<c0.rho>), ``vacf`` (<c0.c>) and ``count``; and ``log_temperature``
    (ln T_phys/T_phys at the block start) and ``time`` (nu_0 t_phys since the block start,
    nu_0 of the block start).
    """
    d = sysm.d
    temp = list(sysm.temp_species)
    t_w = sysm.temperature()
    scale = 1.0 / math.sqrt(t_w) if rescale else 1.0
    sums = np.zeros((2, K.WNEW + 3))
    K.sample_pass(sysm.P, sysm.C0, d, sysm.off, sysm.clock[K.TAU], sysm.rho_factor,
                  sysm.c_factor(), sysm.shift, scale, sums)
    with np.errstate(over="ignore"):
        sysm.t_phys += float(np.exp(sysm.log_lam)) * float(sysm.clock[K.TAU])
    sysm.log_lam += math.log(scale)
    sysm.clock[K.TAU] = 0.0
    n = np.diff(sysm.off).astype(float)
    kin = float(np.dot(sysm.masses[temp], sums[temp, K.W2NEW]))
    sysm.clock[K.KIN] = kin
    sysm.vmax[:] = np.sqrt(sums[:, K.WMAX2]) * (1 + 1e-12)
    sysm.shift[:d] = sysm.masses[temp] @ sums[temp, K.WNEW:K.WNEW + d] / float(
        np.dot(sysm.masses[temp], n[temp]))
    with np.errstate(invalid="ignore", divide="ignore"):
        c2 = sums[:, K.C2] / n
        out = {
            "temperature": c2 * sysm.n_temp / sums[temp, K.C2].sum(),
            "a2": d * (sums[:, K.C4] / n) / ((d + 2) * c2 * c2) - 1.0,
            "msd": sums[:, K.RHO2] / n,
            "gk": sums[:, K.C0RHO] / n,
            "vacf": sums[:, K.C0C] / n,
            "count": n,
        }
    out["log_temperature"] = math.log(kin / sysm.kin0) - 2.0 * sysm.log_lam
    out["time"] = sysm.s_coeff * math.sqrt(sysm.kin0) * sysm.t_phys
    return out


def advance_and_sample(sysm: _System, s_target: float, rescale: bool) -> dict[str, np.ndarray]:
    """Advance to ``s_target`` with a renormalizing pass at least every
    ``RENORMALIZE_INTERVAL``; returns the measurement of the last pass (:func:`sample`)."""
    s_now = float(sysm.clock[K.S])
    steps = max(1, int(math.ceil((s_target - s_now) / RENORMALIZE_INTERVAL - 1e-9)))
    for j in range(1, steps + 1):
        advance(sysm, s_target if j == steps else s_now + (s_target - s_now) * j / steps)
        obs = sample(sysm, rescale)
        if not rescale and obs["log_temperature"] < math.log(REAL_TIME_FLOOR):
            raise ParameterError(
                f"time='real': the temperature fell by exp({obs['log_temperature']:.0f}) "
                "within one block, beyond what double precision keeps; use a shorter "
                "block_length (zeta* block_length below about 450) or time='scaled'")
    return obs


def remove_mean_velocity(sysm: _System) -> None:
    """Subtract the centre-of-mass velocity of the temperature-defining particles from all.

    The HCS has u = 0. Collisions conserve momentum only to round-off, and rescaling to
    T_w = 1 amplifies that round-off by exp(zeta* s/2) over a reduced time s; the passes of
    :func:`sample` remove it every ``RENORMALIZE_INTERVAL``, this exact removal is done at
    every block start.
    """
    mom = np.zeros(sysm.d)
    mass = 0.0
    for i in sysm.temp_species:
        w = sysm.P[sysm.off[i]:sysm.off[i + 1], :sysm.d]
        mom += sysm.masses[i] * w.sum(axis=0)
        mass += sysm.masses[i] * w.shape[0]
    sysm.P[:, :sysm.d] -= mom / mass


def _restart_block(sysm: _System, scale: float) -> None:
    """Scale the velocities, restart positions, clocks and the time map (r = 0, tau = 0,
    log_lam = 0), store c(0)."""
    sysm.clock[K.TAU] = 0.0
    K.start_block(sysm.P, sysm.C0, sysm.d, sysm.off, scale, np.sqrt(sysm.masses / 2.0))
    sysm.refresh_bounds()
    sysm.log_lam = 0.0
    sysm.t_phys = 0.0
    sysm.shift[:] = 0.0
    sysm.kin0 = float(sysm.clock[K.KIN])


def block_start_vacf(sysm: _System) -> np.ndarray:
    """<c(0).c(0)> per species at a block start (NaN for an empty species)."""
    n = np.diff(sysm.off).astype(float)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.array([np.einsum("ij,ij->", sysm.C0[sysm.off[i]:sysm.off[i + 1]],
                                   sysm.C0[sysm.off[i]:sysm.off[i + 1]]) / n[i]
                         for i in range(2)])


def start_block(sysm: _System) -> None:
    """Remove the mean velocity, rescale to T_w = 1, restart positions, clocks and the time
    map at zero, store c(0) (block start)."""
    remove_mean_velocity(sysm)
    sysm.refresh_bounds()
    _restart_block(sysm, 1.0 / math.sqrt(sysm.temperature()))


@dataclass(frozen=True)
class ReplicaResult:
    """Raw measurements of one replica (arrays indexed [block, sample, species]).

    ``sample_s`` are the reduced lags S_k = k * sample_interval, k = 1..K, inside a block.
    ``temperature`` is T_i/T (T the mixture temperature at the same time);
    ``log_temperature`` is ln(T(S_k)/T(0)) of the mixture temperature (for zeta*) and
    ``time`` the physical time since the block start times nu_0 at the block start
    ([block, sample]); ``vacf0`` is <c(0).c(0)> per block and species. ``transient_*`` are
    T_i/T and a_2 sampled during the transient, at reduced times ``transient_s``.
    """

    config: dict
    replica: int
    species_counts: tuple[int, ...]  # per species (2)
    sample_s: np.ndarray
    msd: np.ndarray
    gk: np.ndarray
    vacf: np.ndarray
    vacf0: np.ndarray
    temperature: np.ndarray
    a2: np.ndarray
    log_temperature: np.ndarray
    time: np.ndarray
    transient_s: np.ndarray
    transient_temperature: np.ndarray
    transient_a2: np.ndarray
    collisions: int
    candidates: int
    reduced_time: float

    def to_arrays(self) -> dict[str, np.ndarray]:
        return {k: np.asarray(getattr(self, k)) for k in _ARRAY_FIELDS}


_ARRAY_FIELDS = ("sample_s", "msd", "gk", "vacf", "vacf0", "temperature", "a2",
                 "log_temperature", "time", "transient_s", "transient_temperature",
                 "transient_a2")


def _save_checkpoint(path: str, sysm: _System, meta: dict, series: dict[str, list]) -> None:
    meta = dict(meta)
    meta["rng_state"] = [int(x) for x in sysm.rng_state]
    meta["s"] = float(sysm.clock[K.S])
    meta["counts"] = [int(c) for c in sysm.counts]
    arrays = {k: np.asarray(v) for k, v in series.items()}
    arrays["velocities"] = sysm.P[:, :sysm.d]
    atomic_write_npz(path, meta=np.array(json.dumps(meta, default=int)), **arrays)


def _load_checkpoint(path: str, config: RunConfig, replica: int):
    """``(meta, arrays)`` of the checkpoint at ``path``, or None when the file is corrupt
    (not a complete checkpoint: damaged zip or JSON, missing fields, shapes that do not fit
    ``config``); the replica then starts again from the beginning, which gives the same
    result (a replica is a pure function of its configuration). A sound checkpoint of another
    run raises ParameterError."""
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            arrays = {k: z[k] for k in z.files if k != "meta"}
        fingerprint, ckpt_replica = meta.get("fingerprint"), meta.get("replica")
    except Exception:  # any damage: zip, JSON, a field that is not there
        return None
    if fingerprint != config.fingerprint() or ckpt_replica != replica:
        raise ParameterError(
            f"checkpoint {path} belongs to a different run (configuration or replica differs); "
            "remove it or run without --resume")
    return (meta, arrays) if _checkpoint_ok(meta, arrays, config) else None


def _checkpoint_ok(meta: dict, arrays: dict[str, np.ndarray], config: RunConfig) -> bool:
    """Whether a checkpoint's fields are all there and shaped as ``config`` makes them."""
    try:
        block = meta["block"]
        if (isinstance(block, bool) or not isinstance(block, int)
                or not 0 <= block <= int(config.blocks)):
            return False
        if len(meta["rng_state"]) != 4 or len(meta["counts"]) != 2:
            return False
        float(meta["s"])
        n = sum(species_counts(config.mixture, config.scheme, int(config.particles)))
        d = int(config.mixture.dimension)
        if set(arrays) != {"velocities", *_SERIES}:
            return False
        if arrays["velocities"].shape != (n, d) or arrays["velocities"].dtype.kind != "f":
            return False
        ks = int(config.samples_per_block)
        for k in _BLOCK_SERIES:
            if arrays[k].shape[:2] != ((block, ks) if block else (0,)):
                return False
        return arrays["vacf0"].shape[:1] == (block,)
    except (KeyError, TypeError, ValueError, IndexError):
        return False


_SERIES = ("msd", "gk", "vacf", "vacf0", "temperature", "a2", "log_temperature", "time",
           "transient_s", "transient_temperature", "transient_a2")
_BLOCK_SERIES = ("msd", "gk", "vacf", "temperature", "a2", "log_temperature", "time")


def run_replica(config: RunConfig, replica: int = 0, checkpoint: str | None = None,
                resume: bool = False,
                progress: Callable[[int, int], None] | None = None) -> ReplicaResult:
    """Run one replica; a pure function of (config, replica) — see the module docstring.

    ``checkpoint``: file written atomically at block boundaries. With ``resume=True`` and an
    existing checkpoint the replica continues from it and returns exactly what a straight run
    returns. ``progress(done, total)`` is called after each block (units: blocks, the
    transient counting as one).
    """
    rng = replica_generator(int(config.seed), replica)
    sysm = build_system(config, rng)
    K_s = config.samples_per_block
    total = config.blocks + 1
    series: dict[str, list] = {k: [] for k in _SERIES}
    meta: dict[str, Any] = {"fingerprint": config.fingerprint(), "replica": replica,
                            "block": -1}
    stored = (_load_checkpoint(checkpoint, config, replica)
              if resume and checkpoint and os.path.exists(checkpoint) else None)
    if stored is not None:
        meta, arrays = stored
        sysm.rng_state[:] = np.array(meta["rng_state"], dtype=np.uint64)
        sysm.P[:, :sysm.d] = arrays["velocities"]
        sysm.clock[K.S] = meta["s"]
        sysm.counts[:] = meta["counts"]
        for name in _SERIES:
            series[name] = list(arrays[name])
        # the stored velocities are already those of a block start: rebuild the derived state
        # exactly as start_block left it (scale 1.0 is exact), without rescaling again
        _restart_block(sysm, 1.0)
    else:
        # transient: Maxwellian start -> HCS, sampled (and renormalized) every sample_interval
        s_transient = transient_reduced_time(config)
        n_tr = max(1, int(math.ceil(s_transient / config.sample_interval)))
        for k in range(1, n_tr + 1):
            obs = advance_and_sample(sysm, min(k * config.sample_interval, s_transient), True)
            series["transient_s"].append(float(sysm.clock[K.S]))
            series["transient_temperature"].append(obs["temperature"])
            series["transient_a2"].append(obs["a2"])
        start_block(sysm)
        meta["block"] = 0
        if checkpoint:
            _save_checkpoint(checkpoint, sysm, meta, series)
    if progress:
        progress(meta["block"] + 1, total)
    rescale = config.time == "scaled"
    for b in range(meta["block"], config.blocks):
        s0 = float(sysm.clock[K.S])
        vacf0 = block_start_vacf(sysm)
        rows: dict[str, list] = {k: [] for k in _BLOCK_SERIES}
        for k in range(1, K_s + 1):
            obs = advance_and_sample(sysm, s0 + k * config.sample_interval, rescale)
            for key in _BLOCK_SERIES:
                rows[key].append(obs[key])
        for key, val in rows.items():
            series[key].append(np.array(val))
        series["vacf0"].append(vacf0)
        start_block(sysm)
        meta["block"] = b + 1
        if checkpoint:
            _save_checkpoint(checkpoint, sysm, meta, series)
        if progress:
            progress(b + 2, total)
    arr = {k: np.array(v, dtype=float) for k, v in series.items()}
    return ReplicaResult(
        config=config.as_dict(), replica=replica,
        species_counts=tuple(int(x) for x in np.diff(sysm.off)),
        sample_s=config.sample_interval * np.arange(1, K_s + 1),
        **{k: arr[k] for k in _SERIES},
        collisions=int(sysm.counts[0]), candidates=int(sysm.counts[1]),
        reduced_time=float(sysm.clock[K.S]),
    )


def transient_reduced_time(config: RunConfig) -> float:
    """The transient of ``config`` in reduced time: ``transient`` nominal collisions per
    particle of the species that collides least (:func:`nominal_collision_frequency`)."""
    nu = nominal_collision_frequency(config.mixture, config.scheme)
    present = np.array(species_counts(config.mixture, config.scheme, int(config.particles))) > 0
    return config.transient / float(np.min(nu[present]))
