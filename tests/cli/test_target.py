"""``lce target``: bad keys, ranges and goals are one ``lce: error:`` line (status 2); a goal
the range does not bracket prints the quantity at both ends (cheap cuboid runs)."""

from __future__ import annotations

from pathlib import Path

import pytest
from _helpers import assert_user_error
from click.testing import CliRunner

from lce_cli.cli.main import lce

CASES = Path(__file__).resolve().parents[2] / "cases"
CUBOID, VALVE = str(CASES / "cuboid.yaml"), str(CASES / "microvalve.yaml")


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


@pytest.mark.parametrize(
    ("args", "fragments"),
    [
        (["--vary", "contact.gapp", "--range", "0.2mm,0.6mm", "--goal", "T_first_contact=75"],
         ["--vary contact.gapp: not a key"]),
        (["--vary", "contact.gap", "--range", "0.2mm,0.6kg", "--goal", "T_first_contact=75"],
         ["contact.gap", "'0.6kg' has units of mass"]),
        (["--vary", "contact.gap", "--range", "0.2mm", "--goal", "T_first_contact=75"],
         ["--range '0.2mm': expected LOW,HIGH"]),
        (["--vary", "contact.gap", "--range", "0.2mm,0.6mm", "--goal", "T_first_contact"],
         ["--goal 'T_first_contact': expected NAME=VALUE"]),
    ],
)
def test_bad_arguments(runner, tmp_path, args, fragments):
    result = runner.invoke(lce, ["target", VALVE, "-o", str(tmp_path), *args])
    assert_user_error(result, *fragments)


def test_goal_not_bracketed_prints_both_ends(runner, tmp_path):
    result = runner.invoke(lce, ["target", CUBOID, "--vary", "temperature.final", "--range",
                                 "60,70", "--goal", "stretch_z=5", "--set",
                                 "temperature.steps=2", "-o", str(tmp_path), "--quiet"])
    assert_user_error(result, "not bracketed", "temperature.final=60: stretch_z=",
                      "temperature.final=70: stretch_z=")


def test_unknown_quantity_lists_the_quantities(runner, tmp_path):
    result = runner.invoke(lce, ["target", CUBOID, "--vary", "temperature.final", "--range",
                                 "60,70", "--goal", "strech_z=1", "--set",
                                 "temperature.steps=2", "-o", str(tmp_path), "--quiet"])
    assert_user_error(result, "--goal strech_z: not a quantity", "stretch_z")
