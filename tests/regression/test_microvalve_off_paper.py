"""The microvalve one step off the paper's path, as a new user would try it.

Expected values come from formulas computed here (clamped Euler strut, clamped elastica) with
tolerances stated per test; every run must end with the status its physics implies.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from lce_cli import run_case
from lce_cli.results import read_results

CASE = "cases/microvalve.yaml"
COARSE = ["mesh.refinement=1", "output.plots=false", "output.xdmf=false"]


def _eq1(T, alpha=0.26, beta=0.5, T_NI=80.5):
    return 1 + beta * max(1 - T / T_NI, 0.0) ** alpha


def _stretches(T, convention, T_ref=52.4):
    """(along the beam x, along the director z) eigen-stretch for the director along z."""
    r, r_ref = _eq1(T), _eq1(T_ref)
    if convention == "multiplicative":
        return (r / r_ref) ** -0.5, r / r_ref
    return 1 + r**-0.5 - r_ref**-0.5, 1 + r - r_ref


def _euler(thickness, length, convention, current_section=False):
    """Clamped Euler temperature: 1 - G_xx = pi^2 t^2 / (3 L^2), t optionally stretched."""
    def excess(T):
        along, director = _stretches(T, convention)
        t = thickness * (director if current_section else 1.0)
        return along - 1 - math.pi**2 * t**2 / (3 * length**2)

    return brentq(excess, 52.4, 80.5)


def _ok_or_secondary(summary):
    """ok, or warning for one reason only: a secondary bifurcation after first contact (the
    beam pressed on the wall near T_NI loses stability in another class; reported)."""
    if summary["status"] == "ok":
        return
    q = summary["quantities"]
    assert summary["status"] == "warning", summary.get("error")
    assert q["T_secondary"] is not None and q["T_secondary"] > q["T_first_contact"]
    assert all(r.startswith("followed_branch_stable") for r in summary["reasons"])


def _run(tmp_path, name, *overrides):
    out = tmp_path / name
    summary = run_case(CASE, out=out, overrides=[*COARSE, *overrides])
    return summary, read_results(out)


def test_additive_3d_buckles_and_touches_the_wall(tmp_path):
    """The paper's own convention in 3D: the post-buckling path must leave the straight state
    (it stayed straight before, reported ok). Deflection after T_critical follows the clamped
    elastica with the FE's own eps_c within 2 % before contact; first contact within 0.5 K of
    the elastica estimate eps - eps_c = (pi g / 2L)^2."""
    summary, results = _run(tmp_path, "additive", "lce.convention=additive")
    q, path = summary["quantities"], results.path
    _ok_or_secondary(summary)
    assert summary["critical_mode"] == "sideways"
    T = path["temperature"]
    along_c = _stretches(q["T_critical"], "additive")[0]
    eps = np.array([_stretches(t, "additive")[0] for t in T]) - along_c
    elastica = 2 * 3.9e-3 / math.pi * np.sqrt(np.clip(eps, 0, None))
    window = (T > q["T_critical"] + 1.0) & (T < q["T_first_contact"])
    assert window.sum() >= 2
    ratio = np.abs(path["midspan_deflection"][window]) / elastica[window]
    assert np.all(np.abs(ratio - 1) < 0.02), ratio
    gap, length = 0.35e-3, 3.9e-3
    target = (math.pi * gap / (2 * length)) ** 2
    T_touch = brentq(lambda t: _stretches(t, "additive")[0] - along_c - target, q["T_critical"],
                     80.5)
    assert abs(q["T_first_contact"] - T_touch) < 0.5
    assert abs(q["max_deflection"]) > 0.9 * gap


def test_flat_section_buckles_along_the_height(tmp_path):
    """Height 0.3 mm < width 0.8 mm: the beam buckles along the height (the director, which
    shrinks on heating) at the Euler temperature of that direction with the current height,
    within the shear correction (L/H = 13: eps_E (E/kG) ~ 7 % of eps_c, ~ 0.5 K here)."""
    summary, _ = _run(tmp_path, "flat", "geometry.width=0.8mm", "geometry.height=0.3mm")
    q = summary["quantities"]
    assert summary["critical_mode"] == "along_height"
    expected = _euler(0.3e-3, 3.9e-3, "multiplicative", current_section=True)
    assert q["T_critical_euler_current_section"] == pytest.approx(expected, abs=1e-6)
    assert abs(q["T_critical"] - expected) < 0.5
    assert q["T_critical"] < summary["quantities"]["T_critical_euler_sideways"]
    assert abs(q["buckling_amplitude"]) > 100 * 2.5e-3 * 0.3e-3  # it buckled
    assert summary["status"] == "ok", summary.get("reasons")


def test_square_section_reports_both_modes(tmp_path):
    """A square section: the sideways and along-height classes both cross; both reported."""
    summary, _ = _run(tmp_path, "square", "geometry.width=0.4mm", "geometry.height=0.4mm",
                      "contact.enabled=false", "temperature.final=75")
    classes = summary["stability_classes"]
    for label in ("sideways", "along_height"):
        assert classes[label]["T_linear"] is not None
    # the height shrinks on heating, the width grows: along the height buckles first
    assert summary["critical_mode"] == "along_height"
    assert classes["along_height"]["T_linear"] < classes["sideways"]["T_linear"]


def test_director_along_the_beam_never_buckles(tmp_path):
    summary, _ = _run(tmp_path, "axial", "lce.director=[1,0,0]")
    q = summary["quantities"]
    assert summary["status"] == "ok"
    assert q["T_critical"] is None and q["T_critical_linear"] is None
    assert any("no instability" in note for note in summary["notes"])
    assert q["T_final"] == pytest.approx(80.5)


def test_stop_before_buckling_is_an_answer(tmp_path):
    summary, _ = _run(tmp_path, "cool", "temperature.final=60", "model=plane_stress")
    assert summary["status"] == "ok" and summary["quantities"]["T_critical"] is None


def test_tilted_director_drops_the_planes_it_breaks():
    from lce_cli.config import load_case
    from lce_cli.scenes import microvalve

    case = load_case(CASE, [*COARSE, "lce.director=[0,0.5,0.866]", "contact.enabled=false"])
    point = microvalve.critical_point(case)
    assert [p.name for p in point["model"].planes] == ["midspan"]
    assert len(point["notes"]) == 2 and all("breaks" in n for n in point["notes"])
    # the sideways mode now lives in the path's own class; found and below T_NI
    assert point["critical_mode"] == "fundamental" and 60 < point["T_critical"] < 70


@pytest.mark.parametrize("model, convention, length, width, gap, modulus", [
    ("plane_stress", "multiplicative", "3mm", "0.3mm", "0.35mm", "60kPa"),     # L/b = 10
    ("plane_stress", "additive", "6mm", "0.25mm", "0.5mm", "100kPa"),        # L/b = 24
    ("plane_stress", "multiplicative", "5mm", "0.3mm", "0.2mm", "30kPa"),     # L/b = 17
    ("3d", "additive", "4.5mm", "0.3mm", "0.35mm", "60kPa"),                 # L/b = 15
])
def test_valves_reach_the_final_temperature_on_the_buckled_branch(
        tmp_path, model, convention, length, width, gap, modulus):
    summary, results = _run(tmp_path, "valve", f"model={model}",
                            f"lce.convention={convention}", f"geometry.length={length}",
                            f"geometry.width={width}", f"contact.gap={gap}", f"lce.E={modulus}")
    q = summary["quantities"]
    assert q["T_final"] == pytest.approx(80.5, abs=1e-6)
    assert math.isfinite(q["T_critical"]) and q["T_first_contact"] is not None
    assert abs(q["max_deflection"]) > 0.5 * results.case["contact"]["gap"]
    _ok_or_secondary(summary)  # the only acceptable warning: a secondary instability


def test_cooling_ramp_never_buckles(tmp_path):
    """Cooling lengthens the across-director stretch's inverse: the clamps pull, no buckling."""
    summary, _ = _run(tmp_path, "cool", "temperature.final=40", "model=plane_stress")
    assert summary["status"] == "ok" and summary["quantities"]["T_critical"] is None
    assert summary["quantities"]["T_final"] == pytest.approx(40.0)


def test_too_soft_a_penalty_is_a_warning(tmp_path):
    """contact.penalty = 1 Pa/m lets the beam sink through the wall: the run must say so."""
    summary, _ = _run(tmp_path, "soft", "contact.penalty=1", "model=plane_stress")
    assert summary["status"] == "warning"
    assert summary["checks"]["penetration"]["ok"] is False
    assert summary["checks"]["penetration"]["value"] > 1.0  # deeper than the gap itself
