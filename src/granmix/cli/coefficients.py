"""``granmix coefficients``: D*, Dp*, D'* and Lambda of a grid of mixtures per Sonine order.

The rows come from :func:`granmix.tables.coefficient_rows`; this module parses the options and
writes them (:func:`granmix.cli.options.emit`).
"""

from __future__ import annotations

import click

from .options import (
    emit_grid,
    grid_from_options,
    memory_option,
    mixture_options,
    output_options,
    point_progress,
    reference_keyword,
    reference_option,
)

__all__ = ["coefficients", "parse_orders"]


@click.command()
@mixture_options
@click.option("--order", default="both", show_default=True,
              help="Sonine approximation(s): 1, 2, both (= 1,2), or a list of orders N such as "
                   "1,2,3,4 (N >= 3 by exact quadrature: about 10 ms per point at N = 4, "
                   "40 ms with --reference hcs-cumulants); 'converged' (alone or in the list, "
                   "e.g. 1,2,converged) adds the converged solution of docs/converged.md, "
                   "about 1-5 s per point, with its own HCS columns")
@reference_option
@output_options
@memory_option
@click.option("--output", "-o", type=click.Path(dir_okay=False, writable=True), default=None,
              help="write to this file instead of standard output")
def coefficients(order: str, reference: str, fmt: str, columns: str | None,
                 output: str | None, **options) -> None:
    """Reduced diffusion coefficients D*, Dp*, D'* and Lambda (eqs. 3.23-3.27, a28-a31, 6.3).

    Every mixture option takes one value, a list (0.5,0.7) or a range (0.5:1:6); the grid of
    all combinations is evaluated, one row per point.

    \b
    Example:
      granmix coefficients --dimension 3 --mole-fraction 0.2 --mass-ratio 4 --alpha 0.5:1:6
      granmix coefficients --alpha 0.5:1:6 --columns alpha_12,D_star_1,D_star_2
    """
    from ..tables import coefficient_rows

    grid = grid_from_options(options)
    orders = parse_orders(order)
    ref = reference_keyword(reference)
    title = ("granmix: reduced diffusion coefficients (first [1] and second [2] Sonine)"
             if ref == "maxwellian" else "granmix: reduced diffusion coefficients, Sonine [N] "
             "around the HCS reference with fourth cumulants")
    if "converged" not in orders:
        emit_grid(grid, lambda mix: coefficient_rows(mix, orders, reference=ref), fmt, title,
                  columns=columns, output=output)
        return
    # the converged solution takes seconds per point: a progress bar, and csv/json rows
    # written point by point
    with point_progress(grid.size, "converged solution") as advance:
        emit_grid(grid, lambda mix: coefficient_rows(mix, orders, reference=ref,
                                                     progress=lambda done, total: advance()),
                  fmt, title + "; (conv): converged solution", columns=columns,
                  output=output, chunk=1)


def parse_orders(text: str) -> tuple[int | str, ...]:
    """The orders of ``--order``: ``both`` = (1, 2), or distinct integers >= 1 and/or
    ``converged`` such as 1,2,converged."""
    from ..mixture import ParameterError
    from ..tables import parse_order_list

    if text.strip() == "both":
        return (1, 2)
    try:
        return parse_order_list(text.split(","))
    except ParameterError:
        raise click.BadParameter(f"--order must be 'both' or distinct integers >= 1 and/or "
                                 f"'converged' such as 1,2,converged, got {text!r}") from None
