"""``lce plot OUT``: re-draw the plots of a finished (or interrupted) run."""

from __future__ import annotations

from pathlib import Path

import click

from lce_cli.cli.errors import UserError


def incomplete_note(out_dir: Path) -> str | None:
    """Why the plots of ``out_dir`` show a partial run (no summary, or not ok), or None."""
    import json

    try:
        summary = json.loads((out_dir / "summary.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        summary = None
    status = summary.get("status") if isinstance(summary, dict) else None
    if status in ("ok", "warning"):
        return None
    reached = (summary or {}).get("reached") or {}
    where = (f" at {reached['temperature']:.4g} °C" if isinstance(reached.get("temperature"),
                                                                 (int, float)) else "")
    if status is None:
        state = "has no readable summary.json (killed?)"
    elif status == "running":
        state = "is still running, or was killed"
    else:
        state = f"stopped{where} ({status})"
    return f"{out_dir}: the run {state}; the plots show only the steps written so far"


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
    note = incomplete_note(out_dir)
    if note:
        click.echo(f"lce: warning: {note}", err=True)
    from lce_cli.post.plots import draw

    for path in draw(out_dir):
        click.echo(str(path))
