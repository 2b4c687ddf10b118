"""``dsmc`` command group: DSMC of the homogeneous cooling state (paper, Sec. 4).

Commands: ``hcs`` (T_1/T_2, a_2, zeta* of a mixture), ``self-diffusion`` (mechanically
equivalent particles), ``tracer-diffusion`` (the paper's tracer scheme, x_1 -> 0) and
``segregation`` (the slab between two plates, Lambda of eq. 6.1: :mod:`granmix.dsmc.slab`,
:mod:`granmix.dsmc.segregation`; it writes ``result.json`` and ``profiles.csv``, its
checkpoint is ``--out/checkpoint.npz``). Each of the first three
runs a pilot that measures the relaxation and correlation times, plans the run length from
them (:mod:`granmix.dsmc.policy`; every run-length option overrides the plan), runs the
replicas and writes ``plan.json``, ``result.json`` (estimates, error bars, verdict, run length
in correlation times, theory values) and ``series.npz`` into ``--out``, atomically;
checkpoints go to ``--out/checkpoints`` and finished replicas to ``--out/replicas``, so
``--resume`` continues an interrupted run to exactly the numbers of a straight run.

Exit status: 0 for a converged result, 3 when the run's own diagnostics say it is not
converged (the reasons are printed and stored in result.json), 2 for bad input, 130 when
interrupted (with the message how to resume). The computation lives in
:mod:`granmix.dsmc.study`; this module only parses options and prints. Errors go through the
one error path of :func:`granmix.cli.main` (``granmix dsmc ...``, ``python -m granmix dsmc
...``).
"""

from __future__ import annotations

import math
from pathlib import Path

import click

from ..dsmc.parallel import default_workers
from ..dsmc.policy import PILOT_PARTICLES
from ..dsmc.run import TIME_MODES
from ..dsmc.slab import CELL_FRACTION, TIME_STEP_FRACTION, WALLS
from ..dsmc.study import (
    COMMANDS,
    command_mixture,
    pilot_key,
    plan_measurement,
    read_pilot,
    run_measurement,
)
from ..mixture import ParameterError
from .options import memory_option, mixture_options, single_mixture_from_options

__all__ = ["dsmc", "EXIT_NOT_CONVERGED"]

#: exit status of a run whose diagnostics say it is not a result
EXIT_NOT_CONVERGED = 3


def _options(default_x: float):
    def deco(f):
        opts = [
            memory_option,
            click.option("--particles", type=int, default=100_000, show_default=True,
                         help="Simulated particles: total N (mixture scheme) or per species "
                              "(tracer scheme)."),
            click.option("--replicas", type=int, default=2, show_default=True),
            click.option("--time", "time_mode", type=click.Choice(TIME_MODES),
                         default="scaled", show_default=True,
                         help="scaled: exact frequent renormalization; real: blocks in real "
                              "time without rescaling, D* from eq. (4.1) with the measured "
                              "T(t) (the cross-check of the time map)."),
            click.option("--block-length", type=float, default=None,
                         help="Block length in 1/nu_0 [default: 20 correlation times, from "
                              "the pilot]."),
            click.option("--transient", type=float, default=None,
                         help="Collisions per particle discarded to reach the HCS [default: "
                              "15 relaxation times and 10 correlation times, from the pilot]."),
            click.option("--blocks", type=int, default=None,
                         help="Blocks per replica [default: 10 in all]."),
            click.option("--collisions-per-particle", type=float, default=None,
                         help="Ask for more blocks: at least this many nominal collisions per "
                              "particle of the species that collides least."),
            click.option("--sample-interval", type=float, default=None,
                         help="Sampling interval in 1/nu_0 [default: 0.5]."),
            click.option("--pilot-particles", type=int, default=PILOT_PARTICLES,
                         show_default=True, help="Particles of the pilot (at most --particles)."),
            click.option("--seed", type=int, default=0, show_default=True),
            click.option("--out", type=click.Path(file_okay=False), default=None,
                         help="Output directory (default results/dsmc/<command>)."),
            click.option("--resume", is_flag=True, help="Continue an interrupted run."),
            click.option("--workers", type=int, default=None,
                         help=f"Processes (default: all cores, {default_workers()})."),
            click.option("--scheduler", type=str, default=None,
                         help="Address of a Dask distributed scheduler (tcp://host:port)."),
            click.option("--local-cluster", is_flag=True,
                         help="Run the replicas on a Dask LocalCluster."),
            click.option("--quiet", is_flag=True, help="No progress bar."),
        ]
        for o in reversed(opts):
            f = o(f)
        # the mixture options shared with every granmix command (single values here)
        return mixture_options(f, mole_fraction=f"{default_x:g}", single=True)
    return deco


def _fmt(v, e=None) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    return f"{v:.5g}" if e is None or not math.isfinite(e) else f"{v:.5g} ± {e:.2g}"


def _print_table(summary: dict) -> None:
    from rich.console import Console
    from rich.table import Table

    th = summary["theory"]
    undefined = th.get("undefined", {})
    est = summary["estimates"]
    h = est["hcs"]
    rl = summary["run_length"]
    table = Table(title=f"granmix dsmc {summary['command']}: "
                        f"{summary['replicas']} replicas × {summary['species_counts']} particles, "
                        f"{rl['blocks']} blocks × {rl['block_length']:.4g}/ν₀, "
                        f"{summary['collisions_per_particle']:.3g} collisions/particle")
    for col in ("quantity", "DSMC", "theory (1st Sonine / Maxwellian)", "2nd Sonine",
                "DSMC/theory"):
        table.add_column(col)

    def cell(key):
        if key in undefined:
            return undefined[key]["word"]
        return _fmt(th.get(key))

    def ratio(v, t):
        return "—" if t is None or not math.isfinite(t) or t == 0 else f"{v / t:.4f}"

    g = h["temperature_ratio"]
    if summary["command"] != "self-diffusion":
        table.add_row("T1/T2", _fmt(g.value, g.error), _fmt(th.get("temperature_ratio")), "",
                      ratio(g.value, th.get("temperature_ratio")))
    z = h["zeta_star"]
    zt = th.get("zeta_star") or th.get("zeta_star_maxwellian")
    table.add_row("zeta*", _fmt(z.value, z.error), _fmt(zt), "", ratio(z.value, zt))
    for k in ("a2_1", "a2_2"):
        a = h[k]
        table.add_row(k, _fmt(a.value, a.error), _fmt(th.get("a2_sonine")), "", "")
    if "diffusion" in est:
        k1 = ("D_star_first_sonine_eq_3_31" if "D_star_first_sonine_eq_3_31" in th
              else "D_star_first_sonine")
        t2 = th.get("D_star_second_sonine")
        t2 = t2 if t2 is not None and math.isfinite(t2) else th.get(k1)
        headline = summary["result"]["estimator"]
        for k, name in (("msd", "D* (MSD, eq. 4.1)"), ("gk", "D* (Green-Kubo)"),
                        ("real_time", "D* (real time, eq. 4.1)")):
            e = est["diffusion"][k]
            if k == "real_time" and headline != "real_time":
                continue
            table.add_row(name + (" ◀" if k == headline else ""), _fmt(e.value, e.error),
                          cell(k1), cell("D_star_second_sonine"), ratio(e.value, t2))
        wd = est["diffusion"]["window_dependence"]
        table.add_row("D* late − early window", _fmt(wd.value, wd.error), "0", "", "")
    Console(stderr=False).print(table)
    for key, info in undefined.items():
        click.echo(f"{info['word']}: {key.replace('_', ' ')}: {info['reason']}")
    for note in (summary.get("pilot") or {}).get("notes", []):
        click.echo(f"pilot: {note} (the verdict below is the run's own)")
    if "diffusion" in est:
        click.echo(f"run length: transient {rl['transient_reduced_time']:.4g}/ν₀ "
                   f"({rl['transient_correlation_times']:.3g} correlation times), window "
                   f"[{rl['window'][0]:.4g}, {rl['window'][1]:.4g}]/ν₀ starting "
                   f"{rl['window_start_correlation_times']:.3g} correlation times in; "
                   f"correlation time {rl['correlation_time']:.4g}/ν₀ (this run's VACF), "
                   f"{rl['degrees_of_freedom']} degrees of freedom")


def _make_command(command: str):
    spec = COMMANDS[command]

    @click.command(name=command)
    @_options(spec["default_x"])
    @click.pass_context
    def cmd(ctx, particles, replicas, time_mode, block_length, transient, blocks,
            collisions_per_particle, sample_interval, pilot_particles, seed, out, resume,
            workers, scheduler, local_cluster, quiet, **options):
        out_dir = Path(out) if out else Path("results") / "dsmc" / command
        # bad input raises ParameterError / click.UsageError: one line and exit 2 (cli.main)
        mix = single_mixture_from_options(options, f"dsmc {command}")
        mix = command_mixture(
            command, dimension=int(mix.dimension), mole_fraction=float(mix.x_1),
            mass_ratio=float(mix.mass_ratio), diameter_ratio=float(mix.diameter_ratio),
            alpha_11=float(mix.alpha_11), alpha_22=float(mix.alpha_22),
            alpha_12=float(mix.alpha_12))
        for name, v in (("replicas", replicas), ("workers", workers),
                        ("pilot_particles", pilot_particles)):
            if v is not None and v < 1:
                raise ParameterError(f"{name} must be an integer >= 1, got {v}")
        key = pilot_key(command, mix, particles, seed, pilot_particles)
        pilot = read_pilot(out_dir / "plan.json", key) if resume else None
        with _Status(quiet) as status:
            plan = plan_measurement(
                command, mix, particles=particles, replicas=replicas, seed=seed,
                time=time_mode, block_length=block_length, transient=transient,
                sample_interval=sample_interval, blocks=blocks,
                collisions_per_particle=collisions_per_particle, pilot=pilot,
                pilot_particles=pilot_particles, progress=status)
        summary = _run_with_progress(command, plan, replicas, out_dir, resume, workers,
                                     scheduler, local_cluster, quiet, key)
        if summary is None:
            ctx.exit(130)
        _print_table(summary)
        click.echo(f"wrote {out_dir / 'result.json'} and {out_dir / 'series.npz'}")
        _exit_unless(ctx, summary, "converged", "NOT CONVERGED — these numbers are not a result:")

    cmd.__doc__ = {
        "hcs": "Homogeneous cooling state of a mixture: T1/T2, a2 of each species, zeta*.",
        "self-diffusion": "Self-diffusion D* of mechanically equivalent particles (MSD and "
                          "Green-Kubo), eq. (3.23) units.",
        "tracer-diffusion": "Tracer diffusion D* (x1 -> 0) with the paper's tracer scheme.",
    }[command]
    return cmd


class _Status:
    """A one-line status for the pilot stage (rich), silent with --quiet."""

    def __init__(self, quiet: bool):
        self.quiet = quiet
        self._status = None

    def __enter__(self):
        if not self.quiet:
            from rich.console import Console

            self._status = Console(stderr=True).status("pilot")
            self._status.__enter__()
        return self

    def __call__(self, text: str) -> None:
        if self._status is not None:
            self._status.update(text)

    def __exit__(self, *exc):
        if self._status is not None:
            self._status.__exit__(*exc)
        return False


def _run_with_progress(command, plan, replicas, out_dir, resume, workers, scheduler,
                       local_cluster, quiet, key):
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    total = replicas * (plan.config.blocks + 1)
    state = {}
    columns = (TextColumn("[bold]dsmc " + command), BarColumn(), MofNCompleteColumn(),
               TextColumn("blocks"), TimeElapsedColumn(), TextColumn("ETA"),
               TimeRemainingColumn())
    with Progress(*columns, disable=quiet, transient=False) as bar:
        task = bar.add_task(command, total=total)

        def progress(replica, done, tot):
            state[replica] = done
            bar.update(task, completed=sum(state.values()))

        try:
            return run_measurement(command, plan, replicas=replicas, out=out_dir,
                                   resume=resume, workers=workers, scheduler=scheduler,
                                   local_cluster=local_cluster, progress=progress,
                                   pilot_key_value=key)
        except KeyboardInterrupt:
            bar.stop()
            click.echo(f"interrupted; checkpoints are in {out_dir / 'checkpoints'}, continue "
                       "with the same options and --resume", err=True)
            return None


@click.group(name="dsmc")
def dsmc():
    """Direct simulation Monte Carlo: the homogeneous cooling state (paper, Sec. 4) and the
    segregation between two plates (Sec. 6)."""




def _pair(name: str, text: str) -> tuple[float, float]:
    """``A,B`` as two floats (a --wall-temperatures or --window value)."""
    parts = str(text).split(",")
    try:
        if len(parts) != 2:
            raise ValueError
        return float(parts[0]), float(parts[1])
    except ValueError:
        raise click.BadParameter(f"{name} must be two numbers A,B, got {text!r}") from None


def _slab_options(f):
    """The slab settings of ``dsmc segregation`` and ``dsmc segregation-map``."""
    options = [
        click.option("--wall-temperatures", default="1.5,1", show_default=True,
                     metavar="T_BOTTOM,T_TOP",
                     help="Temperatures of the plates at z = 0 and z = H."),
        click.option("--height", type=float, default=20.0, show_default=True,
                     help="H in mean free paths at the mean density, lambda = 1/(sqrt(2) pi "
                          "n sigma_12^2) (d = 3), 1/(2 sqrt(2) n sigma_12) (d = 2)."),
        click.option("--gravity", type=float, default=0.0, show_default=True,
                     help="Acceleration g along -z, in units T/(m_2 lambda)."),
        click.option("--walls", type=click.Choice(WALLS), default="diffuse",
                     show_default=True,
                     help="diffuse: thermal walls; specular: elastic reflection."),
        click.option("--thermostat-temperature", type=float, default=None, metavar="T_TH",
                     help="Bulk white-noise thermostat whose strength per species balances "
                          "the homogeneous cooling at the mean density and temperature T_TH "
                          "(needs alpha < 1; docs/segregation_dsmc.md) [default: none]."),
        click.option("--particles", type=int, default=20_000, show_default=True,
                     help="Simulated particles (both species)."),
        click.option("--time-step", type=float, default=None,
                     help=f"Delta t [default: {TIME_STEP_FRACTION:g} of the shortest local "
                          "mean free time]."),
        click.option("--cell-width", type=float, default=None,
                     help=f"Delta z in mean free paths [default: {CELL_FRACTION:g} of the "
                          "shortest local one]."),
        click.option("--bins", type=int, default=None,
                     help="Sampling bins across H [default: 2 per mean free path]."),
        click.option("--transient", type=float, default=None,
                     help="Time discarded before the blocks [default: 5 diffusion times "
                          "H^2/(pi^2 D_12)]."),
        click.option("--blocks", type=int, default=20, show_default=True,
                     help="Measurement blocks (>= 10 for block error bars)."),
        click.option("--block-length", type=float, default=None,
                     help="Block length [default: 2 diffusion times]."),
        click.option("--seed", type=int, default=0, show_default=True),
    ]
    for option in reversed(options):
        f = option(f)
    return f


def _slab_config(mix, wall_temperatures, height, gravity, walls, thermostat_temperature,
                 particles, time_step, cell_width, bins, transient, blocks, block_length,
                 seed):
    from ..dsmc.slab import SlabConfig

    return SlabConfig(mix, _pair("--wall-temperatures", wall_temperatures), height=height,
                      particles=particles, gravity=gravity, walls=walls,
                      time_step=time_step, cell_width=cell_width, bins=bins,
                      transient=transient, blocks=blocks, block_length=block_length,
                      seed=seed, thermostat_temperature=thermostat_temperature)


@click.command(name="segregation")
@memory_option
@_slab_options
@click.option("--window", default=None, metavar="Z_LO,Z_HI",
              help="Fit window in mean free paths [default: 3 local mean free paths from "
                   "each plate left out].")
@click.option("--out", type=click.Path(file_okay=False), default=None,
              help="Output directory (default results/dsmc/segregation).")
@click.option("--resume", is_flag=True, help="Continue an interrupted run.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
@mixture_options(single=True)
@click.pass_context
def segregation(ctx, wall_temperatures, height, gravity, walls, thermostat_temperature,
                particles, time_step, cell_width, bins, transient, blocks, block_length,
                window, seed, out, resume, quiet, **options):
    """Thermal-diffusion segregation between two plates: slab DSMC, Lambda of eq. (6.1)
    against the theory (docs/segregation_dsmc.md)."""
    from rich.progress import (
        BarColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    from ..dsmc.segregation import run_segregation

    out_dir = Path(out) if out else Path("results") / "dsmc" / "segregation"
    mix = single_mixture_from_options(options, "dsmc segregation")
    config = _slab_config(mix, wall_temperatures, height, gravity, walls,
                          thermostat_temperature, particles, time_step, cell_width, bins,
                          transient, blocks, block_length, seed)
    win = _pair("--window", window) if window is not None else None
    if win is not None and not (0 <= win[0] < win[1] <= height):
        raise ParameterError(f"--window must satisfy 0 <= Z_LO < Z_HI <= H = {height:g}, "
                             f"got {window}")
    columns = (TextColumn("[bold]dsmc segregation"), BarColumn(), TextColumn("steps"),
               TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn())
    with Progress(*columns, disable=quiet, transient=False) as bar:
        task = bar.add_task("segregation", total=1)

        def progress(done, total):
            bar.update(task, completed=done, total=total)

        try:
            summary = run_segregation(config, out_dir, resume=resume, window=win,
                                      progress=progress)
        except KeyboardInterrupt:
            bar.stop()
            click.echo(f"interrupted; the checkpoint is {out_dir / 'checkpoint.npz'}, "
                       "continue with the same options and --resume", err=True)
            ctx.exit(130)
    _print_segregation(summary)
    click.echo(f"wrote {out_dir / 'result.json'} and {out_dir / 'profiles.csv'}")
    _exit_unless(ctx, summary, "steady", "NOT A RESULT — Lambda above is not a measurement:")


@click.command(name="segregation-map")
@memory_option
@_slab_options
@click.option("--out", type=click.Path(file_okay=False), default=None,
              help="Output directory, one folder per point (default "
                   "results/dsmc/segregation-map); an existing one is resumed point by point.")
@click.option("--workers", type=int, default=None,
              help=f"Processes (default: all cores, {default_workers()}).")
@click.option("--scheduler", type=str, default=None,
              help="Address of a Dask distributed scheduler (tcp://host:port).")
@click.option("--local-cluster", is_flag=True, help="Run the points on a Dask LocalCluster.")
@click.option("--quiet", is_flag=True, help="No per-point lines.")
@mixture_options
@click.pass_context
def segregation_map(ctx, wall_temperatures, height, gravity, walls, thermostat_temperature,
                    particles, time_step, cell_width, bins, transient, blocks, block_length,
                    seed, out, workers, scheduler, local_cluster, quiet, **options):
    """A slab run at every point of the mixture grid (e.g. --diameter-ratio 1:5:6
    --mass-ratio 0.5,1,2,4,8,16 for the map of Fig. 14): which regime (BNE, RBNE) each gives,
    against the sign of Lambda in each approximation (docs/segregation_dsmc.md)."""
    from ..dsmc.segregation import SONINE_ORDER
    from ..dsmc.segregation_map import run_segregation_map
    from .options import mixture_from_options

    out_dir = Path(out) if out else Path("results") / "dsmc" / "segregation-map"
    mixtures = mixture_from_options(options)
    base = _slab_config(mixtures[0], wall_temperatures, height, gravity, walls,
                        thermostat_temperature, particles, time_step, cell_width, bins,
                        transient, blocks, block_length, seed)

    def on_point(done, total, row):
        if not quiet:
            lam = f"{row['Lambda']:.4g} ± {row['Lambda_error']:.2g}"
            click.echo(f"[{done}/{total}] m1/m2 = {row['mass_ratio']:g}, sigma1/sigma2 = "
                       f"{row['diameter_ratio']:g}, x1 = {row['mole_fraction']:g}, alpha = "
                       f"{row['alpha_11']:g}/{row['alpha_22']:g}/{row['alpha_12']:g}: Lambda "
                       f"{lam}, {row['regime']} ({row['status']}); converged "
                       f"{row['Lambda_converged']:.4g}")

    try:
        result = run_segregation_map(base, mixtures, out_dir, workers=workers,
                                     scheduler=scheduler, local_cluster=local_cluster,
                                     on_point=on_point)
    except KeyboardInterrupt:
        click.echo(f"interrupted; finished points are in {out_dir}, continue with the same "
                   "options", err=True)
        ctx.exit(130)
    agree = result["sign_agreement"]
    click.echo(f"{agree['decided_points']} of {agree['points']} points decided (BNE or RBNE)")
    for key, name in (("first_sonine", "first Sonine"), ("second_sonine", "second Sonine"),
                      (f"order_{SONINE_ORDER}", f"order-{SONINE_ORDER} Sonine"),
                      ("converged", "converged solution")):
        a = agree[key]
        click.echo(f"  sign agreement, {name}: {a['agree']} of {a['decided']}"
                   + (f" (undefined at {a['undefined']})" if a["undefined"] else ""))
    click.echo(f"wrote {out_dir / 'map.json'} and {out_dir / 'map.csv'}")


def _exit_unless(ctx, summary: dict, status: str, headline: str) -> None:
    """A run whose own diagnostics reject it: the headline and its reasons on stderr, exit 3."""
    if summary["status"] != status:
        click.echo(headline, err=True)
        for reason in summary["reasons"]:
            click.echo(f"  - {reason}", err=True)
        ctx.exit(EXIT_NOT_CONVERGED)


def _print_segregation(summary: dict) -> None:
    from rich.console import Console
    from rich.table import Table

    lam = summary["thermal_diffusion_factor"]
    th = summary["theory"]
    kn = summary["knudsen"]
    win = summary["window"]["z"]
    cfg = summary["config"]
    table = Table(title=f"granmix dsmc segregation: {sum(summary['species_counts'])} "
                        f"particles, H = {cfg['height']:g}, walls "
                        f"{cfg['wall_temperatures'][0]:g}/{cfg['wall_temperatures'][1]:g}, "
                        f"{summary['run_length']['blocks']} blocks"
                        + (f", thermostat T = {cfg['thermostat_temperature']:g}"
                           if cfg.get("thermostat_temperature") is not None else ""))
    for col in ("quantity", "value"):
        table.add_column(col)
    shown = _fmt(lam["value"], lam["error"]) if lam["valid"] else \
        f"{_fmt(lam['value'])} (not a result)"
    grav = summary.get("gravity")
    table.add_row("-dln(n1/n2)/dlnT (not Lambda)" if "gravity" in summary
                  else "Lambda (DSMC)", shown)
    if lam["valid"]:
        table.add_row("error widened for block correlation",
                      f"x{lam['factor']:.3g} (lag-1 {lam['lag1_correlation_corrected']:.2f}"
                      f", at least {lam['lag1_correlation_floor']:.2f})")
    for key, name in (("first_sonine", "Lambda[1]"), ("second_sonine", "Lambda[2]"),
                      (f"order_{th.get('sonine_order')}", f"Lambda[{th.get('sonine_order')}]"),
                      ("converged", "Lambda (converged solution)")):
        if key in th:
            table.add_row(name, _fmt(th[key]))
    table.add_row("regime", summary["regime"])
    if grav:
        sl = grav["slope_ln_n1_over_n2"]
        table.add_row("gravity g (m g H/T)", f"{grav['gravity']:g} "
                                             f"({_fmt(grav['barometric_number'])})")
        table.add_row("d ln(n1/n2)/dz DSMC", _fmt(sl["value"], sl["error"]))
        table.add_row("rises", grav["rises"])
        for key, name in (("converged", "converged solution"),
                          ("second_sonine", "second Sonine")):
            pr = grav["predicted_slope"].get(key)
            if pr:
                table.add_row(f"predicted slope ({name})",
                              f"{_fmt(pr['value'], pr['error'])} ({pr['rises']}; "
                              f"{pr['deviation_in_errors']:+.1f} errors)")
        g0 = grav.get("zero_gravity_criterion")
        if g0:
            table.add_row("g = 0 criterion (sign of Lambda)",
                          f"{g0['paper_regime']}: {g0['rises']}"
                          + (" (reversed by gravity)" if g0["reversed_by_gravity"] else ""))
    table.add_row("bulk x1", _fmt(summary["mole_fraction_bulk"]))
    tr = summary["temperature_range_bulk"] or [math.nan, math.nan]
    table.add_row("bulk T range", f"{_fmt(tr[0])} – {_fmt(tr[1])}")
    table.add_row("window z", f"{win[0]:.3g} – {win[1]:.3g} ({summary['window']['bins']} bins)")
    table.add_row("Knudsen max (T, x1)", f"{_fmt(kn.get('temperature_max'))}, "
                                         f"{_fmt(kn.get('mole_fraction_max'))}")
    Console(stderr=False).print(table)


for _name in COMMANDS:
    dsmc.add_command(_make_command(_name))
dsmc.add_command(segregation)
dsmc.add_command(segregation_map)
