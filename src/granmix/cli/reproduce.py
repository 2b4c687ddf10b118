"""``granmix reproduce``: regenerate the paper's figures (:func:`granmix.figures.reproduce.
reproduce`); this module only parses the options and prints what was written."""

from __future__ import annotations

import time

import click

__all__ = ["reproduce"]


@click.command("reproduce")
@click.option("--quick", is_flag=True, help="Coarse curves and small DSMC runs (minutes).")
@click.option("--out", "out_dir", default="figures_out", show_default=True,
              type=click.Path(file_okay=False), help="Output folder.")
@click.option("--only", "only", multiple=True, metavar="FIG",
              help="Only this figure (name like fig04_D_alpha or number 4); repeatable.")
@click.option("--recompute-dsmc", is_flag=True,
              help="Run the full-scale DSMC points instead of reading the shipped ones "
                   "(about 1.5 h on 2 cores; resumable).")
def reproduce(quick: bool, out_dir: str, only: tuple[str, ...], recompute_dsmc: bool):
    """Regenerate the paper's figures: PNG, PDF, CSV of every curve, and index.html.

    Without --quick the DSMC points are at full scale (N = 5x10^5 per species, run length
    from the measured correlation times); the ones computed by granmix are shipped with it
    and read unless --recompute-dsmc is given.
    """
    from ..figures import figure_by_name
    from ..figures.dsmc_points import use_shipped
    from ..figures.reproduce import reproduce as run_reproduce

    use_shipped(not recompute_dsmc)

    names = []
    for item in only:
        names += [s for s in item.replace(",", " ").split() if s]
    if only and not names:  # --only "" would otherwise mean every figure, minutes of work
        raise click.UsageError("--only needs a figure number or name, e.g. --only 3 or "
                               "--only fig03_tracer_mass_ratio (leave it out for every figure)")
    for n in names:
        try:
            figure_by_name(n)
        except KeyError as exc:
            raise click.UsageError(str(exc.args[0])) from None
    t0 = time.perf_counter()
    res = run_reproduce(out_dir, quick=quick, only=names or None,
                        progress=lambda m: click.echo(f"  {m}", err=True))
    click.echo(f"wrote {len(res.figures)} figure(s), {len(res.files)} files to {res.out_dir} "
               f"in {time.perf_counter() - t0:.1f} s")
    if res.report is not None:
        click.echo(f"report: {res.report}")
