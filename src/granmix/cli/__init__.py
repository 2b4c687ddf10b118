"""Command-line interface: the ``granmix`` program (``[project.scripts]``, ``python -m granmix``).

One module per command, each only parsing options and calling the library function that does
the work: ``cli/coefficients.py`` (:func:`granmix.tables.coefficient_rows`),
``cli/convergence.py`` (:func:`granmix.convergence.convergence_table`),
``cli/hcs.py`` (:func:`granmix.figures.hcs.write_hcs_distributions`),
``cli/segregation.py`` (:func:`granmix.tables.segregation_rows`,
:func:`granmix.figures.phase.write_phase_diagram`), ``cli/reproduce.py``
(:func:`granmix.figures.reproduce.reproduce`) and the ``dsmc`` group ``cli/dsmc.py``
(:mod:`granmix.dsmc.study`); shared options and the output writer are in ``cli/options.py``.

``main(argv=None) -> int`` parses and runs every command and is the one error path: no
traceback reaches the user (unless ``granmix --debug ...``). Every failure is one line
``error: ...`` on stderr and an exit status:

* 2: bad input or environment: a bad option or parameter, memory exhausted (MemoryError), a
  file that cannot be written or read (the path and the reason, e.g. ``error: cannot write
  results/x.json: Permission denied``; full disk, missing or read-only folder), a checkpoint
  of another run (damaged run files are recomputed, :mod:`granmix.dsmc.study`);
* 3: a DSMC run that finished but is not converged;
* 130: interrupted (Ctrl-C; an interrupted write leaves the old file as it was);
* 1: anything else, a bug: ``error: internal error (<type>: <message>); rerun with --debug
  for the traceback``.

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

import errno
import os
import sys
from collections.abc import Sequence

import click

from .. import __version__
from ..io import WriteError
from ..mixture import ParameterError
from .coefficients import coefficients
from .convergence import convergence
from .dsmc import dsmc
from .hcs import hcs
from .reproduce import reproduce
from .segregation import segregation

__all__ = ["main", "cli"]


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="granmix")
@click.option("--debug", is_flag=True,
              help="Let the Python traceback of an error through (for bug reports).")
@click.pass_context
def cli(ctx: click.Context, debug: bool) -> None:
    """granmix: kinetic theory and DSMC of diffusion in dilute granular binary mixtures."""
    if isinstance(ctx.obj, dict):
        ctx.obj["debug"] = debug


for _command in (coefficients, convergence, dsmc, hcs, reproduce, segregation):
    cli.add_command(_command)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; return the exit status (0 ok, 1 internal error, 2 bad input or
    environment, 3 a DSMC run that is not converged, 130 interrupted)."""
    args = list(sys.argv[1:] if argv is None else argv)
    no_args = getattr(click.exceptions, "NoArgsIsHelpError", None)
    state = {"debug": False}
    try:
        # standalone_mode=False: a command's ctx.exit(code) comes back as the return value
        rv = cli.main(args=args, prog_name="granmix", standalone_mode=False, obj=state)
    except click.UsageError as exc:
        if no_args is not None and isinstance(exc, no_args):
            click.echo(cli.get_help(click.Context(cli, info_name="granmix")))
            return 0
        return _fail(exc.format_message(), 2)
    except click.ClickException as exc:
        return _fail(exc.format_message(), 2)
    except ParameterError as exc:
        return _fail(str(exc), 2)
    except (click.exceptions.Abort, KeyboardInterrupt):
        return _fail("interrupted", 130)
    except click.exceptions.Exit as exc:
        return int(exc.exit_code or 0)
    except Exception as exc:
        if state["debug"]:
            raise
        return _fail(*_describe(exc))
    return rv if isinstance(rv, int) else 0


def _fail(message: str, code: int) -> int:
    message = " ".join(str(message).split())  # one line, whatever the exception carried
    try:
        click.echo(f"error: {message}", err=True)
    except OSError:  # standard error itself is gone
        pass
    return code


def _describe(exc: Exception) -> tuple[str, int]:
    """The one-line message and exit status of an exception that no command handled."""
    if isinstance(exc, MemoryError):
        detail = str(exc) or "no detail"
        return (f"out of memory ({detail}); use a smaller grid, fewer particles or a lower "
                "order", 2)
    if isinstance(exc, WriteError):
        return str(exc), 2
    if isinstance(exc, OSError):
        reason = exc.strerror or str(exc) or type(exc).__name__
        if exc.errno == errno.ENOSPC:
            reason = "No space left on device"
        if exc.filename is not None:
            return f"cannot access {os.fsdecode(exc.filename)}: {reason}", 2
        return reason, 2
    return (f"internal error ({type(exc).__name__}: {exc}); rerun with --debug for the "
            "traceback", 1)
