"""``lce fit curve DATA.csv`` and ``lce fit film CASE --wavelength W``: material parameters
from measurements (library: :func:`lce_cli.fit.fit_curve`, :func:`lce_cli.fit.fit_film`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from lce_cli.cli.errors import Interrupted, NumericalFailure, UserError, solver_error_class
from lce_cli.cli.options import set_option


def print_parameters(result: Any, out: Path) -> None:
    """``name = value [low, high] unit`` per parameter, then where the files are."""
    width = max(len(name) for name in result.parameters)
    for name, entry in result.parameters.items():
        low, high = entry["interval"]
        unit = "" if entry.get("unit") in ("1", "", None) else f" {entry['unit']}"
        click.echo(f"  {name.ljust(width)} = {entry['value']:.6g}{unit}   "
                   f"95 % [{low:.6g}, {high:.6g}]")
    for note in result.record.get("notes", []):
        click.echo(f"lce: note: {note}", err=True)
    name = "target.json" if result.record["command"] == "target" else "fit.json"
    click.echo(f"results in {out / name}")


def call(function: Any, out: Path, *args: Any, **kwargs: Any) -> Any:
    """Run a fit/target function, mapping bad input to exit 2 and solver failures to 1."""
    from lce_cli.config import CaseError
    from lce_cli.fit import FitError

    solver_error = solver_error_class()
    try:
        return function(*args, out=out, **kwargs)
    except (CaseError, FitError) as error:
        raise UserError(str(error)) from None
    except solver_error as error:
        raise NumericalFailure(f"{error}; the runs so far are in {out}") from None
    except KeyboardInterrupt:
        raise Interrupted(f"interrupted; the runs so far are in {out}") from None


@click.group("fit", short_help="Fit material parameters to measurements.")
def fit_command() -> None:
    """Fit eq. 1 to measured stretches (curve) or a film modulus to a wrinkle wavelength (film).

    Each writes OUT/fit.json (every parameter's value and 95 % interval, SI units / degC) and
    a plot; see docs/fit.md.
    """


@fit_command.command("curve", short_help="alpha, beta, T_NI of eq. 1 from stretch data.")
@click.argument("data", metavar="DATA.csv")
@click.option("-o", "--out", metavar="OUT", default=None,
              help="Output directory [default: out/<DATA file stem>_fit].")
@set_option
@click.option("--across", is_flag=True,
              help="The stretch is measured across the director (r^(-1/2)), not along it.")
@click.option("--quiet", is_flag=True, help="No progress output.")
def curve_command(data: str, out: str | None, overrides: tuple[str, ...], across: bool,
                  quiet: bool) -> None:
    """Fit eq. 1, r = 1 + beta (1 - T/T_NI)^alpha (1 above T_NI), to DATA.csv.

    DATA.csv has a header naming the columns temperature (degC) and stretch (along the
    director, or across it with --across). --set alpha=..., beta=..., T_NI=... gives a
    starting guess.
    """
    from lce_cli.fit import PARAMETERS, fit_curve

    guess = {}
    for item in overrides:
        key, sep, value = item.partition("=")
        if not sep or key.strip() not in PARAMETERS:
            raise UserError(f"--set {item}: fit curve takes a starting guess "
                            f"{', '.join(f'{p}=VALUE' for p in PARAMETERS)}")
        try:
            guess[key.strip()] = float(value)
        except ValueError:
            raise UserError(f"--set {item}: {value!r} is not a number") from None
    out_dir = Path(out) if out else Path("out") / f"{Path(data).stem}_fit"
    result = call(fit_curve, out_dir, data, across=across, guess=guess or None)
    print_parameters(result, out_dir)


@fit_command.command("film", short_help="film.E from a wrinkle wavelength (FE inversion).")
@click.argument("case_path", metavar="CASE")
@click.option("--wavelength", required=True, metavar="LENGTH",
              help='Measured wrinkle wavelength, e.g. "39 um".')
@click.option("--uncertainty", default=None, metavar="LENGTH",
              help='Its standard uncertainty (one standard deviation), e.g. "1 um".')
@click.option("--configuration", type=click.Choice(["reference", "deformed"]),
              default="reference", show_default=True,
              help="reference: the flat film's length at temperature.reference; deformed: "
                   "measured on the wrinkled film at temperature.final.")
@click.option("-o", "--out", metavar="OUT", default=None,
              help="Output directory [default: out/<CASE file stem>_fit].")
@set_option
@click.option("--quiet", is_flag=True, help="No progress output.")
def film_command(case_path: str, wavelength: str, uncertainty: str | None, configuration: str,
                 out: str | None, overrides: tuple[str, ...], quiet: bool) -> None:
    """film.E of CASE (a wrinkling case) whose FE wavelength is the measured one.

    Inverts the FE wrinkling cell (one run per evaluation in OUT/eval_<i>_film.E=<value>/),
    starting from the finite-depth closed form; the interval is from --uncertainty by the
    local derivative.
    """
    from lce_cli.fit import fit_film

    out_dir = Path(out) if out else Path("out") / f"{Path(case_path).stem}_fit"
    result = call(fit_film, out_dir, case_path, wavelength, uncertainty=uncertainty,
                  overrides=list(overrides), configuration=configuration, quiet=quiet)
    print_parameters(result, out_dir)
