"""``lce plot OUT``: re-draw the plots of a finished (or interrupted) run."""

from __future__ import annotations

from pathlib import Path

import click

from lce_cli.cli.errors import UserError


@click.command("plot", short_help="Re-draw the plots of a run.")
@click.argument("out", metavar="OUT")
def plot_command(out: str) -> None:
    """Re-draw the scene's plots from OUT/results.h5 and list the files written."""
    out_dir = Path(out)
    if not out_dir.is_dir():
        raise UserError(f"{out}: no such output directory; run `lce run CASE -o {out}` first")
    if not (out_dir / "results.h5").is_file():
        raise UserError(
            f"{out}: no results.h5 in this directory; run `lce run CASE -o {out}` first"
        )
    from lce_cli.post.plots import draw

    for path in draw(out_dir):
        click.echo(str(path))
