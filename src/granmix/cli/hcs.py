"""``granmix hcs``: the converged HCS of one mixture, its distributions as CSV and a plot.

The data come from :func:`granmix.figures.hcs.write_hcs_distributions`
(:func:`granmix.theory.converged.hcs_distributions`); this module parses the options.
"""

from __future__ import annotations

import click

from .options import grid_from_options, memory_option, mixture_options

__all__ = ["hcs"]


@click.command("hcs")
@mixture_options
@memory_option
@click.option("--c-max", type=click.FloatRange(min=0.5, max=40.0), default=6.0,
              show_default=True, help="Largest c = V/sqrt(2T_i/m_i) of the tables.")
@click.option("--points", type=click.IntRange(min=2, max=100_000), default=241,
              show_default=True, help="Values of c in [0, c_max].")
@click.option("--out", type=click.Path(file_okay=False), default="results/hcs",
              show_default=True, help="Folder of hcs_distributions.csv and the plot.")
@click.option("--image", default="hcs_distributions.png", show_default=True,
              help="File name of the plot in --out (its suffix picks the format).")
@click.option("--resolution", type=click.IntRange(min=0, max=3), default=1, show_default=True,
              help="Resolution level of the speed grid (each level doubles it; level 1 puts "
                   "phi of a Maxwellian within 0.1 %% of it down to c = 0, level 0 within 5 %% "
                   "at c = 0, where the weight c^(d-1) leaves it least determined).")
def hcs(c_max: float, points: int, out: str, image: str, resolution: int, **options) -> None:
    """Converged homogeneous cooling state: T1/T2, zeta*, a2,i and the distributions.

    Solves the HCS of one mixture without a Sonine ansatz (docs/converged.md) and writes
    phi_i(c) of each species in its own thermal speed, the Maxwellian and the first-Sonine
    shape with the converged a2,i, to OUT/hcs_distributions.csv, and plots them.

    \b
    Example:
      granmix hcs --mole-fraction 0 --mass-ratio 5 --diameter-ratio 0.5 --alpha 0.5
    """
    from ..figures.hcs import write_hcs_distributions

    grid = grid_from_options(options)
    if grid.size != 1:
        raise click.UsageError(f"granmix hcs takes one mixture (one value of each option), "
                               f"got a grid of {grid.size} points")
    csv_path, png, data = write_hcs_distributions(grid.mixture()[0], out, c_max, points, image,
                                                  level=resolution)
    click.echo(f"T1/T2 = {float(data['temperature_ratio']):.8g}, "
               f"zeta* = {float(data['zeta_star']):.8g}, a2,1 = {float(data['a2_1']):.6g}, "
               f"a2,2 = {float(data['a2_2']):.6g}")
    click.echo(f"wrote {csv_path} and {png}", err=True)
