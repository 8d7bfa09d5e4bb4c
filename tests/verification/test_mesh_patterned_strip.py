"""Verification: a free strip with a director gradient through its thickness bends as the
classical small-strain strip solution says (issue 11), run as a user runs it (`scene: mesh` on a
gmsh mesh, director pattern by name, no boundary condition: the scene's 3-2-1 support).

The thin-limit solution, derived here.  A free plate of thickness t (0 <= z <= t) with an
in-plane eigen-strain e*(z) that varies only through the thickness takes the total strain
e(z) = e0 + z k that minimises int (e - e*)^T C (e - e*) dz; with C constant through the
thickness this is the L2 projection of each component of e* onto {1, z}, so the bending strain
slope is k = 12/t^3 int_0^t e*(z) (z - t/2) dz per component, and the curvature of the
mid-surface is -k (w'' = -slope: the side with the larger eigen-strain ends up convex).  The
transverse shear and thickness eigen-strains cause no stress in a free thin plate.

With the multiplicative eigen-stretch G = rho n n + rho^-1/2 (I - n n), a = rho - 1 (along the
director), c = rho^-1/2 - 1 (across it):

* splay-bend, n = (cos th, 0, sin th), th = pi z / (2 t):  e*_xx = c + (a - c)(1 + cos(pi z/t))/2,
  and int_0^t cos(pi z / t)(z - t/2) dz = -2 t^2 / pi^2, so k_x = -12 (a - c) / (pi^2 t),
  k_y = 0 (e*_yy = c is uniform): an arc along the strip, w'' = 12 (a - c) / (pi^2 t) < 0
  on heating (a < 0 < c: the bottom, where the director lies along x, contracts).
* twisted nematic, n = (cos ph, sin ph, 0), ph = pi z / (2 t): e*_xx as above, e*_yy = c +
  (a - c)(1 - cos(pi z/t))/2, e*_xy = (a - c) sin(pi z/t) / 2 whose moment vanishes: a saddle,
  w_xx = 12 (a - c)/(pi^2 t) = -w_yy.

The FE curvature is fitted to the deformed centre line (a circle through the deformed mid-
surface nodes along the strip, 2 t away from the free ends) at a small temperature rise
(|a| ~ 3e-3: small strain, kappa L ~ 0.2), so the comparison is with the thin, small-strain
limit; tolerance 2 % (the issue's).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from lce_cli import run_case
from lce_cli.results import read_results

pytest.importorskip("gmsh")

ALPHA, BETA, T_NI, T_REF, T_HOT = 0.26, 0.5, 80.5, 52.4, 53.4
LENGTH, WIDTH, THICKNESS = 6e-3, 1e-3, 0.2e-3


def order_stretch(T: float) -> float:
    return 1.0 + BETA * max(1.0 - T / T_NI, 0.0) ** ALPHA


def strain_parameters() -> tuple[float, float]:
    rho = order_stretch(T_HOT) / order_stretch(T_REF)
    return rho - 1.0, rho**-0.5 - 1.0


def thin_limit_curvature() -> float:
    """w'' of the splay-bend strip (and w_xx of the twisted one): 12 (a - c) / (pi^2 t)."""
    a, c = strain_parameters()
    return 12.0 * (a - c) / (math.pi**2 * THICKNESS)


def strip_mesh(folder: Path, nx: int = 24, ny: int = 2, nz: int = 2) -> Path:
    import gmsh

    target = folder / "strip.msh"
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        for name, value in (("nx", nx), ("ny", ny), ("nz", nz)):
            gmsh.parser.setNumber(name, [value])
        gmsh.merge(str(Path(__file__).resolve().parents[2] / "cases" / "mesh_sheet.geo"))
        gmsh.model.mesh.generate(3)
        gmsh.write(str(target))
    finally:
        gmsh.finalize()
    return target


def tetrahedral_strip_mesh(folder: Path, size: float = 0.3) -> Path:
    """The same strip meshed with unstructured tetrahedra of about ``size`` mm (one layer of
    quadratic-plus-bubble tetrahedra through the 0.2 mm thickness; measured +0.37 % at 0.3
    and 0.2 mm, against +0.12 % on hexahedra: the bottom fibre bends by a factor 1 + kappa t/2
    more than the mid-surface)."""
    import gmsh

    target = folder / "strip_tet.msh"
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("strip")
        box = gmsh.model.occ.addBox(0, 0, 0, LENGTH * 1e3, WIDTH * 1e3, THICKNESS * 1e3)
        gmsh.model.occ.synchronize()
        gmsh.model.addPhysicalGroup(3, [box], name="sheet")
        gmsh.option.setNumber("Mesh.MeshSizeMax", size)
        gmsh.option.setNumber("Mesh.MeshSizeMin", size)
        gmsh.model.mesh.generate(3)
        gmsh.write(str(target))
    finally:
        gmsh.finalize()
    return target


def run_strip(folder: Path, director: dict, mesh: Path | None = None
              ) -> tuple[np.ndarray, np.ndarray]:
    """Reference vertices and final displacement of the heated free strip."""
    case = {
        "scene": "mesh", "model": "3d",
        "geometry": {"mesh": str(mesh or strip_mesh(folder)), "unit": "mm"},
        "lce": {"alpha": ALPHA, "beta": BETA, "T_NI": T_NI},
        "materials": {"sheet": {"type": "lce", "E": "60 kPa", "nu": 0.5,
                                "director": director}},
        "temperature": {"reference": T_REF, "final": T_HOT, "steps": 2},
        "output": {"plots": False, "xdmf": False},
    }
    summary = run_case(case, out=folder / "out")
    assert summary["status"] in ("ok", "warning"), summary.get("error")
    assert summary["quantities"].get("T_critical") is None or not math.isfinite(
        summary["quantities"]["T_critical"])  # a free strip does not buckle
    results = read_results(folder / "out")
    displacement = results.step_fields(results.steps[-1])["displacement"]
    return results.points, displacement


def circle_curvature(x: np.ndarray, z: np.ndarray) -> float:
    """Signed curvature of the least-squares circle through (x, z): 1/R with the sign of z''
    (positive when the centre lies above the curve)."""
    # algebraic (Kasa) fit: x^2 + z^2 + D x + E z + F = 0
    matrix = np.column_stack([x, z, np.ones_like(x)])
    D, E, F = np.linalg.lstsq(matrix, -(x**2 + z**2), rcond=None)[0]
    centre = np.array([-D / 2, -E / 2])
    radius = math.sqrt(centre @ centre - F)
    middle = np.argmin(np.abs(x - x.mean()))
    return (1.0 / radius) * (1.0 if centre[1] > z[middle] else -1.0)


def line_of_nodes(points, displacement, along: int, fixed: dict[int, float]):
    """Deformed positions of the vertices on a line (coordinates ``fixed``), sorted along."""
    mask = np.ones(points.shape[0], dtype=bool)
    for axis, value in fixed.items():
        mask &= np.abs(points[:, axis] - value) < 1e-9
    order = np.argsort(points[mask, along])
    return (points[mask] + displacement[mask])[order], points[mask][order]


def test_splay_bend_strip_bends_with_the_thin_limit_curvature(tmp_path):
    points, u = run_strip(tmp_path, {"pattern": "splay_bend", "axis": "z", "from": 0,
                                     "to": f"{THICKNESS * 1e3} mm", "planar": [1, 0, 0]})
    deformed, reference = line_of_nodes(points, u, 0, {1: WIDTH / 2, 2: THICKNESS / 2})
    inner = (reference[:, 0] > 2 * THICKNESS) & (reference[:, 0] < LENGTH - 2 * THICKNESS)
    kappa = circle_curvature(deformed[inner, 0], deformed[inner, 2])
    expected = thin_limit_curvature()
    assert expected < 0  # heating: bottom contracts along x, the strip arches up in the middle
    assert kappa == pytest.approx(expected, rel=0.02), (kappa, expected)
    # no curvature across the width (e*_yy is uniform through the thickness)
    across, ref_across = line_of_nodes(points, u, 1, {0: LENGTH / 2, 2: THICKNESS / 2})
    slope = np.polyfit(across[:, 1], across[:, 2], 2)[0] * 2
    assert abs(slope) < 0.05 * abs(expected)


def test_twisted_nematic_strip_takes_the_saddle_of_the_thin_limit(tmp_path):
    points, u = run_strip(tmp_path, {"pattern": "twisted_nematic", "axis": "z", "from": 0,
                                     "to": f"{THICKNESS * 1e3} mm", "start": [1, 0, 0],
                                     "twist": 90})
    deformed, reference = line_of_nodes(points, u, 0, {1: WIDTH / 2, 2: THICKNESS / 2})
    inner = (reference[:, 0] > 2 * THICKNESS) & (reference[:, 0] < LENGTH - 2 * THICKNESS)
    kappa_x = circle_curvature(deformed[inner, 0], deformed[inner, 2])
    expected = thin_limit_curvature()
    assert kappa_x == pytest.approx(expected, rel=0.02), (kappa_x, expected)
    across, _ = line_of_nodes(points, u, 1, {0: LENGTH / 2, 2: THICKNESS / 2})
    kappa_y = np.polyfit(across[:, 1], across[:, 2], 2)[0] * 2
    # across a 1 mm width (5 t) the end effects of the free long edges are larger: 5 %
    assert kappa_y == pytest.approx(-expected, rel=0.05), (kappa_y, -expected)


def test_splay_bend_strip_on_tetrahedra(tmp_path):
    """The same arc from an unstructured tetrahedral mesh (the director pattern evaluated at the
    tetrahedra's quadrature points).  The free edges' vertices are not on a line at mid-
    thickness here, so the curvature is fitted to the bottom edge's vertices (y = 0, z = 0)."""
    points, u = run_strip(tmp_path, {"pattern": "splay_bend", "axis": "z", "from": 0,
                                     "to": f"{THICKNESS * 1e3} mm", "planar": [1, 0, 0]},
                          mesh=tetrahedral_strip_mesh(tmp_path))
    deformed, reference = line_of_nodes(points, u, 0, {1: 0.0, 2: 0.0})
    inner = (reference[:, 0] > 2 * THICKNESS) & (reference[:, 0] < LENGTH - 2 * THICKNESS)
    kappa = circle_curvature(deformed[inner, 0], deformed[inner, 2])
    expected = thin_limit_curvature()
    assert kappa == pytest.approx(expected, rel=0.02), (kappa, expected)
