"""``target``: a quantity at a known key value, then target for that value gives the key back.

Why the microvalve's T_critical against geometry.length (plane stress, refinement 1, stopped
after the critical point): it is a real run per evaluation yet costs ~1 s, it is monotonic
(Euler: the critical strain goes as (t/L)^2), and the answer is known independently.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import lce_cli
from lce_cli.targeting import TargetError

CASE = str(Path(__file__).resolve().parents[2] / "cases" / "microvalve.yaml")
CHEAP = ["model=plane_stress", "mesh.refinement=1", "analysis.stop_after=critical"]


def test_round_trip_recovers_the_length(tmp_path, captured):
    known = 3.9e-3
    summary = lce_cli.run_case(CASE, out=tmp_path / "known",
                               overrides=CHEAP + [f"geometry.length={known}",
                                                  "output.plots=false"])
    goal = summary["quantities"]["T_critical"]
    result = lce_cli.target(CASE, "geometry.length", ["3.5 mm", "4.5mm"],
                            f"T_critical={goal!r}", out=tmp_path / "target", overrides=CHEAP)
    value, (low, high) = result.value("geometry.length"), result.interval("geometry.length")
    xtol = result.record["xtol"]
    assert value == pytest.approx(known, abs=2 * xtol)
    assert low - xtol <= known <= high + xtol
    record = json.loads((tmp_path / "target" / "target.json").read_text())
    assert record["range"] == [3.5e-3, 4.5e-3] and record["key_unit"] == "m"
    assert record["goal"] == {"name": "T_critical", "value": goal, "unit": "degC",
                              "given": repr(goal)}
    values = [row["value"] for row in record["evaluations"]]
    assert len(values) == len(set(values))  # each value run once
    assert all(Path(row["folder"], "summary.json").exists() for row in record["evaluations"])
    assert [figure["file"] for figure in captured] == ["target.png"]
    assert "geometry.length (m)" in captured[0]["xlabels"]


def test_goal_outside_the_range_names_both_ends():
    with pytest.raises(TargetError) as error:
        lce_cli.target(CASE.replace("microvalve", "cuboid"), "temperature.final", [60, 70],
                       "stretch_z=5", overrides=["temperature.steps=2"])
    message = str(error.value)
    assert "not bracketed" in message
    assert "temperature.final=60: stretch_z=" in message
    assert "temperature.final=70: stretch_z=" in message
