"""``reproduce(out_dir, quick, only)``: PNG + PDF per figure, CSV per curve, and the HTML report.

Layout of ``out_dir``::

    index.html                       the report (relative links only)
    figNN_name.png, figNN_name.pdf   each figure
    data/figNN_name/<curve>.csv      every curve of the figure (one CSV per curve)
    cache/dsmc/*.json                finished DSMC points (see granmix.figures.dsmc_points)
    cache/converged.json             converged values solved in this run (converged_points)
    timings.json                     wall time of each computation

Figures of one group share one ``compute`` call.
"""

from __future__ import annotations

import csv
import io
import json
import re
import time
from dataclasses import dataclass
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from ..io import atomic_write_text, make_folder
from . import FIGURES, GROUPS, figure_by_name
from .base import curve, curve_names, save_figure, status
from .style import RC

__all__ = ["reproduce", "ReproduceResult", "write_curves"]


@dataclass(frozen=True)
class ReproduceResult:
    out_dir: Path
    figures: list
    files: list
    timings: dict
    report: Path | None
    wall_s: float


def _slug(text: str) -> str:
    s = re.sub(r"[^A-Za-z0-9.=_-]+", "_", text.replace("/", "over")).strip("_")
    return s or "curve"


def write_curves(data: dict, folder: Path) -> list[Path]:
    """One CSV per curve of ``data`` in ``folder`` (columns in insertion order), each written
    atomically."""
    make_folder(folder)
    paths = []
    for name in curve_names(data):
        cols = curve(data, name)
        path = folder / f"{_slug(name)}.csv"
        fh = io.StringIO(newline="")
        w = csv.writer(fh)
        fh.write(f"# {name}\n")
        w.writerow(list(cols))
        for row in zip(*cols.values()):
            w.writerow(["" if not np.isfinite(v) else repr(float(v)) for v in row])
        atomic_write_text(path, fh.getvalue())
        paths.append(path)
    return paths


def reproduce(out_dir, quick: bool = False, only=None, *, report: bool = True,
              progress=None) -> ReproduceResult:
    """Regenerate the figures ``only`` (names or numbers; default all) into ``out_dir``.

    ``quick`` uses coarser curves and small DSMC runs. ``progress(message)`` is called before
    each step (for the command line).
    """
    t_start = time.perf_counter()
    out = Path(out_dir)
    make_folder(out)
    specs = FIGURES if not only else [figure_by_name(n) for n in only]
    cache = out / "cache"
    say = progress or (lambda msg: None)
    data_by_group: dict = {}
    timings: dict = {}
    for group in dict.fromkeys(s.group for s in specs):
        say(f"computing {group}")
        t0 = time.perf_counter()
        data_by_group[group] = GROUPS[group].compute(quick, dsmc_cache=cache)
        timings[group] = time.perf_counter() - t0
    files = []
    done = []
    with plt.rc_context(RC):
        for spec in specs:
            say(f"plotting {spec.name}")
            data = data_by_group[spec.group]
            fig = spec.plot(data)
            for ext in ("png", "pdf"):
                path = out / f"{spec.name}.{ext}"
                save_figure(fig, path)
                files.append(path)
            plt.close(fig)
            files += write_curves(data, out / "data" / spec.name)
            done.append(spec)
    wall = time.perf_counter() - t_start
    meta = {"quick": bool(quick), "timings_s": timings, "total_s": wall,
            "figures": [s.name for s in done]}
    atomic_write_text(out / "timings.json", json.dumps(meta, indent=1))
    index = None
    if report:
        from .report import write_report

        rows = []
        for spec in done:
            rows += [(spec.number, *r) for r in spec.headline(data_by_group[spec.group])]
        notes = {s.name: status(data_by_group[s.group], "dsmc_status") for s in done
                 if s.uses_dsmc}
        index = write_report(out, done, rows, notes=notes, quick=quick, timings=meta)
    return ReproduceResult(out, done, files, timings, index, time.perf_counter() - t_start)
