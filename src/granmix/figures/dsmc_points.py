"""DSMC points of Figs. 1-3 behind one adapter, with an atomic on-disk cache.

The figures never talk to the simulation code directly: they build :class:`DSMCRequest`
objects and call :func:`measure_diffusion`, the only function that runs :mod:`granmix.dsmc`.

Cache: every finished point is written as ``<cache>/dsmc/<key>.json`` (write to a temporary
file in the same folder, then ``os.replace``: a file is either complete or absent). The key
hashes the physical parameters, the run length, the number of replicas and the seed, so a
second run is instant and any change of run length computes anew. Replica checkpoints live
in ``<cache>/dsmc/checkpoints/`` so an interrupted point resumes instead of restarting.

Shipped points: the paper-scale points of ``granmix reproduce`` (39 of them, about an hour on
2 cores) were computed with this code and are shipped in ``dsmc_reference/`` under the same
keys, so the default run reads them instead of recomputing; ``--recompute-dsmc`` runs them
anew (into the cache).
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from collections import Counter
from dataclasses import asdict, dataclass
from pathlib import Path

from ..io import atomic_write_json

__all__ = ["DSMCRequest", "DSMCPoint", "run_length", "measure_diffusion",
           "measure_hcs_cumulants", "describe_run", "CACHE_VERSION", "SHIPPED_DIR",
           "use_shipped", "read_shipped"]

#: bump when the meaning of a cached number changes
CACHE_VERSION = 1


@dataclass(frozen=True)
class DSMCRequest:
    """One DSMC measurement of a diffusion coefficient in the HCS (paper Sec. 4).

    ``kind``: ``"self"`` (mechanically equivalent particles, the MSD of all particles) or
    ``"tracer"`` (x_1 -> 0, the paper's tracer scheme: 1-1 collisions ignored, a 1-2
    collision changes only the tracer). Run length: ``particles`` simulated particles (per
    species for the tracer scheme), ``transient`` collisions per particle discarded,
    ``blocks`` measurement blocks of ``block_length`` (units 1/nu_0) sampled every
    ``sample_interval``, on ``replicas`` independent replicas from root ``seed``.
    """

    kind: str
    dimension: int
    mass_ratio: float = 1.0
    diameter_ratio: float = 1.0
    alpha_11: float = 1.0
    alpha_22: float = 1.0
    alpha_12: float = 1.0
    particles: int = 10_000
    transient: float = 20.0
    blocks: int = 5
    block_length: float = 20.0
    sample_interval: float = 0.5
    replicas: int = 2
    seed: int = 2013

    def __post_init__(self):
        if self.kind not in ("self", "tracer"):
            raise ValueError(f"kind must be 'self' or 'tracer', got {self.kind!r}")

    def key(self) -> str:
        text = json.dumps({"v": CACHE_VERSION, **asdict(self)}, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:20]


@dataclass(frozen=True)
class DSMCPoint:
    """A measured reduced diffusion coefficient with its standard error."""

    value: float
    error: float
    request: dict
    wall_s: float
    source: str


def run_length(quick: bool) -> dict:
    """Run-length fields of :class:`DSMCRequest`: small runs for --quick, paper scale otherwise.

    Paper scale (Sec. 4): N = 2 x 10^6 simulated particles per species (in the tracer
    scheme 2 x 10^6 tracers and 2 x 10^6 gas particles; for self-diffusion all 2 x 10^6
    particles are tagged, the same number of diffusing particles). Run length: 20 collisions
    per particle of transient, then 2 blocks of 40/nu_0 on each of 2 replicas. The standard
    error of D* is then ~0.05 % (about 1/sqrt(N) per block), far below the symbol size and
    the differences between the Sonine approximations, and 39 points take about an hour on 2
    cores (``docs/figures.md``).
    """
    if quick:
        return dict(particles=10_000, transient=20.0, blocks=5, block_length=20.0,
                    sample_interval=0.5, replicas=2)
    return dict(particles=2_000_000, transient=20.0, blocks=2, block_length=40.0,
                sample_interval=0.5, replicas=2)


#: where the points returned by :func:`measure_diffusion` came from, since the last
#: :func:`describe_run` (``"dsmc"``, ``"cache"`` or ``"shipped"``)
_sources: Counter = Counter()


def describe_run(lengths: dict) -> str:
    """One line describing a DSMC run length and where the points since the previous call
    came from (for figure notes and the report)."""
    text = (f"DSMC: {lengths['particles']:,} particles, {lengths['replicas']} replicas, "
            f"{lengths['blocks']} blocks of {lengths['block_length']:g}/nu_0")
    if _sources:
        text += " (points: " + ", ".join(f"{n} {k}" for k, n in sorted(_sources.items())) + ")"
    _sources.clear()
    return text


def _cache_file(cache_dir: Path, req: DSMCRequest) -> Path:
    return Path(cache_dir) / "dsmc" / f"{req.key()}.json"


#: paper-scale points computed by this code and shipped with the package (read only)
SHIPPED_DIR = Path(__file__).parent / "dsmc_reference"
_use_shipped = True


def use_shipped(enabled: bool) -> None:
    """Let :func:`measure_diffusion` fall back on the shipped paper-scale points (default)
    or not (``granmix reproduce --recompute-dsmc``: every point not in the cache is run)."""
    global _use_shipped
    _use_shipped = bool(enabled)


def _read_point(path: Path, req: DSMCRequest, source: str) -> DSMCPoint | None:
    try:
        payload = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if payload.get("key") != req.key() or payload.get("request") != asdict(req):
        return None
    return DSMCPoint(float(payload["value"]), float(payload["error"]), payload["request"],
                     float(payload["wall_s"]), source)


def read_cached(cache_dir: Path | None, req: DSMCRequest) -> DSMCPoint | None:
    """The cached point of ``req``, or None (also for an unreadable or foreign file)."""
    if cache_dir is None:
        return None
    return _read_point(_cache_file(cache_dir, req), req, "cache")


def read_shipped(req: DSMCRequest) -> DSMCPoint | None:
    """The shipped paper-scale point of ``req`` (same key: parameters, run length, seed and
    cache version), or None."""
    return _read_point(SHIPPED_DIR / f"{req.key()}.json", req, "shipped")


def _simulate(req: DSMCRequest, checkpoint_dir: Path | None) -> tuple[float, float]:
    """Run granmix.dsmc for ``req``; returns (D*, standard error). The single wiring point."""
    from granmix import Mixture
    from granmix.dsmc import RunConfig, measure, parallel

    x_1 = 0.0 if req.kind == "tracer" else 0.5
    mixture = Mixture(req.dimension, x_1, req.mass_ratio, req.diameter_ratio, req.alpha_11,
                      req.alpha_22, req.alpha_12)
    config = RunConfig(mixture=mixture, scheme="tracer" if req.kind == "tracer" else "mixture",
                       particles=int(req.particles), transient=float(req.transient),
                       blocks=int(req.blocks), block_length=float(req.block_length),
                       sample_interval=float(req.sample_interval), seed=int(req.seed))
    replicas = list(range(int(req.replicas)))
    checkpoints = None
    if checkpoint_dir is not None:
        checkpoint_dir.mkdir(parents=True, exist_ok=True)
        checkpoints = [str(checkpoint_dir / f"{req.key()}_r{k}.ckpt") for k in replicas]
    results = parallel.run_replicas(config, replicas, checkpoints=checkpoints, resume=True)
    species = [0] if req.kind == "tracer" else [0, 1]
    est = measure.diffusion(results, species)["msd"]
    return float(est.value), float(est.error)


def measure_diffusion(req: DSMCRequest, cache_dir: Path | None = None) -> DSMCPoint:
    """D* of ``req`` with its error bar: from the cache, else from the shipped paper-scale
    points (unless switched off by :func:`use_shipped`), else from a DSMC run (then cached).
    """
    hit = read_cached(cache_dir, req)
    if hit is None and _use_shipped:
        hit = read_shipped(req)
    if hit is not None:
        _sources[hit.source] += 1
        return hit
    t0 = time.perf_counter()
    ckpt = None if cache_dir is None else Path(cache_dir) / "dsmc" / "checkpoints"
    value, error = _simulate(req, ckpt)
    wall = time.perf_counter() - t0
    if cache_dir is not None:
        atomic_write_json(_cache_file(cache_dir, req), {
            "key": req.key(), "request": asdict(req), "value": value, "error": error,
            "wall_s": wall, "written": time.strftime("%Y-%m-%dT%H:%M:%S")})
    _sources["dsmc"] += 1
    return DSMCPoint(value, error, asdict(req), wall, "dsmc")


def ratio_series(requests, reference: DSMCRequest, cache_dir: Path | None):
    """D(x)/D(reference) with propagated errors for a list of requests.

    The elastic reference is DSMC's own value ("consistently obtained", as the paper
    normalizes each approximation by its own elastic value).
    """
    import numpy as np

    ref = measure_diffusion(reference, cache_dir)
    vals, errs = [], []
    for req in requests:
        p = measure_diffusion(req, cache_dir)
        r = p.value / ref.value
        vals.append(r)
        errs.append(abs(r) * math.hypot(p.error / p.value, ref.error / ref.value))
    return np.array(vals), np.array(errs)


def measure_hcs_cumulants(mixture, lengths: dict, cache_dir: Path | None = None,
                          seed: int = 2013) -> dict:
    """DSMC gamma = T_1/T_2, a_2,1, a_2,2 (value, error) of a scalar mixture's HCS, cached.

    Used to check :func:`granmix.modified_sonine.hcs_with_cumulants` (issue 4, item 3).
    """
    params = {k: float(v) for k, v in mixture.as_dict().items()}
    key_src = json.dumps({"v": CACHE_VERSION, "hcs": params, "lengths": lengths, "seed": seed},
                         sort_keys=True)
    key = "hcs_" + hashlib.sha256(key_src.encode()).hexdigest()[:20]
    path = None if cache_dir is None else Path(cache_dir) / "dsmc" / f"{key}.json"
    if path is not None and path.exists():
        try:
            payload = json.loads(path.read_text())
            if payload.get("key") == key:
                return payload["result"]
        except (OSError, ValueError):
            pass
    from granmix.dsmc import RunConfig, measure, parallel

    cfg = RunConfig(mixture=mixture, scheme="mixture", particles=int(lengths["particles"]),
                    transient=float(lengths["transient"]), blocks=int(lengths["blocks"]),
                    block_length=float(lengths["block_length"]),
                    sample_interval=float(lengths["sample_interval"]), seed=int(seed))
    results = parallel.run_replicas(cfg, list(range(int(lengths["replicas"]))))
    est = measure.hcs(results)
    result = {k: [float(est[k].value), float(est[k].error)]
              for k in ("temperature_ratio", "a2_1", "a2_2")}
    if path is not None:
        atomic_write_json(path, {"key": key, "params": params, "lengths": lengths,
                                  "result": result})
    return result
