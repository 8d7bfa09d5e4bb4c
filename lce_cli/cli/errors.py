"""How the CLI reports failures: one line on stderr, a status that tells what kind of failure.

Status 2 is a user error (bad case, bad arguments, missing files): the message says what to fix
and no traceback is shown. Status 1 is a numerical failure of a valid case: the solver could not
continue, and whatever was computed so far has been written.
"""

from __future__ import annotations

import typing

import click

USER_ERROR = 2
NUMERICAL_FAILURE = 1


class UserError(click.ClickException):
    """A mistake in what the user asked for; printed as ``lce: error: <message>``, status 2."""

    exit_code = USER_ERROR
    label = "error"

    def show(self, file: typing.IO[str] | None = None) -> None:
        click.echo(f"lce: {self.label}: {self.format_message()}", err=True)


class NumericalFailure(UserError):
    """The solver gave up on a valid case; printed as ``lce: numerical failure: ...``, status 1."""

    exit_code = NUMERICAL_FAILURE
    label = "numerical failure"


class Interrupted(UserError):
    """SIGINT/SIGTERM stopped a run after its current step; ``lce: interrupted: ...``, status
    128 + the signal number (130 for Ctrl-C, 143 for SIGTERM), as a shell reports it."""

    label = "interrupted"

    def __init__(self, message: str, exit_code: int = 130) -> None:
        super().__init__(message)
        self.exit_code = exit_code


def solver_error_class() -> type[Exception]:
    """``lce_cli.solver.errors.SolverError``, or a placeholder that nothing raises.

    Imported lazily and defensively: the solver package is developed alongside the CLI, and a
    broken or missing solver must not stop ``lce check`` or ``lce init`` from working.
    """
    try:
        from lce_cli.solver.errors import SolverError
    except Exception:  # ImportError, or any error while the solver package is in flux

        class SolverError(Exception):
            """Placeholder until lce_cli.solver.errors exists."""

    return SolverError
