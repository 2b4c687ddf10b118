"""DSMC points of Figs. 1-3 and 16 behind one adapter, with an atomic on-disk cache.

The figures never talk to the simulation code directly: they build :class:`DSMCRequest`
objects and call :func:`measure_diffusion`, which measures through the same path as the
``granmix dsmc`` commands (:mod:`granmix.dsmc.study`: pilot, run-length policy, replicas,
verdict).

Keys: a point is identified by its physics (kind, dimension, mass and diameter ratio, the
three restitution coefficients), its scale (``"quick"`` or ``"paper"``, :data:`SCALES`)
and the versions of the run-length policy (:data:`granmix.dsmc.policy.POLICY_VERSION`) and
of this cache (:data:`CACHE_VERSION`): not by a hash of every default, so restructuring the
code does not discard points. Changing what a scale means (its particle number, say) must
bump ``CACHE_VERSION``; a test checks that every shipped point was run at its scale.

Cache: every finished point is written as ``<cache>/dsmc/<key>.json`` (atomically: a file is
either complete or absent), with its verdict, its run length in correlation times, the
estimator and the kernel version. The run itself lives in ``<cache>/dsmc/runs/<key>/``
(plan, checkpoints, replicas), so an interrupted point resumes instead of restarting.

Stale points: a stored point of the same physics and scale under another key (another
policy or cache version) is reported, kept and not used (:func:`stale_entries`).

Shipped points: the full-scale points of ``granmix reproduce`` were computed with this code
and are shipped in ``dsmc_reference/`` under the same keys, so the default run reads them
instead of recomputing; ``--recompute-dsmc`` runs them anew (into the cache).
"""

from __future__ import annotations

import hashlib
import json
import math
import tempfile
import time
import warnings
from collections import Counter
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..io import atomic_write_json

__all__ = ["DSMCRequest", "DSMCPoint", "SCALES", "scale_for", "measure_diffusion",
           "measure_hcs_cumulants", "describe_run", "CACHE_VERSION", "SHIPPED_DIR",
           "use_shipped", "read_shipped", "read_cached", "ratio_series", "point_record",
           "stale_entries", "cache_key"]

#: bump when the meaning of a cached number or of a scale changes
CACHE_VERSION = 2

#: run sizes; the run length (transient, blocks, window) comes from the policy's pilot.
#: "full" (``granmix reproduce`` without --quick, the shipped points): N = 5 x 10^5
#: simulated particles per species in the tracer scheme (5 x 10^5 tracers and 5 x 10^5 gas
#: particles) and 5 x 10^5 tagged particles for self-diffusion, 2 replicas, at least 10
#: blocks of 24 correlation times: standard errors ~ 0.05 % (about 1.4/sqrt(N) per block),
#: the finite-N bias O(1/N) far below. The paper used 2 x 10^6; with blocks long enough for
#: the heavy tracers that would take ~5 h on 2 cores for no visible gain. "quick": 10^4.
SCALES = {
    "quick": {"particles": 10_000, "replicas": 2, "seed": 2013},
    "full": {"particles": 500_000, "replicas": 2, "seed": 2013},
}


def scale_for(quick: bool) -> str:
    """The scale of ``granmix reproduce --quick`` (``"quick"``) or of the full run (``"full"``)."""
    return "quick" if quick else "full"


def cache_key(physics: dict) -> str:
    """The one key of a stored DSMC measurement (cache file, run folder, shipped point): a hash
    of what was measured and of the versions of this cache and of the run-length policy."""
    from granmix.dsmc.policy import POLICY_VERSION

    text = json.dumps({"cache": CACHE_VERSION, "policy": POLICY_VERSION, **physics},
                      sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


@dataclass(frozen=True)
class DSMCRequest:
    """One DSMC measurement of a diffusion coefficient in the HCS (paper Sec. 4).

    ``kind``: ``"self"`` (mechanically equivalent particles, the MSD of all particles) or
    ``"tracer"`` (x_1 -> 0, the paper's tracer scheme: 1-1 collisions ignored, a 1-2
    collision changes only the tracer). ``scale``: a key of :data:`SCALES`.
    """

    kind: str
    dimension: int
    mass_ratio: float = 1.0
    diameter_ratio: float = 1.0
    alpha_11: float = 1.0
    alpha_22: float = 1.0
    alpha_12: float = 1.0
    scale: str = "quick"

    def __post_init__(self):
        if self.kind not in ("self", "tracer"):
            raise ValueError(f"kind must be 'self' or 'tracer', got {self.kind!r}")
        if self.scale not in SCALES:
            raise ValueError(f"scale must be one of {tuple(SCALES)}, got {self.scale!r}")

    def key(self) -> str:
        return cache_key(asdict(self))

    @property
    def command(self) -> str:
        return "tracer-diffusion" if self.kind == "tracer" else "self-diffusion"

    def mixture(self):
        from granmix import Mixture

        x_1 = 0.0 if self.kind == "tracer" else 0.5
        return Mixture(self.dimension, x_1, self.mass_ratio, self.diameter_ratio,
                       self.alpha_11, self.alpha_22, self.alpha_12)


@dataclass(frozen=True)
class DSMCPoint:
    """A measured reduced diffusion coefficient with its standard error and verdict."""

    value: float
    error: float
    request: dict
    wall_s: float
    source: str
    converged: bool = True
    record: dict = field(default_factory=dict)


#: where the points returned by :func:`measure_diffusion` came from, since the last
#: :func:`describe_run` (``"dsmc"``, ``"cache"`` or ``"shipped"``), and how many of them
#: their own diagnostics call not converged
_sources: Counter = Counter()


def describe_run(scale: str) -> str:
    """One line describing a DSMC scale and where the points since the previous call came
    from (for figure notes and the report)."""
    from granmix.dsmc.measure import MIN_BLOCKS
    from granmix.dsmc.policy import WINDOW_MARGIN, WINDOW_START

    s = SCALES[scale]
    text = (f"DSMC: {s['particles']:,} particles, {s['replicas']} replicas, run length from "
            f"the measured correlation time (>= {MIN_BLOCKS} blocks of "
            f"{2 * WINDOW_MARGIN * WINDOW_START:g} correlation times)")
    if _sources:
        parts = [f"{n} {k}" for k, n in sorted(_sources.items())
                 if k not in ("not converged", "stale")]
        if _sources["not converged"]:
            parts.append(f"{_sources['not converged']} NOT CONVERGED")
        if _sources["stale"]:
            parts.append(f"{_sources['stale']} stale stored point(s) kept, not used")
        text += " (points: " + ", ".join(parts) + ")"
    _sources.clear()
    return text


def _cache_file(cache_dir: Path, req: DSMCRequest) -> Path:
    return Path(cache_dir) / "dsmc" / f"{req.key()}.json"


#: full-scale points computed by this code and shipped with the package (read only)
SHIPPED_DIR = Path(__file__).parent / "dsmc_reference"
_use_shipped = True


def use_shipped(enabled: bool) -> None:
    """Let :func:`measure_diffusion` fall back on the shipped full-scale points (default)
    or not (``granmix reproduce --recompute-dsmc``: every point not in the cache is run)."""
    global _use_shipped
    _use_shipped = bool(enabled)


def _read_point(path: Path, req: DSMCRequest, source: str) -> DSMCPoint | None:
    try:
        payload = json.loads(path.read_text())
        if not isinstance(payload, dict) or payload.get("key") != req.key() \
                or payload.get("request") != asdict(req):
            return None
        return DSMCPoint(float(payload["value"]), float(payload["error"]), payload["request"],
                         float(payload["wall_s"]), source,
                         payload.get("status", "converged") == "converged", payload)
    except (OSError, ValueError, KeyError, TypeError):
        return None


def read_cached(cache_dir: Path | None, req: DSMCRequest) -> DSMCPoint | None:
    """The cached point of ``req``, or None (also for an unreadable or foreign file)."""
    if cache_dir is None:
        return None
    return _read_point(_cache_file(cache_dir, req), req, "cache")


def read_shipped(req: DSMCRequest) -> DSMCPoint | None:
    """The shipped full-scale point of ``req`` (same key), or None."""
    return _read_point(SHIPPED_DIR / f"{req.key()}.json", req, "shipped")


def point_record(req: DSMCRequest, summary: dict, wall: float) -> dict:
    """The stored form of a measured point: value, verdict, run length, provenance (also
    used by ``tools/rederive_dsmc_records.py`` to rewrite shipped points from their runs)."""
    D = summary["result"]["D_star"]
    rl = summary["run_length"]
    return {
        "key": req.key(), "request": asdict(req), "cache_version": CACHE_VERSION,
        "policy_version": rl["policy_version"], "value": D.value, "error": D.error,
        "blocks": D.n, "status": summary["status"], "reasons": summary["reasons"],
        "estimator": summary["result"]["estimator"],
        "estimator_description": summary["result"]["estimator_description"],
        "window_dependence": summary["result"]["window_dependence"].as_dict(),
        "green_kubo": summary["estimates"]["diffusion"]["gk"].as_dict(),
        "temperature_ratio": summary["result"]["temperature_ratio"].as_dict(),
        "zeta_star": summary["result"]["zeta_star"].as_dict(),
        "a2_1": summary["result"]["a2_1"].as_dict(),
        "run_length": {k: rl[k] for k in (
            "policy_version", "blocks", "degrees_of_freedom", "block_length", "window",
            "transient_reduced_time", "transient_relaxation_times", "correlation_time",
            "block_length_correlation_times", "window_start_correlation_times",
            "transient_correlation_times")},
        "pilot_correlation_time": summary["pilot"]["correlation_time"],
        "pilot_relaxation_times": summary["pilot"]["relaxation_times"],
        "particles": summary["config"]["particles"], "replicas": summary["replicas"],
        "seed": summary["config"]["seed"], "kernel_version": summary["kernel_version"],
        "granmix_version": summary["granmix_version"],
        "collisions": summary["collisions"], "wall_s": wall,
        "written": time.strftime("%Y-%m-%dT%H:%M:%S"),
    }


def _simulate(req: DSMCRequest, run_dir: Path) -> dict:
    """Measure ``req`` through :mod:`granmix.dsmc.study` in ``run_dir`` (resumable)."""
    from granmix.dsmc.study import pilot_key, plan_measurement, read_pilot, run_measurement

    s = SCALES[req.scale]
    mix = req.mixture()
    key = pilot_key(req.command, mix, s["particles"], s["seed"])
    plan = plan_measurement(req.command, mix, particles=s["particles"],
                            replicas=s["replicas"], seed=s["seed"],
                            pilot=read_pilot(run_dir / "plan.json", key))
    return run_measurement(req.command, plan, replicas=s["replicas"], out=run_dir,
                           resume=True, pilot_key_value=key, write_series=False)


def stale_entries(req: DSMCRequest, cache_dir: Path | None = None) -> list[dict]:
    """Stored points of the same physics and scale as ``req`` under another key: made with
    another run-length policy or cache version (in the cache and among the shipped points).

    Each entry: ``path``, ``policy_version`` and ``cache_version`` it was made with (None if
    the record predates those fields) and ``value``, ``error``. They are never deleted.
    """
    dirs = [SHIPPED_DIR] + ([] if cache_dir is None else [Path(cache_dir) / "dsmc"])
    want, key = asdict(req), req.key()
    out = []
    for d in dirs:
        for path in sorted(d.glob("*.json")) if d.is_dir() else []:
            try:
                payload = json.loads(path.read_text())
            except (OSError, ValueError):
                continue
            if (isinstance(payload, dict) and payload.get("request") == want
                    and payload.get("key") != key):
                run_length = payload.get("run_length")
                out.append({"path": str(path),
                            "policy_version": payload.get("policy_version", (
                                run_length.get("policy_version")
                                if isinstance(run_length, dict) else None)),
                            "cache_version": payload.get("cache_version"),
                            "value": payload.get("value"), "error": payload.get("error")})
    return out


def _report_stale(req: DSMCRequest, cache_dir: Path | None) -> None:
    from granmix.dsmc.policy import POLICY_VERSION

    stale = stale_entries(req, cache_dir)
    if not stale:
        return
    _sources["stale"] += len(stale)
    for e in stale:
        warnings.warn(
            f"stale DSMC point kept, not used: {e['path']} ({req.kind}, d = {req.dimension}, "
            f"mu = {req.mass_ratio:g}, alpha_12 = {req.alpha_12:g}, scale {req.scale}; made "
            f"with run-length policy {e['policy_version']}, cache version "
            f"{e['cache_version']}; now {POLICY_VERSION}, {CACHE_VERSION}); the point is "
            "measured anew", RuntimeWarning, stacklevel=3)


def measure_diffusion(req: DSMCRequest, cache_dir: Path | None = None) -> DSMCPoint:
    """D* of ``req`` with its error bar and verdict: from the cache, else from the shipped
    full-scale points (unless switched off by :func:`use_shipped`), else from a DSMC run
    (then cached).

    A stored point of the same physics made under another run-length policy or cache
    version is never used and never deleted: it is reported (a RuntimeWarning naming the file
    and the versions, and a count in :func:`describe_run`) before the point is measured
    anew, so a changed version never triggers a recompute silently.
    """
    hit = read_cached(cache_dir, req)
    if hit is None and _use_shipped:
        hit = read_shipped(req)
    if hit is None:
        _report_stale(req, cache_dir)
        t0 = time.perf_counter()
        if cache_dir is None:
            with tempfile.TemporaryDirectory() as tmp:
                summary = _simulate(req, Path(tmp))
        else:
            summary = _simulate(req, Path(cache_dir) / "dsmc" / "runs" / req.key())
        record = point_record(req, summary, time.perf_counter() - t0)
        if cache_dir is not None:
            atomic_write_json(_cache_file(cache_dir, req), record)
        hit = DSMCPoint(record["value"], record["error"], record["request"],
                        record["wall_s"], "dsmc", record["status"] == "converged", record)
    _sources[hit.source] += 1
    if not hit.converged:
        _sources["not converged"] += 1
    return hit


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


def measure_hcs_cumulants(mixture, particles: int, replicas: int = 2,
                          cache_dir: Path | None = None, seed: int = 2013) -> dict:
    """DSMC gamma = T_1/T_2, a_2,1, a_2,2 (value, error) of a scalar mixture's HCS, cached,
    with the run-length policy (``status`` says whether the run converged).

    Used to check :func:`granmix.theory.hcs_cumulants.hcs_with_cumulants` (issue 4, item 3).
    """
    from granmix.dsmc.study import plan_measurement, run_measurement

    params = {k: float(v) for k, v in mixture.as_dict().items()}
    key = "hcs_" + cache_key({"hcs": params, "particles": particles, "replicas": replicas,
                              "seed": seed})
    path = None if cache_dir is None else Path(cache_dir) / "dsmc" / f"{key}.json"
    if path is not None and path.exists():
        try:
            payload = json.loads(path.read_text())
            if isinstance(payload, dict) and payload.get("key") == key \
                    and isinstance(payload.get("result"), dict):
                return payload["result"]
        except (OSError, ValueError):
            pass
    plan = plan_measurement("hcs", mixture, particles=particles, replicas=replicas, seed=seed)
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = Path(tmp) if cache_dir is None else Path(cache_dir) / "dsmc" / "runs" / key
        summary = run_measurement("hcs", plan, replicas=replicas, out=run_dir,
                                  resume=cache_dir is not None, write_series=False)
    est = summary["estimates"]["hcs"]
    result = {k: [float(est[k].value), float(est[k].error)]
              for k in ("temperature_ratio", "a2_1", "a2_2")}
    result["status"] = summary["status"]
    if path is not None:
        atomic_write_json(path, {"key": key, "params": params, "result": result})
    return result
