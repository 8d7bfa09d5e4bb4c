"""``lce sweep CASE --param KEY --values V1,V2,...``: a grid of runs, one process per point."""

from __future__ import annotations

from pathlib import Path

import click

from lce_cli.cli.errors import NUMERICAL_FAILURE, Interrupted, UserError
from lce_cli.cli.options import set_option


class PointsFailed(UserError):
    """Some points of a valid sweep failed; printed as ``lce: failed: ...``, status 1."""

    exit_code = NUMERICAL_FAILURE
    label = "failed"


def default_out_dir(case_path: str) -> Path:
    """``out/<case file stem>_sweep``."""
    return Path("out") / f"{Path(case_path).stem}_sweep"


@click.command("sweep", short_help="Run a case over a grid of parameter values.")
@click.argument("case_path", metavar="CASE")
@click.option("--param", "keys", metavar="KEY.PATH", multiple=True,
              help="Case key to vary, e.g. film.thickness; repeat (with --values) for a grid.")
@click.option("--values", "value_lists", metavar="V1,V2,...", multiple=True,
              help="Comma-separated values of the preceding --param, as in a case file "
                   "(100nm,200nm); brackets keep lists together ([1,0,0],[0,0,1]).")
@click.option("-o", "--out", metavar="OUT", default=None,
              help="Output directory [default: out/<CASE file stem>_sweep].")
@set_option
@click.option("--workers", type=click.IntRange(min=1), default=1, show_default=True,
              help="Points run at the same time, each in its own process.")
@click.option("--executor", type=click.Choice(["process", "dask"]), default="process",
              show_default=True,
              help="process: this machine; dask: a dask.distributed cluster (--scheduler).")
@click.option("--scheduler", metavar="ADDRESS", default=None,
              help="dask scheduler address, e.g. tcp://10.0.0.1:8786 (with --executor dask).")
@click.option("--resume", is_flag=True,
              help="Skip points whose folder already has a summary.json with status ok.")
@click.option("--plot", "plot", metavar="NAME[,NAME]", multiple=True,
              help="After the sweep, plot these summary quantities against the first --param.")
@click.option("--quiet", is_flag=True, help="No progress output on stderr.")
def sweep_command(case_path: str, keys: tuple[str, ...], value_lists: tuple[str, ...],
                  out: str | None, overrides: tuple[str, ...], workers: int, executor: str,
                  scheduler: str | None, resume: bool, plot: tuple[str, ...],
                  quiet: bool) -> None:
    """Run CASE at every combination of the --param/--values pairs.

    Each point writes OUT/point_<i>_<key>=<value>/; OUT/sweep.csv and OUT/sweep.json collect
    every point and are rewritten after each one. Exit status 0 if every point is ok, 1 if some
    failed (they are listed), 2 for a bad command line or case (nothing is run).
    """
    if not keys:
        raise UserError("give at least one --param KEY.PATH --values V1,V2,...")
    if len(keys) != len(value_lists):
        raise UserError(f"--param and --values come in pairs: got {len(keys)} --param and "
                        f"{len(value_lists)} --values")
    from lce_cli.config import CaseError  # lazily: `lce --version` stays light
    from lce_cli.sweep import SweepError, run_sweep, split_values

    params = [(key, split_values(values)) for key, values in zip(keys, value_lists, strict=True)]
    out_dir = Path(out) if out else default_out_dir(case_path)
    try:
        result = run_sweep(case_path, params, out=out_dir, overrides=list(overrides),
                           workers=workers, executor=executor, scheduler=scheduler,
                           resume=resume, quiet=quiet, plot=list(plot) or None)
    except (CaseError, SweepError) as error:
        raise UserError(str(error)) from None
    except KeyboardInterrupt:  # Ctrl-C or SIGTERM: the running points have been stopped
        raise Interrupted(f"the completed points are in {out_dir / 'sweep.csv'} "
                          "(add --resume to continue)") from None

    for warning in result.warnings:
        click.echo(f"lce: warning: {warning}", err=True)
    for path in result.plots:
        click.echo(str(path))
    ok, total = len(result.ok), result.total
    click.echo(f"{ok} of {total} points ok; results in {out_dir / 'sweep.csv'}")
    failed = result.failed
    if failed:
        for point in failed:
            first_line = (str(point["error"] or "").splitlines() or [""])[0]
            click.echo(f"lce: {point['folder']}: {first_line}", err=True)
        raise PointsFailed(f"{len(failed)} of {total} points failed; "
                           f"see {out_dir / 'sweep.csv'}")
