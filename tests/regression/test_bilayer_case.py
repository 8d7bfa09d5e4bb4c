"""Regression of cases/bilayer.yaml on a coarse, short run (seconds): it runs end to end,
writes the path quantities, and the shape is a saddle that has started to close."""

import json
from pathlib import Path

import pytest

from lce_cli.pipeline import run_case

CASE = Path(__file__).resolve().parents[2] / "cases" / "bilayer.yaml"


@pytest.fixture(scope="module")
def summary(tmp_path_factory):
    out = tmp_path_factory.mktemp("bilayer")
    run_case(CASE, out, overrides=["geometry.length=1.5mm", "geometry.width=1.5mm",
                                   "temperature.final=50", "study.report_temperatures=[40]",
                                   "temperature.steps=4", "output.xdmf=false"])
    return json.loads((out / "summary.json").read_text()), out


def test_bilayer_case_runs_and_reports(summary):
    data, out = summary
    q = data["quantities"]
    assert data["status"] == "ok" and data["shape"] == "saddle" and q["shape_code"] == 1
    assert q["curvature_parallel"] > 0 > q["curvature_perpendicular"]
    assert q["curvature_parallel"] == pytest.approx(q["curvature_parallel_finite_strain"],
                                                    rel=0.04)
    assert q["curvature_ratio"] < 0
    assert q["eigenvalue_crossings"] == 0
    # stability tracked in all four symmetry classes of the quarter model, none near zero
    assert data["stability"]["classes"] == ["SS", "AS", "SA", "AA"]
    assert all(0.2 < q[f"lowest_eigenvalue_min_ratio_{c}"] <= 1.0 + 1e-9
               for c in ("SS", "AS", "SA", "AA"))
    assert q["surface_roughness_max"] < 1.0  # the regularised film stays smooth
    assert q["unstable_directions_final"] == 0  # inertia: stable in every class
    assert "curvature_parallel_40" in q and data["shapes"]["40"] == "saddle"
    assert (out / "curvature_vs_temperature.png").exists()
    assert (out / "deformed_plate.png").exists()
    assert (out / "stability_vs_temperature.png").exists()


@pytest.mark.slow
def test_inertia_flags_the_film_wrinkling_mode_that_lanczos_misses(tmp_path):
    """The plate with the most compressed film of the 6 x 3 sweep (L/W = 0.5, L = 1.5 mm,
    -0.61 % at 80 degC): the inertia finds negative directions from ~79 degC in the SS and SA
    classes while the Lanczos values nearest zero stay positive; a stiffer regularisation
    (300 x D_f) removes them and moves the curvatures by < 2 % (a film artefact, not a shape
    bifurcation).  Measured: 79.13 degC (SS), 79.05 degC (SA)."""
    common = ["geometry.length=1.5mm", "geometry.aspect_ratio=0.5", "output.xdmf=false",
              "output.plots=false"]
    run_case(CASE, tmp_path / "a", overrides=common)
    run_case(CASE, tmp_path / "b", overrides=common + ["film.bending=300"])
    a, b = (json.loads((tmp_path / x / "summary.json").read_text()) for x in "ab")
    crossings = a["stability"]["crossings"]
    assert set(crossings) == {"SS", "SA"}
    assert all(78.5 < c["temperature"] < 80.0 and "inertia" in c["detected_by"]
               for c in crossings.values())
    # the mode, found by spectrum slicing far below the Lanczos values, is the film's own
    assert all(c["eigenvalue_at_end"] < 0 and c["kind"].startswith("film")
               for c in crossings.values())
    assert min(a["stability"]["lowest_eigenvalue_last"].values()) > 0  # Lanczos: all positive
    assert b["quantities"]["unstable_directions_final"] == 0
    for key in ("curvature_parallel_mean", "curvature_perpendicular_mean"):
        assert a["quantities"][key] == pytest.approx(b["quantities"][key], rel=0.02)
