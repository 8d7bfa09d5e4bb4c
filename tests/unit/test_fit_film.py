"""``fit_film``: film.E -> FE wavelength -> film.E again (issue 13).

Why: the inversion must give back the modulus that made the wavelength, through the same FE
cell (not eq. 4), with an interval that contains it, and its closed-form starting guess must be
the finite-depth route the README documents.  At refinement 1 (the default case) the FE
wavelength is ~0.1 % long (bench/bench_wrinkling.py), i.e. ~1 % in E; the 1 % agreement with
the finite-depth bonded route is checked at refinement 2 (slow).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import lce_cli

CASE = str(Path(__file__).resolve().parents[2] / "cases" / "wrinkling.yaml")
FAST = ["output.plots=false", "output.xdmf=false", "temperature.steps=2"]


def _wavelength(tmp_path: Path, E: float, extra: list[str]) -> dict:
    summary = lce_cli.run_case(CASE, out=tmp_path / "truth", overrides=FAST + extra
                               + [f"film.E={E}"])
    return summary["quantities"]


def test_round_trip_recovers_film_modulus(tmp_path, captured):
    E_true = 5.0e9
    q = _wavelength(tmp_path, E_true, [])
    # the data came from the case's refinement-1 cell: invert with the same model (fit film
    # would otherwise use refinement 2, its default for the 1 % agreement with the formula)
    result = lce_cli.fit_film(CASE, q["wavelength"], uncertainty="0.5 um",
                              out=tmp_path / "fit",
                              overrides=["temperature.steps=2", "mesh.refinement=1"])
    E, (low, high) = result.value("film.E"), result.interval("film.E")
    rtol = result.record["rtol"]  # on the wavelength; E ~ lambda^3
    assert E == pytest.approx(E_true, rel=3 * 3 * rtol)
    assert low < E_true < high
    record = json.loads((tmp_path / "fit" / "fit.json").read_text())
    assert record["parameters"]["film.E"]["unit"] == "Pa"
    waves = record["wavelength"]
    assert waves["reference"] == pytest.approx(q["wavelength"], rel=rtol)
    assert waves["deformed_final"] == pytest.approx(
        waves["reference"] * (1 - q["film_strain_final"]), rel=1e-12)
    assert record["closed_form"]["bonded"]["relative_difference"] == pytest.approx(0, abs=0.02)
    assert len(record["evaluations"]) == record["iterations"] + 2  # + the derivative pair
    assert all(Path(row["folder"], "summary.json").exists() for row in record["evaluations"])
    assert [figure["file"] for figure in captured] == ["fit_film.png"]


@pytest.mark.slow
def test_deformed_configuration_is_the_reference_one_shrunk(tmp_path):
    """A wavelength measured on the wrinkled film at temperature.final is the reference one
    times 1 - film_strain_final: both inputs give the same modulus."""
    E_true = 3.25e9
    q = _wavelength(tmp_path, E_true, [])
    deformed = q["wavelength"] * (1 - q["film_strain_final"])
    result = lce_cli.fit_film(CASE, deformed, configuration="deformed",
                              overrides=["temperature.steps=2", "mesh.refinement=1"], step=0.05)
    assert result.value("film.E") == pytest.approx(E_true, rel=1e-3)


@pytest.mark.slow
def test_agrees_with_finite_depth_route_within_one_percent(tmp_path):
    result = lce_cli.fit_film(CASE, "39 um", overrides=["mesh.refinement=2",
                                                        "temperature.steps=2"])
    agreement = result.record["agreement"]
    assert agreement["route_holds"] and agreement["relative_difference"] < 0.01


def test_bad_inputs_name_the_option():
    from lce_cli.config import CaseError
    from lce_cli.fit import FitError

    with pytest.raises(FitError, match="--wavelength: '39 kg' has units of mass"):
        lce_cli.fit_film(CASE, "39 kg")
    with pytest.raises(FitError, match="fit film needs a wrinkling case"):
        lce_cli.fit_film(CASE.replace("wrinkling", "cuboid"), "39 um")
    with pytest.raises(CaseError, match="film.E"):
        lce_cli.fit_film(CASE, "39 um", overrides=["film.E=soft"])
