"""Shared pieces of the command-line interface (no commands here, so every command module
can import them without import cycles): value/range parsing, the mixture options, the
``--format``/``--columns`` options, the table/JSON/CSV writer and the warning report.

Output formats (:func:`write_rows`): ``table`` (default) fits in :data:`TABLE_WIDTH` columns:
mixture parameters that are the same in every row go to the title, the others are repeated
in every block, and the remaining columns are split into blocks, each at most
:data:`TABLE_WIDTH` wide; ``wide`` is one table of all columns (as wide as it takes);
``json`` and ``csv`` carry the stable field names. Numbers are the same in every format.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import sys
import warnings
from collections.abc import Callable, Iterator

import click
import numpy as np

from .. import __version__
from ..io import to_jsonable
from ..mixture import Mixture, ParameterError, check_range
from ..tables import MIXTURE_FIELDS, select_columns

__all__ = ["parse_values", "mixture_options", "mixture_from_options",
           "single_mixture_from_options", "reference_option", "reference_keyword",
           "output_options", "write_rows", "emit", "report_warnings", "FORMATS", "TABLE_WIDTH"]

#: values of --format
FORMATS = ("table", "wide", "json", "csv")
#: the most characters per line of the default table view
TABLE_WIDTH = 100


# ---------------------------------------------------------------------------- parameter parsing
def parse_values(name: str, text: str | float | int | None) -> np.ndarray | None:
    """Parse ``VALUE``, ``START:STOP:NUM`` (inclusive linspace) or ``A,B,C`` into an array."""
    if text is None:
        return None
    if isinstance(text, (int, float)):
        return np.array([float(text)])
    s = str(text).strip()
    try:
        if ":" in s:
            parts = s.split(":")
            if len(parts) != 3:
                raise ValueError
            start, stop, num = float(parts[0]), float(parts[1]), int(parts[2])
            if num < 1:
                raise ValueError
            return np.linspace(start, stop, num)
        return np.array([float(v) for v in s.split(",")])
    except ValueError:
        raise click.BadParameter(
            f"{name} must be a number, a list A,B,C or a range START:STOP:NUM, got {text!r}"
        ) from None


_MIXTURE_OPTIONS = [
    ("dimension", "3", "spatial dimension d (2 disks, 3 spheres)"),
    ("mole-fraction", "0.5", "mole fraction x1 in [0, 1]"),
    ("mass-ratio", "1", "mass ratio m1/m2 > 0"),
    ("diameter-ratio", "1", "diameter ratio sigma1/sigma2 > 0"),
    ("alpha", "1", "common coefficient of restitution in (0, 1]"),
    ("alpha-11", None, "alpha_11 (default: --alpha)"),
    ("alpha-22", None, "alpha_22 (default: --alpha)"),
    ("alpha-12", None, "alpha_12 (default: --alpha)"),
]


def mixture_options(func: Callable | None = None, *, mole_fraction: str = "0.5",
                    single: bool = False) -> Callable:
    """Click decorator adding the mixture options (each accepts a value, list or range).

    Use as ``@mixture_options`` or ``@mixture_options(mole_fraction="0", single=True)``:
    ``mole_fraction`` changes the default of ``--mole-fraction``, ``single`` the help text for
    commands that take one point (:func:`single_mixture_from_options`).
    """
    defaults = {"mole-fraction": mole_fraction}
    suffix = "" if single else "; VALUE, A,B,C or START:STOP:NUM"

    def deco(f: Callable) -> Callable:
        for opt, default, help_text in reversed(_MIXTURE_OPTIONS):
            default = defaults.get(opt, default)
            f = click.option(f"--{opt}", default=default, show_default=default is not None,
                             help=f"{help_text}{suffix}")(f)
        return f

    return deco if func is None else deco(func)


def single_mixture_from_options(options: dict, command: str) -> Mixture:
    """:func:`mixture_from_options` for commands that take one parameter point."""
    mix = mixture_from_options(options)
    if mix.size != 1:
        raise click.UsageError(f"{command} takes one mixture point (single values), the "
                               f"options give {mix.size}")
    return mix[0]


def mixture_from_options(options: dict) -> Mixture:
    """The Cartesian grid of all given values, flattened to one row per point.

    ``--alpha`` is one axis of the grid; an ``--alpha-ij`` that is not given follows it
    (alpha_ij = alpha along that axis), one that is given is an axis of its own.
    """
    axes = {n: parse_values("--" + n.replace("_", "-"), options.get(n))
            for n in ("dimension", "mole_fraction", "mass_ratio", "diameter_ratio", "alpha")}
    check_range("alpha", axes["alpha"], low=0.0, high=1.0, low_open=True)
    explicit = {n: parse_values("--" + n.replace("_", "-"), options.get(n))
                for n in ("alpha_11", "alpha_22", "alpha_12") if options.get(n) is not None}
    axes.update(explicit)
    if explicit and len(explicit) == 3:
        axes.pop("alpha")  # every alpha_ij given: --alpha plays no role
    dims = axes["dimension"]
    if np.any(dims != np.round(dims)):
        raise ParameterError(f"dimension must be an integer >= 2, got {dims.tolist()}")
    names = list(axes)
    grids = dict(zip(names, (g.ravel() for g in np.meshgrid(*axes.values(), indexing="ij"))))
    alphas = [grids[n] if n in grids else grids["alpha"]
              for n in ("alpha_11", "alpha_22", "alpha_12")]
    return Mixture(grids["dimension"].astype(int), grids["mole_fraction"], grids["mass_ratio"],
                   grids["diameter_ratio"], *alphas)


#: --reference values and the keyword of granmix.theory.sonine_n.sonine_solution they select
_REFERENCES = {"maxwellian": "maxwellian", "hcs-cumulants": "hcs_cumulants"}

reference_option = click.option(
    "--reference", type=click.Choice(list(_REFERENCES)), default="maxwellian", show_default=True,
    help="reference distributions of the Sonine expansion: maxwellian (the paper, eq. 3.14) or "
         "hcs-cumulants (HCS with fourth cumulants, linearized; every order by quadrature, "
         "N = 1 is the modified first Sonine approximation)")


def reference_keyword(value: str) -> str:
    """The ``reference`` keyword of :func:`granmix.theory.sonine_n.sonine_solution` for a
    ``--reference`` value."""
    return _REFERENCES[value]


# ---------------------------------------------------------------------------- output options
def output_options(func: Callable) -> Callable:
    """Click decorator adding ``--format`` (``fmt``) and ``--columns`` (``columns``)."""
    func = click.option(
        "--columns", default=None, metavar="A,B,C",
        help="only these fields, in this order, by their stable names (those of --format "
             "json/csv); applies to every format")(func)
    return click.option(
        "--format", "fmt", type=click.Choice(FORMATS), default="table", show_default=True,
        help=f"output format: table (fits in {TABLE_WIDTH} columns, split into blocks), wide "
             "(one table of all columns), json or csv (stable field names)")(func)


def emit(rows: list[dict], fmt: str, title: str, *, columns: str | None = None,
         output: str | None = None) -> None:
    """Write ``rows`` in format ``fmt`` to standard output or atomically to the file
    ``output``; ``columns`` is the text of ``--columns`` (comma-separated field names)."""
    if columns is not None:
        try:
            rows = select_columns(rows, columns.split(","))
        except ParameterError as exc:
            raise click.UsageError(f"--columns: {exc}") from None
    fold = columns is None
    if output:
        from ..io import atomic_write_text

        buf = io.StringIO()
        write_rows(rows, fmt, buf, title, fold_constants=fold)
        atomic_write_text(output, buf.getvalue())
        click.echo(f"wrote {len(rows)} row(s) to {output}", err=True)
    else:
        write_rows(rows, fmt, sys.stdout, title, fold_constants=fold)


@contextlib.contextmanager
def report_warnings(show: bool = True) -> Iterator[None]:
    """Collect the RuntimeWarnings of the block (flagged points) and print each as one line
    ``warning: ...`` on standard error after it (none with ``show=False``)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always" if show else "ignore", RuntimeWarning)
        yield
    for w in caught:
        if show and issubclass(w.category, RuntimeWarning):
            click.echo(f"warning: {w.message}", err=True)


# ---------------------------------------------------------------------------- output formats
def _csv_cell(v) -> str:
    if isinstance(v, (str, np.str_)):
        return str(v)
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    f = float(v)
    return "nan" if math.isnan(f) else repr(f)


def write_rows(rows: list[dict], fmt: str, stream, title: str = "", *,
               fold_constants: bool = True, width: int = TABLE_WIDTH) -> None:
    """Write rows (dicts with the same keys) as a table (``table``: blocks at most ``width``
    characters wide; ``wide``: one table), JSON or CSV.

    With ``fold_constants`` the table view moves the mixture parameters that are the same in
    every row into the title.
    """
    if fmt == "json":
        json.dump({"granmix_version": __version__,
                   "rows": to_jsonable(rows)},
                  stream, indent=2)
        stream.write("\n")
    elif fmt == "csv":
        if not rows:
            return
        w = csv.DictWriter(stream, fieldnames=list(rows[0]), lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: _csv_cell(v) for k, v in r.items()})
    elif fmt == "wide":
        from rich.console import Console

        keys = list(rows[0]) if rows else []
        Console(file=stream, width=max(100, 12 * len(keys))).print(_table(rows, keys, title))
    else:
        _write_blocks(rows, stream, title, fold_constants, width)


def _table(rows: list[dict], keys: list[str], title: str):
    from rich.table import Table

    table = Table(title=title or None)
    for k in keys:
        table.add_column(_HEADERS.get(k, k), justify="right")
    for r in rows:
        table.add_row(*(_fmt(r[k]) for k in keys))
    return table


def _write_blocks(rows, stream, title, fold_constants, width):
    """The table view: constant mixture parameters in the title (with ``fold_constants``),
    the varying ones repeated as the first columns of every block; the other columns packed
    into blocks of at most ``width`` characters, keeping the columns of one Sonine order
    (field names ending in ``_N``) together where they fit."""
    from rich.cells import cell_len
    from rich.console import Console

    keys = list(rows[0]) if rows else []
    lead: list[str] = []
    if fold_constants and rows:
        constant = [k for k in keys if k in MIXTURE_FIELDS
                    and all(_fmt(r[k]) == _fmt(rows[0][k]) for r in rows)]
        if constant:
            text = ", ".join(f"{_HEADERS.get(k, k)}={_fmt(rows[0][k])}" for k in constant)
            title = f"{title}\n{text}" if title else text
        keys = [k for k in keys if k not in constant]
        lead = [k for k in keys if k in MIXTURE_FIELDS]
    rest = [k for k in keys if k not in lead]

    def cw(k):  # columns take content + 2 padding + 1 rule; the table 1 more rule
        return max([cell_len(_HEADERS.get(k, k))] + [cell_len(_fmt(r[k])) for r in rows]) + 3

    groups: list[list[str]] = []
    for k in rest:
        suffix = k.rsplit("_", 1)[-1] if k.rsplit("_", 1)[-1].isdigit() else None
        if groups and suffix is not None and groups[-1][-1].endswith(f"_{suffix}"):
            groups[-1].append(k)
        else:
            groups.append([k])
    base = 1 + sum(cw(k) for k in lead)
    blocks: list[list[str]] = []
    used = base
    for g in groups:
        need = sum(cw(k) for k in g)
        if blocks and used + need <= width:
            blocks[-1] += g
            used += need
            continue
        if base + need <= width or len(g) == 1:
            blocks.append(list(g))
            used = base + need
            continue
        for k in g:  # a group wider than a block: one column at a time
            if blocks and used + cw(k) <= width and blocks[-1]:
                blocks[-1].append(k)
                used += cw(k)
            else:
                blocks.append([k])
                used = base + cw(k)
    if not blocks:
        blocks = [[]]
    console = Console(file=stream, width=width)
    for i, block in enumerate(blocks):
        console.print(_table(rows, lead + block, title if i == 0 else ""))


_HEADERS = {
    "dimension": "d", "mole_fraction": "x1", "mass_ratio": "m1/m2", "diameter_ratio": "s1/s2",
    "alpha_11": "a11", "alpha_22": "a22", "alpha_12": "a12", "temperature_ratio": "T1/T2",
    "zeta_star": "zeta*", "D_star_1": "D*[1]", "D_star_2": "D*[2]", "D_p_star_1": "Dp*[1]",
    "D_p_star_2": "Dp*[2]", "D_prime_star_1": "D'*[1]", "D_prime_star_2": "D'*[2]",
    "Lambda_1": "Lambda[1]", "Lambda_2": "Lambda[2]", "flags_1": "flags[1]", "flags_2": "flags[2]",
    "a2_1": "a2,1", "a2_2": "a2,2",
}
for _n in range(3, 13):
    _HEADERS.update({f"D_star_{_n}": f"D*[{_n}]", f"D_p_star_{_n}": f"Dp*[{_n}]",
                     f"D_prime_star_{_n}": f"D'*[{_n}]", f"Lambda_{_n}": f"Lambda[{_n}]",
                     f"flags_{_n}": f"flags[{_n}]"})


def _fmt(v) -> str:
    if isinstance(v, str):
        return v
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    f = float(v)
    if math.isnan(f):
        return "nan"
    return f"{f:.6g}"
