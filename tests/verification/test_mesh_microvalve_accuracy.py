"""Accuracy of `scene: mesh`'s critical point on the microvalve beam (issue 11), against the
built-in scene computed here (scenes.microvalve, its own structured mesh and symmetry classes).

* The hexahedral gmsh beam (cases/mesh_microvalve.geo at k = 1: the built-in's graded
  refinement-1 mesh over the whole beam, read as drawn) is the built-in's discretisation: its
  T_critical and T_critical_linear equal the built-in's at mesh.refinement 1 (65.29500 degC)
  to 1e-4 K (measured 8e-12 K).  Its path is perfect (the mesh keeps the beam's symmetry).
* The unstructured tetrahedral beam (cases/mesh_microvalve_tet.geo, element size h along the
  beam, h / 3 at the clamps) is not symmetric: its path is an imperfect bifurcation and
  T_critical comes from the lowest eigenvalue's fit about the knee (analysis/critical.py,
  ``imperfect``).  Measured, mesh.refinement 1 (critical point only, 2 shared cores):

      h (mm)   tetrahedra  unknowns  T_critical  T_critical - T_linear   wall
      0.4         468        9021    65.3805       0.0673               16 s
      0.3         732       13935    65.3636       0.0676               32 s
      0.25        985       18595    65.3363       0.0675               33 s
      0.2        1670       31121    65.3186       0.0675               48 s
      0.15       3355       61621    65.2825       0.0672              294 s *
      0.3, mesh.refinement 2 (the shipped case)  105453 unknowns: 65.2799, 0.0672  510 s *

  against the built-in 65.2681 at refinement 2 (65.2613 converged, docs/microvalve_study.md)
  and T_critical - T_linear = 0.0670 (refinement 1) / 0.0673 (refinement 2) there: the
  tetrahedra are stiffer (T_critical high by 0.12 K at h = 0.4, 0.05 K at 0.2, 0.014 K at
  0.15 and 0.012 K for the shipped case), but the path's own shift from the linearised
  prediction is the built-in's to 0.001 K at every size, which a fit landing anywhere in the
  knee would not give (the knee's eigenvalue minimum is ~0.03 K past s_c).
  * measured with SuperLU refused above 50k unknowns: next to s_c the nearly singular
    tangent's perturbed LDL^T fails its residual check after GMRES, and the SuperLU
    factorization linear.py then falls back to took more than 18 GB at 105k unknowns; refused,
    Newton fails there and load control cuts back (the critical search takes that as the knee).
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

pytest.importorskip("gmsh")

from lce_cli.config import load_case  # noqa: E402
from lce_cli.scenes import mesh as mesh_scene  # noqa: E402
from lce_cli.scenes import microvalve  # noqa: E402
from lce_cli.scenes.base import thermal_load  # noqa: E402

CASES = Path(__file__).resolve().parents[2] / "cases"
BUILTIN_CONVERGED = 65.2613  # docs/microvalve_study.md (Richardson)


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


def mesh_critical(case_file: Path, mesh: Path, refinement: int = 1) -> dict:
    """The mesh scene's critical point (no error estimate: the companion mesh is not asked)."""
    case = load_case(case_file, [f"geometry.mesh={mesh}", f"mesh.refinement={refinement}"])
    scene = mesh_scene.build(case)
    point = mesh_scene.critical_point(scene.info["body"], case, scene.load)
    point["load"] = scene.load
    return point


@pytest.fixture(scope="module")
def builtin_refinement_1() -> dict:
    case = load_case(CASES / "microvalve.yaml", ["mesh.refinement=1"])
    return microvalve.critical_point(case, load=thermal_load(case))


def test_hexahedral_gmsh_beam_is_the_builtin_at_refinement_1(tmp_path, builtin_refinement_1):
    mesh = mesh_from_geo(CASES / "mesh_microvalve.geo", tmp_path / "hex_k1.msh", k=1)
    point = mesh_critical(CASES / "mesh_microvalve.yaml", mesh)
    builtin = builtin_refinement_1
    assert builtin["T_critical"] == pytest.approx(65.29500, abs=1e-5)
    assert point["T_critical"] == pytest.approx(builtin["T_critical"], abs=1e-4)
    assert point["T_critical_linear"] == pytest.approx(builtin["T_critical_linear"], abs=1e-4)
    assert not point["result"].imperfect  # the structured mesh keeps the symmetry


def _tetrahedral(tmp_path, h: float, builtin: dict, bound: float) -> dict:
    mesh = mesh_from_geo(CASES / "mesh_microvalve_tet.geo", tmp_path / f"tet_{h}.msh", h=h)
    point = mesh_critical(CASES / "mesh_microvalve_tet.yaml", mesh)
    result = point["result"]
    assert result.imperfect and result.label == point["critical_mode"]
    assert point["T_critical"] == pytest.approx(BUILTIN_CONVERGED, abs=bound)
    # the path's nonlinear shift from the linearised prediction is the built-in's
    shift = point["T_critical"] - point["T_critical_linear"]
    assert shift == pytest.approx(builtin["T_critical"] - builtin["T_critical_linear"],
                                  abs=2e-3)
    # the fit is consistent (leave-one-out) to well within the tolerance, and the state
    # reported lies on the path below the crossing
    assert result.extrapolation_change < 1e-4 * result.load_parameter
    assert 0 < result.extrapolation < 0.01 * result.load_parameter
    if math.isfinite(result.southwell):  # the classical check, where two amplitudes exist
        T_southwell = point["load"].temperature_at(result.southwell)
        assert T_southwell == pytest.approx(point["T_critical"], abs=0.01)
    return point


def test_tetrahedral_beam_coarse(tmp_path, builtin_refinement_1):
    # h = 0.4 mm (468 tetrahedra, 9k unknowns; 16 s): 0.119 K above the converged value
    _tetrahedral(tmp_path, 0.4, builtin_refinement_1, bound=0.15)


@pytest.mark.slow
def test_tetrahedral_beam_finer(tmp_path, builtin_refinement_1):
    # h = 0.2 mm (1670 tetrahedra, 31k unknowns; 48 s): 0.057 K above the converged value,
    # 0.0505 K above the built-in at refinement 2 (65.2681)
    point = _tetrahedral(tmp_path, 0.2, builtin_refinement_1, bound=0.07)
    assert point["T_critical"] == pytest.approx(65.2681, abs=0.06)
