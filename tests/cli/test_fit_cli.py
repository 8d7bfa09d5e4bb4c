"""``lce fit curve`` / ``lce fit film`` from the command line: a fit, and bad input as one
``lce: error:`` line with status 2 (nothing heavy is run)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from _helpers import assert_user_error
from click.testing import CliRunner

from lce_cli.cli.main import lce
from lce_cli.material.thermo import order_stretch

WRINKLING = str(Path(__file__).resolve().parents[2] / "cases" / "wrinkling.yaml")


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


def test_fit_curve_writes_fit_json_and_plot(runner, tmp_path):
    T = np.arange(25.0, 95.0, 1.5)
    data = tmp_path / "strips.csv"
    data.write_text("temperature,stretch\n" + "".join(
        f"{t},{s}\n" for t, s in zip(T, order_stretch(T, 0.3, 0.4, 75.2) ** -0.5,
                                     strict=True)))
    result = runner.invoke(lce, ["fit", "curve", str(data), "--across", "-o",
                                 str(tmp_path / "out"), "--quiet"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    assert "T_NI" in result.stdout and "95 %" in result.stdout
    record = json.loads((tmp_path / "out" / "fit.json").read_text())
    assert record["parameters"]["T_NI"]["value"] == pytest.approx(75.2, rel=1e-6)
    assert (tmp_path / "out" / "fit_curve.png").exists()


@pytest.mark.parametrize(
    ("text", "fragments"),
    [
        ("temperature,stretch\n30,1.4\n40,x\n", ["bad.csv: line 3: stretch 'x'"]),
        ("temperature\n30\n", ["bad.csv: line 1: missing column 'stretch'"]),
        ("temperature,stretch\n30,1.4\n", ["1 data points", "at least 4"]),
    ],
)
def test_fit_curve_bad_file(runner, tmp_path, text, fragments):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    result = runner.invoke(lce, ["fit", "curve", str(path), "-o", str(tmp_path / "o")])
    assert_user_error(result, *fragments)


def test_fit_curve_bad_guess(runner, tmp_path):
    path = tmp_path / "d.csv"
    path.write_text("temperature,stretch\n30,1.4\n")
    result = runner.invoke(lce, ["fit", "curve", str(path), "--set", "gamma=1"])
    assert_user_error(result, "--set gamma=1", "alpha=VALUE")


@pytest.mark.parametrize(
    ("args", "fragments"),
    [
        (["--wavelength", "39 kg"], ["--wavelength: '39 kg' has units of mass"]),
        (["--wavelength", "39 um", "--uncertainty", "-1um"], ["--uncertainty", "negative"]),
        (["--wavelength", "39 um", "--set", "film.E=soft"], ["wrinkling.yaml", "film.E"]),
    ],
)
def test_fit_film_bad_input(runner, tmp_path, args, fragments):
    result = runner.invoke(lce, ["fit", "film", WRINKLING, "-o", str(tmp_path), *args])
    assert_user_error(result, *fragments)
