"""``granmix segregation``: Lambda (eq. 6.3) and the BNE/RBNE regime, optionally the phase
diagram.

The rows come from :func:`granmix.tables.segregation_rows`, the diagram from
:func:`granmix.figures.phase.write_phase_diagram`; this module parses the options and writes.
"""

from __future__ import annotations

import click
import numpy as np

from .options import (
    emit_grid,
    grid_from_options,
    memory_option,
    mixture_options,
    output_options,
    parse_values,
)

__all__ = ["segregation"]


@click.command("segregation")
@mixture_options
@click.option("--order", type=click.Choice(["1", "2", "both"]), default="both",
              show_default=True, help="Sonine approximation.")
@output_options
@memory_option
@click.option("--phase-diagram", "phase_png", default=None, type=click.Path(dir_okay=False),
              help="Also draw the BNE/RBNE diagram in the (sigma_1/sigma_2, m_1/m_2) plane at "
                   "the given x_1 and alphas to this PNG (boundary data to the same name .csv).")
@click.option("--diameter-ratio-range", default="1:5", show_default=True,
              help="Phase diagram: sigma_1/sigma_2 range lo:hi.")
@click.option("--mass-ratio-range", default="0.05:10", show_default=True,
              help="Phase diagram: m_1/m_2 range lo:hi.")
@click.option("--resolution", type=int, default=400, show_default=True,
              help="Phase diagram: grid points per axis.")
def segregation(order, fmt, columns, phase_png, diameter_ratio_range, mass_ratio_range,
                resolution, **options):
    """Thermal diffusion factor Lambda (eq. 6.3) and BNE/RBNE regime for given parameters.

    Lists (0.5,0.7) and ranges (start:stop:count) of any parameter give the table of all
    combinations. Lambda > 0: Brazil-nut effect (larger species 1 rises, sigma_1 >= sigma_2).
    Output fields: the mixture parameters, Lambda_N and regime_N (BNE, RBNE, boundary or
    undefined) for each order N.
    """
    from ..tables import segregation_rows

    grid = grid_from_options(options)
    orders = (1, 2) if order == "both" else (int(order),)
    emit_grid(grid, lambda mix: segregation_rows(mix, orders), fmt,
              "granmix: thermal diffusion factor and segregation regime", columns=columns,
              show_warnings=False)
    if phase_png:
        mix = grid.mixture()
        fixed = {k: np.unique(np.reshape(v, -1)) for k, v in mix.as_dict().items()
                 if k not in ("mass_ratio", "diameter_ratio")}
        many = [k for k, v in fixed.items() if v.size != 1]
        if many:
            raise click.UsageError(f"--phase-diagram needs one value of {', '.join(many)}")
        from ..figures.phase import write_phase_diagram

        points = np.column_stack([np.reshape(mix.diameter_ratio, -1),
                                  np.reshape(mix.mass_ratio, -1)])
        png, csv_path = write_phase_diagram(
            phase_png, dimension=int(fixed.pop("dimension")[0]), orders=orders,
            diameter_ratio_range=_range(diameter_ratio_range, "--diameter-ratio-range"),
            mass_ratio_range=_range(mass_ratio_range, "--mass-ratio-range"),
            resolution=resolution, points=points, **{k: float(v[0]) for k, v in fixed.items()})
        click.echo(f"phase diagram: {png} (boundary data: {csv_path})", err=True)


def _range(text: str, name: str) -> tuple[float, float]:
    """``lo:hi`` of a phase-diagram range option."""
    vals = parse_values(name, text.replace(":", ",")) if text.count(":") == 1 else None
    if vals is None or vals.size != 2:
        raise click.BadParameter(f"{text!r} must be lo:hi", param_hint=name)
    return float(vals[0]), float(vals[1])
