"""Class screening on the coarse mesh (``analysis.class_screening``) against the search of every
class on the fine mesh, on and off the paper's layout.

The unscreened search is the independent route: the screened one must give its mode, its
coarse-mesh crossing to round-off (the same coarse search), and its critical temperature
within the search's tolerance (a quarter of ``analysis.critical_tolerance``: its secant starts
at the coarse crossing, the unscreened one at the linearised prediction), both within that
tolerance of the crossing converged to a thousandth of it; it must mark the classes it judged
on the coarse mesh, and fall back to the full search when its premise fails.
"""

import math

import pytest

from lce_cli import run_case
from lce_cli.analysis.critical import (
    SCREEN_EIGENVALUE_FRACTION,
    SCREEN_PREDICTION_FACTOR,
    ClassStability,
    CriticalResult,
    screened_classes,
    screening_holds,
)

CASE = "cases/microvalve.yaml"
COARSE = ["mesh.refinement=1", "analysis.stop_after=critical"]


def _pair(tmp_path, name, overrides):
    screened = run_case(CASE, out=tmp_path / f"{name}-coarse",
                        overrides=[*COARSE, *overrides, "analysis.class_screening=coarse"])
    full = run_case(CASE, out=tmp_path / f"{name}-none",
                    overrides=[*COARSE, *overrides, "analysis.class_screening=none"])
    return screened, full


@pytest.mark.parametrize("overrides", [
    [],                                 # the paper's valve: sideways
    ["geometry.height=0.2mm"],          # a flat section: along the height
    ["lce.convention=additive"],        # the paper's convention
    ["lce.director=[0,1,0]"],           # director across the channel
    ["clamp=free_height"],
], ids=["paper", "flat", "additive", "director_y", "free_height"])
def test_screened_search_gives_the_full_search_answer(tmp_path, overrides):
    screened, full = _pair(tmp_path, "v", overrides)
    converged = run_case(CASE, out=tmp_path / "converged", overrides=[
        *COARSE, *overrides, "analysis.class_screening=none", "analysis.critical_tolerance=1e-5"])
    assert screened["status"] == full["status"] == "ok"
    assert screened["critical_mode"] == full["critical_mode"] == converged["critical_mode"]
    assert screened["quantities"]["T_critical_coarse"] == pytest.approx(
        full["quantities"]["T_critical_coarse"], abs=1e-7)
    tolerance = 0.25 * 0.01  # a quarter of the default analysis.critical_tolerance (K)
    exact = converged["quantities"]["T_critical"]
    for summary in (screened, full):  # measured: within 1e-5 K (screened), 3e-4 K (full)
        assert summary["quantities"]["T_critical"] == pytest.approx(exact, abs=tolerance)
    table = screened["stability_classes"]
    assert set(table) == set(full["stability_classes"])
    assert table[screened["critical_mode"]]["mesh"] == "fine"
    coarse = [label for label, row in table.items() if row["mesh"] == "coarse"]
    assert coarse, "the 3D valve has classes far from critical: some must be screened"
    for label in coarse:  # screened: no crossing, predicted well beyond the critical point
        assert table[label]["T_crossing"] is None
        assert table[label]["eigenvalue_at_critical"] > 0
    assert any("judged on the coarser mesh only" in note for note in screened["notes"])
    assert all(row["mesh"] == "fine" for row in full["stability_classes"].values())


def test_a_distrusted_screening_searches_every_class(tmp_path, monkeypatch):
    import lce_cli.scenes.microvalve as microvalve

    monkeypatch.setattr(microvalve, "screening_holds", lambda fine, coarse: False)
    summary = run_case(CASE, out=tmp_path / "distrusted", overrides=COARSE)
    assert any("class screening distrusted" in note for note in summary["notes"])
    assert all(row["mesh"] == "fine" for row in summary["stability_classes"].values())
    monkeypatch.undo()
    reference = run_case(CASE, out=tmp_path / "none",
                         overrides=[*COARSE, "analysis.class_screening=none"])
    assert summary["quantities"]["T_critical"] == pytest.approx(
        reference["quantities"]["T_critical"], abs=1e-7)


def _result(s_c, rows):
    classes = {}
    for label, (predicted, mu0, mu_c, crossing) in rows.items():
        classes[label] = ClassStability(label, predicted=predicted, eigenvalue_reference=mu0,
                                        eigenvalue_at_critical=mu_c, crossing=crossing)
    return CriticalResult(s_c, "lead", None, None, classes)


def test_screening_rule():
    s_c = 0.2
    far = SCREEN_PREDICTION_FACTOR * s_c * 1.01
    result = _result(s_c, {
        "lead": (0.19, 1.0, 0.0, s_c),
        "far": (far, 1.0, 0.9, math.inf),
        "near_prediction": (SCREEN_PREDICTION_FACTOR * s_c * 0.99, 1.0, 0.9, math.inf),
        "fallen_eigenvalue": (far, 1.0, SCREEN_EIGENVALUE_FRACTION * 0.99, math.inf),
        "crossed": (far, 1.0, 0.9, 0.5),
        "unknown_reference": (far, math.nan, 0.9, math.inf),
    })
    assert screened_classes(result) == ["far"]
    nothing = _result(math.inf, {"lead": (2.0, 1.0, 0.5, math.inf)})
    assert screened_classes(nothing) == []


def test_screening_trust():
    coarse = _result(0.200, {"lead": (0.19, 1.0, 0.0, 0.200)})
    assert screening_holds(_result(0.199, {}), coarse)
    assert not screening_holds(_result(0.150, {}), coarse)
    assert not screening_holds(_result(math.inf, {}), coarse)
