"""Command-line interface: ``granmix coefficients`` and the other commands.

``main(argv=None) -> int`` parses and runs; errors print one line ``error: ...`` on stderr and
return exit code 2 (no traceback). ``python -m granmix`` is the same program.

Output field names of ``coefficients --format json|csv`` are stable (scripts parse them) and
documented in the README:
``dimension, mole_fraction, mass_ratio, diameter_ratio, alpha_11, alpha_22, alpha_12,
temperature_ratio, zeta_star`` and, per Sonine order N in {1, 2},
``D_star_N, D_p_star_N, D_prime_star_N, Lambda_N, flags_N``; with
``--reference hcs-cumulants`` also ``a2_1, a2_2`` (the HCS fourth cumulants; temperature_ratio
and zeta_star are then those of the HCS with cumulants).
"""

from __future__ import annotations

import io
import sys
import warnings
from collections.abc import Callable, Sequence

import click
import numpy as np

from . import __version__
from .cli_options import (
    mixture_from_options,
    mixture_options,
    reference_keyword,
    reference_option,
    write_rows,
)
from .mixture import ParameterError

__all__ = ["main", "cli"]


# ---------------------------------------------------------------------------- commands
@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="granmix")
def cli() -> None:
    """granmix: kinetic theory and DSMC of diffusion in dilute granular binary mixtures."""


@cli.command()
@mixture_options
@click.option("--order", default="both", show_default=True,
              help="Sonine approximation(s): 1, 2, both (= 1,2), or a list of orders N such as "
                   "1,2,3,4 (N >= 3 by exact quadrature: about 10 ms per point at N = 4, "
                   "40 ms with --reference hcs-cumulants)")
@reference_option
@click.option("--format", "fmt", type=click.Choice(["table", "json", "csv"]), default="table",
              show_default=True, help="output format")
@click.option("--output", "-o", type=click.Path(dir_okay=False, writable=True), default=None,
              help="write to this file instead of standard output")
def coefficients(order: str, reference: str, fmt: str, output: str | None, **options) -> None:
    """Reduced diffusion coefficients D*, Dp*, D'* and Lambda (eqs. 3.23-3.27, a28-a31, 6.3).

    Every mixture option takes one value, a list (0.5,0.7) or a range (0.5:1:6); the grid of
    all combinations is evaluated, one row per point.

    \b
    Example:
      granmix coefficients --dimension 3 --mole-fraction 0.2 --mass-ratio 4 --alpha 0.5:1:6
    """
    from .theory.collision import collision_frequencies
    from .theory.diffusion import diffusion_coefficients
    from .theory.hcs import homogeneous_cooling_state

    mix = mixture_from_options(options)
    orders = _parse_orders(order)
    ref = reference_keyword(reference)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", RuntimeWarning)
        hints = {}
        if ref == "maxwellian":  # solve the HCS once for all orders
            h = homogeneous_cooling_state(mix)
            hints = dict(hcs=h, frequencies=collision_frequencies(mix, h.temperature_ratio))
        results = {o: diffusion_coefficients(mix, o, reference=ref, **hints) for o in orders}
    hcs = results[orders[0]].hcs
    for w in caught:
        click.echo(f"warning: {w.message}", err=True)
    cols: dict[str, np.ndarray] = {k: v for k, v in mix.as_dict().items()}
    cols["temperature_ratio"] = hcs.temperature_ratio
    cols["zeta_star"] = hcs.zeta_star
    if ref != "maxwellian":
        cols["a2_1"] = hcs.a2_1
        cols["a2_2"] = hcs.a2_2
    for o, r in results.items():
        cols[f"D_star_{o}"] = r.D_star
        cols[f"D_p_star_{o}"] = r.D_p_star
        cols[f"D_prime_star_{o}"] = r.D_prime_star
        cols[f"Lambda_{o}"] = r.thermal_diffusion_factor
        cols[f"flags_{o}"] = r.flags
    n = mix.size
    rows = [{k: (np.asarray(v).reshape(-1)[i] if np.ndim(v) else v) for k, v in cols.items()}
            for i in range(n)]
    for r in rows:
        for k in ["dimension"] + [f"flags_{o}" for o in orders]:
            r[k] = int(r[k])
    title = ("granmix: reduced diffusion coefficients (first [1] and second [2] Sonine)"
             if ref == "maxwellian" else "granmix: reduced diffusion coefficients, Sonine [N] "
             "around the HCS reference with fourth cumulants")
    if output:
        _atomic_write(output, lambda s: write_rows(rows, fmt, s, title))
        click.echo(f"wrote {n} row(s) to {output}", err=True)
    else:
        write_rows(rows, fmt, sys.stdout, title)


def _parse_orders(text: str) -> tuple[int, ...]:
    if text.strip() == "both":
        return (1, 2)
    try:
        orders = tuple(int(v) for v in text.split(","))
    except ValueError:
        orders = ()
    if not orders or min(orders) < 1 or len(set(orders)) != len(orders):
        raise click.BadParameter(f"--order must be 'both' or distinct integers >= 1 such as "
                                 f"1,2,3, got {text!r}")
    return orders


def _atomic_write(path: str, writer: Callable[[io.TextIOBase], None]) -> None:
    from .io import atomic_write_text

    buf = io.StringIO()
    writer(buf)
    atomic_write_text(path, buf.getvalue())


def _register_optional_commands() -> None:
    """Attach the command groups of other subpackages (DSMC, figures) when present."""
    for module, names in (("granmix.dsmc.cli", ("dsmc",)),
                          ("granmix.figures.cli", ("reproduce_command", "segregation_command")),
                          ("granmix.convergence_cli", ("convergence_command",))):
        try:
            mod = __import__(module, fromlist=list(names))
        except ModuleNotFoundError as exc:
            if exc.name and module.startswith(exc.name):
                continue
            raise
        for name in names:
            cmd = getattr(mod, name)
            cli.add_command(cmd)


_register_optional_commands()


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; return the exit status (0 ok, 2 bad input, 3 a DSMC run that is not
    converged, 130 interrupted)."""
    args = list(sys.argv[1:] if argv is None else argv)
    no_args = getattr(click.exceptions, "NoArgsIsHelpError", None)
    try:
        # standalone_mode=False: a command's ctx.exit(code) comes back as the return value
        rv = cli.main(args=args, prog_name="granmix", standalone_mode=False)
    except click.UsageError as exc:
        if no_args is not None and isinstance(exc, no_args):
            click.echo(cli.get_help(click.Context(cli, info_name="granmix")))
            return 0
        click.echo(f"error: {exc.format_message()}", err=True)
        return 2
    except click.ClickException as exc:
        click.echo(f"error: {exc.format_message()}", err=True)
        return 2
    except ParameterError as exc:
        click.echo(f"error: {exc}", err=True)
        return 2
    except click.exceptions.Abort:
        click.echo("error: interrupted", err=True)
        return 130
    except KeyboardInterrupt:
        click.echo("error: interrupted", err=True)
        return 130
    except click.exceptions.Exit as exc:
        return int(exc.exit_code or 0)
    return rv if isinstance(rv, int) else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
