"""``granmix convergence``: D*, D_p*, D'*, Lambda and the condition number per Sonine order N.

The pure computation is :func:`granmix.convergence.convergence_table` (rows:
:meth:`granmix.convergence.ConvergenceTable.to_rows`); this module only parses the shared
mixture options (one point) and writes the rows (:func:`granmix.cli.options.emit`).
"""

from __future__ import annotations

import click

from .options import (
    emit,
    memory_option,
    mixture_options,
    output_options,
    reference_keyword,
    reference_option,
    report_warnings,
    single_mixture_from_options,
)

__all__ = ["convergence", "MAX_ORDER"]

#: the order-N systems beyond this are slow (the bracket nodes grow as N^5 in d = 3, N^4 in
#: d = 2: granmix.quadrature.laguerre.pair_bracket_cost) and ill-conditioned
MAX_ORDER = 10


@click.command("convergence")
@mixture_options(single=True)
@click.option("--max-order", default=6, show_default=True, type=click.IntRange(1, MAX_ORDER),
              help="highest Sonine order N (N >= 3 by exact quadrature: ~0.03 s at N = 5, "
                   "~0.1 s at N = 6; a few times more with --reference hcs-cumulants)")
@reference_option
@output_options
@memory_option
def convergence(max_order: int, reference: str, fmt: str, columns: str | None,
                **options) -> None:
    """Convergence of the Sonine expansion at one mixture point: one row per order N = 1..max.

    N = 1, 2 are the closed forms (eqs. 3.25-3.27, a28-a31), N >= 3 the order-N Galerkin
    solution (docs/theory.md, "Any order N"); D_ratio = D*/D*[1]; condition = normalized
    condition number of the order-N system. Every mixture option takes a single value here.
    With --reference hcs-cumulants every N is the order-N solution around the HCS with fourth
    cumulants (N = 1: modified first Sonine approximation).

    \b
    Example:
      granmix convergence --dimension 3 --alpha 0.5 --max-order 6
    """
    from ..convergence import convergence_table

    mix = single_mixture_from_options(options, "convergence")
    with report_warnings():
        table = convergence_table(mix, range(1, max_order + 1),
                                  reference=reference_keyword(reference))
    p = {k: float(v) for k, v in table.mixture.as_dict().items()}
    title = (f"granmix: Sonine convergence, d={int(p['dimension'])}, x1={p['mole_fraction']:g}, "
             f"m1/m2={p['mass_ratio']:g}, s1/s2={p['diameter_ratio']:g}, "
             f"a11={p['alpha_11']:g}, a22={p['alpha_22']:g}, a12={p['alpha_12']:g}"
             + ("" if reference == "maxwellian" else ", reference: HCS with fourth cumulants"))
    emit(table.to_rows(), fmt, title, columns=columns)
