"""Command-line interface: the ``granmix`` program (``[project.scripts]``, ``python -m granmix``).

One module per command, each only parsing options and calling the library function that does
the work: :mod:`.coefficients` (:func:`granmix.tables.coefficient_rows`), :mod:`.convergence`
(:func:`granmix.convergence.convergence_table`), :mod:`.segregation`
(:func:`granmix.tables.segregation_rows`, :func:`granmix.figures.phase.write_phase_diagram`),
:mod:`.reproduce` (:func:`granmix.figures.reproduce.reproduce`) and the ``dsmc`` group
:mod:`.dsmc` (:mod:`granmix.dsmc.study`); shared options and the output writer are in
:mod:`.options`.

``main(argv=None) -> int`` parses and runs every command; errors of any command print one line
``error: ...`` on stderr and return exit code 2 (no traceback); a DSMC run that is not
converged returns 3, an interrupted one 130.

Output field names of ``coefficients --format json|csv`` are stable (scripts parse them) and
documented in the README:
``dimension, mole_fraction, mass_ratio, diameter_ratio, alpha_11, alpha_22, alpha_12,
temperature_ratio, zeta_star`` and, per Sonine order N in {1, 2},
``D_star_N, D_p_star_N, D_prime_star_N, Lambda_N, flags_N``; with
``--reference hcs-cumulants`` also ``a2_1, a2_2`` (the HCS fourth cumulants; temperature_ratio
and zeta_star are then those of the HCS with cumulants). ``--columns`` selects fields by these
names; ``--format table`` (default) fits in 100 columns, ``--format wide`` is one table.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

import click

from .. import __version__
from ..mixture import ParameterError
from .coefficients import coefficients
from .convergence import convergence
from .dsmc import dsmc
from .reproduce import reproduce
from .segregation import segregation

__all__ = ["main", "cli"]


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="granmix")
def cli() -> None:
    """granmix: kinetic theory and DSMC of diffusion in dilute granular binary mixtures."""


for _command in (coefficients, convergence, dsmc, reproduce, segregation):
    cli.add_command(_command)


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
    except (click.exceptions.Abort, KeyboardInterrupt):
        click.echo("error: interrupted", err=True)
        return 130
    except click.exceptions.Exit as exc:
        return int(exc.exit_code or 0)
    return rv if isinstance(rv, int) else 0
