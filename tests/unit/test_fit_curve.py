"""``fit_curve``: eq. 1 refitted from data generated with known parameters (issue 13).

Why these cases: noise-free data from the paper's own alpha = 0.26, beta = 0.5, T_NI = 80.5
must come back to the optimiser's precision (on a temperature grid that does not contain T_NI,
so the fit has to find it); noisy data must come back inside the reported 95 % intervals, along
and across the director; bad files are refused naming the file and the line.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from lce_cli.fit import FitError, fit_curve, read_curve_csv
from lce_cli.material.thermo import order_stretch

PAPER = {"alpha": 0.26, "beta": 0.5, "T_NI": 80.5}


def test_paper_values_refit_from_their_own_curve(tmp_path, captured):
    T = np.arange(22.0, 96.0, 1.3)  # 80.5 is not a grid point
    r = order_stretch(T, **PAPER)
    result = fit_curve((T, r), out=tmp_path, label="paper eq. 1")
    for name, value in PAPER.items():
        assert result.value(name) == pytest.approx(value, rel=1e-8), name
    assert result.record["residual"]["max_abs"] < 1e-9
    record = json.loads((tmp_path / "fit.json").read_text())
    assert set(record["parameters"]) == set(PAPER)
    assert record["parameters"]["T_NI"]["unit"] == "degC"
    assert 1 <= record["iterations"] <= len(record["evaluations"])
    (figure,) = captured
    assert figure["file"] == "fit_curve.png" and "Eq. 1 fitted" in figure["titles"][0]
    assert figure["xlabels"] == ["temperature (°C)"]


@pytest.mark.parametrize("across", [False, True])
def test_noisy_data_recovers_parameters_within_intervals(tmp_path, across):
    rng = np.random.default_rng(13)
    T = np.arange(25.0, 96.0, 1.0)
    r = order_stretch(T, **PAPER)
    measured = (r**-0.5 if across else r) + rng.normal(0.0, 0.003, T.size)
    path = tmp_path / "strips.csv"
    lines = ["temperature [degC],stretch"] + [f"{t},{s}" for t, s in zip(T, measured,
                                                                        strict=True)]
    path.write_text("\n".join(lines) + "\n")
    result = fit_curve(path, across=across)
    for name, value in PAPER.items():
        low, high = result.interval(name)
        assert low < value < high, (name, low, value, high)
        assert high - low < 0.1 * abs(value), name  # informative, not vacuous
    assert result.record["residual"]["standard_deviation"] == pytest.approx(0.003, rel=0.2)


@pytest.mark.parametrize(
    ("text", "fragments"),
    [
        ("temperature,stretch\n30,1.4\n40,abc\n", ["line 3", "stretch 'abc'"]),
        ("temp,stretch\n30,1.4\n", ["line 1", "missing column 'temperature'"]),
        ("# a comment\ntemperature,stretch\n30,1.4\n40,\n", ["line 4", "no stretch value"]),
        ("temperature,stretch\n30,nan\n", ["line 2", "not a finite number"]),
    ],
)
def test_bad_files_name_the_file_and_line(tmp_path, text, fragments):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(FitError) as error:
        read_curve_csv(path)
    message = str(error.value)
    assert message.startswith(str(path)) and "\n" not in message
    for fragment in fragments:
        assert fragment in message


def test_fewer_points_than_parameters(tmp_path):
    path = tmp_path / "few.csv"
    path.write_text("temperature,stretch\n30,1.4\n40,1.3\n90,1.0\n")
    with pytest.raises(FitError, match="3 data points.*at least 4"):
        fit_curve(path)


def test_headerless_two_columns(tmp_path):
    T = np.arange(30.0, 90.0, 2.0)
    path = tmp_path / "plain.csv"
    path.write_text("".join(f"{t},{s}\n" for t, s in zip(T, order_stretch(T, **PAPER),
                                                          strict=True)))
    temperature, stretch = read_curve_csv(path)
    assert temperature.size == T.size and stretch[0] == pytest.approx(order_stretch(30, **PAPER))
