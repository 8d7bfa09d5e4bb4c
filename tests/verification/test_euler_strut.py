"""Verification of the stability engine on the Euler strut: a clamped-clamped incompressible
strip compressed by its own eigen-stretch (the microvalve machinery in 2D).

Expected values are computed here from beam theory:

* Critical elastic strain of a clamped-clamped shear-deformable strut (Engesser):
  eps_c = eps_E / (1 + eps_E E_eff / (k G)), eps_E = pi^2 b'^2 / (3 L^2), k = 5/6, with the
  current thickness b' = b G_yy (the eigen-stretch thickens the strip before it buckles) and
  E_eff/G = 3 in plane stress, 4 in plane strain (E' = E/(1 - nu^2), nu = 1/2).  The
  elastic strain is 1 - 1/G_xx (the clamps hold the length).  Shear alone lowers eps_c by
  3 % at slenderness 20, so it is part of "the beam formula" at the 1 % level.
* Post-buckling (clamped elastica, small amplitude): mid-span deflection
  delta = (2L/pi) sqrt(Delta/L) with the excess length Delta/L = G_xx(s)/G_xx(s_c) - 1.
"""

import math

import numpy as np
import pytest

from lce_cli import run_case
from lce_cli.config import load_case
from lce_cli.results import read_results
from lce_cli.scenes import microvalve
from lce_cli.scenes.base import thermal_load

WIDTH = 0.3e-3


def _strut(model, slenderness, refinement, **extra):
    data = {"scene": "microvalve", "model": model, "contact": {"enabled": False},
            "geometry": {"length": slenderness * WIDTH, "width": WIDTH},
            "mesh": {"refinement": refinement}, "output": {"plots": False}}
    data.update(extra)
    return load_case(data)


def _beam_formula(case, load, s_critical, shear_ratio):
    G = load.eigen_stretch_at(s_critical)
    b_current, length = case.geometry.width * G[1, 1], case.geometry.length
    euler = math.pi**2 * b_current**2 / (3 * length**2)
    return euler / (1 + euler * shear_ratio / (5 / 6))


@pytest.mark.parametrize("model,shear_ratio", [("plane_stress", 3.0),
                                               ("generalized_plane_strain", 4.0)])
@pytest.mark.parametrize("slenderness", [20, 40])
def test_critical_strain_matches_beam_formula_and_converges(model, shear_ratio, slenderness):
    elastic_strains = []
    for refinement in (1, 2, 3):
        case = _strut(model, slenderness, refinement)
        load = thermal_load(case)
        point = microvalve.critical_point(case, load=load)
        G = load.eigen_stretch_at(point["s_critical"])
        elastic_strains.append(1 - 1 / G[0, 0])
        # linearised buckling about the reference and the path-tracked point agree
        linear_strain = 1 - 1 / load.eigen_stretch_at(point["s_linear"])[0, 0]
        assert abs(linear_strain / elastic_strains[-1] - 1) < 0.01
    expected = _beam_formula(case, load, point["s_critical"], shear_ratio)
    assert abs(elastic_strains[-1] / expected - 1) < 0.01, (elastic_strains, expected)
    # mesh convergence: successive changes shrink
    changes = np.abs(np.diff(elastic_strains))
    assert changes[1] < changes[0] or changes[1] < 1e-4 * expected


def _post_buckling(tmp_path, imperfection, branch, model="plane_stress"):
    out = tmp_path / f"strut_{imperfection}_{branch}"
    summary = run_case("cases/microvalve.yaml", out=out, overrides=[
        f"model={model}", "geometry.length=12 mm", "contact.enabled=false",
        "temperature.final=58", "temperature.steps=10", f"analysis.imperfection={imperfection}",
        f"analysis.branch={branch}", "output.plots=false", "mesh.refinement=2"])
    results = read_results(out)
    case = load_case(results.case)
    load = thermal_load(case)
    s_c = load.load_parameter_at(summary["quantities"]["T_critical"])
    s = results.path["load_parameter"]
    excess = np.array([load.eigen_stretch_at(x)[0, 0] for x in s]) / load.eigen_stretch_at(
        s_c)[0, 0] - 1
    elastica = 2 * case.geometry.length / math.pi * np.sqrt(np.clip(excess, 0, None))
    return s, s_c, results.path["midspan_deflection"], elastica


def test_post_buckling_follows_the_elastica_on_both_branches(tmp_path):
    for branch in (1, -1):
        s, s_c, deflection, elastica = _post_buckling(tmp_path, 0.0, branch)
        after = s > s_c
        assert after.sum() >= 5
        assert np.all(np.sign(deflection[after]) == branch), "the chosen branch is followed"
        # small amplitudes (delta / L < 0.05): within 2 % of the elastica
        small = after & (np.abs(deflection) < 0.05 * 12e-3)
        ratio = np.abs(deflection[small]) / elastica[small]
        assert np.all(np.abs(ratio - 1) < 0.02), ratio
        assert np.all(np.abs(deflection[~after]) < 1e-9), "perfect strut stays straight"


def test_imperfect_strut_tends_to_branch_switched_perfect_strut(tmp_path):
    _, _, perfect, _ = _post_buckling(tmp_path, 0.0, 1)
    gaps = []
    for imperfection in (1e-2, 2.5e-3):
        s, s_c, deflection, _ = _post_buckling(tmp_path, imperfection, 1)
        after = np.flatnonzero(s > s_c)[2:]  # away from the knee
        gaps.append(np.max(np.abs(deflection[after] - perfect[after]) / np.abs(perfect[after])))
    assert gaps[1] < 0.5 * gaps[0], gaps  # first order in the imperfection
    assert gaps[1] < 0.01
