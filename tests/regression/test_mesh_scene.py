"""Regression: scene mesh on coarse hexahedral meshes built here with scikit-fem.

Expected values come from independent routes:
* the built-in microvalve's critical point on the identical mesh (the 1/8 beam with the same
  graded divisions, the three mid-planes declared as symmetry boundaries): the same fundamental
  path, classes and eigenproblems, so T_critical agrees to 1e-6 K (measured: bit-identical);
* a half beam with a declared mid-width symmetry against the whole beam without any: the union
  of the two class spectra is the whole model's spectrum, so T_critical agrees to the critical
  point's tolerance (both located to 2.5e-5 K here);
* a free block: a homogeneous stress-free state F = R G (eq. 1 with a tilted director), so the
  right Cauchy-Green tensor is G^2 to round-off and the stress vanishes (3-2-1 support);
* incompressible neo-Hookean uniaxial stress: a prescribed stretch lambda gives the nominal
  force mu (lambda - lambda^-2) A; a follower pressure p on the end face gives the Cauchy stress
  -p, i.e. mu (lambda^2 - 1/lambda) = -p, and the resultant p A / lambda on the shrunk face;
* contact: the penetration is a small part of the element (penalty 100 E / h).
"""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import yaml
from scipy.optimize import brentq
from skfem import MeshHex

from lce_cli.config import CaseError, load_case
from lce_cli.results import read_results
from lce_cli.scenes.mesh import analyse, build_scene, critical_point
from lce_cli.scenes.mesh.spec import (
    BoundarySpec,
    FilmSpec,
    MaterialSpec,
    MeshRegions,
    MeshSceneSpec,
    WallSpec,
)

LCE_E = 60e3


def settings(overrides: list[str] | None = None, model: str = "3d", **analysis):
    """The case sections the scene reads (lce curve, temperature ramp, analysis), from a
    validated built-in case: the mesh scene's spec is built here, not from a mesh file."""
    case = load_case("cases/microvalve.yaml", ["mesh.refinement=1", *(overrides or [])])
    return SimpleNamespace(scene="mesh", model=model, lce=case.lce, temperature=case.temperature,
                           analysis=case.analysis.model_copy(update=analysis), mesh=case.mesh,
                           output=case.output)


def run(spec: MeshSceneSpec, case, out):
    """build_scene + analyse with the real results writer and recorder."""
    from lce_cli.pipeline import Recorder
    from lce_cli.results import ResultsWriter

    scene = build_scene(spec, case)
    writer = ResultsWriter(out, {"scene": "mesh"}, scene.points, scene.cells, scene.cell_type,
                           scene="mesh")
    with writer:
        result = analyse(scene, case, Recorder(writer, scene, case))
    return scene, result


def facets(mesh, predicate):
    return mesh.facets_satisfying(predicate, boundaries_only=True)


def box(nx, ny, nz, size=(1e-3, 0.5e-3, 0.8e-3), x=None):
    lengths = [np.linspace(0.0, s, n + 1) for s, n in zip(size, (nx, ny, nz), strict=True)]
    if x is not None:
        lengths[0] = x
    return MeshHex.init_tensor(*lengths)


def lce(region="all", director=(0.0, 0.0, 1.0), nu=0.5):
    return MaterialSpec(region, "lce", LCE_E, nu, list(director))


# ----------------------------------------------------------------------------- the microvalve
def microvalve_eighth(case):
    """The built-in microvalve's reduced mesh (graded toward the clamp) with its regions: the
    1/8 beam in 3D, the 1/4 strip of the length-width plane in plane stress."""
    from skfem import MeshQuad

    from lce_cli.scenes import microvalve

    counts, g = microvalve.divisions(case), case.geometry
    x = microvalve.graded_nodes(g.length / 2, counts["x"], case.mesh.grading)
    y = np.linspace(0.0, g.width / 2, counts["y"] // 2 + 1)
    z = np.linspace(0.0, g.height / 2, counts["z"] + 1)
    three = case.model == "3d"
    mesh = MeshHex.init_tensor(x, y, z) if three else MeshQuad.init_tensor(x, y)
    tol = 1e-9 * g.length
    surfaces = {
        "ends": facets(mesh, lambda p: np.abs(p[0]) < tol),
        "midspan": facets(mesh, lambda p: np.abs(p[0] - g.length / 2) < tol),
        "midwidth": facets(mesh, lambda p: np.abs(p[1] - g.width / 2) < tol),
        "side": facets(mesh, lambda p: np.abs(p[1]) < tol)}
    boundaries = [BoundarySpec("ends", "clamp"), BoundarySpec("midspan", "symmetry", 0),
                  BoundarySpec("midwidth", "symmetry", 1)]
    if three:
        surfaces["midheight"] = facets(mesh, lambda p: np.abs(p[2] - g.height / 2) < tol)
        boundaries.append(BoundarySpec("midheight", "symmetry", 2))
    regions = MeshRegions(mesh, {"beam": np.arange(mesh.nelements)}, surfaces)
    return MeshSceneSpec(regions, case.model, {"beam": lce("beam")}, boundaries)


@pytest.mark.parametrize("model, classes", [("3d", 8), ("plane_stress", 4)])
def test_microvalve_critical_point_matches_the_built_in_scene(model, classes):
    from lce_cli.scenes import microvalve

    overrides = ["analysis.critical_tolerance=1e-4", f"model={model}"]
    built_in_case = load_case("cases/microvalve.yaml", ["mesh.refinement=1", *overrides])
    built_in = microvalve.critical_point(built_in_case)
    case = settings(overrides, model=model)
    scene = build_scene(microvalve_eighth(built_in_case), case)
    mine = critical_point(scene.info["body"], case, scene.load)
    assert mine["T_critical"] == pytest.approx(built_in["T_critical"], abs=1e-6)
    assert mine["T_critical_linear"] == pytest.approx(built_in["T_critical_linear"], abs=1e-6)
    assert mine["critical_mode"] == "antisymmetric_midwidth"  # the built-in's "sideways"
    assert built_in["critical_mode"] == "sideways"
    assert len(mine["views"]) == classes  # 2^(planes) parity classes


@pytest.mark.slow
def test_microvalve_post_buckling_with_walls_matches_the_built_in_scene(tmp_path):
    """The whole run: the post-buckling model mirrored across mid-width, the wall's image
    added, first contact and the secondary bifurcation as the built-in scene's (~25 s)."""
    from lce_cli import run_case

    built_in = run_case("cases/microvalve.yaml", out=tmp_path / "built_in", overrides=[
        "mesh.refinement=1", "output.plots=false", "analysis.critical_tolerance=1e-4"])
    case = settings(["analysis.critical_tolerance=1e-4"])
    spec = microvalve_eighth(load_case("cases/microvalve.yaml", ["mesh.refinement=1"]))
    spec.walls = [WallSpec((0.0, -0.35e-3, 0.0), (0.0, 1.0, 0.0), "auto")]
    _, result = run(spec, case, tmp_path / "mesh")
    q, ref = result.quantities, built_in["quantities"]
    assert result.extra["mirrored_across"] == ["midwidth"]
    assert len(result.extra["penalty"]) == 2  # the wall and its mirror image
    assert q["T_first_contact"] == pytest.approx(ref["T_first_contact"], abs=0.01)
    assert q["T_secondary"] == pytest.approx(ref["T_secondary"], abs=0.01)
    assert q["max_penetration"] == pytest.approx(ref["max_penetration"], rel=0.01)


# ----------------------------------------------------------------------------- symmetry
def beam(nx, ny, nz, width, symmetric: bool):
    """A clamped beam 3.9 x 0.3 x 0.63 mm (director along the height), whole or its half
    y <= b/2 with the mid-width plane declared as a symmetry boundary."""
    L, b, H = 3.9e-3, 0.3e-3, 0.63e-3
    mesh = box(nx, ny, nz, size=(L, width, H))
    tol = 1e-9 * L
    surfaces = {"ends": facets(mesh, lambda p: (np.abs(p[0]) < tol) | (np.abs(p[0] - L) < tol))}
    boundaries = [BoundarySpec("ends", "clamp")]
    if symmetric:
        surfaces["midwidth"] = facets(mesh, lambda p: np.abs(p[1] - b / 2) < tol)
        boundaries.append(BoundarySpec("midwidth", "symmetry", 1))
    regions = MeshRegions(mesh, {"beam": np.arange(mesh.nelements)}, surfaces)
    return MeshSceneSpec(regions, "3d", {"beam": lce("beam")}, boundaries)


def test_declared_symmetry_gives_the_whole_model_and_reports_both_classes(tmp_path):
    case = settings(["analysis.critical_tolerance=1e-4"], stop_after="critical")
    _, whole = run(beam(8, 2, 2, 0.3e-3, symmetric=False), case, tmp_path / "whole")
    _, half = run(beam(8, 1, 2, 0.15e-3, symmetric=True), case, tmp_path / "half")
    assert half.quantities["T_critical"] == pytest.approx(whole.quantities["T_critical"],
                                                          abs=1e-4)
    assert whole.extra["critical_mode"] == "first_mode"
    assert half.extra["critical_mode"] == "antisymmetric_midwidth"
    classes = half.extra["stability_classes"]
    assert set(classes) == {"fundamental", "antisymmetric_midwidth"}
    assert classes["antisymmetric_midwidth"]["T_crossing"] == pytest.approx(
        half.quantities["T_critical"], abs=1e-9)
    assert classes["fundamental"]["eigenvalue_at_critical"] > 0
    assert half.extra["stopped_after"] == "critical"
    # the refined mesh's error estimate of the run mesh's value (Richardson, p = 2)
    refined = half.quantities["T_critical_refined"]
    assert half.quantities["T_critical_error_estimate"] == pytest.approx(
        abs(refined - half.quantities["T_critical"]) * 4 / 3, rel=1e-12)


def test_a_director_that_breaks_the_declared_symmetry_is_warned_and_held_as_a_roller():
    spec = beam(8, 1, 2, 0.15e-3, symmetric=True)
    spec.materials["beam"] = lce("beam", director=(0.0, 1.0, 1.0))
    scene = build_scene(spec, settings())
    body = scene.info["body"]
    assert body.planes == [] and body.rollers == ("midwidth",)
    (warning,) = scene.info["warnings"]
    assert "'midwidth'" in warning and "broken by the director" in warning
    assert "cannot represent the other side" in warning
    nodes = np.setdiff1d(body.nodes_of("midwidth"), body.nodes_of("ends"))
    fixed = set(body.constraints().fixed.tolist())
    assert all(3 * n + 1 in fixed for n in nodes) and not any(3 * n in fixed for n in nodes)


# ----------------------------------------------------------------------------- free block
@pytest.mark.parametrize("kind", ["hex", "tet"])
def test_free_block_with_a_tilted_director_is_stress_free_with_eq1_stretches(tmp_path, kind):
    """No boundary at all: the 3-2-1 support; a distorted mesh (hexahedra, or tetrahedra of
    the CCR/P1disc pair), so the homogeneous solution is not a property of a regular grid."""
    from skfem import MeshTet

    director = np.array([1.0, 1.0, 2.0]) / math.sqrt(6.0)
    mesh = box(2, 2, 2) if kind == "hex" else MeshTet.init_tensor(
        *(np.linspace(0.0, s, 3) for s in (1e-3, 0.5e-3, 0.8e-3)))
    rng = np.random.default_rng(0)
    p = mesh.p.copy()
    inside = np.all((p > 1e-12) & (p < p.max(axis=1, keepdims=True) - 1e-12), axis=0)
    p[:, inside] += 0.08e-3 * rng.standard_normal((3, inside.sum()))
    mesh = type(mesh)(p, mesh.t)
    regions = MeshRegions(mesh, {"all": np.arange(mesh.nelements)},
                          {"boundary": mesh.boundary_facets()})
    spec = MeshSceneSpec(regions, "3d", {"all": lce(director=director)}, [])
    # Newton to 1e-12 of the force scale: the stress left is the residual's
    case = settings(["temperature.steps=4", "analysis.rtol=1e-12"])
    scene, result = run(spec, case, tmp_path)
    q = result.quantities
    assert result.extra["status"] == "ok"
    assert any("3-2-1 support" in note for note in result.extra["notes"])
    assert any("no instability up to T_final" in note for note in result.extra["notes"])
    assert math.isnan(q["T_critical"]) and q["T_final"] == pytest.approx(80.5)
    assert q["max_von_mises"] / LCE_E < 1e-10
    # the final displacement is affine: u = (F - I) X + c with F^T F = G^2 (eq. 1)
    results = read_results(tmp_path)
    u = results.step_fields(results.steps[-1])["displacement"]
    X = results.points.T
    A = np.vstack([X, np.ones(X.shape[1])]).T
    coefficients, *_ = np.linalg.lstsq(A, u, rcond=None)
    assert np.abs(A @ coefficients - u).max() < 1e-11 * 1e-3
    F = np.eye(3) + coefficients[:3].T
    G = scene.info["body"].fe_regions[0].load.eigen_stretch_at(1.0)
    np.testing.assert_allclose(G @ director, (director @ G @ director) * director, atol=1e-14)
    np.testing.assert_allclose(F.T @ F, G @ G, atol=1e-10)
    r = 1 + 0.5 * (1 - 52.4 / 80.5) ** 0.26  # eq. 1 at T_ref; r(T_NI) = 1
    np.testing.assert_allclose(np.sort(np.linalg.eigvalsh(G)),
                               np.sort([(1 / r), (1 / r) ** -0.5, (1 / r) ** -0.5]), rtol=1e-12)


# ----------------------------------------------------------------------------- loads
def uniaxial_block(condition: BoundarySpec, nu: float = 0.5, kind: str = "hex"):
    """A neo-Hookean block 1 x 0.5 x 0.8 mm on a roller at x = 0; ``condition`` on x = L."""
    from skfem import MeshTet

    # tetrahedra: 4 x 3 x 3 nodes (the 3 x 2 x 2 grid's 307 unknowns show a spurious
    # divergence of the follower-loaded block at 0.2 mu; 2007 unknowns none up to 0.3 mu)
    mesh = box(2, 1, 1) if kind == "hex" else MeshTet.init_tensor(
        *(np.linspace(0.0, s, n) for s, n in ((1e-3, 4), (0.5e-3, 3), (0.8e-3, 3))))
    tol = 1e-12
    regions = MeshRegions(mesh, {"all": np.arange(mesh.nelements)}, {
        "left": facets(mesh, lambda p: np.abs(p[0]) < tol),
        "right": facets(mesh, lambda p: np.abs(p[0] - 1e-3) < tol)})
    material = MaterialSpec("all", "neo_hookean", LCE_E, nu)
    return MeshSceneSpec(regions, "3d", {"all": material},
                         [BoundarySpec("left", "roller", 0), condition])


@pytest.mark.parametrize("kind", ["hex", "tet"])
def test_prescribed_displacement_reaction_is_uniaxial_tension(tmp_path, kind):
    stretch = 1.1
    spec = uniaxial_block(BoundarySpec("right", "displacement",
                                       values=((stretch - 1) * 1e-3, None, None)), kind=kind)
    # Newton to 1e-12 (the default 1e-9 leaves a stress error of that order, here 7e-9): the
    # 1e-9 below then tests the discretisation, which is exact for a homogeneous stretch
    _, result = run(spec, settings(["temperature.steps=2", "analysis.rtol=1e-12"]), tmp_path)
    q = result.quantities
    mu, area = LCE_E / 3, 0.5e-3 * 0.8e-3
    assert q["reaction_right_x"] == pytest.approx(mu * (stretch - stretch**-2) * area,
                                                  rel=1e-9)
    assert abs(q["reaction_right_y"]) < 1e-9 * q["reaction_right_x"]
    # the roller and the prescribed u_x leave T_y, T_z, R_x: removed by determinate supports
    assert any("3 rigid motion(s) free" in note for note in result.extra["notes"])
    assert q["max_von_mises"] == pytest.approx(mu * (stretch**2 - 1 / stretch), rel=1e-9)


@pytest.mark.parametrize("kind", ["hex", "tet"])
def test_follower_pressure_gives_uniaxial_compression_and_p_times_the_deformed_area(tmp_path,
                                                                                    kind):
    pressure = 0.2 * LCE_E / 3
    spec = uniaxial_block(BoundarySpec("right", "pressure", pressure=pressure), kind=kind)
    _, result = run(spec, settings(["temperature.steps=2"]), tmp_path)
    q = result.quantities
    mu, area = LCE_E / 3, 0.5e-3 * 0.8e-3
    stretch = brentq(lambda lam: mu * (lam**2 - 1 / lam) + pressure, 0.5, 1.0, xtol=1e-15)
    assert q["pressure_force_right"] == pytest.approx(pressure * area / stretch, rel=1e-9)
    assert q["min_principal_stress"] == pytest.approx(-pressure, rel=1e-8)
    assert any("unsymmetric" in note for note in result.extra["notes"])
    assert math.isnan(q["T_critical"])  # no divergence: the homogeneous path throughout


def test_lowest_real_eigenpair_of_an_unsymmetric_pencil_skips_complex_pairs():
    """Against a dense QZ: a 120-unknown pencil with a multiplier block (M = 0 there), a
    complex pair below the lowest real eigenvalue (which the divergence criterion skips)."""
    import scipy.linalg as la
    import scipy.sparse as sp

    from lce_cli.scenes.mesh.body import lowest_real_eigenpair

    rng = np.random.default_rng(3)
    n, m = 100, 20
    values = np.concatenate([[-0.5], np.linspace(1.0, 50.0, n - 3)])
    blocks = [np.diag(values), np.array([[-2.0, 3.0], [-3.0, -2.0]])]  # -2 +- 3i
    A = la.block_diag(*blocks)
    Q = np.linalg.qr(rng.standard_normal((n, n)))[0]
    A = Q @ A @ Q.T  # unsymmetric (the complex pair), mass I
    B = rng.standard_normal((m, n))
    K = np.block([[A, B.T], [B, np.zeros((m, m))]])
    M = la.block_diag(np.eye(n), np.zeros((m, m)))
    mu, vector = lowest_real_eigenpair(sp.csr_matrix(K), sp.csr_matrix(M), shift=-5.0)
    dense = la.eig(K, M, right=False)
    finite = dense[np.isfinite(dense)]
    real = finite[np.abs(finite.imag) < 1e-8].real
    assert mu == pytest.approx(real.min(), rel=1e-8)
    assert np.linalg.norm(K @ vector - mu * (M @ vector)) < 1e-8 * np.linalg.norm(K)


# ----------------------------------------------------------------------------- contact
def test_a_heated_block_pressing_on_a_wall_touches_it_with_small_penetration(tmp_path):
    """Director along y: heating lengthens the block along x (by 17.5 % at T_NI, rho^-1/2)
    into a wall 0.12 mm past its free end; clamped at x = 0.  Pressed by ~4 %, below the
    sideways buckling strain of the clamped block sliding on the wall (~5 %)."""
    mesh = box(3, 2, 2)
    tol = 1e-12
    regions = MeshRegions(mesh, {"all": np.arange(mesh.nelements)}, {
        "left": facets(mesh, lambda p: np.abs(p[0]) < tol),
        "right": facets(mesh, lambda p: np.abs(p[0] - 1e-3) < tol)})
    spec = MeshSceneSpec(regions, "3d", {"all": lce(director=(0.0, 1.0, 0.0))},
                         [BoundarySpec("left", "clamp")],
                         walls=[WallSpec((1.12e-3, 0.0, 0.0), (-1.0, 0.0, 0.0), "auto",
                                         "right")])
    _, result = run(spec, settings(["temperature.steps=8"]), tmp_path)
    q = result.quantities
    assert result.extra["status"] == "ok", result.extra["reasons"]
    assert q["contact_force"] > 0 and q["contact_area"] > 0
    # first contact located on the wall-free twin problem, between the recorded steps
    path = read_results(tmp_path).path
    touching = path["contact_force"] > 0
    before = path["temperature"][~touching].max()
    assert before < q["T_first_contact"] < path["temperature"][touching].min()
    assert result.extra["checks"]["penetration"]["value"] < 0.02
    assert any(text.startswith("in contact from") for text in result.extra["events"])
    # the wall pushes the block along -x with contact_force; the clamp holds it along +x
    assert q["reaction_left_x"] == pytest.approx(q["contact_force"], rel=1e-6)


# ----------------------------------------------------------------------------- films
def test_a_membrane_film_on_a_rotated_face_is_the_same_film():
    """A film on a tilted face (per-facet frames) against the same body in the coordinate
    frame: the energy is invariant and the residual rotates with the body."""
    from skfem import CellBasis, ElementHex2

    from lce_cli.forms.membrane import MembraneFilm

    mesh = box(2, 2, 1)
    angle = 0.4
    Q = np.array([[1.0, 0.0, 0.0], [0.0, math.cos(angle), -math.sin(angle)],
                  [0.0, math.sin(angle), math.cos(angle)]])
    rotated = MeshHex(Q @ mesh.p, mesh.t)
    top = facets(mesh, lambda p: np.abs(p[2] - 0.8e-3) < 1e-12)
    flat = MembraneFilm(CellBasis(mesh, ElementHex2()), top, 1e-6, 3e9, 0.32)
    tilted = MembraneFilm(CellBasis(rotated, ElementHex2()), top, 1e-6, 3e9, 0.32,
                          normal_axis=None)
    u = 1e-5 * np.random.default_rng(2).standard_normal((flat.n_u // 3, 3))
    u_rotated = (Q @ u.T).T.ravel()
    assert tilted.energy(u_rotated) == pytest.approx(flat.energy(u.ravel()), rel=1e-12)
    np.testing.assert_allclose(tilted.residual(u_rotated, 1.0).reshape(-1, 3),
                               (Q @ flat.residual(u.ravel(), 1.0).reshape(-1, 3).T).T,
                               atol=1e-12 * np.abs(flat.residual(u.ravel(), 1.0)).max())


def test_a_film_on_the_top_face_bends_the_heated_plate(tmp_path):
    mesh = box(4, 1, 2, size=(2e-3, 0.5e-3, 0.3e-3))
    tol = 1e-12
    regions = MeshRegions(mesh, {"all": np.arange(mesh.nelements)}, {
        "top": facets(mesh, lambda p: np.abs(p[2] - 0.3e-3) < tol)})
    spec = MeshSceneSpec(regions, "3d", {"all": lce(director=(1.0, 0.0, 0.0))}, [],
                         films=[FilmSpec("top", 1e-6, 3.25e9, 0.32)])
    _, result = run(spec, settings(["temperature.steps=4"]), tmp_path)
    # heating shortens the plate along the director; the stiff top film resists: it bends
    assert result.quantities["max_deflection"] > 1e-6
    assert result.extra["status"] == "ok", result.extra["reasons"]


# ----------------------------------------------------------------------------- bad input
def _bad(spec_change):
    spec = beam(8, 1, 2, 0.15e-3, symmetric=True)
    spec_change(spec)
    with pytest.raises(CaseError) as error:
        build_scene(spec, settings())
    return error.value


@pytest.mark.parametrize(("change", "key", "text"), [
    (lambda s: s.materials.update(rod=lce("rod")), "materials.rod", "it has: beam"),
    (lambda s: s.materials.clear(), "materials", "no material"),
    (lambda s: s.boundaries.append(BoundarySpec("inlet", "clamp")), "boundaries.inlet",
     "ends, midwidth"),
    (lambda s: s.walls.append(WallSpec((0, 0, 0), (0, 1, 0), "auto", "side")),
     "walls[0].surface", "not a surface region"),
    (lambda s: s.films.append(FilmSpec("top", 1e-6, 3e9, 0.32)), "films.top",
     "not a surface region"),
    (lambda s: s.boundaries.append(BoundarySpec("ends", "symmetry", 2)),
     "boundaries.ends.symmetry", "not a plane z = const"),
    (lambda s: s.boundaries.append(BoundarySpec("midwidth", "displacement",
                                                values=(None, 1e-6, None))),
     "boundaries.midwidth.displacement", "contradicts"),
    (lambda s: s.boundaries.append(BoundarySpec("ends", "roller", 5)),
     "boundaries.ends.roller", "not an axis"),
])
def test_bad_inputs_name_the_key(change, key, text):
    error = _bad(change)
    assert error.key == key
    assert text in str(error)


# ----------------------------------------------------------------------------- case files
VALVE_MESH = Path(__file__).resolve().parents[1] / "data" / "meshes" / "valve.msh"


def valve_case(tmp_path, **changes) -> Path:
    """A case file on tests/data/meshes/valve.msh (the whole 3.9 x 0.3 x 0.63 mm beam,
    8 x 2 x 2 hexahedra, mm), both ends clamped, the channel walls 0.35 mm off the sides."""
    case = {"scene": "mesh", "model": "3d",
            "geometry": {"mesh": str(VALVE_MESH), "unit": "mm"},
            "materials": {"beam": {"type": "lce", "E": "60 kPa", "nu": 0.5,
                                   "director": [0, 0, 1]}},
            "boundaries": {"clamp_left": "clamp", "clamp_right": "clamp"},
            "walls": [{"point": [0, "-0.35 mm", 0], "normal": [0, 1, 0],
                       "surface": "side_minus"},
                      {"point": [0, "0.65 mm", 0], "normal": [0, -1, 0],
                       "surface": "side_plus"}],
            "analysis": {"critical_tolerance": 1e-4}, **changes}
    path = tmp_path / "valve.yaml"
    path.write_text(yaml.safe_dump(case))
    return path


def test_a_case_file_gives_the_critical_point_of_the_same_mesh_built_in_python(tmp_path):
    from lce_cli import run_case

    summary = run_case(valve_case(tmp_path, analysis={"critical_tolerance": 1e-4,
                                                      "stop_after": "critical"}),
                       out=tmp_path / "out")
    L, b, H = 3.9e-3, 0.3e-3, 0.63e-3
    mesh = MeshHex.init_tensor(np.linspace(0, L, 9), np.linspace(0, b, 3),
                               np.linspace(0, H, 3))
    tol = 1e-9 * L
    regions = MeshRegions(mesh, {"beam": np.arange(mesh.nelements)}, {
        "ends": facets(mesh, lambda p: (np.abs(p[0]) < tol) | (np.abs(p[0] - L) < tol))})
    case = settings(["analysis.critical_tolerance=1e-4"])
    scene = build_scene(MeshSceneSpec(regions, "3d", {"beam": lce("beam")},
                                      [BoundarySpec("ends", "clamp")]), case)
    mine = critical_point(scene.info["body"], case, scene.load)
    assert summary["quantities"]["T_critical"] == pytest.approx(mine["T_critical"], abs=1e-6)
    assert summary["critical_mode"] == "first_mode"
    assert summary["mesh"]["cells"] == 32 and summary["mesh"]["element_type"] == "MeshHex1"


@pytest.fixture(scope="module")
def valve_run(tmp_path_factory):
    """The whole pipeline on the valve file, uninterrupted (~7 s)."""
    from lce_cli.pipeline import run_case

    folder = tmp_path_factory.mktemp("valve")
    case = valve_case(folder)
    return case, run_case(case, out=folder / "out"), folder / "out"


def test_a_case_file_runs_through_buckling_into_contact_with_plots_and_xdmf(valve_run):
    """Buckled, pressed on the wall, the secondary bifurcation near T_NI reported as the
    built-in microvalve's is."""
    _, summary, out = valve_run
    q = summary["quantities"]
    assert summary["status"] in ("ok", "warning")
    assert all(r.startswith("followed_branch_stable") for r in summary["reasons"])
    assert summary["checks"]["branch_switch"]["ok"]
    assert summary["checks"]["penetration"]["ok"]
    assert q["T_critical"] < q["T_first_contact"] < q["T_final"] == pytest.approx(80.5)
    assert q["contact_force"] > 0 and q["max_deflection"] > 0.3e-3  # across the 0.35 mm gap
    # the two clamps share the wall's push (the beam is symmetric about mid-span)
    assert q["reaction_clamp_left_y"] == pytest.approx(q["reaction_clamp_right_y"], rel=1e-6)
    assert (out / "results.xdmf").is_file()
    assert (out / "path_response.png").is_file() and (out / "path_quantities.png").is_file()
    results = read_results(out)
    assert results.modes[0]["displacement"].shape == (81, 3)


@pytest.mark.parametrize("stage, after", [("critical", 1), ("path", 12)])
def test_an_interrupted_run_resumes_to_the_uninterrupted_answer(tmp_path, monkeypatch, stage,
                                                                after, valve_run):
    """Interrupted right after its ``after``-th checkpoint of ``stage`` (as SIGINT does: the
    step written, RunInterrupted), then ``--resume``d: every quantity as the run never
    interrupted, to 1e-7 relative (a resumed load-control segment restarts without the
    secant predictor: equal within Newton's tolerance, not bit for bit)."""
    from lce_cli import pipeline
    from lce_cli.interrupts import RunInterrupted
    from lce_cli.pipeline import run_case

    case, reference, reference_out = valve_run
    original, seen = pipeline.Recorder.checkpoint, [0]

    def checkpoint(self, name, *args, **kwargs):
        original(self, name, *args, **kwargs)
        if name == stage:
            seen[0] += 1
            if seen[0] == after:
                raise RunInterrupted(2)

    monkeypatch.setattr(pipeline.Recorder, "checkpoint", checkpoint)
    out = tmp_path / "resumed"
    with pytest.raises(RunInterrupted):
        run_case(case, out=out)
    monkeypatch.setattr(pipeline.Recorder, "checkpoint", original)
    resumed = run_case(case, out=out, resume=True)
    assert resumed["status"] == reference["status"]
    for name, value in reference["quantities"].items():
        if value is None:
            assert resumed["quantities"][name] is None, name
        else:
            assert resumed["quantities"][name] == pytest.approx(value, rel=1e-7, abs=1e-12), name
    assert len(read_results(out).path["temperature"]) == len(
        read_results(reference_out).path["temperature"])


@pytest.mark.parametrize("director, broken", [
    ({"pattern": "splay_bend", "axis": 2, "from": 0.0, "to": 0.63e-3, "planar": [1, 0, 0]},
     False),  # turns in the x-z plane: the mid-width mirror keeps it
    ({"pattern": "twisted_nematic", "axis": 2, "from": 0.0, "to": 0.63e-3, "start": [1, 0, 0],
      "twist": 90.0}, True),  # turns through y: the mirror image is the opposite twist
])
def test_a_director_pattern_keeps_or_breaks_a_declared_symmetry(director, broken):
    spec = beam(8, 1, 2, 0.15e-3, symmetric=True)
    spec.materials["beam"] = MaterialSpec("beam", "lce", LCE_E, 0.5, director)
    scene = build_scene(spec, settings())
    body = scene.info["body"]
    assert (body.rollers == ("midwidth",)) is broken
    assert [p.name for p in body.planes] == ([] if broken else ["midwidth"])
    # the eigen-stretch is a field at the quadrature points
    G = body.fe_regions[0].load.eigen_stretch_at(0.5)
    assert G.shape == (3, 3, body.mesh.nelements, body.assembler.dx.shape[1])


def test_a_temperature_gradient_across_a_declared_symmetry_breaks_it():
    from lce_cli.scenes.mesh.spec import TemperatureField

    spec = beam(8, 1, 2, 0.15e-3, symmetric=True)
    spec.temperature_field = TemperatureField("linear", axis=1, points=(0.0, 0.3e-3),
                                              rise=(1.0, 0.5))
    scene = build_scene(spec, settings())
    assert scene.info["body"].rollers == ("midwidth",)
    assert "broken by the temperature field" in scene.info["warnings"][0]
