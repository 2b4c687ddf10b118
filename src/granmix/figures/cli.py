"""Command line: ``granmix reproduce`` and ``granmix segregation`` (click commands).

Both are plain :mod:`click` commands, registered in the main ``granmix`` group
(:mod:`granmix.cli`, whose ``main`` turns errors into one line ``error: ...`` and exit code 2).
The mixture options, value/range parsing and output formats are shared with
``granmix coefficients`` (:mod:`granmix.cli_options`).
"""

from __future__ import annotations

import csv
import sys
import time
from pathlib import Path

import click
import numpy as np

from ..cli_options import mixture_from_options, mixture_options, parse_values, write_rows

__all__ = ["reproduce_command", "segregation_command", "commands"]


@click.command("reproduce")
@click.option("--quick", is_flag=True, help="Coarse curves and small DSMC runs (minutes).")
@click.option("--out", "out_dir", default="figures_out", show_default=True,
              type=click.Path(file_okay=False), help="Output folder.")
@click.option("--only", "only", multiple=True, metavar="FIG",
              help="Only this figure (name like fig04_D_alpha or number 4); repeatable.")
@click.option("--recompute-dsmc", is_flag=True,
              help="Run the full-scale DSMC points instead of reading the shipped ones "
                   "(about 1.5 h on 2 cores; resumable).")
def reproduce_command(quick: bool, out_dir: str, only: tuple[str, ...], recompute_dsmc: bool):
    """Regenerate the paper's figures: PNG, PDF, CSV of every curve, and index.html.

    Without --quick the DSMC points are at full scale (N = 5x10^5 per species, run length
    from the measured correlation times); the ones computed by granmix are shipped with it
    and read unless --recompute-dsmc is given.
    """
    from . import figure_by_name
    from .dsmc_points import use_shipped
    from .reproduce import reproduce

    use_shipped(not recompute_dsmc)

    names = []
    for item in only:
        names += [s for s in item.replace(",", " ").split() if s]
    for n in names:
        try:
            figure_by_name(n)
        except KeyError as exc:
            raise click.UsageError(str(exc.args[0])) from None
    t0 = time.perf_counter()
    res = reproduce(out_dir, quick=quick, only=names or None,
                    progress=lambda m: click.echo(f"  {m}", err=True))
    click.echo(f"wrote {len(res.figures)} figure(s), {len(res.files)} files to {res.out_dir} "
               f"in {time.perf_counter() - t0:.1f} s")
    if res.report is not None:
        click.echo(f"report: {res.report}")


def _regime(lam):
    return np.where(np.isnan(lam), "undefined", np.where(lam > 0, "BNE",
                                                         np.where(lam < 0, "RBNE", "boundary")))


@click.command("segregation")
@mixture_options
@click.option("--order", type=click.Choice(["1", "2", "both"]), default="both",
              show_default=True, help="Sonine approximation.")
@click.option("--format", "fmt", type=click.Choice(["table", "json", "csv"]), default="table",
              show_default=True)
@click.option("--phase-diagram", "phase_png", default=None, type=click.Path(dir_okay=False),
              help="Also draw the BNE/RBNE diagram in the (sigma_1/sigma_2, m_1/m_2) plane at "
                   "the given x_1 and alphas to this PNG (boundary data to the same name .csv).")
@click.option("--diameter-ratio-range", default="1:5", show_default=True,
              help="Phase diagram: sigma_1/sigma_2 range lo:hi.")
@click.option("--mass-ratio-range", default="0.05:10", show_default=True,
              help="Phase diagram: m_1/m_2 range lo:hi.")
@click.option("--resolution", type=int, default=400, show_default=True,
              help="Phase diagram: grid points per axis.")
def segregation_command(order, fmt, phase_png, diameter_ratio_range, mass_ratio_range,
                        resolution, **options):
    """Thermal diffusion factor Lambda (eq. 6.3) and BNE/RBNE regime for given parameters.

    Lists (0.5,0.7) and ranges (start:stop:count) of any parameter give the table of all
    combinations. Lambda > 0: Brazil-nut effect (larger species 1 rises, sigma_1 >= sigma_2).
    Output fields: the mixture parameters, Lambda_N and regime_N (BNE, RBNE, boundary or
    undefined) for each order N.
    """
    import warnings

    from ..theory.diffusion import diffusion_coefficients, evaluate_both

    mix = mixture_from_options(options)
    orders = (1, 2) if order == "both" else (int(order),)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        if len(orders) == 2:
            results = dict(zip((1, 2), evaluate_both(mix)))
        else:
            results = {orders[0]: diffusion_coefficients(mix, orders[0])}
    cols = {k: np.asarray(v).reshape(-1) for k, v in mix.as_dict().items()}
    for o, r in results.items():
        cols[f"Lambda_{o}"] = np.asarray(r.Lambda, dtype=float).reshape(-1)
        cols[f"regime_{o}"] = _regime(cols[f"Lambda_{o}"])
    rows = [{k: (int(v[i]) if k == "dimension" else v[i]) for k, v in cols.items()}
            for i in range(mix.size)]
    write_rows(rows, fmt, sys.stdout, "granmix: thermal diffusion factor and segregation regime")
    if phase_png:
        _phase(cols, orders, phase_png, diameter_ratio_range, mass_ratio_range, resolution)


def _range(text, name):
    vals = parse_values(name, text.replace(":", ",")) if text.count(":") == 1 else None
    if vals is None or vals.size != 2:
        raise click.BadParameter(f"{text!r} must be lo:hi", param_hint=name)
    return float(vals[0]), float(vals[1])


def _phase(cols, orders, png, drange, mrange, resolution):
    from ..segregation_diagram import phase_diagram
    from . import style

    fixed = {k: np.unique(cols[k]) for k in ("dimension", "mole_fraction", "alpha_11", "alpha_22",
                                             "alpha_12")}
    many = [k for k, v in fixed.items() if v.size != 1]
    if many:
        raise click.UsageError(f"--phase-diagram needs one value of {', '.join(many)}")
    dimension = int(fixed.pop("dimension")[0])
    p = {k: float(v[0]) for k, v in fixed.items()}
    diagrams = phase_diagram(dimension=dimension, orders=orders,
                             diameter_ratio_range=_range(drange, "--diameter-ratio-range"),
                             mass_ratio_range=_range(mrange, "--mass-ratio-range"),
                             resolution=resolution, **p)
    import matplotlib.pyplot as plt

    with plt.rc_context(style.RC):
        fig, (ax,) = style.new_figure(1)
        any_line = False
        for o, dg in diagrams.items():
            lab = "first" if o == 1 else "second"
            for k, pts in enumerate(dg.boundaries):
                style.sonine_line(ax, pts[:, 0], pts[:, 1], lab, style.COLORS[0],
                                  label=f"{lab} Sonine" if k == 0 else None)
                any_line = True
        pts = np.column_stack([cols["diameter_ratio"], cols["mass_ratio"]])
        ax.plot(pts[:, 0], pts[:, 1], "k+", ms=6, label="requested point(s)")
        ax.set_xlabel(r"$\sigma_1/\sigma_2$")
        ax.set_ylabel(r"$m_1/m_2$")
        ax.set_yscale("log")
        ax.set_title(f"$d={dimension}$, $x_1={p['mole_fraction']:g}$, "
                     f"$\\alpha_{{11}}={p['alpha_11']:g}$, $\\alpha_{{22}}={p['alpha_22']:g}$, "
                     f"$\\alpha_{{12}}={p['alpha_12']:g}$", fontsize=7.5)
        ax.text(0.97, 0.95, "BNE above", transform=ax.transAxes, ha="right", va="top")
        ax.text(0.97, 0.05, "RBNE below", transform=ax.transAxes, ha="right", va="bottom")
        ax.legend(loc="upper left")
        if not any_line:
            style.note(ax, "no boundary Lambda = 0 in this range", loc=(0.03, 0.5))
        Path(png).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(png)
        plt.close(fig)
    out_csv = Path(png).with_suffix(".csv")
    with out_csv.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["order", "piece", "diameter_ratio", "mass_ratio"])
        for o, dg in diagrams.items():
            for k, pts in enumerate(dg.boundaries):
                for x, y in pts:
                    w.writerow([o, k, repr(float(x)), repr(float(y))])
    click.echo(f"phase diagram: {png} (boundary data: {out_csv})", err=True)


commands = [reproduce_command, segregation_command]
