"""Regression: cases/microvalve.yaml runs coarse in both models and its key quantities hold.

Tolerances on T_critical against the clamped Euler formula (computed here):
* 2D (plane stress): at slenderness L/b = 13 shear deformation lowers the critical strain by
  eps_E E/(k G) ~ 7 % and the thickening of the strip by the eigen-stretch raises it by
  ~ 2 eps ~ 4 %, net ~ 3 % of eps_c, i.e. ~ 0.4 degC: tolerance 0.5 degC.
* 3D with the full clamp, the clamped end faces also hold the height contraction, which
  stiffens the ends: measured +0.7 degC over Euler (free_height: +0.2 degC): tolerance 1 degC.
Post-buckling against the clamped elastica delta = (2L/pi) sqrt(eps - eps_c) (with the FE's
own eps_c) before contact within 5 % (the formula is first order in the amplitude).
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from lce_cli import run_case
from lce_cli.results import read_results

CASE = "cases/microvalve.yaml"


def _eq1(T, alpha=0.26, beta=0.5, T_NI=80.5):
    return 1 + beta * max(1 - T / T_NI, 0.0) ** alpha


def _euler_temperature(convention, length=3.9e-3, width=0.3e-3, T_ref=52.4):
    strain_critical = math.pi**2 * width**2 / (3 * length**2)

    def across(T):
        if convention == "multiplicative":
            return (_eq1(T) / _eq1(T_ref)) ** -0.5 - 1
        return _eq1(T) ** -0.5 - _eq1(T_ref) ** -0.5

    return brentq(lambda T: across(T) - strain_critical, T_ref, 80.5)


@pytest.fixture(scope="module", params=["plane_stress", "3d"])
def run(request, tmp_path_factory):
    out = tmp_path_factory.mktemp(f"microvalve_{request.param}")
    summary = run_case(CASE, out=out, overrides=[f"model={request.param}",
                                                 "output.plots=false", "mesh.refinement=1"])
    return request.param, summary, read_results(out)


def test_critical_temperatures(run):
    model, summary, _ = run
    q = summary["quantities"]
    euler = _euler_temperature("multiplicative")
    assert q["T_critical_euler"] == pytest.approx(euler, abs=1e-6)
    tolerance = 0.5 if model == "plane_stress" else 1.0
    assert abs(q["T_critical"] - euler) < tolerance
    assert abs(q["T_critical_linear"] - euler) < tolerance
    assert q["T_critical_error_estimate"] < 0.2
    assert summary["critical_mode"] == "sideways"
    # pressed against the wall near T_NI the beam meets a secondary bifurcation (its
    # followed branch loses stability): the run says so (warning, T_secondary), nothing else
    if summary["status"] != "ok":
        assert summary["status"] == "warning" and q["T_secondary"] > q["T_first_contact"]
        assert all(r.startswith("followed_branch_stable") for r in summary["reasons"])


def test_post_buckling_against_elastica_before_contact(run):
    _, summary, results = run
    q, path = summary["quantities"], results.path
    T, deflection = path["temperature"], path["midspan_deflection"]
    elastica = path["midspan_deflection_elastica"]
    window = (T > q["T_critical"] + 1.0) & (T < q["T_first_contact"])
    assert window.sum() >= 1
    assert np.all(np.abs(deflection[window] / elastica[window] - 1) < 0.05)


def test_contact_bounds_and_onset(run):
    _, summary, results = run
    q, path = summary["quantities"], results.path
    gap = results.case["contact"]["gap"]
    assert np.all(np.abs(path["midspan_deflection"]) <= gap + q["max_penetration"] + 1e-12)
    before = path["temperature"] < q["T_first_contact"] - 1e-9
    assert np.all(path["max_contact_pressure"][before] == 0.0)
    assert q["max_contact_pressure"] > 0 and q["contact_length"] > 0
    assert q["max_penetration"] < 0.02 * gap
    # the elastica estimate of first contact (computed by the run from the same formula)
    assert abs(q["T_first_contact"] - summary["reference"]["T_first_contact"]) < 1.0
    # without the wall the beam goes on deflecting beyond the gap
    assert q["max_deflection_free"] > gap


def test_additive_convention_reproduces_the_paper_euler_estimate(tmp_path):
    summary = run_case(CASE, out=tmp_path, overrides=[
        "model=plane_stress", "lce.convention=additive", "contact.enabled=false",
        "temperature.final=67", "output.plots=false", "mesh.refinement=1", "output.xdmf=false"])
    q = summary["quantities"]
    assert q["T_critical_euler"] == pytest.approx(_euler_temperature("additive"), abs=1e-6)
    assert abs(q["T_critical_euler"] - 66.1) < 0.1  # the paper's estimate, printed to 0.1 degC
    assert abs(q["T_critical"] - q["T_critical_euler"]) < 0.5


def test_arclength_and_load_control_agree(tmp_path):
    """The buckled branch followed by pseudo-arclength ends where load control ends."""
    common = ["model=plane_stress", "mesh.refinement=1", "output.plots=false",
              "output.xdmf=false"]
    by_load = run_case(CASE, out=tmp_path / "load", overrides=common)["quantities"]
    by_arc = run_case(CASE, out=tmp_path / "arc",
                      overrides=[*common, "analysis.method=arclength"])["quantities"]
    for name in ("max_deflection", "max_deflection_free"):
        assert by_arc[name] == pytest.approx(by_load[name], rel=1e-4)
    assert by_arc["T_first_contact"] == pytest.approx(by_load["T_first_contact"], abs=0.01)
