"""A sweep of slab DSMC runs over mixture points: the DSMC BNE/RBNE map (issue 12, item 4).

:func:`run_segregation_map` runs :func:`granmix.dsmc.segregation.run_segregation` at every
point of a grid of mixtures (for the map of Fig. 14: diameter ratio x mass ratio at one
alpha and x_1; any other grid of the mixture parameters works the same way), all with the
slab settings of one :class:`~granmix.dsmc.slab.SlabConfig`, on a local process pool or a
Dask scheduler (:func:`granmix.dsmc.parallel.run_tasks`).

* **Resumable point by point.** Each point has its own folder under ``out`` (``point_NNN_...``,
  the point's parameters in the name). A point whose ``result.json`` holds the same slab
  configuration is not run again; an interrupted point resumes from its checkpoint. A folder
  that holds a run of other settings is refused before anything runs (nothing is
  overwritten).
* **Seeds.** Point k runs with seed ``config.seed + k``: independent random streams.
* **The map.** ``map.json`` and ``map.csv`` (atomic) list, per point, the DSMC Lambda with its
  error, the run's own status and regime (BNE, RBNE or undecided; a run that is not a result
  is "undecided"), and the sign of Lambda in the first and second Sonine approximations,
  the order-6 Sonine solution and the converged solution at the run's bulk x_1.
  ``sign_agreement`` gives, for each of them, the fraction of the decided points where its
  sign is the DSMC's (the points where it is undefined are counted apart).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np

from .. import __version__
from ..io import atomic_write_json, atomic_write_text, make_folder
from ..mixture import Mixture, ParameterError
from .parallel import run_tasks
from .segregation import SONINE_ORDER, run_segregation
from .slab import SLAB_KERNEL_VERSION, SlabConfig, check_slab_memory

__all__ = ["run_segregation_map", "map_configs", "sign_agreement", "MAP_FIELDS",
           "APPROXIMATIONS"]

#: the theory columns of the map: result.json theory key -> map column
APPROXIMATIONS = {"first_sonine": "first_sonine", "second_sonine": "second_sonine",
                  f"order_{SONINE_ORDER}": f"order_{SONINE_ORDER}", "converged": "converged"}

MAP_FIELDS = ["point", "folder", "dimension", "mole_fraction", "mass_ratio", "diameter_ratio",
              "alpha_11", "alpha_22", "alpha_12", "seed", "status", "regime",
              "Lambda", "Lambda_error", "mole_fraction_bulk",
              *[f"Lambda_{c}" for c in APPROXIMATIONS.values()]]


def _folder_name(k: int, m: Mixture) -> str:
    def g(v) -> str:
        return f"{float(v):.6g}"

    return (f"point_{k:03d}_x{g(m.mole_fraction)}_m{g(m.mass_ratio)}_s{g(m.diameter_ratio)}"
            f"_a{g(m.alpha_11)}-{g(m.alpha_22)}-{g(m.alpha_12)}_d{int(m.dimension)}")


def map_configs(base: SlabConfig, mixtures: Mixture) -> list[tuple[str, SlabConfig]]:
    """(folder name, slab configuration) of every point of ``mixtures`` (flattened): the slab
    settings of ``base`` with the point's mixture and seed ``base.seed + k``."""
    out = []
    for k, index in enumerate(np.ndindex(*mixtures.shape)):
        m = mixtures[index]
        out.append((_folder_name(k, m), replace(base, mixture=m, seed=int(base.seed) + k)))
    return out


def _stored(folder: Path, config: SlabConfig) -> dict | None:
    """The summary in ``folder/result.json`` if it is of ``config`` (same slab configuration,
    compared as JSON); None if there is none (or it is unreadable: the point runs again).
    ParameterError if it is the result of another configuration: the map does not overwrite
    it."""
    path = folder / "result.json"
    if not path.exists():
        return None
    try:
        summary = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if summary.get("config") != json.loads(json.dumps(config.as_dict())):
        raise ParameterError(f"{folder} holds the result of another slab configuration: use "
                             "another --out for these settings (or remove that folder)")
    if summary.get("slab_kernel_version") != SLAB_KERNEL_VERSION:
        raise ParameterError(f"{folder} holds a result of slab kernel version "
                             f"{summary.get('slab_kernel_version')} (this is version "
                             f"{SLAB_KERNEL_VERSION}): use another --out (or remove that "
                             "folder)")
    return summary


def _run_point(config: SlabConfig, folder: str) -> dict:
    """One point of the map (module-level: it runs in worker processes): resumed from its
    checkpoint if there is one."""
    path = Path(folder)
    return run_segregation(config, path, resume=(path / "checkpoint.npz").exists())


def _sign(value: float) -> int:
    if not math.isfinite(value):
        return 0
    return 1 if value > 0 else -1


def _row(k: int, name: str, config: SlabConfig, summary: dict) -> dict:
    m = config.mixture
    lam = summary["thermal_diffusion_factor"]
    theory = summary.get("theory", {})
    row = {"point": k, "folder": name, "dimension": int(m.dimension),
           "mole_fraction": float(m.mole_fraction), "mass_ratio": float(m.mass_ratio),
           "diameter_ratio": float(m.diameter_ratio), "alpha_11": float(m.alpha_11),
           "alpha_22": float(m.alpha_22), "alpha_12": float(m.alpha_12),
           "seed": int(config.seed), "status": summary["status"],
           "regime": summary["regime"] if summary["status"] == "steady" else "undecided",
           "Lambda": lam["value"], "Lambda_error": lam["error"],
           "mole_fraction_bulk": summary.get("mole_fraction_bulk", math.nan)}
    for key, col in APPROXIMATIONS.items():
        value = theory.get(key)
        row[f"Lambda_{col}"] = float(value) if value is not None else math.nan
    return row


def sign_agreement(rows: list[dict]) -> dict:
    """For each approximation: among the points whose DSMC regime is BNE or RBNE, how many
    have the theory's Lambda of the same sign (``agree`` of ``decided``, and ``fraction``), and
    at how many the theory is undefined (``undefined``: NaN, e.g. an unstable normal solution).
    """
    decided = [r for r in rows if r["regime"] in ("BNE", "RBNE")]
    out: dict = {"decided_points": len(decided), "points": len(rows)}
    for col in APPROXIMATIONS.values():
        dsmc = [1 if r["regime"] == "BNE" else -1 for r in decided]
        theory = [_sign(r[f"Lambda_{col}"]) for r in decided]
        defined = [(a, b) for a, b in zip(dsmc, theory) if b != 0]
        agree = sum(1 for a, b in defined if a == b)
        out[col] = {"agree": agree, "decided": len(defined),
                    "fraction": agree / len(defined) if defined else math.nan,
                    "undefined": len(decided) - len(defined)}
    return out


def _csv(rows: list[dict]) -> str:
    def cell(v) -> str:
        if isinstance(v, float):
            return "" if math.isnan(v) else f"{v:.10g}"
        return str(v)

    lines = [",".join(MAP_FIELDS)]
    lines += [",".join(cell(r[f]) for f in MAP_FIELDS) for r in rows]
    return "\n".join(lines) + "\n"


def run_segregation_map(base: SlabConfig, mixtures: Mixture, out: str | Path, *,
                        workers: int | None = None, scheduler: str | None = None,
                        local_cluster: bool = False,
                        on_point: Callable[[int, int, dict], None] | None = None) -> dict:
    """Run the slab of ``base`` at every point of ``mixtures`` (module docstring); write
    ``out/map.json`` and ``out/map.csv``; return the map. ``on_point(done, total, row)`` is
    called as each point is known (stored ones first)."""
    out = Path(out)
    make_folder(out)
    configs = map_configs(base, mixtures)
    for _, config in configs:  # every point validated (replace) and sized before any runs
        check_slab_memory(config)
    summaries: dict[int, dict] = {}
    todo = []
    for k, (name, config) in enumerate(configs):
        stored = _stored(out / name, config)
        if stored is not None:
            summaries[k] = stored
        else:
            todo.append(k)
    total = len(configs)
    for k in sorted(summaries):
        if on_point:
            on_point(len([j for j in summaries if j <= k]), total,
                     _row(k, configs[k][0], configs[k][1], summaries[k]))

    def finished(i: int, summary: dict) -> None:
        k = todo[i]
        summaries[k] = summary
        if on_point:
            on_point(len(summaries), total, _row(k, configs[k][0], configs[k][1], summary))

    run_tasks(_run_point, [(configs[k][1], str(out / configs[k][0])) for k in todo],
              workers=workers, scheduler=scheduler, local_cluster=local_cluster,
              keys=[f"granmix-slab-{configs[k][1].fingerprint()}" for k in todo],
              on_result=finished)
    rows = [_row(k, name, config, summaries[k]) for k, (name, config) in enumerate(configs)]
    result = {"granmix_version": __version__, "slab_kernel_version": SLAB_KERNEL_VERSION,
              "command": "segregation-map",
              "points": rows, "sign_agreement": sign_agreement(rows),
              "regime_rule": "a point's regime is its run's (Lambda beyond 2 errors of 0, "
                             "docs/segregation_dsmc.md); a run that is not a result counts "
                             "as undecided",
              "theory_note": "Lambda of each approximation at the run's bulk x_1 (the "
                             "undriven gas of the paper, no thermostat)",
              "slab": {k: v for k, v in base.as_dict().items() if k not in ("mixture",
                                                                            "resolved")},
              "grid_size": int(mixtures.size)}
    atomic_write_json(out / "map.json", result)
    atomic_write_text(out / "map.csv", _csv(rows))
    return result
