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
import json
import math
import re
import sys
import textwrap
import warnings
from collections.abc import Callable, Iterator

import click
import numpy as np

from .. import __version__
from ..io import to_jsonable
from ..mixture import Mixture, ParameterError
from ..resources import check_memory
from ..tables import MIXTURE_FIELDS, ParameterGrid, select_columns

__all__ = ["parse_values", "mixture_options", "mixture_from_options", "grid_from_options",
           "single_mixture_from_options", "reference_option", "reference_keyword",
           "output_options", "write_rows", "emit", "emit_grid", "write_row_stream",
           "report_warnings", "memory_option", "FORMATS", "TABLE_WIDTH", "TABLE_MAX_ROWS"]

#: values of --format
FORMATS = ("table", "wide", "json", "csv")
#: the most characters per line of the default table view
TABLE_WIDTH = 100
#: the most rows the table formats print (a larger grid: --format csv or json, streamed)
TABLE_MAX_ROWS = 10_000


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
        else:
            return np.array([float(v) for v in s.split(",")])
    except ValueError:
        raise click.BadParameter(
            f"{name} must be a number, a list A,B,C or a range START:STOP:NUM, got {text!r}"
        ) from None
    check_memory(16.0 * num, f"{name} {s} ({num:,} values)")
    return np.linspace(start, stop, num)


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


def grid_from_options(options: dict) -> ParameterGrid:
    """The Cartesian grid of all given values (:class:`granmix.tables.ParameterGrid`), not yet
    evaluated: every value validated, the point count checked.

    ``--alpha`` is one axis of the grid; an ``--alpha-ij`` that is not given follows it
    (alpha_ij = alpha along that axis), one that is given is an axis of its own.
    """
    axes = {n: parse_values("--" + n.replace("_", "-"), options.get(n))
            for n in ("dimension", "mole_fraction", "mass_ratio", "diameter_ratio", "alpha")}
    explicit = {n: parse_values("--" + n.replace("_", "-"), options.get(n))
                for n in ("alpha_11", "alpha_22", "alpha_12") if options.get(n) is not None}
    axes.update(explicit)
    if explicit and len(explicit) == 3:
        axes.pop("alpha")  # every alpha_ij given: --alpha plays no role
    return ParameterGrid({k: v for k, v in axes.items() if v is not None})


def mixture_from_options(options: dict) -> Mixture:
    """The grid of :func:`grid_from_options` as one mixture, flattened to one row per point
    (refused, in one line, beyond the memory budget)."""
    return grid_from_options(options).mixture()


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


def _set_memory_budget(ctx, param, value):
    """Set the budget for this command only: the previous one is restored when the command's
    context closes (an in-process call, e.g. click's CliRunner, leaves no budget behind)."""
    from ..resources import set_memory_budget

    try:
        previous = set_memory_budget(value)  # None (not given): the available memory
    except ParameterError as exc:
        raise click.BadParameter(str(exc).replace("max_memory must", "must")) from None
    ctx.call_on_close(lambda: set_memory_budget(previous))
    return value


#: ``--max-memory SIZE``: the budget of every memory estimate of the command
#: (:mod:`granmix.resources`); without it the memory available to the process
memory_option = click.option(
    "--max-memory", default=None, metavar="SIZE", expose_value=False, is_eager=True,
    callback=_set_memory_budget,
    help="memory budget, e.g. 8G or 500M (default: the memory available; also "
         "GRANMIX_MAX_MEMORY): a computation estimated to need more is refused before it "
         "starts")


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


def _select(rows: list[dict], names: list[str]) -> list[dict]:
    """:func:`granmix.tables.select_columns` with its error as a ``--columns`` usage error."""
    try:
        return select_columns(rows, names)
    except ParameterError as exc:
        raise click.UsageError(f"--columns: {exc}") from None


def emit(rows: list[dict], fmt: str, title: str, *, columns: str | None = None,
         output: str | None = None) -> None:
    """Write ``rows`` in format ``fmt`` to standard output or atomically to the file
    ``output``; ``columns`` is the text of ``--columns`` (comma-separated field names)."""
    if columns is not None:
        rows = _select(rows, columns.split(","))
    fold = columns is None
    if output:
        from ..io import atomic_write_stream

        atomic_write_stream(output, lambda stream: write_rows(rows, fmt, stream, title,
                                                              fold_constants=fold))
        click.echo(f"wrote {len(rows)} row(s) to {output}", err=True)
    else:
        write_rows(rows, fmt, sys.stdout, title, fold_constants=fold)


def emit_grid(grid: ParameterGrid, make_rows: Callable[[Mixture], list[dict]], fmt: str,
              title: str, *, columns: str | None = None, output: str | None = None,
              show_warnings: bool = True, chunk: int | None = None) -> None:
    """Evaluate ``make_rows`` over ``grid`` and write the rows like :func:`emit`.

    ``json`` and ``csv`` stream: the grid is evaluated :data:`granmix.tables.ROWS_PER_CHUNK`
    points at a time and each chunk is written before the next is computed, so any grid runs
    in constant memory (the output is the same as :func:`write_rows` would write). The table
    formats hold every row and print at most :data:`TABLE_MAX_ROWS` of them; a larger grid
    is refused, naming the formats that stream. The RuntimeWarnings of flagged points are
    printed as ``warning: ...`` lines (:func:`report_warnings`; with ``show_warnings``), the
    counts of a streamed grid added up over its chunks. ``chunk``: points per streamed chunk
    (default ROWS_PER_CHUNK; 1 writes each row as soon as it is computed, for slow methods).
    """
    if fmt in ("table", "wide"):
        if grid.size > TABLE_MAX_ROWS:
            raise click.UsageError(
                f"--format {fmt}: a table of {grid.size:,} rows is too large to print (at most "
                f"{TABLE_MAX_ROWS:,}); use --format csv or --format json, which stream any grid "
                "in constant memory (with --output FILE to write it to a file)")
        with report_warnings(show_warnings):
            rows = make_rows(grid.mixture())
        emit(rows, fmt, title, columns=columns, output=output)
        return
    names = None if columns is None else columns.split(",")

    totals: dict = {}

    def chunks():
        for mixture in grid.chunks(chunk):
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", RuntimeWarning)
                rows = make_rows(mixture)
            _tally(caught, totals)
            yield rows if names is None else _select(rows, names)

    if output:
        from ..io import atomic_write_stream

        counted = []
        atomic_write_stream(output, lambda stream: counted.append(
            write_row_stream(chunks(), fmt, stream)))
        click.echo(f"wrote {counted[0]} row(s) to {output}", err=True)
    else:
        write_row_stream(chunks(), fmt, sys.stdout)
    for (text, k), count in totals.items() if show_warnings else ():
        if k >= 0:
            click.echo(f"warning: {text if count is None else f'{count}{text}'}", err=True)
    if show_warnings:
        _echo_numpy_reports(totals.get(("numpy", -1)) or 0)


@contextlib.contextmanager
def point_progress(total: int, what: str):
    """A progress bar on standard error over ``total`` points (rich; shown only when standard
    error is a terminal and there is more than one point); yields ``advance()``."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeRemainingColumn

    console = Console(stderr=True)
    show = total > 1 and console.is_terminal
    with Progress(f"[bold]{what}", BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                  console=console, disable=not show, transient=True) as bar:
        task = bar.add_task(what, total=total)
        yield lambda: bar.advance(task)


def write_row_stream(chunks, fmt: str, stream) -> int:
    """Write an iterable of row lists as ``json`` or ``csv``, chunk by chunk, exactly as
    :func:`write_rows` writes their concatenation; returns the number of rows."""
    n = 0
    if fmt == "csv":
        writer = None
        for rows in chunks:
            for r in rows:
                if writer is None:
                    writer = csv.DictWriter(stream, fieldnames=list(r), lineterminator="\n")
                    writer.writeheader()
                writer.writerow({k: _csv_cell(v) for k, v in r.items()})
                n += 1
        return n
    if fmt != "json":
        raise ValueError(f"write_row_stream writes json or csv, not {fmt!r}")
    stream.write('{\n  "granmix_version": ' + json.dumps(__version__) + ',\n  "rows": [')
    for rows in chunks:
        for r in rows:
            stream.write(("," if n else "") + "\n"
                         + textwrap.indent(json.dumps(to_jsonable(r), indent=2), "    "))
            n += 1
    stream.write("\n  ]\n}\n" if n else "]\n}\n")
    return n


@contextlib.contextmanager
def report_warnings(show: bool = True) -> Iterator[None]:
    """Collect the RuntimeWarnings of the block (flagged points) and print each as one line
    ``warning: ...`` on standard error after it (none with ``show=False``)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always" if show else "ignore", RuntimeWarning)
        yield
    numpy_reports = 0
    for w in caught:
        if show and issubclass(w.category, RuntimeWarning):
            if _NUMPY_FP.match(str(w.message)):
                numpy_reports += 1
            else:
                click.echo(f"warning: {w.message}", err=True)
    _echo_numpy_reports(numpy_reports)


#: numpy's floating-point reports ("overflow encountered in multiply", ...): at extreme
#: parameters there can be dozens; they are counted into one line
_NUMPY_FP = re.compile(r"^(overflow|underflow|invalid value|divide by zero) encountered in ")


def _echo_numpy_reports(n: int) -> None:
    if n:
        click.echo(f"warning: numpy reported {n} floating-point exception(s) (overflow, "
                   "invalid value, division by zero) at these parameters; see the flags_N "
                   "fields for the points the theory leaves undefined", err=True)


#: "<count> point(s) ..." messages of flagged points, added up over the chunks of a grid
_COUNTED = re.compile(r"^(\d+)( point\(s\) .*)$", re.S)


def _tally(caught, totals: dict) -> None:
    """Add the RuntimeWarnings of one chunk to ``totals``: the k-th message of a kind (its
    text without the leading count) is added to the k-th of that kind of the other chunks."""
    seen: dict = {}
    for w in caught:
        if not issubclass(w.category, RuntimeWarning):
            continue
        if _NUMPY_FP.match(str(w.message)):
            totals[("numpy", -1)] = (totals.get(("numpy", -1)) or 0) + 1
            continue
        m = _COUNTED.match(str(w.message))
        rest, count = (m.group(2), int(m.group(1))) if m else (str(w.message), None)
        k = seen.get(rest, 0)
        seen[rest] = k + 1
        old = totals.get((rest, k))
        totals[(rest, k)] = None if count is None else (old or 0) + count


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
# the converged solution (rich would read "[converged]" as markup)
_HEADERS.update({"D_star_converged": "D*(conv)", "D_p_star_converged": "Dp*(conv)",
                 "D_prime_star_converged": "D'*(conv)", "Lambda_converged": "Lambda(conv)",
                 "flags_converged": "flags(conv)", "temperature_ratio_converged": "T1/T2(conv)",
                 "zeta_star_converged": "zeta*(conv)", "a2_1_converged": "a2,1(conv)",
                 "a2_2_converged": "a2,2(conv)"})


def _fmt(v) -> str:
    if isinstance(v, str):
        return v
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    f = float(v)
    if math.isnan(f):
        return "nan"
    return f"{f:.6g}"
