"""Regression: cases/wrinkling.yaml runs end to end (coarse path) and its key quantities follow
the formulas, computed here: the half-space eps_c and lambda_c, the plane-strain free stretch
of the substrate lambda_x = rho^(3/4) (rho = r(T)/r(30 degC) from eq. 1), the onset temperature
where 1 - lambda_x reaches eps_c, and eq. 3 for the amplitude."""

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from lce_cli import run_case
from lce_cli.results import read_results

CASE = Path(__file__).resolve().parents[2] / "cases" / "wrinkling.yaml"


def _r(T, alpha=0.26, beta=0.5, T_NI=80.5):
    return 1 + beta * max(1 - T / T_NI, 0.0) ** alpha


def _film_strain(T, model):
    rho = _r(T) / _r(30.0)
    return 1 - (rho**0.75 if model == "plane_strain" else rho)


def _half_space(h, E_f=3.25e9, nu_f=0.32, E_s=0.24e6):
    ebar_f, ebar_s = E_f / (1 - nu_f**2), E_s / 0.75
    return (0.25 * (3 * ebar_s / ebar_f) ** (2 / 3),
            2 * math.pi * h * (ebar_f / (3 * ebar_s)) ** (1 / 3))


@pytest.mark.parametrize("model", ["plane_strain", "generalized_plane_strain"])
def test_wrinkling_case(tmp_path, model):
    summary = run_case(CASE, out=tmp_path, overrides=[
        f"model={model}", "temperature.steps=8", "output.xdmf=false", "output.plots=false"])
    q = summary["quantities"]
    eps_c, lam = _half_space(400e-9)
    assert q["strain_critical"] == pytest.approx(eps_c, rel=0.01)
    assert q["wavelength"] == pytest.approx(lam, rel=0.01)
    assert q["wavelength"] == pytest.approx(40e-6, rel=0.03)  # the paper's 0.04 mm
    T_onset = brentq(lambda T: _film_strain(T, model) - eps_c, 30.0, 40.0)
    assert q["T_onset"] == pytest.approx(T_onset, abs=0.02)
    results = read_results(tmp_path)
    T = results.path["temperature"]
    strain = results.path["film_strain"]
    amplitude = results.path["amplitude"]
    assert np.allclose(strain, [_film_strain(t, model) for t in T], rtol=1e-8, atol=1e-12)
    assert strain[-1] == pytest.approx(_film_strain(40.0, model), rel=1e-8)
    above = strain > 1.2 * eps_c
    assert above.sum() >= 5
    expected = 400e-9 * np.sqrt(strain[above] / eps_c - 1)
    assert np.all(np.abs(amplitude[above] / expected - 1) < 0.05)
    assert np.all(amplitude[strain < 0.9 * eps_c] < 0.05 * 400e-9)  # flat below the onset
    assert 0 in results.modes and "displacement" in results.modes[0]
    assert summary["mesh"]["dofs"] > 0


def test_wrinkling_plots(tmp_path):
    from lce_cli.post.plots import draw

    run_case(CASE, out=tmp_path, overrides=["temperature.steps=3", "output.xdmf=false",
                                            "output.plots=false", "substrate.ratio_study=[40]"])
    names = {p.name for p in draw(tmp_path)}
    assert {"critical_strain_vs_ratio.png", "wrinkle_profiles.png",
            "amplitude_vs_temperature.png", "wavenumber_search.png",
            "buckling_mode.png"} <= names
    table = read_results(tmp_path).tables["ratio_study"]
    assert list(table[:, 0]) == [40.0, 100.0]
