"""``lce init SCENE``: print an annotated case file to start from."""

from __future__ import annotations

import click

from lce_cli.cli.errors import UserError


@click.command("init", short_help="Print an annotated case for a scene.")
@click.argument("scene", metavar="SCENE")
def init_command(scene: str) -> None:
    """Print an annotated case for SCENE (cuboid, microvalve, wrinkling, bilayer) to stdout.

    Redirect it to a file and edit: lce init microvalve > valve.yaml
    """
    from lce_cli.config import CaseError, case_template  # lazily: `lce --version` stays light

    try:
        click.echo(case_template(scene), nl=False)
    except CaseError as error:
        raise UserError(str(error)) from None
