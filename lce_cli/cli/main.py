"""The ``lce`` command group and the console entry point.

The CLI only parses arguments and calls one library function per command (see
docs/internals.md). Every user error leaves as one ``lce: error: ...`` line on stderr with
status 2, including click's own usage errors, which would otherwise print a multi-line usage
block.
"""

from __future__ import annotations

import gc
import logging
import sys
from collections.abc import Sequence
from typing import Any

import click

from lce_cli import __version__
from lce_cli.cli.check import check_command
from lce_cli.cli.errors import USER_ERROR, UserError
from lce_cli.cli.fit import fit_command
from lce_cli.cli.init import init_command
from lce_cli.cli.plot import plot_command
from lce_cli.cli.run import run_command
from lce_cli.cli.sweep import sweep_command
from lce_cli.cli.target import target_command

LOG_LEVELS = ("debug", "info", "warning", "error")


class LceGroup(click.Group):
    """A group whose usage errors are one line (``lce: error: ...``, status 2), like ours."""

    def main(self, *args: Any, standalone_mode: bool = True, **kwargs: Any) -> Any:
        if not standalone_mode:
            return super().main(*args, standalone_mode=False, **kwargs)
        try:
            result = super().main(*args, standalone_mode=False, **kwargs)
        except click.exceptions.UsageError as error:
            hint = ""
            if error.ctx is not None:
                hint = f" (see '{error.ctx.command_path} --help')"
            click.echo(f"lce: error: {error.format_message()}{hint}", err=True)
            sys.exit(USER_ERROR)
        except click.ClickException as error:
            error.show()
            sys.exit(error.exit_code)
        except (click.exceptions.Abort, KeyboardInterrupt):  # Ctrl-C outside a run's guard
            click.echo("lce: interrupted", err=True)
            sys.exit(130)
        sys.exit(result if isinstance(result, int) else 0)


@click.group("lce", cls=LceGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "--version", prog_name="lce", message="%(prog)s %(version)s")
@click.option(
    "--log-level",
    type=click.Choice(LOG_LEVELS, case_sensitive=False),
    default="warning",
    show_default=True,
    help="How much the library logs to stderr.",
)
def lce(log_level: str) -> None:
    """Finite-element buckling, wrinkling and contact of constrained liquid crystal elastomers.

    Start with `lce init microvalve > valve.yaml`, then `lce check valve.yaml` and
    `lce run valve.yaml`.
    """
    logging.basicConfig(
        level=getattr(logging, log_level.upper()),
        format="lce: %(levelname)s: %(name)s: %(message)s",
        force=True,
    )
    from lce_cli.forms.parallel import assembly_threads

    try:  # the environment the library reads, judged before any work starts
        assembly_threads()
    except ValueError as error:
        raise UserError(str(error)) from None


lce.add_command(init_command)
lce.add_command(check_command)
lce.add_command(run_command)
lce.add_command(plot_command)
lce.add_command(sweep_command)
lce.add_command(fit_command)
lce.add_command(target_command)


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point: run ``lce`` with ``argv`` (default sys.argv[1:]), return the status."""
    try:
        lce.main(args=list(argv) if argv is not None else None, prog_name="lce")
    except SystemExit as exit_:
        code = exit_.code
        return code if isinstance(code, int) else (0 if code is None else 1)
    return 0


def console() -> None:
    """The ``lce`` executable: :func:`main`, then the interpreter's exit without its final
    garbage-collection passes over everything the command left (``gc.freeze``).

    Why: the interpreter's exit collects garbage several times over every object still alive
    (NumPy, SciPy, scikit-fem, pydantic and the run's own: a few hundred thousand) before it
    frees the modules: 0.10-0.20 s of every ``lce run`` (measured from the last line of the
    command to the end of the process, 3 runs each: 0.10-0.20 s against 0.04 s frozen).  The
    process ends right after, so nothing is lost: the atexit handlers (HDF5's, the PARDISO
    handles' release, logging's) still run, and the memory goes back with the process.  Only
    the executable does this; :func:`main` called in a longer-lived process (the tests, a
    notebook) collects as usual."""
    status = main()
    gc.freeze()
    sys.exit(status)


if __name__ == "__main__":
    console()
