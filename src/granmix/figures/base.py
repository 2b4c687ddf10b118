"""What every figure module provides, and the data convention shared by CSV export and plots.

A figure module has ``compute(quick: bool, **kw) -> dict`` and ``plot(data, ax=None)``.
``compute`` returns a flat dict of numpy arrays whose keys are ``"<curve>:<column>"`` (for
example ``"mu=4, second Sonine:alpha"``); every curve becomes one CSV file with those columns.
Keys without a colon hold metadata (0-d arrays, e.g. ``"dsmc_status"``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..io import atomic_write_bytes
from ..mixture import ParameterError

__all__ = ["FigureSpec", "put_curve", "curve", "curve_names", "status", "save_figure",
           "image_format", "value_at"]


@dataclass(frozen=True)
class FigureSpec:
    """One figure of the paper as granmix reproduces it.

    ``name``: output file stem (``fig04_D_alpha``); ``number``: the paper's figure number;
    ``title``; ``caption``: what the figure shows, in our words; ``group``: the module whose
    ``compute`` provides the data (figures of one group share one computation); ``plot``:
    ``plot(data, ax=None) -> Figure``; ``headline``: ``headline(data) -> list of (quantity,
    granmix value, paper)`` rows for the report; ``uses_dsmc``: the paper shows DSMC points.
    """

    name: str
    number: int
    title: str
    caption: str
    group: str
    plot: Callable[..., Any]
    headline: Callable[[dict], list] = field(default=lambda data: [])
    uses_dsmc: bool = False


def put_curve(data: dict, name: str, **columns) -> None:
    """Store the columns of curve ``name`` (all 1-D arrays of equal length) in ``data``."""
    if ":" in name:
        raise ValueError(f"curve names must not contain ':', got {name!r}")
    lengths = {k: np.shape(v) for k, v in columns.items()}
    arrays = {k: np.asarray(v, dtype=float).ravel() for k, v in columns.items()}
    if len({a.size for a in arrays.values()}) != 1:
        raise ValueError(f"columns of curve {name!r} differ in length: {lengths}")
    for k, v in arrays.items():
        data[f"{name}:{k}"] = v


def curve(data: dict, name: str) -> dict[str, np.ndarray]:
    """The columns of curve ``name``."""
    prefix = name + ":"
    cols = {k[len(prefix):]: v for k, v in data.items() if k.startswith(prefix)}
    if not cols:
        raise KeyError(f"no curve {name!r}; have {curve_names(data)}")
    return cols


def value_at(data: dict, name: str, xcol: str, x: float, ycol: str) -> float:
    """Column ``ycol`` of curve ``name`` where its abscissa ``xcol`` equals ``x`` (to
    ``numpy.isclose``); NaN if the curve was not computed or has no such abscissa (the
    converged curves of the figures are evaluated at a few abscissae only)."""
    if f"{name}:{xcol}" not in data:
        return float("nan")
    cur = curve(data, name)
    at = np.isclose(cur[xcol], x)
    return float(cur[ycol][at][0]) if np.any(at) else float("nan")


def curve_names(data: dict) -> list[str]:
    seen: dict[str, None] = {}
    for k in data:
        if ":" in k:
            seen.setdefault(k.split(":", 1)[0], None)
    return list(seen)


def status(data: dict, key: str, default: str = "") -> str:
    v = data.get(key)
    return default if v is None else str(np.asarray(v).item())


def image_format(path) -> str:
    """The matplotlib format of the image file ``path`` from its suffix (``png`` if none);
    :class:`ParameterError` naming the path for a suffix matplotlib cannot write."""
    from matplotlib.backend_bases import FigureCanvasBase

    path = Path(path)
    fmt = path.suffix[1:].lower() or "png"
    supported = FigureCanvasBase.get_supported_filetypes()
    if fmt not in supported:
        raise ParameterError(f"cannot write {path}: unknown image format {fmt!r} (use one of "
                             f"{', '.join('.' + k for k in sorted(supported))})")
    return fmt


def save_figure(fig, path) -> Path:
    """Write the matplotlib figure ``fig`` to ``path`` atomically (never half an image), in
    the format of its suffix (:func:`image_format`); the file gets the mode of an ordinary
    new file (:mod:`granmix.io`)."""
    import io

    fmt = image_format(path)
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt)
    return atomic_write_bytes(path, buf.getvalue())
