"""``lce init SCENE``: print an annotated case file to start from."""

from __future__ import annotations

import click

from lce_cli.cli.errors import UserError


@click.command("init", short_help="Print an annotated case for a scene.")
@click.argument("scene", metavar="SCENE")
def init_command(scene: str) -> None:
    """Print an annotated case for SCENE (cuboid, microvalve, wrinkling, bilayer, mesh).

    Redirect it to a file and edit: lce init microvalve > valve.yaml. The mesh template is
    written for the microvalve's beam as a mesh file (valve.msh next to the case); put your
    mesh and its region names in.
    """
    from lce_cli.config import CaseError, case_template  # lazily: `lce --version` stays light

    try:
        click.echo(case_template(scene), nl=False)
    except CaseError as error:
        raise UserError(str(error)) from None
