"""Rows of the command-line tables, callable from Python: one dict per mixture point.

The ``granmix coefficients`` and ``granmix segregation`` commands print exactly these rows
(:mod:`granmix.cli`); ``granmix convergence`` prints :meth:`granmix.convergence.ConvergenceTable.
to_rows`. Field names are stable (scripts parse the JSON/CSV output, README "Output fields"):

* :func:`coefficient_rows`: ``dimension, mole_fraction, mass_ratio, diameter_ratio, alpha_11,
  alpha_22, alpha_12, temperature_ratio, zeta_star`` (with ``reference="hcs_cumulants"`` also
  ``a2_1, a2_2``) and per Sonine order N ``D_star_N, D_p_star_N, D_prime_star_N, Lambda_N,
  flags_N``;
* :func:`segregation_rows`: the mixture parameters and per order ``Lambda_N, regime_N``;
* :func:`select_columns`: a subset of the fields, by name (``--columns``).

Warnings of flagged points (RuntimeWarning) pass through to the caller.

>>> from granmix import Mixture
>>> rows = coefficient_rows(Mixture.create(3, 0.5, 1.0, 1.0, alpha=1.0), orders=(1, 2))
>>> [round(float(rows[0][k]), 6) for k in ("D_star_1", "D_star_2")]   # eqs. (3.31), (3.30)
[0.75, 0.762931]
>>> [{k: float(v) for k, v in r.items()} for r in select_columns(rows, ["alpha_12", "flags_2"])]
[{'alpha_12': 1.0, 'flags_2': 0.0}]
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .mixture import Mixture, ParameterError
from .resources import check_memory

__all__ = ["MIXTURE_FIELDS", "coefficient_rows", "parse_order_list", "regime_labels",
           "segregation_rows",
           "select_columns", "ParameterGrid", "ROWS_PER_CHUNK", "MAX_GRID_POINTS"]

#: points evaluated (and rows held) at a time when a grid is streamed: ~50 MB of rows
ROWS_PER_CHUNK = 1 << 14
#: the largest grid accepted at all: 10^12 points take ~12 days at 10^6 points/s
MAX_GRID_POINTS = 10**12
#: bytes per point of a grid held whole: 7 parameter arrays (and their meshgrid), the
#: results of two orders with their HCS and frequencies (~60 arrays), one row dict (~2 kB)
BYTES_PER_HELD_POINT = 8 * (3 * 7 + 60) + 2048

#: the mixture parameters, first fields of every row (names of :meth:`Mixture.as_dict`)
MIXTURE_FIELDS = ("dimension", "mole_fraction", "mass_ratio", "diameter_ratio", "alpha_11",
                  "alpha_22", "alpha_12")


@dataclass(frozen=True)
class ParameterGrid:
    """The Cartesian product of parameter axes, read point range by point range.

    ``axes`` maps names of :class:`~granmix.mixture.Mixture` fields (``dimension``,
    ``mole_fraction``, ``mass_ratio``, ``diameter_ratio``, ``alpha_11``, ``alpha_22``,
    ``alpha_12``), or ``alpha`` for the alpha_ij that are not axes of their own, to 1-D
    arrays; the grid runs over them in C order (the last axis fastest), as
    ``numpy.meshgrid(..., indexing="ij")`` does. Every value is validated when the grid is
    made, so an error comes before any output. :meth:`chunks` yields the grid as mixtures of
    at most ``ROWS_PER_CHUNK`` points, so any grid is evaluated in constant memory;
    :meth:`mixture` holds it whole (refused beyond the memory budget).
    """

    axes: dict

    def __post_init__(self):
        axes = {k: np.asarray(v, dtype=float).reshape(-1) for k, v in self.axes.items()}
        object.__setattr__(self, "axes", axes)
        defaults = {"dimension": 3, "mole_fraction": 0.5}
        dims = axes.get("dimension")
        if dims is not None and not np.all(np.isfinite(dims) & (dims == np.round(dims))
                                           & (dims >= 2)):
            raise ParameterError(f"dimension must be an integer >= 2, got {dims.tolist()}")
        for name, values in axes.items():  # the rules of Mixture itself, axis by axis
            field = "alpha_12" if name == "alpha" else name
            kw = {**defaults, field: values}
            try:
                Mixture(kw.pop("dimension"), kw.pop("mole_fraction"), **kw)
            except ParameterError as exc:
                if name == "alpha":
                    raise ParameterError(str(exc).replace("alpha_12", "alpha")) from None
                raise
        if self.size > MAX_GRID_POINTS:
            raise ParameterError(
                f"the parameter grid has {self.size:.3g} points (axes of "
                f"{' x '.join(str(n) for n in self.shape)}), more than {MAX_GRID_POINTS:.0e}, "
                f"which would take ~{self.size / 1e6 / 86400 / 365:.3g} years at 10^6 points/s")

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(int(v.size) for v in self.axes.values())

    @property
    def size(self) -> int:
        """Number of points (a Python integer: no overflow)."""
        return math.prod(self.shape)

    def points(self, start: int, stop: int) -> Mixture:
        """The points ``start <= k < stop`` of the flattened grid as a 1-D mixture."""
        index = np.unravel_index(np.arange(start, stop), self.shape)
        v = {name: axis[i] for (name, axis), i in zip(self.axes.items(), index)}
        alphas = [v[n] if n in v else v.get("alpha", 1.0)
                  for n in ("alpha_11", "alpha_22", "alpha_12")]
        return Mixture(np.asarray(v.get("dimension", 3)).astype(int),
                       v.get("mole_fraction", 0.5), v.get("mass_ratio", 1.0),
                       v.get("diameter_ratio", 1.0), *alphas)

    def mixture(self) -> Mixture:
        """The whole grid as one mixture (one row per point); refused (one line) if holding it
        and its results would exceed the memory budget."""
        check_memory(self.size * BYTES_PER_HELD_POINT,
                     f"a grid of {self.size:,} points held at once",
                     "--format csv or json streams any grid in constant memory")
        return self.points(0, self.size)

    def chunks(self, size: int | None = None) -> Iterator[Mixture]:
        """The grid as consecutive 1-D mixtures of at most ``size`` points (default
        :data:`ROWS_PER_CHUNK`)."""
        size = ROWS_PER_CHUNK if size is None else int(size)
        for start in range(0, self.size, size):
            yield self.points(start, min(self.size, start + size))


def _rows(columns: dict, shape: tuple, integer: Iterable[str]) -> list[dict]:
    """Split columns (arrays broadcastable to the grid ``shape``) into one row dict per grid
    point (C order); ``integer`` fields become Python ints."""
    flat = {k: np.broadcast_to(np.asarray(v), shape).reshape(-1) for k, v in columns.items()}
    n = int(np.prod(shape, dtype=int))
    rows = [{k: v[i] for k, v in flat.items()} for i in range(n)]
    integer = list(integer)
    for r in rows:
        for k in integer:
            r[k] = int(r[k])
    return rows


def coefficient_rows(mixture: Mixture, orders: Sequence[int | str] = (1, 2), *,
                     reference: str = "maxwellian", progress=None) -> list[dict]:
    """D*, D_p*, ``D'*``, Lambda and flags of every point of ``mixture`` for each Sonine order.

    ``orders``: distinct integers >= 1 (N <= 2 closed forms with the Maxwellian reference,
    the order-N solution otherwise, :func:`granmix.diffusion_coefficients`) and/or
    ``"converged"`` (the converged solution, docs/converged.md); ``reference``:
    ``"maxwellian"`` (one HCS solve shared by all orders) or ``"hcs_cumulants"`` (adds the
    fourth cumulants ``a2_1, a2_2``; ``temperature_ratio`` and ``zeta_star`` are then those of
    the HCS with cumulants). ``progress``: called as ``progress(done, total)`` after each
    point of the converged solution (for a progress bar). Returns one dict per point of the
    flattened grid, fields as in the module docstring; NaN marks a flagged coefficient
    (``flags_N`` says why).
    """
    from .theory.collision import collision_frequencies
    from .theory.converged import converged_solution
    from .theory.diffusion import diffusion_coefficients
    from .theory.hcs import homogeneous_cooling_state

    orders = parse_order_list(orders)
    numeric = [o for o in orders if o != "converged"]
    hints: dict[str, Any] = {}
    if reference == "maxwellian":  # solve the HCS once for all orders
        h = homogeneous_cooling_state(mixture)
        hints = dict(hcs=h, frequencies=collision_frequencies(mixture, h.temperature_ratio))
    results: dict[int | str, Any] = {}
    for o in orders:
        if o == "converged":
            results[o] = converged_solution(mixture, progress=progress)
        else:
            results[o] = diffusion_coefficients(mixture, o, reference=reference, **hints)
    hcs = results[numeric[0]].hcs if numeric else (
        hints["hcs"] if hints else homogeneous_cooling_state(mixture))
    cols: dict[str, np.ndarray] = dict(mixture.as_dict())
    cols["temperature_ratio"] = hcs.temperature_ratio
    cols["zeta_star"] = hcs.zeta_star
    if reference != "maxwellian" and numeric:
        cols["a2_1"] = np.asarray(hcs.a2_1)
        cols["a2_2"] = np.asarray(hcs.a2_2)
    if "converged" in results:
        h = results["converged"].hcs
        cols["temperature_ratio_converged"] = h.temperature_ratio
        cols["zeta_star_converged"] = h.zeta_star
        cols["a2_1_converged"] = np.asarray(h.a2_1)
        cols["a2_2_converged"] = np.asarray(h.a2_2)
    for o, r in results.items():
        cols[f"D_star_{o}"] = r.D_star
        cols[f"D_p_star_{o}"] = r.D_p_star
        cols[f"D_prime_star_{o}"] = r.D_prime_star
        cols[f"Lambda_{o}"] = r.thermal_diffusion_factor
        cols[f"flags_{o}"] = r.flags
    return _rows(cols, mixture.shape, ["dimension"] + [f"flags_{o}" for o in orders])


def parse_order_list(orders: Sequence[int | str]) -> tuple[int | str, ...]:
    """Validated orders of :func:`coefficient_rows`: distinct integers >= 1 and/or
    ``"converged"``."""
    out: list[int | str] = []
    for o in orders:
        value: int | str = 0
        if isinstance(o, str):
            text = o.strip()
            value = "converged" if text == "converged" else (int(text) if text.isdigit() else 0)
        elif isinstance(o, (int, np.integer)) and not isinstance(o, bool):
            value = int(o)
        if value == 0:
            raise ParameterError(f"orders must be distinct integers >= 1 and/or 'converged', "
                                 f"got {tuple(orders)!r}")
        out.append(value)
    if not out or len(set(out)) != len(out):
        raise ParameterError(f"orders must be distinct integers >= 1 and/or 'converged', got "
                             f"{tuple(orders)!r}")
    return tuple(out)


def regime_labels(lam) -> np.ndarray:
    """The segregation regime of each thermal diffusion factor Lambda (eq. 6.3), as words
    (:func:`granmix.segregation_regime` gives it as +1/-1/0 from a mixture):
    ``"BNE"`` (Lambda > 0, Brazil-nut effect), ``"RBNE"`` (< 0), ``"boundary"`` (= 0) or
    ``"undefined"`` (NaN). (:attr:`granmix.segregation_diagram.PhaseDiagram.regime` is the
    same as +1/-1/0.)"""
    lam = np.asarray(lam, dtype=float)
    return np.where(np.isnan(lam), "undefined",
                    np.where(lam > 0, "BNE", np.where(lam < 0, "RBNE", "boundary")))


def segregation_rows(mixture: Mixture, orders: Sequence[int] = (1, 2)) -> list[dict]:
    """Lambda (eq. 6.3) and the BNE/RBNE regime of every point of ``mixture`` for the first
    and/or second Sonine approximation: the mixture parameters, then ``Lambda_N, regime_N``
    per order N in ``orders`` (1 and/or 2)."""
    from .theory.diffusion import diffusion_coefficients, evaluate_both

    orders = tuple(int(o) for o in orders)
    if not orders or any(o not in (1, 2) for o in orders) or len(set(orders)) != len(orders):
        raise ParameterError(f"orders must be 1 and/or 2, got {orders!r}")
    if orders == (1, 2):
        results = dict(zip((1, 2), evaluate_both(mixture)))
    else:
        results = {o: diffusion_coefficients(mixture, o) for o in orders}
    cols = dict(mixture.as_dict())
    for o, r in results.items():
        cols[f"Lambda_{o}"] = np.asarray(r.Lambda, dtype=float)
        cols[f"regime_{o}"] = regime_labels(cols[f"Lambda_{o}"])
    return _rows(cols, mixture.shape, ["dimension"])


def select_columns(rows: list[dict], columns: Sequence[str]) -> list[dict]:
    """The rows restricted to the fields ``columns``, in that order (a name given twice counts
    once). An unknown name raises :class:`granmix.ParameterError` naming the choices."""
    names = list(dict.fromkeys(c.strip() for c in columns))
    known = list(rows[0]) if rows else []
    if not names or "" in names:
        raise ParameterError(f"give a comma-separated list of column names (choose from "
                             f"{', '.join(known)})")
    for name in names:
        if name not in known:
            raise ParameterError(f"unknown column {name!r} (choose from {', '.join(known)})")
    return [{k: r[k] for k in names} for r in rows]
