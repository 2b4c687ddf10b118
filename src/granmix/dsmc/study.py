"""DSMC measurements from request to result: plan (pilot), replicas, estimates, verdict, files.

One path for every caller (the ``granmix dsmc`` commands and the figure points of
``granmix reproduce``):

1. :func:`command_mixture` validates the mixture of a measurement kind (``COMMANDS``);
2. :func:`plan_measurement` runs the pilot and fixes the run length
   (:func:`granmix.dsmc.policy.plan_run`);
3. :func:`run_measurement` runs (or resumes) the replicas on a process pool or Dask, and
   writes ``plan.json`` (first), ``result.json`` and ``series.npz`` (at the end) atomically,
   with finished replicas in ``replicas/`` and checkpoints in ``checkpoints/``;
4. :func:`summarize` (pure) computes the estimates, the theory values and the verdict of
   :func:`granmix.dsmc.measure.assess`: ``status`` is ``"converged"`` or
   ``"not converged"`` with the reasons, and ``result`` holds the headline numbers with the
   estimator that produced them.
"""

from __future__ import annotations

import hashlib
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..io import atomic_write_json, atomic_write_npz, make_folder
from ..mixture import Mixture, ParameterError
from . import _kernels as K
from . import measure
from .parallel import run_replicas
from .policy import PILOT_PARTICLES, POLICY_VERSION, Pilot, Plan, plan_run
from .reference import (
    cooling_rate_one_component,
    self_diffusion_first_sonine,
    theory_values,
    van_noije_ernst_a2,
)
from .run import _ARRAY_FIELDS, ReplicaResult, RunConfig

__all__ = ["COMMANDS", "ESTIMATORS", "command_mixture", "plan_measurement", "run_measurement",
           "summarize", "pilot_key", "read_pilot", "load_replica"]

COMMANDS: dict[str, dict[str, Any]] = {
    "hcs": {"scheme": "mixture", "species": None, "default_x": 0.5},
    "self-diffusion": {"scheme": "mixture", "species": (0, 1), "default_x": 0.5},
    "tracer-diffusion": {"scheme": "tracer", "species": (0,), "default_x": 0.0},
}

#: the estimator behind ``result["D_star"]``, by time mode
ESTIMATORS = {
    "scaled": ("msd", "mean-square displacement, eq. (4.1), slope over the window [L/2, L] "
                      "of each block"),
    "real": ("real_time", "eq. (4.1) in physical time with the measured T(t) (no reduced "
                          "time), window [L/2, L] of each block"),
}


def command_mixture(command: str, *, dimension=3, mole_fraction=None, mass_ratio=1.0,
                    diameter_ratio=1.0, alpha=1.0, alpha_11=None, alpha_22=None,
                    alpha_12=None) -> Mixture:
    """The validated scalar mixture of a measurement ``command`` (ParameterError if bad)."""
    if command not in COMMANDS:
        raise ParameterError(f"command must be one of {tuple(COMMANDS)}, got {command!r}")
    spec = COMMANDS[command]
    x = spec["default_x"] if mole_fraction is None else mole_fraction
    mix = Mixture.create(dimension, x, mass_ratio, diameter_ratio, alpha=alpha,
                         alpha_11=alpha_11, alpha_22=alpha_22, alpha_12=alpha_12)
    if command == "self-diffusion":
        bad = [f"{k}={float(v):g}" for k, v in (("mass_ratio", mix.mass_ratio),
                                              ("diameter_ratio", mix.diameter_ratio)) if v != 1]
        if not (mix.alpha_11 == mix.alpha_22 == mix.alpha_12):
            bad.append(f"alpha_11={float(mix.alpha_11):g}, alpha_22={float(mix.alpha_22):g}, "
                       f"alpha_12={float(mix.alpha_12):g}")
        if bad:
            raise ParameterError("self-diffusion needs mechanically equivalent particles "
                                 "(mass_ratio=1, diameter_ratio=1, alpha_11=alpha_22=alpha_12); "
                                 "got " + "; ".join(bad))
    return mix


def pilot_key(command: str, mixture: Mixture, particles: int, seed: int,
              pilot_particles: int = PILOT_PARTICLES) -> str:
    """Key of a pilot: it depends on the physics, its own size, the seed and the policy."""
    n = min(int(particles), int(pilot_particles))
    text = json.dumps({"v": POLICY_VERSION, "command": command, "particles": n, "seed": seed,
                       "mixture": {k: float(v) for k, v in mixture.as_dict().items()}},
                      sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def read_pilot(path: Path, key: str) -> Pilot | None:
    """The pilot stored in ``plan.json`` at ``path`` if it has ``key``, else None: also when
    the file is missing, unreadable or corrupt (then the pilot is run again and the file
    rewritten; a damaged file is never used)."""
    try:
        payload = json.loads(Path(path).read_text(encoding="utf-8"))
        if (isinstance(payload, dict) and payload.get("pilot_key") == key
                and isinstance(payload.get("pilot"), dict)):
            return Pilot.from_dict(payload["pilot"])
    except (OSError, ValueError, TypeError, KeyError, AttributeError):
        pass
    return None


def plan_measurement(command: str, mixture: Mixture, **options) -> Plan:
    """Pilot and run length of ``command``: :func:`granmix.dsmc.policy.plan_run` for the
    scheme and tagged species of the command; ``options`` are its keyword arguments
    (``particles``, ``replicas``, ``seed``, ``time``, the run-length overrides, ``pilot``,
    ``pilot_particles``, ``progress``)."""
    spec = COMMANDS[command]
    return plan_run(mixture, spec["scheme"], spec["species"], **options)


def _save_replica(path: Path, res: ReplicaResult) -> None:
    meta = {"config": res.config, "replica": res.replica, "species_counts": res.species_counts,
            "collisions": res.collisions, "candidates": res.candidates,
            "reduced_time": res.reduced_time}
    atomic_write_npz(path, meta=np.array(json.dumps(meta)), **res.to_arrays())


def load_replica(path: Path, config: RunConfig) -> ReplicaResult | None:
    """A finished replica written by :func:`run_measurement`, or None if the file is missing,
    unreadable, corrupt (not a complete NPZ of the expected arrays and shapes) or belongs to
    another configuration (fingerprint): the replica is then run again."""
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            arrays = {k: z[k] for k in z.files if k != "meta"}
        if meta["config"] != json.loads(json.dumps(config.as_dict())):
            return None
        if not _replica_arrays_ok(arrays, config):
            return None
        return ReplicaResult(config=meta["config"], replica=int(meta["replica"]),
                             species_counts=tuple(int(c) for c in meta["species_counts"]),
                             collisions=int(meta["collisions"]),
                             candidates=int(meta["candidates"]),
                             reduced_time=float(meta["reduced_time"]), **arrays)
    except Exception:  # any damage (zip, JSON, fields, types): run the replica again
        return None


def _replica_arrays_ok(arrays: dict[str, np.ndarray], config: RunConfig) -> bool:
    """Whether the arrays of a stored replica are complete and shaped as ``config`` makes
    them (blocks x samples per block for the block series)."""
    if set(arrays) != set(_ARRAY_FIELDS):
        return False
    if any(a.dtype.kind not in "fiu" for a in arrays.values()):
        return False
    nb, ks = int(config.blocks), int(config.samples_per_block)
    if arrays["sample_s"].shape != (ks,):
        return False
    return all(arrays[k].shape[:2] == (nb, ks) for k in ("msd", "gk", "vacf", "temperature",
                                                          "a2", "log_temperature", "time"))


def summarize(command: str, plan: Plan, results: list[ReplicaResult]) -> dict:
    """Estimates, verdict, run length, theory values and run information (pure; no I/O)."""
    config = plan.config
    mix = config.mixture
    d = int(mix.dimension)
    spec = COMMANDS[command]
    est: dict = {"hcs": measure.hcs(results)}
    if spec["species"] is not None:
        est["diffusion"] = measure.diffusion(results, spec["species"])
    verdict = measure.assess(results, est)
    theory = theory_values(mix if command != "self-diffusion" else
                           Mixture.create(d, float(mix.x_1), alpha=float(mix.alpha_11)))
    equal = bool(mix.mass_ratio == 1 and mix.diameter_ratio == 1
                 and mix.alpha_11 == mix.alpha_22 == mix.alpha_12)
    h = est["hcs"]
    if equal and config.scheme == "mixture":
        a = float(mix.alpha_11)
        theory["a2_sonine"] = float(van_noije_ernst_a2(d, a))
        theory["zeta_star_maxwellian"] = float(cooling_rate_one_component(d, a))
        a2 = h["a2_2"].value if mix.x_1 in (0, 1) else 0.5 * (h["a2_1"].value + h["a2_2"].value)
        theory["zeta_star_with_measured_a2"] = float(cooling_rate_one_component(d, a, a2))
    if command == "self-diffusion":
        theory["D_star_first_sonine_eq_3_31"] = float(self_diffusion_first_sonine(
            d, float(mix.alpha_11)))
    nblocks = sum(r.msd.shape[0] for r in results)
    L = float(config.block_length)
    s_tr = float(plan.choices["transient"]["reduced_time"])
    run_length = {"policy_version": POLICY_VERSION, "choices": plan.choices,
                  "blocks": nblocks, "degrees_of_freedom": nblocks - 1,
                  "block_length": L, "window": [L / 2, L], "transient_reduced_time": s_tr}
    tau_r = plan.pilot.relaxation_time if plan.pilot is not None else 0.0
    run_length["transient_relaxation_times"] = s_tr / tau_r if tau_r > 0 else None
    result: dict = {}
    if "diffusion" in est:
        D = est["diffusion"]
        tau = D["correlation_time"]["value"]
        run_length.update(
            correlation_time=tau, correlation_time_detail=D["correlation_time"],
            block_length_correlation_times=L / tau,
            window_start_correlation_times=D["window_start_correlation_times"],
            transient_correlation_times=s_tr / tau)
        key, description = ESTIMATORS[config.time]
        result = {"D_star": D[key], "estimator": key, "estimator_description": description,
                  "window_dependence": D["window_dependence"]}
    result.update({k: h[k] for k in ("temperature_ratio", "zeta_star", "a2_1", "a2_2")})
    ncoll = sum(r.collisions for r in results)
    ncand = sum(r.candidates for r in results)
    n_total = sum(sum(r.species_counts) for r in results)
    return {
        "granmix_version": __version__,
        "kernel_version": K.KERNEL_VERSION,
        "command": command,
        "status": "converged" if verdict["converged"] else "not converged",
        "reasons": verdict["reasons"],
        "result": result,
        "run_length": run_length,
        "pilot": None if plan.pilot is None else plan.pilot.as_dict(),
        "config": config.as_dict(),
        "replicas": len(results),
        "species_counts": list(results[0].species_counts),
        "estimates": est,
        "theory": theory,
        "collisions": ncoll,
        "candidates": ncand,
        "acceptance": ncoll / ncand if ncand else None,
        "collisions_per_particle": 2.0 * ncoll / n_total,
        "reduced_time_per_replica": results[0].reduced_time,
    }


def run_measurement(command: str, plan: Plan, *, replicas: int = 2, out: str | Path,
                    resume: bool = False, workers: int | None = None,
                    scheduler: str | None = None, local_cluster: bool = False,
                    progress=None, pilot_key_value: str | None = None,
                    write_series: bool = True) -> dict:
    """Run (or resume) ``replicas`` replicas of ``plan``; write the files; return the summary.

    ``progress(replica, blocks done, blocks total)`` as in
    :func:`granmix.dsmc.parallel.run_replicas`.
    """
    if isinstance(replicas, bool) or not isinstance(replicas, int) or replicas < 1:
        raise ParameterError(f"replicas must be an integer >= 1, got {replicas!r}")
    config = plan.config
    out = Path(out)
    make_folder(out / "checkpoints")
    make_folder(out / "replicas")
    atomic_write_json(out / "plan.json", {
        "pilot_key": pilot_key_value, "command": command, **plan.as_dict(), "config": config})
    fp = config.fingerprint()
    done: dict[int, ReplicaResult] = {}
    for k in range(replicas):
        rp = out / "replicas" / f"replica_{k:04d}_{fp}.npz"
        cp = out / "checkpoints" / f"replica_{k:04d}_{fp}.npz"
        if resume and rp.exists():
            res = load_replica(rp, config)
            if res is not None:
                done[k] = res
        elif not resume:
            for p in (rp, cp):
                if p.exists():
                    p.unlink()
    todo = [k for k in range(replicas) if k not in done]
    t0 = time.perf_counter()

    def save(res: ReplicaResult) -> None:
        _save_replica(out / "replicas" / f"replica_{res.replica:04d}_{fp}.npz", res)
        cp = out / "checkpoints" / f"replica_{res.replica:04d}_{fp}.npz"
        if cp.exists():
            cp.unlink()

    new = run_replicas(config, todo,
                       checkpoints=[str(out / "checkpoints" / f"replica_{k:04d}_{fp}.npz")
                                    for k in todo],
                       resume=resume, workers=workers, scheduler=scheduler,
                       local_cluster=local_cluster, progress=progress, on_result=save)
    for res in new:
        done[res.replica] = res
    results = [done[k] for k in range(replicas)]
    summary = summarize(command, plan, results)
    summary["wall_time_s_this_invocation"] = time.perf_counter() - t0
    if write_series:
        series = measure.time_series(results, COMMANDS[command]["species"] or (0, 1))
        atomic_write_npz(out / "series.npz", **series)
    atomic_write_json(out / "result.json", summary)
    return summary

