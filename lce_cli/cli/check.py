"""``lce check CASE``: validate a case without running it."""

from __future__ import annotations

import click

from lce_cli.cli.errors import UserError
from lce_cli.cli.options import set_option


@click.command("check", short_help="Validate a case without running it.")
@click.argument("case_path", metavar="CASE")
@set_option
def check_command(case_path: str, overrides: tuple[str, ...]) -> None:
    """Validate CASE (units, ranges, keys) and exit 0 if it can be run, 2 if not.

    For scene mesh the mesh file is read too: every region the case names must be in it, and
    every volume region must have a material.
    """
    from lce_cli.config import CaseError, load_case  # lazily: `lce --version` stays light

    try:
        case = load_case(case_path, list(overrides))
    except CaseError as error:
        raise UserError(str(error)) from None
    for warning in case.warnings:
        click.echo(f"lce: warning: {warning}", err=True)
    click.echo(f"{case_path}: ok (scene {case.scene}, model {case.model})")
    if case.scene == "mesh":
        click.echo(f"  {mesh_summary(case.geometry.mesh_path)}")


def mesh_summary(path) -> str:
    """One line on a scene mesh's file: elements and the regions the case may name."""
    from lce_cli.mesh_input import describe_mesh

    mesh = describe_mesh(path)  # cached: load_case has read it
    size = (f"{mesh.elements} {mesh.element_type} elements" if mesh.elements is not None
            else "meshed when run")
    interfaces = f"; interfaces: {', '.join(mesh.interfaces)}" if mesh.interfaces else ""
    return (f"{path.name}: {mesh.dimension}D, {size}; volumes: {', '.join(mesh.volumes)}; "
            f"surfaces: {', '.join(mesh.surfaces)}{interfaces}")
