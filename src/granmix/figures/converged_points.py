"""Converged-solution values of the figures behind one adapter, with a shipped store.

A converged point (:func:`granmix.theory.converged.solve_point`) takes seconds, and the
figures of issue 13 need a few hundred of them (the converged curves of Figs. 1-3 and
10-13, the boundaries of Figs. 14-15, the error maps of Fig. 17). The figures therefore
never call the solver directly: they call :func:`converged_values` with a Mixture of any
shape, which looks every scalar point up, in this order, in

1. the values already read in this process;
2. the shipped store ``converged_reference.json`` (next to this module), computed with this
   code by ``python tools/converged_reference.py`` and shipped so that ``granmix reproduce``
   draws the converged curves in seconds;
3. the run's own store ``<cache>/converged.json`` (``granmix reproduce`` passes its
   ``cache`` folder), written atomically after every new point, so an interrupted run
   loses nothing;

and solves only what none of them holds. A point is keyed by its seven parameters (12
significant digits), the resolution level and :data:`granmix.theory.converged.SOLVER_VERSION`;
a stored value of another version is never used. Tests recompute shipped points from
scratch (tests/figures/test_converged_points.py), so a store that no longer matches the
solver fails CI.
"""

from __future__ import annotations

import hashlib
import json
import warnings
from pathlib import Path

import numpy as np

from ..io import atomic_write_json
from ..mixture import Mixture

__all__ = ["converged_values", "point_key", "SHIPPED_FILE", "FIELDS", "use_shipped_converged",
           "stored_points", "write_store", "requested"]

#: the shipped store (tools/converged_reference.py writes it)
SHIPPED_FILE = Path(__file__).with_name("converged_reference.json")
#: what is stored per point: the coefficients of eq. (3.23), Lambda (eq. 6.3), the HCS and
#: the flags of the converged solution
FIELDS = ("D_star", "D_p_star", "D_prime_star", "Lambda", "temperature_ratio", "zeta_star",
          "a2_1", "a2_2", "flags")
_PARAMS = ("dimension", "mole_fraction", "mass_ratio", "diameter_ratio", "alpha_11",
           "alpha_22", "alpha_12")

_memory: dict[str, dict] = {}
_files: dict[Path, dict] = {}
_use_shipped = True
#: keys of every point requested in this process (tools/converged_reference.py ships these)
requested: set[str] = set()


def use_shipped_converged(enabled: bool) -> None:
    """Read the shipped store (default) or ignore it (tools/converged_reference.py, tests)."""
    global _use_shipped
    _use_shipped = bool(enabled)
    _memory.clear()


def _params(point: Mixture) -> dict:
    d = point.as_dict()
    return {k: float(np.asarray(d[k])) for k in _PARAMS}


def point_key(params: dict, level: int) -> str:
    """The key of one stored point: its parameters to 12 significant digits, the level and
    the solver version."""
    from ..theory.converged import SOLVER_VERSION

    text = json.dumps({"solver": SOLVER_VERSION, "level": int(level),
                       **{k: f"{float(params[k]):.12g}" for k in _PARAMS}}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def _read_store(path: Path) -> dict:
    if path not in _files:
        try:
            _files[path] = json.loads(path.read_text())["points"] if path.exists() else {}
        except (OSError, ValueError, KeyError):
            warnings.warn(f"converged store {path} is unreadable; it is ignored and rewritten "
                          "with the points solved now", RuntimeWarning, stacklevel=3)
            _files[path] = {}
    return _files[path]


def write_store(path: Path, points: dict[str, dict] | None = None) -> None:
    """Write a store atomically: ``points`` (key -> record), or the store's points as read and
    extended in this process."""
    from ..theory.converged import SOLVER_VERSION

    path = Path(path)
    if points is not None:
        _files[path] = dict(points)
    atomic_write_json(path, {"solver_version": SOLVER_VERSION,
                             "about": "converged-solution values of granmix's figures "
                                      "(granmix.figures.converged_points)",
                             "points": dict(sorted(_files[path].items()))})


def stored_points(path: Path = SHIPPED_FILE) -> dict[str, dict]:
    """Every point of a store (key -> record with the parameters, level and FIELDS)."""
    return dict(_read_store(Path(path)))


def _solve(point: Mixture, level: int) -> dict:
    import time

    from .. import __version__
    from ..theory.diffusion import diffusion_coefficients

    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        r = diffusion_coefficients(point, "converged", resolution=level)
    h = r.hcs
    vals = {"D_star": r.D_star, "D_p_star": r.D_p_star, "D_prime_star": r.D_prime_star,
            "Lambda": r.Lambda, "temperature_ratio": h.temperature_ratio,
            "zeta_star": h.zeta_star, "a2_1": h.a2_1, "a2_2": h.a2_2, "flags": r.flags}
    out: dict[str, float | int | str | None] = {}
    for k, v in vals.items():
        x = float(np.asarray(v))
        out[k] = x if np.isfinite(x) else None
    out["flags"] = int(out["flags"] or 0)
    out["wall_s"] = round(time.perf_counter() - t0, 2)
    out["granmix_version"] = __version__
    return out


def converged_values(mixture: Mixture, cache: Path | None = None, level: int | None = None,
                     *, progress=None) -> dict[str, np.ndarray]:
    """The converged D*, D_p*, D'*, Lambda, T_1/T_2, zeta*, a_{2,i} and flags of every point of
    ``mixture`` (any shape; arrays of that shape, NaN where the solver flags a coefficient).

    ``cache``: the run's cache folder (its ``converged.json`` is read and extended); ``level``:
    the resolution level (default :data:`granmix.theory.converged.DEFAULT_LEVEL`);
    ``progress(done, total)`` is called after each point solved anew.
    """
    from ..theory.converged import DEFAULT_LEVEL

    level = DEFAULT_LEVEL if level is None else int(level)
    shape = mixture.shape
    flat = Mixture(*(np.reshape(v, -1) for v in mixture.as_dict().values()))
    run_file = None if cache is None else Path(cache) / "converged.json"
    stores = ([_read_store(SHIPPED_FILE)] if _use_shipped else []) + (
        [_read_store(run_file)] if run_file is not None else [])
    records: list[dict] = []
    keys = []
    todo = []
    for k in range(flat.size):
        params = _params(flat[k])
        key = point_key(params, level)
        keys.append(key)
        requested.add(key)
        found = _memory.get(key)
        for store in stores:
            if found is None:
                found = store.get(key)
        records.append({} if found is None else found)
        if found is None:
            todo.append((k, key, params))
    for n, (k, key, params) in enumerate(todo):
        rec = {**params, "level": level, **_solve(flat[k], level)}
        records[k] = rec
        if run_file is not None:
            _files[run_file][key] = rec
            write_store(run_file)
        if progress is not None:
            progress(n + 1, len(todo))
    _memory.update(zip(keys, records))
    out: dict[str, np.ndarray] = {}
    for f in FIELDS:
        col = np.array([np.nan if r[f] is None else float(r[f]) for r in records], dtype=float)
        out[f] = col.reshape(shape) if f != "flags" else col.reshape(shape).astype(np.int64)
    return out
