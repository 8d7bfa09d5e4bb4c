"""Microvalve (paper Figs. 2-3): a clamped LCE beam heated until it buckles into a channel wall.

Geometry: length L along x between the clamps, width b along y (across the channel), height H
along z.  With the director along the height, heating shortens the beam along the director and
lengthens it across, so the clamps compress it along x until it buckles: sideways (across the
width) when b < H, along the height when H < b.

A declaration, driven by :mod:`lce_cli.analysis`:

* **Symmetry planes** (data): mid-span x = L/2, mid-width y = b/2 and, in 3D, mid-height
  z = H/2.  A plane the director breaks (a tilted director) is dropped with a note, and the
  model then covers both sides of it.  The heating path is solved on the part of the beam the
  kept planes cut out, in the fully symmetric class; stability is asked in every parity class
  (2^k of them: sideways, along_height, antisymmetric about mid-span, twist, ...), and
  ``T_critical`` is the first crossing over all of them (``critical_mode`` names the class).
* **Post-buckling** runs on the model that keeps only the planes the critical mode is
  symmetric about, with the mode mirrored onto it as the paper's imperfection (A0 =
  imperfection x the section's thickness along the mode: the width for the sideways mode)
  and a verified branch switch at T_critical; load control hands over to pseudo-arclength
  at a limit point, the followed branch's inertia is watched for a secondary bifurcation
  (``T_secondary``), contact onset and lift-off are events.
* **Checks**: the branch switch found a stable buckled branch, the buckled amplitude exceeds
  the imperfection, the penetration is a small part of the gap, the followed branch stayed
  stable, the path reached T_final.  Any failed check makes the run ``warning``.
* `model: plane_stress` is the length-width plane with the incompressible thickness stretch
  eliminated exactly; the director is then the plane's normal.

References: ``T_critical_euler`` is the clamped Euler strut eps_c = pi^2 t^2 / (3 L^2) in the
critical mode's direction (t = b sideways, H along the height; the paper's 66.1 degC with the
additive convention), ``T_critical_euler_current_section`` the same with the section thickness
stretched by the eigen-stretch at that temperature.  ``T_critical_linear`` is linearised
buckling about the reference state (the lowest over the classes), ``T_critical`` the path's
crossing refined to a quarter of ``analysis.critical_tolerance``, with
``T_critical_error_estimate`` from the same class on the mesh of refinement k - 1 (Richardson
with the observed order ``ORDER_GRADED``).
"""

from __future__ import annotations

import math

import numpy as np
from skfem import MeshHex, MeshQuad

from lce_cli.analysis.checks import Checks, postbuckling_checks
from lce_cli.analysis.critical import (
    SCREEN_EIGENVALUE_FRACTION,
    SCREEN_PREDICTION_FACTOR,
    SCREEN_TRUST,
    ClassView,
    class_stage,
    class_table,
    first_critical,
    screened_classes,
    screening_holds,
)
from lce_cli.analysis.path import PathSolvers
from lce_cli.analysis.postbuckling import ClassWatch, Events, follow_buckled
from lce_cli.analysis.symmetry import (
    ParityClass,
    SymmetryPlane,
    antisymmetric_planes,
    class_fixed_dofs,
    extend_mode,
    kept_planes,
    parity_classes,
)
from lce_cli.forms.mixed import MixedAssembler
from lce_cli.meshing import microvalve_divisions
from lce_cli.model import (
    Constraints,
    FEProblem,
    Region,
    cauchy_at_points,
)
from lce_cli.scenes.base import (
    Scene,
    SceneResult,
    inverse_bulk_modulus,
    newton_options,
    output_mesh,
    release_assemblers,
    shear_modulus,
    thermal_load,
)
from lce_cli.solver.errors import StepTooSmallError
from lce_cli.solver.roots import root_in

# observed convergence order of T_critical on graded 3D meshes (2.31 measured by `make study`;
# 0.89 on uniform meshes, see docs/microvalve_study.md): turns a two-mesh difference into an
# error estimate (at refinement 2 it predicts 0.0069 K against the measured 0.0068 K)
ORDER_GRADED = 2.3

# modes named by the planes they are antisymmetric about
COMBINED_MODES = {
    frozenset({"midwidth", "midheight"}): "twist",
    frozenset({"midspan", "midwidth"}): "sideways_antisymmetric_midspan",
    frozenset({"midspan", "midheight"}): "along_height_antisymmetric_midspan",
    frozenset({"midspan", "midwidth", "midheight"}): "twist_antisymmetric_midspan",
}
# the displacement component a mode deflects (its direction) and the section thickness key
MODE_DIRECTION = {"midwidth": (1, "width"), "midheight": (2, "height")}
PAPER = {"convention": "additive", "T_critical_euler": 66.1, "T_critical_linear": 66.6,
         "T_critical": 67.0}


# ----------------------------------------------------------------------------- geometry
def graded_nodes(length: float, elements: int, grading: float) -> np.ndarray:
    """Nodes on [0, length], element sizes growing geometrically from 0 so that the last
    element is ``grading`` times the first (1 = uniform): fine at the clamp, where the clamped
    edge meets the free faces in a stress singularity."""
    if elements == 1 or grading == 1.0:
        return np.linspace(0.0, length, elements + 1)
    ratio = grading ** (1.0 / (elements - 1))
    sizes = ratio ** np.arange(elements)
    return np.concatenate([[0.0], np.cumsum(sizes)]) * length / sizes.sum()


divisions = microvalve_divisions  # the mesh's element counts (lce_cli.meshing)


def symmetry_planes(case) -> list[SymmetryPlane]:
    g = case.geometry
    planes = [SymmetryPlane("midspan", 0, g.length / 2, "antisymmetric_midspan"),
              SymmetryPlane("midwidth", 1, g.width / 2, "sideways")]
    if case.model == "3d":
        planes.append(SymmetryPlane("midheight", 2, g.height / 2, "along_height"))
    return planes


class BeamModel:
    """The part of the beam that a set of kept symmetry planes cuts out, and its problems.

    Each kept plane halves the extent across it (the lower half: x <= L/2, y <= b/2,
    z <= H/2); a dropped plane leaves the whole extent.  Problems on the model differ only in
    their constraints (the clamp plus a parity class's plane conditions) and walls, so a
    state of one is a state of all (``tangent_at_full``).
    """

    def __init__(self, case, planes: list[SymmetryPlane], counts: dict[str, int] | None = None,
                 load=None, mesh=None):
        self.case, self.planes = case, list(planes)
        self.load = load or thermal_load(case)
        self.names = {p.name for p in self.planes}
        self.mesh = mesh if mesh is not None else self._mesh(counts or divisions(case))
        self.assembler = MixedAssembler(self.mesh, case.model)
        self.dim = self.assembler.dim
        self.tolerance = 1e-9 * case.geometry.length

    def _mesh(self, counts):
        g, grading = self.case.geometry, self.case.mesh.grading
        half = graded_nodes(g.length / 2, counts["x"], grading)
        x = half if "midspan" in self.names else np.concatenate(
            [half, g.length - half[-2::-1]])
        ny = counts["y"] // 2 if "midwidth" in self.names else counts["y"]
        y = np.linspace(0.0, g.width / 2 if "midwidth" in self.names else g.width,
                        max(ny, 1) + 1)
        if self.case.model != "3d":
            return MeshQuad.init_tensor(x, y)
        nz = counts["z"] if "midheight" in self.names else 2 * counts["z"]
        z = np.linspace(0.0, g.height / 2 if "midheight" in self.names else g.height, nz + 1)
        return MeshHex.init_tensor(x, y, z)

    def classes(self) -> list[ParityClass]:
        return parity_classes(self.planes, COMBINED_MODES)

    def _clamp_dofs(self) -> np.ndarray:
        g, dim, x = self.case.geometry, self.dim, self.assembler.basis.doflocs
        free_height = self.case.clamp == "free_height" and dim == 3
        components = [0, 1] if free_height else list(range(dim))
        ends = np.abs(x[0]) < self.tolerance
        if "midspan" not in self.names:
            ends |= np.abs(x[0] - g.length) < self.tolerance
        nodes = np.flatnonzero(ends)
        fixed = [(dim * nodes[:, None] + np.asarray(components)[None, :]).ravel()]
        if free_height:
            # the end faces slide along the height about their mid-height line, which stays
            # in place: without it every class antisymmetric about mid-height would hold the
            # rigid translation along the height (the 1/8 model implied it by symmetry)
            line = nodes[np.abs(x[2, nodes] - g.height / 2) < self.tolerance]
            if line.size == 0:
                line = nodes[[np.argmin(np.abs(x[2, nodes] - g.height / 2))]]
            fixed.append(dim * line + 2)
        return np.concatenate(fixed)

    def problem(self, parity_class: ParityClass | None = None, walls=None) -> FEProblem:
        parity_class = parity_class or self.classes()[0]
        fixed = np.unique(np.concatenate([
            self._clamp_dofs(),
            class_fixed_dofs(self.assembler.basis.doflocs, self.dim, parity_class,
                             self.tolerance)]))
        lce = self.case.lce
        region = Region("lce", np.arange(self.mesh.nelements), shear_modulus(lce.E, lce.nu),
                        inverse_bulk_modulus(lce.E, lce.nu))
        return FEProblem(self.assembler, [region], self.load,
                         Constraints(self.assembler.n_u, fixed), extra_terms=walls)

    def imperfect(self, vertex_displacement: np.ndarray, amplitude: float) -> BeamModel:
        mesh = type(self.mesh)(self.mesh.p + amplitude * vertex_displacement.T, self.mesh.t)
        return BeamModel(self.case, self.planes, load=self.load, mesh=mesh)


def _check_model(case) -> None:
    from lce_cli.config import CaseError

    if case.model != "3d":
        if case.model == "plane_stress" and case.lce.nu < 0.5:
            raise CaseError(f"{case.lce.nu!r}: plane_stress is for the incompressible LCE;"
                            " allowed: 0.5", key="lce.nu")
        if not np.allclose(np.abs(case.lce.director), [0, 0, 1]):
            raise CaseError(f"{case.lce.director}: the 2D models of the length-width"
                            " plane need the director along z (the height)",
                            key="lce.director")


# ----------------------------------------------------------------------------- analytic
def euler_strain(case, thickness: float | None = None) -> float:
    """Critical compressive strain of the clamped Euler strut, pi^2 t^2 / (3 L^2) (t: the
    width unless given)."""
    t = case.geometry.width if thickness is None else thickness
    return math.pi**2 * t**2 / (3.0 * case.geometry.length**2)


def axial_strain(load, load_parameter: float) -> float:
    """The compressive eigen-strain along the beam (x) that the clamps hold: 1 - G_xx
    (multiplicative: the stretch ratio; additive: the accumulated difference)."""
    return float(load.eigen_stretch_at(load_parameter)[0, 0] - 1.0)


def euler_critical_temperature(case, load=None, direction: str = "midwidth",
                               current_section: bool = False) -> float:
    """Temperature where the clamps' eigen-strain along x reaches the clamped Euler strain of
    the mode deflecting across the section's ``width`` (sideways) or ``height``; with
    ``current_section`` the thickness is stretched by the eigen-stretch (the height shrinks on
    heating when the director is along it).  NaN if it is not reached by T_final."""
    load = load or thermal_load(case)
    component, key = MODE_DIRECTION.get(direction, (1, "width"))
    thickness = getattr(case.geometry, key)

    def excess(s):
        t = thickness * (load.eigen_stretch_at(s)[component, component] if current_section
                         else 1.0)
        return axial_strain(load, s) - euler_strain(case, t)

    if not excess(0.0) < 0.0 < excess(1.0):
        return math.nan
    return load.temperature_at(root_in(excess, 0.0, 1.0))


def elastica_deflection(case, load, load_parameter: float, strain_critical: float) -> float:
    """Midspan deflection of the clamped elastica, delta = (2L/pi) sqrt(eps - eps_c)."""
    eps = axial_strain(load, load_parameter)
    return 2 * case.geometry.length / math.pi * math.sqrt(max(eps - strain_critical, 0.0))


# ----------------------------------------------------------------------------- stability
def _load_tolerance(case, load, temperature: float | None = None) -> float:
    """A quarter of ``analysis.critical_tolerance`` (K) as a load-parameter tolerance at
    ``temperature`` (default: the Euler estimate, or mid-range): ds/dT varies along eq. 1
    and is infinite at T_NI, so the conversion is local."""
    if temperature is None or not math.isfinite(temperature):
        temperature = euler_critical_temperature(case, load)
    if not math.isfinite(temperature):
        temperature = 0.5 * (load.T_reference + load.T_final)
    low = min(temperature, load.T_NI - 0.02)
    ds_dT = abs(load.load_parameter_at(low + 0.01) - load.load_parameter_at(low - 0.01)) / 0.02
    return 0.25 * case.analysis.critical_tolerance * ds_dT


def critical_point(case, counts=None, load=None, labels: list[str] | None = None,
                   starts: dict[str, float] | None = None) -> dict:
    """T_critical over the parity classes of the director-kept planes (or the ``labels``);
    ``starts``: per class, where its secant starts (a coarser mesh's crossing)."""
    load = load or thermal_load(case)
    planes, notes = kept_planes(symmetry_planes(case), case.lce.director)
    model = BeamModel(case, planes, counts, load)
    classes = model.classes()
    stage = class_stage(model.problem(classes[0]),
                        {c.label: model.problem(c) for c in classes[1:]
                         if labels is None or c.label in labels},
                        PathSolvers.from_case(case), keep_path=labels is None
                        or classes[0].label in labels)
    classes = {c.label: c for c in classes}
    result = first_critical(stage, s_max=1.0, tolerance=_load_tolerance(case, load),
                            starts=starts)
    predictions = [c.predicted for c in result.classes.values()]
    s_linear = min(predictions) if predictions else math.inf
    return {
        "T_critical": load.temperature_at(result.load_parameter) if result.found else math.nan,
        "s_critical": result.load_parameter if result.found else math.nan,
        "T_critical_linear": load.temperature_at(s_linear) if s_linear <= 1.0 else math.nan,
        "s_linear": s_linear, "critical_mode": result.label, "mode": result.mode,
        "state": result.state, "result": result, "classes": classes, "model": model,
        "views": stage.views, "symmetric": stage.path, "notes": notes,
        "problems": [stage.path] + [v.stability_problem for v in stage.views.values()
                                    if hasattr(v, "stability_problem")],
        "dofs": stage.path.size, "cells": model.mesh.nelements,
        "solves": result.solves, "eigensolves": result.eigensolves,
    }


def coarser(case) -> tuple[dict[str, int], float]:
    """The companion mesh of the error estimate and its size ratio: refinement k - 1 (ratio
    k / (k - 1)); refinement 1 halves x and z (the width keeps its one element per half)."""
    k = case.mesh.refinement
    if k >= 2:
        lower = case.model_copy(update={"mesh": case.mesh.model_copy(update={"refinement": k - 1})})
        return divisions(lower), k / (k - 1)
    counts = divisions(case)
    return {"x": counts["x"] // 2, "y": counts["y"], "z": max(1, counts["z"] // 2)}, 2.0


# ----------------------------------------------------------------------------- post-buckling
def mode_direction(parity_class: ParityClass, mode_u: np.ndarray, dim: int) -> int:
    """The displacement component the mode deflects: y for a mode antisymmetric about the
    mid-width plane, z about the mid-height plane, else its largest component."""
    antisymmetric = {p.name for p, parity in zip(parity_class.planes, parity_class.parities,
                                                 strict=True) if parity < 0}
    for name in ("midwidth", "midheight"):
        if name in antisymmetric and MODE_DIRECTION[name][0] < dim:
            return MODE_DIRECTION[name][0]
    return int(np.argmax(np.abs(mode_u.reshape(-1, dim)).max(axis=0)))


class Amplitude:
    """The buckling amplitude of a displacement field: the mean deflection of the mid-span
    section along the mode's direction (for the sideways mode: ``midspan_deflection``), or,
    for a mode antisymmetric about mid-span (zero there), the deflection at the node where
    the mode is largest."""

    def __init__(self, case, assembler: MixedAssembler, component: int, mode_u: np.ndarray):
        x, dim = assembler.basis.doflocs, assembler.dim
        self.dim, self.component = dim, component
        g = case.geometry
        section = np.flatnonzero(np.abs(x[0] - g.length / 2) < 1e-9 * g.length)
        values = mode_u.reshape(-1, dim)[:, component]
        self.nodes = section
        if section.size == 0 or abs(values[section].mean()) < 1e-6 * np.abs(values).max():
            self.nodes = np.array([int(np.argmax(np.abs(values)))])

    def __call__(self, u_full: np.ndarray) -> float:
        return float(np.mean(u_full[self.dim * self.nodes + self.component]))


def reduced(problem: FEProblem, displacement: np.ndarray) -> np.ndarray:
    """The free-unknown vector of a full displacement field (pressures zero)."""
    state = np.zeros(problem.size)
    mapped = np.flatnonzero(problem.mapping[: problem.assembler.n_u] >= 0)
    state[problem.mapping[mapped]] = displacement[mapped]
    return state


def _walls(case, problem: FEProblem, which: list[str], perfect_mesh):
    """Penalty walls on the beam's side faces present in the model: at y = -gap (toward -y)
    and y = b + gap.  Faces are picked on the perfect mesh (same topology)."""
    from lce_cli.contact.walls import PenaltyWall, resolve_penalty

    g, gap = case.geometry, case.contact.gap
    basis = problem.assembler.basis
    tol = 1e-9 * g.length
    walls = []
    sides = {"minus": (lambda p: np.abs(p[1]) < tol, (0.0, 1.0, 0.0), -gap),
             "plus": (lambda p: np.abs(p[1] - g.width) < tol, (0.0, -1.0, 0.0),
                      -(g.width + gap))}
    for side in which:
        facets, normal, offset = sides[side]
        dim = problem.assembler.dim
        facet_indices = perfect_mesh.facets_satisfying(facets, boundaries_only=True)
        if len(facet_indices) == 0:
            continue
        wall = PenaltyWall(basis, facet_indices, normal[:dim], offset, penalty=1.0)
        wall.penalty = resolve_penalty(case.contact.penalty, case.lce.E, wall.element_size)
        wall.side = side
        walls.append(wall)
    return walls


def midspan_deflection(case, problem: FEProblem, full: np.ndarray) -> float:
    """Mean u_y over the midspan cross-section (x = L/2)."""
    assembler = problem.assembler
    x = assembler.basis.doflocs
    nodes = np.flatnonzero(np.abs(x[0] - case.geometry.length / 2) < 1e-9 * case.geometry.length)
    return float(np.mean(full[assembler.dim * nodes + 1]))


def stress_extremes(problem: FEProblem, full: np.ndarray, load_parameter: float) -> dict:
    from lce_cli.material.neo_hookean import von_mises

    sigma = cauchy_at_points(problem, full, load_parameter)
    return {"max_von_mises": float(von_mises(sigma).max()),
            "min_axial_stress": float(sigma[0, 0].min())}


def _contact_length(case, stats: list[dict], model: BeamModel) -> float:
    """Extent D of the contact along the beam, on the finely sampled reference surface: the
    model's contact measure, mirrored about mid-span if the model is the half length, and in
    3D divided by the height the model covers (the mean over z)."""
    measure = sum(st["contact_measure"] for st in stats)
    factor = 2.0 if "midspan" in model.names else 1.0
    if case.model != "3d":
        return factor * measure
    covered = case.geometry.height / 2 if "midheight" in model.names else case.geometry.height
    return factor * measure / covered


def _refine_contact(problem, clearance, point_a, point_b, load, newton, options,
                    iterations: int = 8) -> float:
    """The load where the clearance reaches zero, by Illinois steps between a point before and
    a point after it (each a Newton solve of the wall-free problem: clearance is smooth)."""
    (s_a, x_a, c_a), (s_b, x_b, c_b) = point_a, point_b
    for _ in range(iterations):
        s_new = s_b - c_b * (s_b - s_a) / (c_b - c_a)
        guess = x_a + (s_new - s_a) / (s_b - s_a) * (x_b - x_a)
        x_new = newton(problem, guess, s_new, **options).state
        c_new = clearance(problem.full_state(x_new, s_new), s_new)
        if abs(c_new) < 1e-9 * max(abs(c_a), abs(c_b)):
            return load.temperature_at(s_new)
        if c_new > 0:
            s_a, x_a, c_a = s_new, x_new, c_new
            c_b *= 0.5  # Illinois: keep the bracket shrinking from both sides
        else:
            s_b, x_b, c_b = s_new, x_new, c_new
    return load.temperature_at(s_b - c_b * (s_b - s_a) / (c_b - c_a))


# ----------------------------------------------------------------------------- the scene
def build(case) -> Scene:
    _check_model(case)
    load = thermal_load(case)
    planes, _ = kept_planes(symmetry_planes(case), case.lce.director)
    # the output model until the analysis knows the critical mode: the sideways model
    display = BeamModel(case, [p for p in planes if p.name != "midwidth"], load=load)
    problem = display.problem()
    points, cells, cell_type = output_mesh(display.mesh)
    return Scene("microvalve", problem, load, points, cells, cell_type,
                 info={"problems": [problem]})


def _quantities_so_far(recorder) -> dict:
    own = getattr(recorder, "quantities", None)
    return own if isinstance(own, dict) else {}


def _sides(case) -> list[str]:
    if not case.contact.enabled:
        return []
    if case.contact.walls == "both":
        return ["minus", "plus"]
    return ["plus"] if case.analysis.branch > 0 else ["minus"]


def _searched_critical(scene: Scene, case, recorder, checks: Checks):
    """(fine, coarse, ratio): the critical point searched on the fine mesh over the classes
    the coarse companion mesh does not screen out (``analysis.class_screening: coarse``,
    :func:`~lce_cli.analysis.critical.screened_classes`), the coarse search over every class
    (None with ``none``), and the meshes' size ratio.  Why: seven of the 3D valve's eight
    classes lie far from critical, and each costs the fine mesh a pattern, factorizations and
    Krylov solves that the coarse mesh does for a sixth of the time."""
    load = scene.load
    coarse_counts, ratio = coarser(case)
    coarse, screened = None, []
    if case.analysis.class_screening == "coarse":
        recorder.stage("symmetry classes on the coarser mesh (screening, error estimate)", 0.0)
        coarse = critical_point(case, counts=coarse_counts, load=load)
        coarse["class_table"] = class_table(coarse["result"], load.temperature_at)
        scene.info["problems"] += coarse["problems"]
        screened = screened_classes(coarse["result"])
    recorder.stage("critical point (all symmetry classes)" if not screened else
                   "critical point (the classes the coarser mesh keeps)", 0.0)
    labels = [c for c in coarse["class_table"] if c not in screened] if screened else None
    # the coarse crossings start the fine secants (one path solve fewer: critical module)
    starts = {label: info.crossing for label, info in coarse["result"].classes.items()
              if math.isfinite(info.crossing)} if coarse is not None else None
    fine = critical_point(case, load=load, labels=labels, starts=starts)
    if screened and not screening_holds(fine["result"], coarse["result"]):
        checks.note("class screening distrusted: the first crossing moved from s ="
                    f" {coarse['s_critical']:.6g} (coarser mesh) to {fine['s_critical']:.6g},"
                    f" more than {SCREEN_TRUST:.0%}: every class searched on the fine mesh")
        scene.info["problems"] += fine["problems"]
        fine, screened = critical_point(case, load=load), []  # no starts: distrusted
    elif screened:
        checks.note(f"{len(screened)} of {len(coarse['class_table'])} symmetry classes judged on"
                    f" the coarser mesh only ({', '.join(screened)}): no crossing, predictions"
                    f" >= {SCREEN_PREDICTION_FACTOR:g}x the first crossing and lowest"
                    f" eigenvalues there >= {SCREEN_EIGENVALUE_FRACTION:g}x their reference"
                    " values (analysis.class_screening: none searches all on the fine mesh)")
    fine["screened"] = screened
    return fine, coarse, ratio


def critical_stage(scene: Scene, case, recorder, checks: Checks, quantities: dict) -> dict:
    """T_critical over every class with its two-mesh error estimate, and the Euler references
    for the critical mode's direction (``quantities`` filled as they are known)."""
    load = scene.load
    point = recorder.resume_point("critical")
    if point is not None and point["data"].get("done"):
        fine = resumed_critical(case, load, point)
        quantities.update({k: _number(v) for k, v in point["data"]["quantities"].items()})
        for note in fine["notes"]:
            checks.note(note)
        return fine
    fine, coarse, ratio = _searched_critical(scene, case, recorder, checks)
    label = fine["critical_mode"]
    table = {c: {**row, "mesh": "fine"}
             for c, row in class_table(fine["result"], load.temperature_at).items()}
    # in the model's class order; a class screened out keeps the coarse mesh's row, so marked
    fine["class_table"] = table if coarse is None else {
        c: table.get(c, {**row, "mesh": "coarse"}) for c, row in coarse["class_table"].items()}
    for note in fine["notes"]:
        checks.note(note)
    quantities["T_critical_linear"] = fine["T_critical_linear"]
    quantities["T_critical"] = fine["T_critical"]
    fine["class"] = fine["classes"].get(label) if label else None
    antisymmetric = antisymmetric_planes(fine["class"])
    direction = next((n for n in ("midwidth", "midheight") if n in antisymmetric), "midwidth")
    quantities["T_critical_euler"] = euler_critical_temperature(case, load, direction)
    quantities["T_critical_euler_current_section"] = euler_critical_temperature(
        case, load, direction, current_section=True)
    planes = {p.name for p in symmetry_planes(case)}
    for name, mode in (("midwidth", "sideways"), ("midheight", "along_height")):
        if name in planes:
            quantities[f"T_critical_euler_{mode}"] = euler_critical_temperature(case, load, name)
    quantities["T_critical_coarse"] = quantities["T_critical_error_estimate"] = math.nan
    if label is None:
        checks.note(f"no instability up to T_final = {load.temperature_at(1.0):.2f} degC: the"
                    f" lowest eigenvalue of every symmetry class ({', '.join(fine['views'])})"
                    " stays positive")
    else:
        crossing = coarse["result"].classes[label].crossing if coarse else math.inf
        if not math.isfinite(crossing):  # the coarse mesh has not located this class's
            recorder.stage("critical point on the coarser mesh (error estimate)", 0.0)
            alone = critical_point(case, counts=coarser(case)[0], load=load, labels=[label])
            scene.info["problems"] += alone["problems"]
            crossing = alone["s_critical"]
        T_coarse = load.temperature_at(crossing) if math.isfinite(crossing) else math.nan
        quantities["T_critical_coarse"] = T_coarse
        quantities["T_critical_error_estimate"] = abs(
            fine["T_critical"] - T_coarse) / (ratio**ORDER_GRADED - 1.0)
    scene.info["problems"] += fine["problems"]
    from lce_cli.solver import linear

    linear.clear_cache()  # the coarse mesh's symbolic analyses are not used again
    release_assemblers(scene.info["problems"])  # the path has models of its own
    # a resumed run starts after this stage: its results and the mode (as the state)
    mode = fine["mode"] if fine["mode"] is not None else np.zeros(1)
    recorder.checkpoint("critical", 0, fine["s_critical"] if label else 1.0, mode, 0.0, {
        "done": True, "quantities": {k: quantities[k] for k in CRITICAL_QUANTITIES
                                     if k in quantities},
        "critical_mode": label, "notes": fine["notes"], "class_table": fine["class_table"],
        "s_critical": fine["s_critical"], "T_critical": fine["T_critical"],
        "solves": fine["solves"], "eigensolves": fine["eigensolves"]})
    return fine


CRITICAL_QUANTITIES = ("T_critical_linear", "T_critical", "T_critical_euler",
                       "T_critical_euler_current_section", "T_critical_euler_sideways",
                       "T_critical_euler_along_height", "T_critical_coarse",
                       "T_critical_error_estimate")


def _number(value) -> float:
    """A float read back from a checkpoint's JSON (where NaN was written as null)."""
    return math.nan if value is None else float(value)


def resumed_critical(case, load, point: dict) -> dict:
    """The critical stage's result from its checkpoint: the model and class views rebuilt
    (cheap), the numbers and the mode read back."""
    data = point["data"]
    planes, notes = kept_planes(symmetry_planes(case), case.lce.director)
    model = BeamModel(case, planes, load=load)
    classes = {c.label: c for c in model.classes()}
    label = data["critical_mode"]
    path = model.problem(model.classes()[0])
    views = {c.label: (path if c.is_fundamental else ClassView(path, model.problem(c)))
             for c in model.classes()}
    return {"T_critical": _number(data["T_critical"]), "s_critical": _number(data["s_critical"]),
            "critical_mode": label, "mode": point["state"] if label else None,
            "classes": classes, "class": classes.get(label) if label else None,
            "model": model, "views": views, "notes": notes, "class_table": data["class_table"],
            "solves": data["solves"], "eigensolves": data["eigensolves"], "dofs": path.size,
            "problems": [path]}


class PostBuckling:
    """The post-buckling model (the planes the critical mode is symmetric about), the mode
    mirrored onto it, its amplitude measure, and the imperfect mesh (paper's route)."""

    def __init__(self, case, fine: dict, sides: list[str], load):
        g = case.geometry
        path_model: BeamModel = fine["model"]
        antisymmetric = antisymmetric_planes(fine["class"])
        self.planes = [p for p in path_model.planes if p.name not in antisymmetric]
        if sides and case.contact.walls != "both":
            self.planes = [p for p in self.planes if p.name != "midwidth"]  # one wall
        self.perfect = perfect = BeamModel(case, self.planes, load=load)
        dim = perfect.dim
        self.found = fine["critical_mode"] is not None
        self.mode_u, component = np.zeros(perfect.assembler.n_u), 1
        if self.found:
            view = fine["views"][fine["critical_mode"]]
            source = getattr(view, "stability_problem", view)
            half_u = source.full_state(fine["mode"], fine["s_critical"])[
                : path_model.assembler.n_u].reshape(-1, dim)
            self.mode_u = extend_mode(path_model.assembler.basis.doflocs, half_u,
                                      perfect.assembler.basis.doflocs, fine["class"], g.length)
            component = mode_direction(fine["class"], self.mode_u, dim)
        self.amplitude = Amplitude(case, perfect.assembler, component, self.mode_u)
        if self.found:  # a unit amplitude of the mode moves the structure by analysis.branch
            self.mode_u *= case.analysis.branch / self.amplitude(self.mode_u)
        self.vertex_mode = self.mode_u.reshape(-1, dim)[perfect.assembler.basis.nodal_dofs[0]]
        thickness = g.height if component == 2 else g.width
        self.imperfection = case.analysis.imperfection * thickness
        self.imperfect = perfect.imperfect(self.vertex_mode, self.imperfection)
        self.strain_critical = axial_strain(load, fine["s_critical"]) if self.found else math.inf
        self.s_critical = fine["s_critical"]

    def follow(self, case, problem: FEProblem, callback, events: Events,
               resume: dict | None = None) -> dict:
        """Onto the verified buckled branch at T_critical, then to T_final (or on from a
        checkpoint's point)."""
        load = problem.load
        return follow_buckled(
            problem, PathSolvers.from_case(case), callback, self.s_critical,
            case.analysis.branch * reduced(problem, self.mode_u),
            lambda x, s: self.amplitude(problem.full_state(x, s)[: problem.assembler.n_u]),
            lambda s: elastica_deflection(case, load, s, self.strain_critical),
            case.analysis.branch, events, resume=resume)


def _resume_of(point: dict | None) -> dict | None:
    """follow_buckled's resume point from a stage checkpoint (None: start afresh)."""
    if point is None:
        return None
    data = point["data"]
    return {"state": point["state"], "s": point["load_parameter"],
            "next_step": point["step_size"] or None,  # 0: not a load-control point
            "phase": data["phase"], "switch": data["switch"],
            "count": point["step"]}


def free_path(case, post: PostBuckling, sides, recorder, scene: Scene) -> dict:
    """The wall-free path (the deflection without the channel, and first contact where its
    clearance to the walls' planes reaches zero: smooth there, unlike the penalised one)."""
    from lce_cli.solver.newton import newton

    load, free = scene.load, post.imperfect.problem()
    scene.info["problems"].append(free)
    walls = _walls(case, free, sides, post.perfect.mesh)  # measure only: not in the problem
    point = recorder.resume_point("free_path")
    saved = point["data"] if point is not None else {}
    curve = [tuple(c) for c in saved.get("curve", [])]
    touch: dict = {"last": None, "T": _number(saved.get("T_first_contact"))}
    if point is not None:
        s0, x0 = point["load_parameter"], point["state"]
        touch["last"] = (s0, x0, clearance_of(walls, free, free.full_state(x0, s0), s0))
    if saved.get("done"):
        return {"curve": curve, "T_first_contact": touch["T"], "before_contact": []}
    # the path with the wall is this path until the beam touches: its steps are kept for it
    before_contact: list[tuple] = []

    def clearance(full, s):
        return clearance_of(walls, free, full, s)

    def callback(step, s, state, info):
        recorder.stage(f"T={load.temperature_at(s):.2f} degC", s)
        full = free.full_state(state, s)
        curve.append((load.temperature_at(s), midspan_deflection(case, free, full)))
        here = (s, state.copy(), clearance(full, s))
        if not math.isfinite(touch["T"]) and here[2] < 0 and touch["last"] is not None:
            touch["T"] = _refine_contact(free, clearance, touch["last"], here, load, newton,
                                         newton_options(case))
        touch["last"] = here
        if here[2] > 0 and len(before_contact) == step - (point["step"] + 1 if point else 0):
            before_contact.append((step, s, here[1], dict(info)))
        recorder.checkpoint("free_path", step, s, state, info.get("next_step", 0.0), {
            "phase": info["phase"], "switch": info["switch"], "curve": curve,
            "T_first_contact": touch["T"]})

    recorder.enter("path without the wall")
    post.follow(case, free, callback, Events(), resume=_resume_of(point))
    recorder.write_array("free_path/temperature", np.array([c[0] for c in curve]))
    recorder.write_array("free_path/midspan_deflection", np.array([c[1] for c in curve]))
    last = touch["last"]
    recorder.checkpoint("free_path", len(curve), last[0], last[1], 0.0, {
        "done": True, "phase": "buckled", "switch": None, "curve": curve,
        "T_first_contact": touch["T"]})
    return {"curve": curve, "T_first_contact": touch["T"],
            "before_contact": before_contact if point is None else []}


def clearance_of(walls, problem: FEProblem, full: np.ndarray, s: float) -> float:
    """Smallest gap between the beam's sampled side faces and the walls' planes (m)."""
    return min((float(w.gap(full[: problem.assembler.n_u], s).min()) for w in walls),
               default=math.inf)


def contact_path(case, post: PostBuckling, sides, recorder, scene: Scene, free: dict | None,
                 events: Events) -> dict:
    """The path with the walls, recorded step by step, its stability watched by inertia in
    every class of the post-buckling model."""
    from lce_cli.solver.linear import inertia

    load = scene.load
    problem = post.imperfect.problem()
    walls = _walls(case, problem, sides, post.perfect.mesh)
    problem.extra_terms.extend(walls)
    scene.info["problems"].append(problem)
    scene.problem = problem
    solvers = PathSolvers.from_case(case)
    watch = ClassWatch(problem, {c.label: post.imperfect.problem(c, walls)
                                 for c in post.imperfect.classes()[1:]}, inertia,
                       lambda x, s: solvers.newton(problem, x, s), _load_tolerance(
                           case, load, free["T_first_contact"] if free else None))
    track = {"peak_von_mises": 0.0, "min_axial_stress": 0.0, "in_contact": False,
             "max_amplitude": 0.0}
    point = recorder.resume_point("contact_path")
    if point is not None:
        saved = point["data"]
        track.update(saved["track"])
        for kind, at, text in saved["events"]:
            events.add(kind, at, text)
        watch.restore(saved["watch"], point["load_parameter"], point["state"])
    curve = np.array(free["curve"]).T if free else None

    def callback(step, s, state, info):
        full = problem.full_state(state, s)
        T = load.temperature_at(s)
        values = path_values(case, problem, walls, post, full, s)
        if curve is not None:
            values["midspan_deflection_free"] = float(np.interp(T, curve[0], curve[1]))
        values["unstable_directions"] = watch(s, state, info)
        track["max_amplitude"] = max(track["max_amplitude"], abs(values["buckling_amplitude"]))
        track["peak_von_mises"] = max(track["peak_von_mises"], values["max_von_mises"])
        track["min_axial_stress"] = min(track["min_axial_stress"], values["min_axial_stress"])
        touching = values["contact_force"] > 0
        if touching != track["in_contact"]:
            events.add("contact" if touching else "lift_off", s,
                       f"in contact from the step at T = {T:.3f} degC" if touching
                       else f"lift-off at T = {T:.3f} degC")
        track["in_contact"] = touching
        for w in walls if values["max_contact_pressure"] > 0 else []:
            coords, pressure = w.pressure_profile(full, s)
            if pressure.max() > 0:
                recorder.write_array(
                    f"contact_pressure/step_{recorder.steps}_{w.side}",
                    np.column_stack([coords, pressure]),
                    {"temperature": T, "side": w.side, "columns": "X Y [Z] pressure",
                     "contact_length": values["contact_length"]})
        recorder.record(step, s, state, values, info, problem=problem)
        track["values"], track["s"] = values, s
        recorder.checkpoint("contact_path", step, s, state, info.get("next_step", 0.0), {
            "phase": info["phase"], "switch": info["switch"], "events": events.items,
            "watch": watch.state(), "track": {k: v for k, v in track.items()
                                              if k not in ("switch", "walls")}})

    recorder.enter("path with the wall")
    resume = _resume_of(point)
    if resume is None and free and free["before_contact"]:
        resume = _replay(problem, free["before_contact"], callback, 10 * case.analysis.rtol)
    try:
        track["switch"] = post.follow(case, problem, callback, events, resume=resume)
    except StepTooSmallError as error:
        reached = load.temperature_at(track.get("s", 0.0))
        raise StepTooSmallError(
            f"the path with the wall could not go past T = {reached:.3f} degC: load control"
            " and pseudo-arclength both stalled there (Newton cannot settle the contact set;"
            " try another contact.penalty or mesh.refinement, or contact.enabled=false to"
            f" follow the free beam) [{error}]", load_parameter=error.load_parameter,
            step_size=error.step_size) from error
    secondary = watch.first_secondary()
    track["T_secondary"], track["secondary_mode"] = math.nan, None
    if secondary is not None:
        track["T_secondary"], track["secondary_mode"] = load.temperature_at(secondary[0]), \
            secondary[1]
        events.add("secondary_bifurcation", secondary[0],
                   f"the followed branch loses stability at T = {track['T_secondary']:.3f}"
                   f" degC (secondary bifurcation, class {secondary[1]}); the path beyond it"
                   " is the unstable continuation")
    track["most_unstable"], track["walls"] = watch.most_unstable, walls
    return track


def _replay(problem: FEProblem, steps: list[tuple], callback, rtol: float) -> dict | None:
    """Record the wall-free path's steps before first contact as the path with the wall's (the
    walls exert nothing there, so they are its equilibria: checked on the last one's residual)
    and return the point to go on from; None if the check fails (then solve afresh)."""
    from lce_cli.solver.newton import problem_norm, reference_norm

    step, s, state, info = steps[-1]
    residual = problem.residual(state, s)
    if problem_norm(problem)(residual) > rtol * reference_norm(problem, state, s, residual):
        return None
    for step, s, state, info in steps:
        callback(step, s, state, info)
    return {"state": state, "s": s, "next_step": info.get("next_step") or None,
            "phase": info["phase"], "switch": info["switch"], "count": step}


def path_values(case, problem: FEProblem, walls, post: PostBuckling, full: np.ndarray,
                s: float) -> dict[str, float]:
    """The scene's quantities at one state of the contact path (``path/<name>``)."""
    stats = [w.statistics(full, s) for w in walls]
    strain_critical = post.strain_critical
    values = {
        "midspan_deflection": midspan_deflection(case, problem, full),
        "clearance": min((float(w.gap(full[: problem.assembler.n_u], s).min()) for w in walls),
                         default=math.inf),
        "buckling_amplitude": post.amplitude(full[: problem.assembler.n_u]),
        "midspan_deflection_elastica": case.analysis.branch * elastica_deflection(
            case, problem.load, s, strain_critical) if math.isfinite(strain_critical) else 0.0,
        "max_penetration": max((st["max_penetration"] for st in stats), default=0.0),
        "max_penetration_at_penalty_points": max(
            (st["max_penetration_at_penalty_points"] for st in stats), default=0.0),
        "max_contact_pressure": max((st["max_contact_pressure"] for st in stats), default=0.0),
        "contact_force": sum(st["contact_force"] for st in stats),
        "contact_length": _contact_length(case, stats, post.perfect),
    }
    values.update(stress_extremes(problem, full, s))
    return values


UNITS = {"max_deflection": "m", "max_deflection_free": "m", "max_contact_pressure": "Pa",
         "contact_length": "m", "max_penetration": "m", "max_von_mises": "Pa",
         "max_penetration_at_penalty_points": "m", "buckling_amplitude": "m",
         "min_axial_stress": "Pa", "T_critical_error_estimate": "K"}


def analyse(scene: Scene, case, recorder) -> SceneResult:
    """Critical point over every class -> post-buckling model -> wall-free path -> path with
    the walls -> the run's checks (each stage above is a function of this module)."""
    load, checks, events, sides = scene.load, Checks(), Events(), _sides(case)
    quantities: dict[str, float] = _quantities_so_far(recorder)  # kept if the run fails
    recorder.plan([("critical point", 2.0), ("path without the wall", 3.0 if sides else 0.0),
                   ("path with the wall", 4.0)])
    recorder.enter("critical point")
    fine = critical_stage(scene, case, recorder, checks, quantities)
    extra = {"paper": PAPER, "critical_mode": fine["critical_mode"],
             "stability_classes": fine["class_table"],
             "stability_cost": {"solves": fine["solves"], "eigensolves": fine["eigensolves"],
                                "dofs": fine["dofs"]},
             "symmetry_planes": [p.name for p in fine["model"].planes],
             "mesh_divisions": divisions(case)}
    if getattr(case.analysis, "stop_after", "none") == "critical":
        checks.note("stopped after the critical point (analysis.stop_after: critical): no"
                    " post-buckling, contact, XDMF or plots")
        units = {name: "degC" for name in quantities if name.startswith("T_")}
        units["T_critical_error_estimate"] = "K"
        return SceneResult(quantities, units, {name: quantities["T_critical_euler"] for name in (
            "T_critical_euler", "T_critical", "T_critical_linear")},
            {**extra, "stopped_after": "critical", **checks.summary_extra()})
    post = PostBuckling(case, fine, sides, load)
    recorder.set_mesh(*output_mesh(post.perfect.mesh))
    if post.found:
        recorder.write_mode(0, {"displacement": post.vertex_mode}, {
            "T_critical": fine["T_critical"], "load_parameter": fine["s_critical"],
            "critical_mode": fine["critical_mode"],
            "normalisation": "buckling amplitude = branch (+-1)"})
    free = free_path(case, post, sides, recorder, scene) if sides else None
    track = contact_path(case, post, sides, recorder, scene, free, events)
    final = track["values"]
    quantities.update(
        T_final=load.temperature_at(track["s"]), max_deflection=final["midspan_deflection"],
        buckling_amplitude=final["buckling_amplitude"],
        max_contact_pressure=final["max_contact_pressure"],
        contact_length=final["contact_length"], max_penetration=final["max_penetration"],
        max_penetration_at_penalty_points=final["max_penetration_at_penalty_points"],
        max_von_mises=track["peak_von_mises"], min_axial_stress=track["min_axial_stress"],
        T_first_contact=free["T_first_contact"] if free else math.nan,
        T_secondary=track["T_secondary"])
    if free:
        quantities["max_deflection_free"] = free["curve"][-1][1]
    postbuckling_checks(checks, T_reached=quantities["T_final"], T_final=load.temperature_at(1.0),
                        switch=track["switch"] if post.found else None,
                        T_critical=fine["T_critical"], max_amplitude=track["max_amplitude"],
                        imperfection=post.imperfection, branch=case.analysis.branch,
                        most_unstable=track["most_unstable"])
    if sides:
        checks.at_most("penetration", quantities["max_penetration"] / case.contact.gap, 0.02,
                       "wall penetration over the gap: raise contact.penalty")
    for text in events.texts():
        checks.note(text)
    units = {name: "degC" for name in quantities if name.startswith("T_")}
    units.update({k: v for k, v in UNITS.items() if k in quantities})
    extra.update({"secondary_mode": track["secondary_mode"],
                  "post_buckling_planes": [p.name for p in post.planes],
                  "imperfection_amplitude": post.imperfection, "walls": sides,
                  "penalty": [w.penalty for w in track["walls"]], "events": events.texts(),
                  **checks.summary_extra()})
    return SceneResult(quantities, units, references(case, load, quantities, post, sides),
                       extra)


def references(case, load, quantities: dict, post: PostBuckling, sides) -> dict[str, float]:
    """The analytic values beside the FE ones: Euler for T_critical, and the elastica's first
    contact eps - eps_c = (pi g / 2L)^2 with the FE's own eps_c."""
    reference = {name: quantities["T_critical_euler"]
                 for name in ("T_critical_euler", "T_critical", "T_critical_linear")}
    if sides and post.found:
        eps_touch = post.strain_critical + (
            math.pi * case.contact.gap / (2 * case.geometry.length)) ** 2
        if axial_strain(load, 0.0) < eps_touch < axial_strain(load, 1.0):
            s_touch = root_in(lambda s: axial_strain(load, s) - eps_touch, 0.0, 1.0)
            reference["T_first_contact"] = load.temperature_at(s_touch)
    return reference
