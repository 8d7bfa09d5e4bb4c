"""``lce target CASE --vary KEY --range A,B --goal NAME=VALUE``: the value of one key at
which a summary quantity reaches a goal (library: :func:`lce_cli.targeting.target`)."""

from __future__ import annotations

from pathlib import Path

import click

from lce_cli.cli.errors import UserError
from lce_cli.cli.fit import call, print_parameters
from lce_cli.cli.options import set_option


@click.command("target", short_help="Find the key value at which a quantity reaches a goal.")
@click.argument("case_path", metavar="CASE")
@click.option("--vary", required=True, metavar="KEY.PATH",
              help="The case key to vary, e.g. contact.gap.")
@click.option("--range", "range_", required=True, metavar="LOW,HIGH",
              help="The two ends, as in a case file: 0.2mm,0.6mm.")
@click.option("--goal", required=True, metavar="NAME=VALUE",
              help="A summary quantity and its goal (in its summary unit, or with a unit): "
                   "T_first_contact=75, max_contact_pressure=1kPa.")
@click.option("--xtol", type=float, default=None,
              help="Root tolerance on the key, in SI [default: 1e-4 of the range].")
@click.option("-o", "--out", metavar="OUT", default=None,
              help="Output directory [default: out/<CASE file stem>_target].")
@set_option
@click.option("--quiet", is_flag=True, help="No progress output.")
def target_command(case_path: str, vary: str, range_: str, goal: str, xtol: float | None,
                   out: str | None, overrides: tuple[str, ...], quiet: bool) -> None:
    """Brent's method on NAME - VALUE over KEY in [LOW, HIGH], one run per evaluation
    (OUT/eval_<i>_<key>=<value>/); OUT/target.json and OUT/target.png. Exit 2 if the goal
    is not bracketed (the values at both ends are printed).
    """
    from lce_cli.targeting import target

    ends = [part.strip() for part in range_.split(",")]
    if len(ends) != 2 or not all(ends):
        raise UserError(f"--range {range_!r}: expected LOW,HIGH, e.g. 0.2mm,0.6mm")
    out_dir = Path(out) if out else Path("out") / f"{Path(case_path).stem}_target"
    result = call(target, out_dir, case_path, vary, ends, goal, overrides=list(overrides),
                  xtol=xtol, quiet=quiet)
    print_parameters(result, out_dir)
