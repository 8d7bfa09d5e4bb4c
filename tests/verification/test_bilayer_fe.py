"""Bilayer FE against independent routes: small-plate curvatures vs A-B-D lamination theory
and the finite-strain route (computed here), and the membrane film vs a resolved Q2 film.
The membrane is checked without the bending regularisation (film.bending=0: the model the
theory describes), and the default regularised film (film.bending auto, 100 x D_f on this mesh)
against it: its documented cost is below 1 % of the curvatures."""

import pytest

from lce_cli.config import load_case
from lce_cli.material.thermo import ThermalLoad
from lce_cli.scenes import bilayer as B
from lce_cli.solver.continuation import load_control
from lce_cli.theory import bilayer_theory as th

SMALL = ["geometry.length=1.5mm", "geometry.width=1.5mm", "temperature.final=35",
         "film.bending=0"]


def solve(overrides):
    case = load_case({"scene": "bilayer"}, overrides)
    plate = B.Plate(case)
    result = load_control(plate.problem, plate.problem.initial_state(), 0.0, 1.0,
                          initial_step=0.25, min_step=1e-4, max_step=0.25, keep_states=False,
                          newton_options={"rtol": case.analysis.rtol})
    return case, plate.curvatures(plate.problem.full_state(result.final_state, 1.0))


@pytest.fixture(scope="module")
def membrane():
    return solve(SMALL)


def test_small_plate_matches_lamination_theory(membrane):
    case, values = membrane
    G = ThermalLoad(0.26, 0.5, 80.5, 30.0, 35.0, (1, 0, 0)).eigen_stretch_at(1.0)
    eps = th.eigen_strains(G)
    laminate = th.natural_curvature_small_strain(0.36e-3, 0.24e6, 986e-9, 3.25e9, 0.32, *eps)
    finite = th.natural_curvature_finite_strain(0.36e-3, 0.08e6, 986e-9, 3.25e9, 0.32,
                                                G)["kappa"]
    assert values["curvature_parallel"] == pytest.approx(laminate[0], rel=0.02)
    assert values["curvature_perpendicular"] == pytest.approx(laminate[1], rel=0.02)
    assert values["curvature_parallel"] == pytest.approx(finite[0], rel=0.015)
    assert values["curvature_perpendicular"] == pytest.approx(finite[1], rel=0.015)
    assert values["curvature_perpendicular_mean"] == pytest.approx(laminate[1], rel=0.02)
    assert B.classify(values, finite, 0.36e-3) == 1  # saddle


def test_membrane_matches_resolved_film_within_one_percent(membrane):
    _, values = membrane
    _, resolved = solve(SMALL + ["film.model=resolved"])
    for key in ("curvature_parallel", "curvature_perpendicular", "curvature_parallel_mean",
                "curvature_perpendicular_mean"):
        assert values[key] == pytest.approx(resolved[key], rel=0.01), key


def test_default_film_bending_costs_below_one_percent(membrane):
    _, values = membrane
    case, regularised = solve(SMALL[:-1])
    assert case.film.bending == "auto"  # sized from the mesh: 100 x D_f on this mesh
    D_f = 3.25e9 * 986e-9**3 / (12 * (1 - 0.32**2))
    assert B.Plate(case).bending.modulus == pytest.approx(100 * D_f, rel=1e-3)
    for key in ("curvature_parallel", "curvature_perpendicular", "curvature_parallel_mean",
                "curvature_perpendicular_mean"):
        assert regularised[key] == pytest.approx(values[key], rel=0.01), key
    assert abs(regularised["curvature_parallel"]) < abs(values["curvature_parallel"])
