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


def _additive_eigen_stretch(T, director_axis):
    """The additive convention's G = I + dr n n + d(r^-1/2)(I - n n) (eq. 1, T_ref 30 degC)."""
    dr = _r(T) - _r(30.0)
    da = _r(T) ** -0.5 - _r(30.0) ** -0.5
    G = np.full(3, 1.0 + da)
    G[director_axis] = 1.0 + dr
    return G


def test_director_across_the_cell_is_no_wrinkling(tmp_path):
    """Director along y (through the thickness): the substrate expands along the cell, the
    film is in tension, and the answer is "no wrinkling up to T_final": status ok, the
    critical quantities null (their names kept), a note, no traceback.  The film strain is the
    closed form of the plane-strain free state with that director, F_e = diag(lx rho^1/2,
    ly / rho, rho^1/2) with lx ly = 1 and sigma_xx = sigma_yy: lx = rho^(-3/4)."""
    summary = run_case(CASE, out=tmp_path, overrides=[
        "lce.director=[0,1,0]", "temperature.steps=4", "output.xdmf=false",
        "output.plots=false"])
    q = summary["quantities"]
    assert summary["status"] == "ok"
    for name in ("strain_critical", "wavelength", "T_onset", "strain_critical_cell",
                 "wavelength_cell", "amplitude_eq3_final"):
        assert name in q and q[name] is None
    rho = _r(40.0) / _r(30.0)
    assert q["film_strain_final"] == pytest.approx(1 - rho**-0.75, rel=1e-8)
    assert q["film_strain_final"] < 0
    assert q["amplitude_final"] < 1e-12 * 400e-9 * 100
    assert any("no wrinkling up to T_final = 40 degC" in note for note in summary["notes"])
    assert summary["checks"]["flat_state_stable_at_T_final"]["ok"]


def test_tilted_director_is_refused_naming_the_key(tmp_path):
    from lce_cli.config import CaseError

    with pytest.raises(CaseError, match=r"lce\.director.*along an axis"):
        run_case(CASE, out=tmp_path, overrides=["lce.director=[1,1,0]", "output.plots=false"])


def test_additive_out_of_plane_director_wrinkles_at_the_finite_depth_strain(tmp_path):
    """Off the paper: director out of plane (z), additive convention, plane strain.  The
    additive eigen-stretch is not volume preserving (det G < 1 on heating), so the free
    substrate shrinks in plane, equally along x and y: lx = sqrt(det G) (det F = det G, F33 =
    1), and the film is compressed although no director lies in the cell's plane.  Expected
    here: eps_c and the wavelength of the plate bonded to the H = 100 h layer on its rigid
    base (the finite-depth route, minimised over the wavenumber in this test), and T_onset
    where 1 - sqrt(det G) reaches that eps_c."""
    from scipy.optimize import minimize_scalar

    from lce_cli.theory.wrinkling_theory import bonded_plate_strain

    summary = run_case(CASE, out=tmp_path, overrides=[
        "lce.director=[0,0,1]", "lce.convention=additive", "temperature.steps=6",
        "output.xdmf=false", "output.plots=false"])
    q = summary["quantities"]
    h = 400e-9
    _, lam_inf = _half_space(h)
    k0 = 2 * math.pi / lam_inf
    best = minimize_scalar(lambda x: bonded_plate_strain(k0 * math.exp(x), h, 100 * h, 3.25e9,
                                                         0.32, 0.24e6 / 3),
                           bounds=(-1, 1), method="bounded", options={"xatol": 1e-10})
    eps_c, lam = best.fun, 2 * math.pi / (k0 * math.exp(best.x))
    assert summary["status"] == "ok"
    assert q["strain_critical"] == pytest.approx(eps_c, rel=0.005)
    assert q["wavelength"] == pytest.approx(lam, rel=0.01)

    def strain(T):
        return 1 - math.sqrt(np.prod(_additive_eigen_stretch(T, 2)))

    assert q["film_strain_final"] == pytest.approx(strain(40.0), rel=1e-8)
    T_onset = brentq(lambda T: strain(T) - q["strain_critical"], 30.0, 40.0)
    assert q["T_onset"] == pytest.approx(T_onset, abs=0.01)
    assert 31.0 < q["T_onset"] < 34.0  # later than along the cell (30.5 degC, additive)
