"""Regression: every `scene: mesh` case in cases/ runs, coarse, as a user runs it
(`run_case` on the case file, its mesh swapped for a coarser one meshed from the case's own
.geo with gmsh), and its key quantities are checked against independent values:

* cases/mesh_sheet.yaml: the free splay-bend strip's curvature against the thin-limit strip
  solution 12 (a - c) / (pi^2 t) (derived in tests/verification/test_mesh_patterned_strip.py;
  at the case's 7.6 K rise a - c = -3.3 %, so the small-strain formula is itself only good to
  O(|a - c|): 5 % here);
* cases/mesh_microvalve.yaml at mesh.refinement 1 (its file as drawn: the built-in's graded
  refinement-1 mesh over the whole beam): its critical point equals the built-in microvalve's
  at refinement 1, the beam buckles sideways, touches the wall near the elastica's
  first-contact temperature and the run's own checks pass or warn with a located secondary
  instability only;
* cases/mesh_microvalve_tet.yaml at mesh.refinement 1 (732 tetrahedra, h = 0.3 mm): its
  critical point lies within the coarse mesh's stated accuracy of the converged value.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from lce_cli import run_case
from lce_cli.results import read_results

pytest.importorskip("gmsh")

CASES = Path(__file__).resolve().parents[2] / "cases"


def mesh_from_geo(geo: Path, target: Path, **parameters: float) -> Path:
    """Mesh ``geo`` with gmsh's parser variables set (merge, not open: open clears them)."""
    import gmsh

    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        for name, value in parameters.items():
            gmsh.parser.setNumber(name, [value])
        gmsh.merge(str(geo))
        gmsh.model.mesh.generate(3)
        gmsh.write(str(target))
    finally:
        gmsh.finalize()
    return target


def test_mesh_sheet_case_bends_into_the_strip_arc(tmp_path):
    coarse = mesh_from_geo(CASES / "mesh_sheet.geo", tmp_path / "sheet.msh", nx=24, ny=2, nz=2)
    summary = run_case(CASES / "mesh_sheet.yaml", out=tmp_path / "out", overrides=[
        f"geometry.mesh={coarse}", "output.plots=false"])
    assert summary["status"] == "ok", summary.get("reasons")
    quantities = summary["quantities"]
    assert quantities["T_final"] == pytest.approx(60.0)
    assert quantities["T_critical"] is None or not math.isfinite(quantities["T_critical"])
    results = read_results(tmp_path / "out")
    u = results.step_fields(results.steps[-1])["displacement"]
    points = results.points
    line = (np.abs(points[:, 1] - 0.5e-3) < 1e-9) & (np.abs(points[:, 2] - 0.1e-3) < 1e-9)
    inner = line & (points[:, 0] > 0.4e-3) & (points[:, 0] < 5.6e-3)
    x, z = (points + u)[inner, 0], (points + u)[inner, 2]
    matrix = np.column_stack([x, z, np.ones_like(x)])
    D, E, F = np.linalg.lstsq(matrix, -(x**2 + z**2), rcond=None)[0]
    curvature = 1.0 / math.sqrt(D**2 / 4 + E**2 / 4 - F)
    r = lambda T: 1 + 0.5 * (1 - T / 80.5) ** 0.26  # noqa: E731 (eq. 1 of the case)
    rho = r(60.0) / r(52.4)
    expected = 12 * abs((rho - 1) - (rho**-0.5 - 1)) / (math.pi**2 * 0.2e-3)
    assert curvature == pytest.approx(expected, rel=0.05)
    assert -E / 2 < z.mean()  # the centre lies below: the strip arches up (bottom contracts)


@pytest.fixture(scope="module")
def hexahedral_valve(tmp_path_factory):
    folder = tmp_path_factory.mktemp("mesh_valve")
    summary = run_case(CASES / "mesh_microvalve.yaml", out=folder / "out", overrides=[
        "mesh.refinement=1", "output.plots=false", "output.xdmf=false"])
    return summary


def test_mesh_microvalve_case_matches_the_builtin_critical_point(hexahedral_valve, tmp_path):
    builtin = run_case(CASES / "microvalve.yaml", out=tmp_path / "builtin", overrides=[
        "mesh.refinement=1", "analysis.stop_after=critical"])
    quantities = hexahedral_valve["quantities"]
    reference = builtin["quantities"]
    assert quantities["T_critical"] == pytest.approx(reference["T_critical"], abs=1e-4)
    assert quantities["T_critical_linear"] == pytest.approx(reference["T_critical_linear"],
                                                            abs=1e-4)


def test_mesh_microvalve_case_buckles_into_the_wall(hexahedral_valve):
    summary = hexahedral_valve
    quantities = summary["quantities"]
    assert summary["status"] in ("ok", "warning")
    if summary["status"] == "warning":  # only a located secondary instability may warn
        assert math.isfinite(quantities["T_secondary"]), summary.get("reasons")
    assert quantities["T_final"] == pytest.approx(80.5)
    # the elastica's first contact with the built-in's FE strain: 72.06-72.12 degC on these
    # meshes (docs/microvalve_study.md); the whole beam touches within 0.3 K of it
    assert quantities["T_first_contact"] == pytest.approx(72.1, abs=0.3)
    assert quantities["contact_force"] > 0 and quantities["max_contact_pressure"] > 0
    # the gap is 0.35 mm: the deflection along the mode is the gap plus the penetration
    assert quantities["max_deflection"] == pytest.approx(0.35e-3, rel=0.05)


@pytest.mark.slow  # minutes: the imperfect bifurcation of the unstructured mesh (docs/mesh.md)
def test_mesh_microvalve_tet_case_critical_point(tmp_path):
    summary = run_case(CASES / "mesh_microvalve_tet.yaml", out=tmp_path / "out", overrides=[
        "mesh.refinement=1", "analysis.stop_after=critical"])
    assert summary["status"] in ("ok", "warning")
    # built-in converged value 65.2613 degC (docs/microvalve_study.md, Richardson); the
    # 0.3 mm tetrahedra (732 elements, 15k unknowns) are within 0.15 K of it
    assert summary["quantities"]["T_critical"] == pytest.approx(65.2613, abs=0.15)


def _eigen_stretch(director, convention: str, T_ref: float, T: float) -> np.ndarray:
    """G of eq. 1 computed here (not by the code under test)."""
    r = lambda T: 1 + 0.5 * max(1 - T / 80.5, 0.0) ** 0.26  # noqa: E731
    n = np.asarray(director, float) / np.linalg.norm(director)
    along, across = np.outer(n, n), np.eye(3) - np.outer(n, n)
    if convention == "multiplicative":
        rho = r(T) / r(T_ref)
        return rho * along + rho**-0.5 * across
    return np.eye(3) + (r(T) - r(T_ref)) * along + (r(T) ** -0.5 - r(T_ref) ** -0.5) * across


# multiplicative is slow here (~2 min: the free body's spurious linearised prediction at
# 40 degC is scanned); tests/regression/test_mesh_scene.py covers it on distorted tetrahedra
@pytest.mark.parametrize("convention", [pytest.param("multiplicative", marks=pytest.mark.slow),
                                        "additive"])
def test_free_cube_on_an_unstructured_tetrahedral_mesh_follows_eq1(tmp_path, convention):
    """The cuboid test as a user would pose it on their own mesh: a gmsh cube of unstructured
    tetrahedra, a tilted director, no boundary condition (the scene's 3-2-1 support): the
    cube must stay stress-free and deform by F with F^T F = G^2 (eq. 1) at every vertex."""
    import gmsh

    target = tmp_path / "cube.msh"
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.occ.addBox(0, 0, 0, 1, 1, 1)
        gmsh.model.occ.synchronize()
        gmsh.option.setNumber("Mesh.MeshSizeMax", 1.0)
        gmsh.model.mesh.generate(3)
        gmsh.write(str(target))
    finally:
        gmsh.finalize()
    director = [1.0, 2.0, 3.0]
    summary = run_case({
        "scene": "mesh", "model": "3d", "geometry": {"mesh": str(target), "unit": "mm"},
        "lce": {"convention": convention},
        "materials": {"all": {"type": "lce", "E": "60 kPa", "nu": 0.5, "director": director}},
        "temperature": {"reference": 30, "final": 70, "steps": 2},
        "analysis": {"rtol": 1e-12},
        "output": {"plots": False, "xdmf": False}}, out=tmp_path / "out")
    assert summary["status"] == "ok", summary.get("reasons")
    assert summary["mesh"]["cell_type"] == "tetra"
    assert summary["quantities"]["max_von_mises"] <= 1e-9 * 60e3
    results = read_results(tmp_path / "out")
    u = results.step_fields(results.steps[-1])["displacement"]
    X = results.points
    A = np.column_stack([X, np.ones(X.shape[0])])
    coefficients, *_ = np.linalg.lstsq(A, u, rcond=None)
    assert np.abs(A @ coefficients - u).max() < 1e-12  # affine to round-off (m)
    F = np.eye(3) + coefficients[:3].T
    G = _eigen_stretch(director, convention, 30.0, 70.0)
    np.testing.assert_allclose(F.T @ F, G @ G, atol=1e-10)
