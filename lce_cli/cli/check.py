"""``lce check CASE``: validate a case without running it."""

from __future__ import annotations

import click

from lce_cli.cli.errors import UserError
from lce_cli.cli.options import set_option


@click.command("check", short_help="Validate a case without running it.")
@click.argument("case_path", metavar="CASE")
@set_option
def check_command(case_path: str, overrides: tuple[str, ...]) -> None:
    """Validate CASE (units, ranges, keys) and exit 0 if it can be run, 2 if not."""
    from lce_cli.config import CaseError, load_case  # lazily: `lce --version` stays light

    try:
        case = load_case(case_path, list(overrides))
    except CaseError as error:
        raise UserError(str(error)) from None
    for warning in case.warnings:
        click.echo(f"lce: warning: {warning}", err=True)
    click.echo(f"{case_path}: ok (scene {case.scene}, model {case.model})")
