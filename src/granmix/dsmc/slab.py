r"""Slab DSMC: a binary granular mixture between two plates (thermal-diffusion segregation,
paper Sec. 6), as a pure function (configuration, seed) -> block sums of the profiles.

The kernels are in :mod:`granmix.dsmc._slab_kernels` (their module docstring describes the
time step, the walls and the collision process); this module sets up a run, advances it in
stages (transient chunks, then measurement blocks), checkpoints at stage boundaries and
returns the raw block sums. The profiles, Lambda and the verdict are computed from them by
:mod:`granmix.dsmc.segregation`.

Units (docs/segregation_dsmc.md)
--------------------------------
* length: the mean free path at the mean density n_0 = N/(A H),
  lambda = 1/(sqrt(2) beta_d n_0 sigma_12^{d-1}) with beta_d = pi^{(d-1)/2}/Gamma((d+1)/2)
  (d = 3: lambda = 1/(sqrt 2 pi n_0 sigma_12^2); d = 2: lambda = 1/(2 sqrt 2 n_0 sigma_12)),
  so that a one-component elastic gas at uniform density collides at nu = <v>/lambda (v the speed);
* mass: m_2 = 1 (m_1 = mass_ratio); temperature (k_B = 1): the unit in which the wall
  temperatures are given; time: lambda sqrt(m_2/T_unit); gravity g: T_unit/(m_2 lambda);
* densities in units of n_0.

Only n_0 sigma_12^{d-1} enters the dilute (Boltzmann) gas, so the pair rate constant of
class (i, j) in a cell of width dz is k_ij = (sigma_ij/sigma_12)^{d-1} H/(sqrt(2) N dz)
(per simulated pair, times the relative speed g).

Bulk thermostat (optional, docs/segregation_dsmc.md)
----------------------------------------------------
``thermostat_temperature = T_th`` adds white-noise kicks (in
:func:`_slab_kernels.collide_cells`) with a strength D_i per species chosen so that, in the
homogeneous state at the mean density n_0 and temperature T_th, each species' kicks give
exactly the energy its collisions lose: m_i d D_i = (d/2) zeta_i T_i, i.e. D_i = zeta^(0)
gamma_i T_th/(2 m_i), with zeta^(0) = zeta* nu_0 and gamma_i = T_i/T of the homogeneous
cooling state (eqs. b12-b14 with a Maxwellian reference,
:func:`granmix.theory.hcs.homogeneous_cooling_state`) and nu_0 of eq. (3.24) at n_0, T_th. A
homogeneous gas so driven is stationary at T = T_th with the HCS temperature ratio (to the
accuracy of the Maxwellian cooling rate). The paper's theory has no thermostat: its
transport coefficients are those of the freely cooling gas.

Stages and checkpoints
----------------------
The transient (``transient`` time units) is cut into chunks of at most one block, then come
``blocks`` measurement blocks of ``block_length``; a block samples the particles every
``sample_every`` steps at full time steps (the Strang step is symmetric, so a sample at a
step boundary sees the second-order state). After every stage the particle state, the
random state (six integers) and the block sums so far are written atomically to the
checkpoint; a resumed run continues to exactly the numbers of a straight run.

``benchmarks/dsmc_slab.py`` drives the private ``_Stepper`` and the kernels one by one to time
each part of the step (tests/test_architecture.py allows it).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np

from ..io import atomic_write_npz
from ..mixture import Mixture, ParameterError, hemisphere_factor
from ..resources import check_memory
from . import _slab_kernels as SK
from .run import _sigmas, replica_generator

__all__ = ["SlabConfig", "SlabResult", "run_slab", "WALLS", "SLAB_KERNEL_VERSION",
           "mean_free_path_factor", "slab_bytes_per_particle", "diffusion_time_estimate"]

#: recorded with every slab result and part of the checkpoint fingerprint (bump when the
#: simulated process or its random numbers change). 2: normal numbers by the ziggurat, the
#: thermostat's kick of dt between two collision half-steps (was dt/2 on each side of the
#: collisions), samples taken inside the merged stream. 3: the particles sorted in memory by
#: cell within each species; the kicks inside the collision kernel, cell by cell; one
#: logarithm per change of the rate instead of one per candidate; the class uniform doubles
#: as the acceptance uniform; both particle indices from one draw; two normal numbers per
#: draw; a flight that meets no wall skips the crossing times
SLAB_KERNEL_VERSION = 3
WALLS = ("diffuse", "specular")


def mean_free_path_factor(dimension: int) -> float:
    """sqrt(2) beta_d: lambda = 1/(sqrt(2) beta_d n sigma_12^{d-1}) (pi sqrt 2 in d = 3, 2 sqrt 2
    in d = 2)."""
    return math.sqrt(2.0) * hemisphere_factor(int(dimension))


def slab_bytes_per_particle(dimension: int) -> float:
    """Estimated memory per simulated particle: height and velocity twice (the sort writes a
    second copy), its cell index, the thermostat's normal numbers and a margin."""
    return 1.5 * (2 * (8 + 8 * int(dimension)) + 8 + 8 * int(dimension))


@dataclass(frozen=True)
class SlabConfig:
    """Everything a slab run depends on.

    Parameters
    ----------
    mixture
        Scalar :class:`~granmix.mixture.Mixture`, d = 2 or 3; ``mole_fraction`` is the
        overall x_1 (N_1 = round(x_1 N)).
    wall_temperatures
        (T_bottom, T_top) of the plates at z = 0 and z = H (diffuse walls; with specular
        walls they only set the initial temperature profile).
    height
        H in mean free paths at the mean density (module docstring).
    particles
        Simulated particles N (both species).
    gravity
        g >= 0, the acceleration along -z (units T_unit/(m_2 lambda)).
    walls
        ``"diffuse"`` (thermal walls) or ``"specular"``.
    time_step, cell_width
        Delta t and Delta z in the units above; None: ``TIME_STEP_FRACTION`` of the shortest
        local mean free time and ``CELL_FRACTION`` of the shortest local mean free path,
        estimated for a constant-pressure gas between the wall temperatures
        (:meth:`local_scales`).
    bins
        Sampling bins across H (None: bins of about half a mean free path).
    transient, block_length
        Lengths in the time unit; None: 5 and 2 concentration-diffusion times
        (:func:`diffusion_time_estimate`).
    blocks
        Measurement blocks (at least 10 for block error bars).
    sample_every
        Steps between samples inside a block.
    seed
        Root seed (the generator of :func:`granmix.dsmc.run.replica_generator`, replica 0).
    thermostat_temperature
        None (no bulk heating) or T_th > 0: the white-noise thermostat that balances the
        homogeneous cooling at the mean density and T_th (module docstring); needs some
        alpha_ij < 1.
    """

    mixture: Mixture
    wall_temperatures: tuple[float, float] = (1.5, 1.0)
    height: float = 20.0
    particles: int = 20_000
    gravity: float = 0.0
    walls: str = "diffuse"
    time_step: float | None = None
    cell_width: float | None = None
    bins: int | None = None
    transient: float | None = None
    blocks: int = 20
    block_length: float | None = None
    sample_every: int = 2
    seed: int = 0
    thermostat_temperature: float | None = None

    def __post_init__(self) -> None:
        m = self.mixture
        if not isinstance(m, Mixture):
            raise ParameterError(f"mixture must be a granmix Mixture, got {type(m).__name__}")
        if m.shape != ():
            raise ParameterError(f"the slab DSMC needs a scalar mixture, got shape {m.shape}")
        if int(m.dimension) not in (2, 3):
            raise ParameterError("dimension must be 2 or 3 for DSMC (hard disks or spheres), "
                                 f"got {int(m.dimension)}")
        tw = self.wall_temperatures
        if (not isinstance(tw, (tuple, list)) or len(tw) != 2
                or not all(_finite_positive(t) for t in tw)):
            raise ParameterError("wall_temperatures must be two finite numbers > 0 "
                                 f"(T_bottom, T_top), got {tw!r}")
        object.__setattr__(self, "wall_temperatures", (float(tw[0]), float(tw[1])))
        if not _finite_positive(self.height):
            raise ParameterError(f"height must be a finite number in (0, inf), got "
                                 f"{self.height!r}")
        if not (_finite(self.gravity) and self.gravity >= 0):
            raise ParameterError(f"gravity must be a finite number in [0, inf), got "
                                 f"{self.gravity!r}")
        if self.walls not in WALLS:
            raise ParameterError(f"walls must be one of {WALLS}, got {self.walls!r}")
        for name in ("time_step", "cell_width", "transient", "block_length"):
            v = getattr(self, name)
            if v is not None and not (_finite(v) and (v > 0 or (name == "transient"
                                                                and v == 0))):
                rng = "[0, inf)" if name == "transient" else "(0, inf)"
                raise ParameterError(f"{name} must be a finite number in {rng}, got {v!r}")
        for name, low in (("particles", 2), ("blocks", 1), ("sample_every", 1), ("seed", 0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < low:
                raise ParameterError(f"{name} must be an integer >= {low}, got {v!r}")
        th = self.thermostat_temperature
        if th is not None:
            if not _finite_positive(th):
                raise ParameterError("thermostat_temperature must be a finite number in "
                                     f"(0, inf), got {th!r}")
            if min(float(m.alpha_11), float(m.alpha_22), float(m.alpha_12)) >= 1.0:
                raise ParameterError("the thermostat balances collisional cooling: it needs "
                                     "some alpha_ij < 1 (elastic particles do not cool)")
            object.__setattr__(self, "thermostat_temperature", float(th))
        if self.bins is not None and (isinstance(self.bins, bool)
                                      or not isinstance(self.bins, (int, np.integer))
                                      or self.bins < 3):
            raise ParameterError(f"bins must be an integer >= 3, got {self.bins!r}")
        n1, n2 = self.species_counts
        for name, ni, xi in (("1", n1, float(m.x_1)), ("2", n2, float(m.x_2))):
            if xi > 0 and ni < 2:
                raise ParameterError(f"particles={self.particles} gives {ni} simulated "
                                     f"particles of species {name}; need at least 2")
        if self.cells < 1 or self.cells > 10 * self.particles:
            raise ParameterError(
                f"cell_width={self.dz:g} gives {self.cells} collision cells for "
                f"{self.particles} particles; use a wider cell or more particles")

    # ------------------------------------------------------------------ derived quantities
    @property
    def dimension(self) -> int:
        return int(self.mixture.dimension)

    @property
    def species_counts(self) -> tuple[int, int]:
        n1 = int(round(float(self.mixture.x_1) * int(self.particles)))
        return n1, int(self.particles) - n1

    @property
    def masses(self) -> np.ndarray:
        return np.array([float(self.mixture.mass_ratio), 1.0])

    def local_scales(self) -> dict:
        """Estimates of the shortest local mean free path and time (at the cold wall) for a
        gas at constant pressure with T between the wall temperatures (n ~ 1/T, linear T):
        lambda_min = T_cold <1/T>, tau_min = lambda_min / sqrt(8 T_cold/(pi m_light))."""
        tb, tt = self.wall_temperatures
        cold, hot = min(tb, tt), max(tb, tt)
        mean_inv_t = math.log(hot / cold) / (hot - cold) if hot > cold else 1.0 / cold
        lam_min = cold * mean_inv_t
        v_mean = math.sqrt(8.0 * cold / (math.pi * float(np.min(self.masses))))
        return {"mean_free_path_min": lam_min, "mean_free_time_min": lam_min / v_mean}

    @property
    def dt(self) -> float:
        """The time step Delta t."""
        if self.time_step is not None:
            return float(self.time_step)
        return TIME_STEP_FRACTION * self.local_scales()["mean_free_time_min"]

    @property
    def cells(self) -> int:
        """Number of collision cells (equal widths H/cells)."""
        w = (float(self.cell_width) if self.cell_width is not None
             else CELL_FRACTION * self.local_scales()["mean_free_path_min"])
        return max(1, int(math.ceil(float(self.height) / w - 1e-9)))

    @property
    def dz(self) -> float:
        """The collision cell width Delta z = H/cells."""
        return float(self.height) / self.cells

    @property
    def nbins(self) -> int:
        """Number of sampling bins."""
        if self.bins is not None:
            return int(self.bins)
        return max(3, int(round(2.0 * float(self.height))))

    @property
    def transient_time(self) -> float:
        return (float(self.transient) if self.transient is not None
                else 5.0 * diffusion_time_estimate(self))

    @property
    def block_time(self) -> float:
        return (float(self.block_length) if self.block_length is not None
                else 2.0 * diffusion_time_estimate(self))

    @property
    def block_steps(self) -> int:
        return max(self.sample_every, int(round(self.block_time / self.dt)))

    @property
    def transient_chunks(self) -> list[int]:
        """Steps of each transient chunk (each at most one block long)."""
        total = int(round(self.transient_time / self.dt))
        full, rest = divmod(total, self.block_steps)
        return [self.block_steps] * full + ([rest] if rest else [])

    def thermostat_diffusivities(self) -> np.ndarray:
        """(D_1, D_2) of the white-noise thermostat (velocity diffusivities, the kick variance
        per component is 2 D_i tau), zeros without one: D_i = zeta^(0) gamma_i T_th/(2 m_i)
        (module docstring); n_0 sigma_12^{d-1} = 1/(sqrt 2 beta_d) in the units of λ."""
        th = self.thermostat_temperature
        if th is None:
            return np.zeros(2)
        from ..mixture import collision_frequency_nu_0
        from ..theory.hcs import homogeneous_cooling_state

        hcs = homogeneous_cooling_state(self.mixture)
        m1, m2 = self.masses
        nu0 = float(collision_frequency_nu_0(self.dimension,
                                             1.0 / mean_free_path_factor(self.dimension),
                                             th, m1, m2, 1.0))
        zeta = float(hcs.zeta_star) * nu0
        gam = np.array([float(hcs.gamma_1), float(hcs.gamma_2)])
        return zeta * gam * th / (2.0 * self.masses)

    def as_dict(self) -> dict:
        d = asdict(self)
        if self.thermostat_temperature is None:
            del d["thermostat_temperature"]  # fingerprints of runs without one unchanged
        d["mixture"] = {k: v.item() for k, v in self.mixture.as_dict().items()}
        d["wall_temperatures"] = list(self.wall_temperatures)
        d["resolved"] = {"time_step": self.dt, "cell_width": self.dz, "cells": self.cells,
                         "bins": self.nbins, "transient_time": self.transient_time,
                         "block_time": self.block_steps * self.dt,
                         "block_steps": self.block_steps,
                         "diffusion_time_estimate": diffusion_time_estimate(self),
                         **self.local_scales()}
        if self.thermostat_temperature is not None:
            d["resolved"]["thermostat_diffusivities"] = [float(x) for x in
                                                         self.thermostat_diffusivities()]
        return d

    def fingerprint(self) -> str:
        """Hash of the configuration and of :data:`SLAB_KERNEL_VERSION`: a checkpoint is only
        resumed by the same configuration and kernel."""
        text = json.dumps({**self.as_dict(), "kernel": SLAB_KERNEL_VERSION}, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


#: default Delta t as a fraction of the shortest local mean free time (was 0.2 up to slab
#: kernel version 2; the Delta t study of Lambda in docs/segregation_dsmc.md, "Convergence in
#: Delta t and Delta z", puts its bias at -0.74 +- 0.41 % at 0.5, and at -0.8 +- 0.6 % for
#: the elastic m1/m2 = 8, sigma1/sigma2 = 2 mixture of "Elastic validation")
TIME_STEP_FRACTION = 0.5
#: default Delta z as a fraction of the shortest local mean free path
CELL_FRACTION = 0.25


def _finite(v) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool) \
        and math.isfinite(float(v))


def _finite_positive(v) -> bool:
    return _finite(v) and float(v) > 0


def diffusion_time_estimate(config: SlabConfig) -> float:
    r"""H^2/(pi^2 D_12), the relaxation time of the slowest concentration mode, with the
    elastic first Chapman-Enskog estimate D_12 = (3/8) sqrt(pi) lambda sqrt(T/mu_12) (hard
    spheres; used in d = 2 as well) at the mean wall temperature, mu_12 = m_1 m_2/(m_1+m_2).
    Only sets default run lengths: the steady-state diagnostics of
    :mod:`granmix.dsmc.segregation` judge the run."""
    m1, m2 = config.masses
    t_mean = 0.5 * sum(config.wall_temperatures)
    d12 = 0.375 * math.sqrt(math.pi) * math.sqrt(t_mean * (m1 + m2) / (m1 * m2))
    return float(config.height) ** 2 / (math.pi ** 2 * d12)


@dataclass
class _Slab:
    """Mutable state of a slab run (internal)."""

    Z: np.ndarray
    V: np.ndarray
    off: np.ndarray
    rng_state: np.ndarray
    counts: np.ndarray  # collisions, candidates
    steps: int = 0


def _classes(config: SlabConfig) -> tuple[np.ndarray, ...]:
    """(cls_i, cls_j, cls_k, cls_alpha): the three collision classes with their pair rate
    constants k_ij = (sigma_ij/sigma_12)^{d-1} H/(sqrt 2 N dz) (module docstring)."""
    m = config.mixture
    d = config.dimension
    sig = _sigmas(m)
    alpha = np.array([[float(m.alpha_11), float(m.alpha_12)],
                      [float(m.alpha_12), float(m.alpha_22)]])
    pairs = ((0, 0), (0, 1), (1, 1))
    base = float(config.height) / (math.sqrt(2.0) * int(config.particles) * config.dz)
    return (np.array([p[0] for p in pairs], dtype=np.int64),
            np.array([p[1] for p in pairs], dtype=np.int64),
            np.array([sig[i, j] ** (d - 1) * base for i, j in pairs]),
            np.array([alpha[i, j] for i, j in pairs]))


def initial_state(config: SlabConfig) -> _Slab:
    """Particles at constant pressure in a linear temperature profile between the walls
    (density ~ 1/T, the two species mixed uniformly), Maxwellian at the local temperature."""
    rng = replica_generator(int(config.seed), 0)
    n1, n2 = config.species_counts
    N = n1 + n2
    d = config.dimension
    H = float(config.height)
    tb, tt = config.wall_temperatures
    u = rng.random(N)
    # inverse CDF of the density ~ 1/T(z), T linear from tb to tt: T(z) = tb (tt/tb)^u
    T = tb * (tt / tb) ** u if tt != tb else np.full(N, tb)
    Z = H * (T - tb) / (tt - tb) if tt != tb else H * u
    Z = np.clip(Z, 0.0, H)
    masses = np.repeat(config.masses, [n1, n2])  # heights are iid: species are mixed
    V = rng.standard_normal((N, d)) * np.sqrt(T / masses)[:, None]
    return _Slab(Z=np.ascontiguousarray(Z), V=np.ascontiguousarray(V),
                 off=np.array([0, n1, N], dtype=np.int64),
                 rng_state=np.concatenate([rng.integers(0, 2**64, size=3, dtype=np.uint64),
                                           np.zeros(3, dtype=np.uint64)]),
                 counts=np.zeros(2, dtype=np.int64))


class _Stepper:
    """The time step of the slab (Strang splitting: stream dt/2, collide dt, stream dt/2),
    with the block accumulators."""

    def __init__(self, config: SlabConfig, state: _Slab):
        self.c = config
        self.s = state
        self.d = config.dimension
        self.masses = config.masses
        self.cls = _classes(config)
        self.start = np.zeros((2, config.cells + 1), dtype=np.int64)
        # the sort's other copy of the particles (swapped with the state's at every sort)
        # and its cell indices
        self._Z = np.empty_like(state.Z)
        self._V = np.empty_like(state.V)
        self._cell = np.empty(state.Z.shape[0], dtype=np.int64)
        # the largest squared speed per species and cell (the sort's, for the collisions)
        self.top = np.zeros((2, config.cells))
        self.walls_t = np.array(config.wall_temperatures, dtype=float)
        self.diffuse = 1 if config.walls == "diffuse" else 0
        # the discretization, resolved once (SlabConfig derives it on every access)
        self.dt, self.dz, self.cells = config.dt, config.dz, config.cells
        self.dzb = float(config.height) / config.nbins  # sampling bin width
        self.kick_variance = 2.0 * config.thermostat_diffusivities() * self.dt  # 2 D_i dt
        # scratch space of the thermostat's normal numbers (one per velocity component)
        thermostat = config.thermostat_temperature is not None
        self.normals = np.empty(state.V.size if thermostat else 0)
        self._no_sample = np.zeros((0, 2, SK.NSUM))

    def stream(self, dt: float, wall_sums: np.ndarray, sums: np.ndarray | None = None) -> None:
        """Free flight for dt; with ``sums``, every particle is sampled at half time."""
        SK.stream(self.s.Z, self.s.V, self.d, self.s.off, self.masses, dt,
                  float(self.c.height), float(self.c.gravity), self.diffuse, self.walls_t,
                  self.s.rng_state, wall_sums, self._no_sample if sums is None else sums,
                  self.dzb)

    def collide(self, loss: np.ndarray, heat: np.ndarray | None = None) -> None:
        """The velocity part of the step: collisions for dt, or with the thermostat
        collisions for dt/2, its kicks for dt, collisions for dt/2, cell by cell
        (:func:`_slab_kernels.collide_cells`; ``heat[i]`` += thermostat energy given to
        species i). The collision process is memoryless, so two runs of dt/2 are one of dt;
        the split puts the kicks at the symmetric point of the step."""
        heat = np.zeros(2) if heat is None else heat
        self.sort()
        cls_i, cls_j, cls_k, cls_alpha = self.cls
        SK.collide_cells(self.s.V, self.d, self.masses, self.start, self.top, cls_i, cls_j,
                         cls_k, cls_alpha, self.dt, self.s.rng_state, self.s.counts, loss,
                         self.kick_variance, self.normals, heat)

    def sort(self) -> None:
        """Sort the particles by cell within each species (:func:`_slab_kernels.sort_into_cells`;
        the state's arrays are swapped with the stepper's second copy)."""
        SK.sort_into_cells(self.s.Z, self.s.V, self.s.off, self.dz, self.cells, self.start,
                           self._Z, self._V, self._cell, self.top)
        self.s.Z, self._Z = self._Z, self.s.Z
        self.s.V, self._V = self._V, self.s.V

    def run(self, steps: int, sample_every: int | None, sums: np.ndarray,
            wall_sums: np.ndarray, loss: np.ndarray, heat: np.ndarray | None = None) -> int:
        """``steps`` Strang steps (half-streams merged), sampling after every
        ``sample_every``-th one (None: no samples; the sample is taken inside the merged
        stream, at the step boundary); returns the number of samples."""
        dt = self.dt
        samples = 0
        heat = np.zeros(2) if heat is None else heat
        if steps <= 0:
            return 0
        self.stream(0.5 * dt, wall_sums)
        for k in range(1, steps + 1):
            self.collide(loss, heat)
            sample = sample_every is not None and sample_every > 0 and k % sample_every == 0
            if k == steps:
                self.stream(0.5 * dt, wall_sums)
                if sample:
                    SK.sample_bins(self.s.Z, self.s.V, self.d, self.s.off, self.dzb,
                                   sums.shape[0], sums)
            elif sample:
                self.stream(dt, wall_sums, sums)
            else:
                self.stream(dt, wall_sums)
            samples += sample
        self.s.steps += steps
        return samples


@dataclass(frozen=True)
class SlabResult:
    """Raw block sums of a slab run.

    ``bins[b, k, i, :]``: sums over the samples of block b of (count, v_z, v_z^2, v^2,
    v^2 v_z) of species i in sampling bin k (:data:`_slab_kernels.COUNT` ...);
    ``samples[b]`` the samples of block b; ``walls[b, w, i, :]`` hits and energy given by
    wall w (0 bottom, 1 top) to species i; ``loss[b, c]`` the kinetic energy lost in
    collisions of class c = (1,1), (1,2), (2,2); ``thermostat[b, i]`` the kinetic energy the
    thermostat gave to species i (zeros without one); ``block_time`` the duration of a block.
    """

    config: dict
    species_counts: tuple[int, int]
    bins: np.ndarray
    samples: np.ndarray
    walls: np.ndarray
    loss: np.ndarray
    thermostat: np.ndarray
    block_time: float
    collisions: int
    candidates: int
    steps: int
    final_kinetic_energy: float


def _save_checkpoint(path: str, config: SlabConfig, state: _Slab, stage: int,
                     blocks: dict[str, list]) -> None:
    meta = {"fingerprint": config.fingerprint(), "stage": stage,
            "rng_state": [int(x) for x in state.rng_state],
            "counts": [int(c) for c in state.counts], "steps": int(state.steps)}
    arrays = {k: np.asarray(v, dtype=float) for k, v in blocks.items()}
    atomic_write_npz(path, meta=np.array(json.dumps(meta)), Z=state.Z, V=state.V, **arrays)


def _load_checkpoint(path: str, config: SlabConfig):
    """``(meta, arrays)`` of a sound checkpoint of this configuration; None when the file is
    damaged or incomplete (the run then starts again: same result); ParameterError for a
    checkpoint of another configuration."""
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            arrays = {k: z[k] for k in z.files if k != "meta"}
        fingerprint = meta.get("fingerprint")
    except Exception:  # any damage: zip, JSON, a field that is not there
        return None
    if fingerprint != config.fingerprint():
        raise ParameterError(f"checkpoint {path} belongs to a different run (configuration "
                             "differs); remove it or run without --resume")
    if "thermostat" not in arrays and "loss" in arrays and \
            config.thermostat_temperature is None:  # written before the thermostat existed
        arrays["thermostat"] = np.zeros((arrays["loss"].shape[0], 2))
    try:
        stage = meta["stage"]
        n = int(config.particles)
        nb = stage - len(config.transient_chunks)
        ok = (isinstance(stage, int) and 0 <= stage <= len(config.transient_chunks)
              + config.blocks and len(meta["rng_state"]) == 6 and len(meta["counts"]) == 2
              and arrays["Z"].shape == (n,) and arrays["V"].shape == (n, config.dimension)
              and set(arrays) == {"Z", "V", *_BLOCK_ARRAYS}
              and all(arrays[k].shape[:1] == (max(nb, 0),) for k in _BLOCK_ARRAYS))
    except (KeyError, TypeError, ValueError):
        ok = False
    return (meta, arrays) if ok else None


_BLOCK_ARRAYS = ("bins", "samples", "walls", "loss", "thermostat")


def check_slab_memory(config: SlabConfig) -> None:
    """Refuse (one line, :class:`granmix.resources.ResourceError`) a run whose arrays would
    not fit in the memory budget."""
    need = int(config.particles) * slab_bytes_per_particle(config.dimension) + \
        8.0 * (config.blocks + 1) * config.nbins * 2 * SK.NSUM + 16.0 * config.cells
    check_memory(need, f"particles={int(config.particles):,}, {config.cells:,} cells",
                 "use fewer --particles or a wider --cell-width")


def run_slab(config: SlabConfig, checkpoint: str | None = None, resume: bool = False,
             progress: Callable[[int, int], None] | None = None) -> SlabResult:
    """Run the slab: transient, then ``blocks`` measurement blocks; a pure function of
    ``config`` (module docstring). ``progress(steps done, steps total)`` after every stage."""
    check_slab_memory(config)
    state = initial_state(config)
    chunks = config.transient_chunks
    nstages = len(chunks) + config.blocks
    blocks: dict[str, list] = {k: [] for k in _BLOCK_ARRAYS}
    stage = 0
    stored = (_load_checkpoint(checkpoint, config)
              if resume and checkpoint and os.path.exists(checkpoint) else None)
    if stored is not None:
        meta, arrays = stored
        stage = int(meta["stage"])
        state.Z[:] = arrays["Z"]
        state.V[:] = arrays["V"]
        state.rng_state[:] = np.array(meta["rng_state"], dtype=np.uint64)
        state.counts[:] = meta["counts"]
        state.steps = int(meta["steps"])
        for k in _BLOCK_ARRAYS:
            blocks[k] = list(arrays[k])
    stepper = _Stepper(config, state)
    total = sum(chunks) + config.blocks * config.block_steps
    nb, nsp = config.nbins, 2
    while stage < nstages:
        sums = np.zeros((nb, nsp, SK.NSUM))
        wall_sums = np.zeros((2, nsp, 2))
        loss = np.zeros(3)
        heat = np.zeros(2)
        if stage < len(chunks):
            stepper.run(chunks[stage], None, sums, wall_sums, loss, heat)
        else:
            samples = stepper.run(config.block_steps, config.sample_every, sums, wall_sums,
                                  loss, heat)
            blocks["bins"].append(sums)
            blocks["samples"].append(float(samples))
            blocks["walls"].append(wall_sums)
            blocks["loss"].append(loss)
            blocks["thermostat"].append(heat)
        stage += 1
        if checkpoint:
            _save_checkpoint(checkpoint, config, state, stage, blocks)
        if progress:
            progress(state.steps, total)
    masses = np.repeat(config.masses, np.diff(state.off))
    return SlabResult(
        config=config.as_dict(), species_counts=config.species_counts,
        bins=np.array(blocks["bins"]), samples=np.array(blocks["samples"]),
        walls=np.array(blocks["walls"]), loss=np.array(blocks["loss"]),
        thermostat=np.array(blocks["thermostat"]).reshape(-1, 2),
        block_time=config.block_steps * config.dt, collisions=int(state.counts[0]),
        candidates=int(state.counts[1]), steps=int(state.steps),
        final_kinetic_energy=float(0.5 * np.sum(masses[:, None] * state.V ** 2)))
