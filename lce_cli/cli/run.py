"""``lce run CASE``: validate, solve, write results, print the headline quantities."""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import click

from lce_cli.cli.errors import Interrupted, NumericalFailure, UserError, solver_error_class
from lce_cli.cli.options import set_option

DIMENSIONLESS_UNITS = {"1", "-", "dimensionless"}
UNTIL_STAGES = ("critical",)


def until_overrides(overrides: tuple[str, ...], until: str | None) -> list[str]:
    """The ``--set`` overrides plus the one ``--until`` stands for (last, so it wins):
    ``--until critical`` is ``--set analysis.stop_after=critical``."""
    extra = [f"analysis.stop_after={until}"] if until else []
    return list(overrides) + extra


def default_out_dir(case_path: str) -> Path:
    """``out/<case file stem>``: runs of different cases do not overwrite each other."""
    return Path("out") / Path(case_path).stem


def _value_and_unit(name: str, entry: Any, units: Mapping[str, str]) -> tuple[Any, str]:
    """Accept ``{"value": v, "unit": u}``, ``(v, u)`` or bare ``v`` (unit in summary["units"])."""
    if isinstance(entry, Mapping) and "value" in entry:
        return entry["value"], str(entry.get("unit", "") or "")
    if isinstance(entry, (list, tuple)) and len(entry) == 2 and isinstance(entry[1], str):
        return entry[0], entry[1]
    return entry, str(units.get(name, "") or "")


def _format_value(value: Any) -> str:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return str(value)
    return "nan" if math.isnan(value) else f"{value:.6g}"


def quantities_table(summary: Mapping[str, Any]) -> list[str]:
    """``name = value unit`` lines for summary["quantities"], names aligned."""
    quantities = summary.get("quantities") or {}
    units = summary.get("units") or {}
    if not isinstance(quantities, Mapping) or not quantities:
        return []
    width = max(len(str(name)) for name in quantities)
    lines = []
    for name, entry in quantities.items():
        value, unit = _value_and_unit(str(name), entry, units)
        unit = "" if unit in DIMENSIONLESS_UNITS else unit
        lines.append(f"  {str(name).ljust(width)} = {_format_value(value)} {unit}".rstrip())
    return lines


def print_warning(message: str) -> None:
    """A warning of the run as one ``lce: warning: ...`` line on stderr (no source line)."""
    click.echo(f"lce: warning: {message}", err=True)


@click.command("run", short_help="Solve a case and write its results.")
@click.argument("case_path", metavar="CASE")
@click.option(
    "-o",
    "--out",
    metavar="OUT",
    default=None,
    help="Output directory [default: out/<CASE file stem>].",
)
@set_option
@click.option("--quiet", is_flag=True, help="No progress output, only the final table.")
@click.option("--resume", is_flag=True,
              help="Continue an interrupted or killed run in OUT from its last checkpoint.")
@click.option("--until", "until", type=click.Choice(UNTIL_STAGES), default=None,
              help="Stop after this stage: 'critical' writes the summary once T_critical "
                   "(every symmetry class) and its error estimate are known "
                   "(sets analysis.stop_after).")
def run_command(case_path: str, out: str | None, overrides: tuple[str, ...], quiet: bool,
                resume: bool, until: str | None) -> None:
    """Run CASE: equilibrium path, stability, results in OUT (summary.json, results.h5, plots).

    The run owns OUT: a second run into the same folder is refused while this one writes,
    and the files of an earlier run there (its summary, results and plots) are replaced.
    Ctrl-C or SIGTERM finishes the current step, writes summary.json with status
    "interrupted" and exits 130 / 143; --resume continues from there.
    """
    from lce_cli.config import CaseError, load_case  # lazily: `lce --version` stays light

    override_list = until_overrides(overrides, until)
    # Validate before importing the numerical stack, so a typo costs milliseconds, not a solve.
    try:
        load_case(case_path, override_list)
    except CaseError as error:
        raise UserError(str(error)) from None
    out_dir = Path(out) if out else default_out_dir(case_path)

    from lce_cli.pipeline import RunInterrupted, run_case
    from lce_cli.results.folder import OutputFolderError

    solver_error = solver_error_class()
    try:
        summary = run_case(case_path, out=out_dir, overrides=override_list, quiet=quiet,
                           on_warning=print_warning, resume=resume)
    except (CaseError, OutputFolderError) as error:
        raise UserError(str(error)) from None
    except RunInterrupted as error:
        how = error.resume_command or f"lce run {case_path} -o {out_dir} --resume"
        raise Interrupted(f"by {error.signal_name}; results so far are in {out_dir}; "
                          f"continue with: {how}",
                          error.exit_code) from None
    except NotImplementedError as error:  # a scene or option not built yet: say so, no traceback
        raise UserError(str(error)) from None
    except solver_error as error:
        raise NumericalFailure(f"{error}; results so far are in {out_dir}") from None
    except KeyboardInterrupt:
        raise Interrupted(f"interrupted; results so far are in {out_dir}") from None

    lines = quantities_table(summary or {})
    if lines:
        click.echo("\n".join(lines))
    for note in (summary or {}).get("notes") or []:
        click.echo(f"note: {note}")
    timing = (summary or {}).get("timing") or {}
    if timing.get("total") is not None:
        peak = timing.get("peak_memory_bytes")
        click.echo(f"time {timing['total']:.1f} s (assembly {timing.get('assembly', 0):.1f} s,"
                   f" linear solves {timing.get('solve', 0):.1f} s)"
                   + (f", peak memory {peak / 2**30:.2f} GiB" if peak else ""))
    click.echo(f"results in {out_dir}")
    if (summary or {}).get("status") == "warning":
        # the run finished but one of its own checks failed: say which, one line each
        for reason in summary.get("reasons") or ["see checks in summary.json"]:
            click.echo(f"lce: warning: {reason}", err=True)
        click.echo(f"lce: warning: status warning ({out_dir / 'summary.json'}: checks)",
                   err=True)
