"""Mesh scene: the user's own device from a mesh with named regions (issue 11).

A declaration the analysis stage drives, like the microvalve's, on a body the user drew:

* **Build**: one region per volume (an LCE material carries the eigen-stretch of eq. 1 along
  its director at the ramp temperature, a neo-Hookean one is passive), constraints from the
  boundaries (clamp; roller u_a = 0; prescribed displacement u = s * value, null components
  free; symmetry u_a = 0 on a plane a = const), follower pressures (p(s) = s * p, on the
  deformed face, :mod:`lce_cli.forms.pressure`), membrane films on tagged surfaces and penalty
  walls on a tagged surface or the whole boundary (:class:`body.MeshBody`).  A body no
  boundary holds gets a statically determinate 3-2-1 support; rigid motions a class leaves
  free get determinate point supports (both reported in the notes).
* **Symmetry planes** are the ``symmetry`` boundaries, as
  :class:`lce_cli.analysis.symmetry.SymmetryPlane` data.  The device on the other side of a
  declared plane is the mirror image of the mesh (its loads and walls included), so a plane is
  a mirror plane only if the director and the temperature field are mirror symmetric about
  it (a constant director must keep it, R n = +-n; a pattern or a temperature function of the
  coordinates is compared with its mirror image at the element centres).  A plane they break
  is *dropped* as a mirror plane and kept as what the boundary literally says, a roller
  u_a = 0, with a ``warning``: the half model cannot represent the device's other side.
* **Critical point**: the fundamental path in the fully symmetric class and the lowest
  eigenvalue of every parity class (2^k, labelled by the antisymmetric planes:
  ``antisymmetric_<surface>``; ``first_mode`` without planes), by
  :func:`lce_cli.analysis.critical.first_critical` (prediction by linearised buckling, secant
  refinement, verification of every other class).  ``T_critical_error_estimate``: the critical
  class again on the uniformly refined mesh when that model has at most
  ``ERROR_ESTIMATE_MAX_UNKNOWNS`` unknowns; the reported ``T_critical`` stays the run mesh's
  (the mode and the post-buckling path are on it), its error estimated by Richardson with the
  order ``ERROR_ESTIMATE_ORDER`` p = 2: |T_refined - T| 2^p / (2^p - 1).  A clamped edge is a
  stress singularity that lowers the observed order on uniform meshes (0.89 measured on the
  microvalve, docs/microvalve_study.md), so on such meshes this estimate is optimistic by up
  to ~2x; ``T_critical_refined`` is reported beside it.  ``analysis.stop_after: critical``
  stops here.
* **Post-buckling** (a critical point found): the model is mirrored across the planes the
  critical mode is antisymmetric about (the mode mirrored with parity -1 onto it), the mode
  is the imperfection (``analysis.imperfection`` x the device's smallest bounding-box extent,
  the mode normalised to a unit largest displacement along its dominant component), the
  branch switch at T_critical is verified (:func:`lce_cli.analysis.postbuckling.follow_buckled`)
  and load control hands over to pseudo-arclength at a limit point; the walls are in the
  problem throughout, every other parity class of the post-buckling model is watched by
  inertia (``T_secondary``), contact and lift-off are events, first contact is located on
  the wall-free twin problem.  Without a critical point: the heating path
  (:func:`lce_cli.scenes.base.follow_heating`) with the note "no instability up to T_final".
* **Checks**: the path reached T_final, the branch switch landed on a stable buckled branch,
  the buckled amplitude exceeds the imperfection, the followed branch stayed stable, the
  wall penetration is a small part of the contact facets' size.

Quantities (summary and, per step, ``path/<name>``): T_critical, T_critical_linear,
T_critical_refined or T_critical_coarse, T_critical_error_estimate (K), T_final, T_first_contact,
T_secondary (degC); at the end of the path max_displacement (largest |u|), max_deflection
(largest |u_c| along the mode's dominant component c; the largest component of u when nothing
buckled), buckling_amplitude (the mode's projection), contact_force (N; N/m in 2D),
max_contact_pressure (Pa), contact_area (m^2; contact_length in 2D), reaction_<surface>_<axis>
(the support force on the body at clamps and prescribed displacements), pressure_force_<surface>
(|resultant| of a follower pressure); over the path max_von_mises, max_principal_stress,
min_principal_stress (Pa), max_penetration (m, the sampled surface's).  Forces, areas and
reactions are those of the model: the mesh as given (mirrored across the planes the critical
mode is antisymmetric about); each symmetry plane the model keeps halves them against the
whole device.  ``critical_mode`` (the class label), ``stability_classes`` and
``mode_component`` are top-level summary entries.

A follower pressure makes the tangent unsymmetric: Newton's factorization then takes the LU
route of :func:`lce_cli.solver.linear.factorize` (no LDL^T); the critical stage seeks a real
eigenvalue of the full tangent through zero (divergence, :func:`body.lowest_real_eigenpair`),
while the branch switch and the inertia watch use its symmetric part
(:class:`body.MeshProblem`; exact for a conservative pressure).  Linearised predictions are
screened (:class:`ScreenedPathStability`): a spurious one (a stress-free growth, a free sheet
bending) no longer makes the search walk the path in 1 % steps.  Reported temperatures are the
ramp's (the field's w = 1 temperature).
"""

from __future__ import annotations

import math

import numpy as np

from lce_cli.analysis.checks import Checks, postbuckling_checks
from lce_cli.analysis.critical import (
    PathStability,
    class_predictor,
    class_table,
    first_critical,
)
from lce_cli.analysis.path import PathSolvers
from lce_cli.analysis.postbuckling import ClassWatch, Events, follow_buckled
from lce_cli.analysis.symmetry import (
    ParityClass,
    SymmetryPlane,
    antisymmetric_planes,
    director_keeps,
)

# the error estimate's refined model is solved when it has at most this many unknowns (its
# critical search at 105k unknowns takes 6 minutes on 2 cores); lce check's estimate uses it
from lce_cli.config.resources import ERROR_ESTIMATE_MAX_UNKNOWNS
from lce_cli.model import FEProblem, cauchy_at_points
from lce_cli.scenes.base import (
    Scene,
    SceneResult,
    SubspacePath,
    follow_heating,
    newton_options,
    output_mesh,
    release_assemblers,
    thermal_load,
)
from lce_cli.scenes.mesh import geometry
from lce_cli.scenes.mesh.body import MeshBody, lowest_real_eigenpair
from lce_cli.scenes.mesh.spec import MeshRegions, MeshSceneSpec, spec_from_case, validate

__all__ = ["analyse", "build", "build_scene", "spec_from_case"]

# the convergence order assumed by the two-mesh estimate (Q2 displacements, smooth fields)
ERROR_ESTIMATE_ORDER = 2.0
# wall penetration at the penalty points over the contact facets' size above which the run
# warns (what the penalty controls: delta / h = p / (factor E) with the automatic penalty;
# between the points the sampled surface penetrates more, a discretisation effect reported
# as max_penetration that a stiffer penalty does not remove)
PENETRATION_LIMIT = 0.01
AXES = "xyz"


# ----------------------------------------------------------------------------- symmetry
def _director_breaks(material, plane: SymmetryPlane, regions: MeshRegions) -> bool:
    """Does a material's director break the mirror plane?  A constant one unless R n = +-n; a
    pattern if n(R X) is not +-R n(X) at the region's element centres; cell data never (the
    other side is its mirror image by declaration)."""
    n = material.constant_director
    if n is not None:
        return not director_keeps(plane, n)
    if isinstance(material.director, dict) and "cell_data" in material.director:
        return False
    from lce_cli.scenes.mesh.body import director_at

    mesh = regions.mesh
    elements = np.asarray(regions.volumes[material.region], dtype=np.int64)
    centres = mesh.p[:, mesh.t[:, elements]].mean(axis=1)
    centres3 = np.zeros((3, centres.shape[1]))
    centres3[: centres.shape[0]] = centres
    here = np.asarray(director_at(material.director, centres3))
    image = np.asarray(director_at(material.director, plane.reflect(centres3)))
    reflected = here.copy()
    reflected[plane.axis] *= -1.0
    alignment = np.abs(np.sum(image * reflected, axis=0))
    return bool(np.any(alignment < 1.0 - 1e-9))


def _temperature_breaks(spec: MeshSceneSpec, plane: SymmetryPlane) -> bool:
    """A temperature field linear along the plane's normal breaks it (unless flat); uniform
    and per-node fields do not (the node data's other side is its mirror image)."""
    field = spec.temperature_field
    if field.kind != "linear" or field.axis != plane.axis:
        return False
    return not math.isclose(field.rise[0], field.rise[1], abs_tol=1e-12)


def symmetry_planes(spec: MeshSceneSpec, tolerance: float, scale: float
                    ) -> tuple[list[SymmetryPlane], dict[str, str], tuple[str, ...], list[str]]:
    """The mirror planes of the declared symmetry boundaries, their surfaces, the ones broken
    (held as rollers) and one warning per broken plane."""
    from lce_cli.config import CaseError

    regions = spec.regions
    planes, surfaces, rollers, warnings_out = [], {}, [], []
    for boundary in spec.boundaries_of("symmetry"):
        facets = regions.surfaces[boundary.region]
        position = geometry.plane_of(regions.mesh, facets, boundary.axis, tolerance)
        if position is None:
            raise CaseError(f"the surface {boundary.region!r} is not a plane"
                            f" {AXES[boundary.axis]} = const (within {1e-9 * scale:.3g} m,"
                            " 1e-9 of the mesh size): a symmetry boundary must be a mirror"
                            " plane; use a roller for a sliding support",
                            key=f"boundaries.{boundary.region}.symmetry")
        plane = SymmetryPlane(boundary.region, boundary.axis, position,
                              f"antisymmetric_{boundary.region}")
        breakers = [f"the director of {m.region!r}" for m in spec.materials.values()
                    if m.kind == "lce" and _director_breaks(m, plane, regions)]
        if _temperature_breaks(spec, plane):
            breakers.append("the temperature field")
        if breakers:
            rollers.append(boundary.region)
            warnings_out.append(
                f"the declared symmetry {boundary.region!r} ({AXES[plane.axis]} ="
                f" {position:.6g} m) is broken by {' and '.join(breakers)}: the device is not"
                " mirror symmetric about it, and the model cannot represent the other side;"
                f" the boundary is held as a roller u_{AXES[plane.axis]} = 0 (a sliding"
                " support) and not used as a mirror plane: model the whole device to"
                " analyse it")
            continue
        planes.append(plane)
        surfaces[plane.name] = boundary.region
    return planes, surfaces, tuple(rollers), warnings_out


def check_displacements_on_planes(body: MeshBody) -> None:
    """A prescribed displacement across a mirror plane on its nodes contradicts the plane."""
    from lce_cli.config import CaseError

    for plane in body.planes:
        plane_nodes = set(body.nodes_of(body.plane_surfaces[plane.name]).tolist())
        for boundary in body.spec.boundaries_of("displacement"):
            value = boundary.values[plane.axis] if plane.axis < len(boundary.values) else None
            if value in (None, 0.0):
                continue
            if plane_nodes & set(body.nodes_of(boundary.region).tolist()):
                raise CaseError(f"a displacement u_{AXES[plane.axis]} = {value:g} m on the"
                                f" symmetry plane {plane.name!r} contradicts it (u_"
                                f"{AXES[plane.axis]} = 0 there)",
                                key=f"boundaries.{boundary.region}.displacement")


# ----------------------------------------------------------------------------- build
def build(case) -> Scene:
    return build_scene(spec_from_case(case), case)


def build_scene(spec: MeshSceneSpec, case) -> Scene:
    """The scene of a spec (``case`` gives the lce curve, the temperature ramp and the
    analysis settings): the user's body, its fundamental-class problem and output mesh."""
    validate(spec)
    ramp = thermal_load(case)
    scale = geometry.length_scale(spec.regions.mesh)
    tolerance = 1e-9 * scale
    planes, surfaces, rollers, warnings_out = symmetry_planes(spec, tolerance, scale)
    body = MeshBody(spec, ramp, spec.regions, planes, surfaces, rollers)
    check_displacements_on_planes(body)
    walls = body.walls()
    problem = body.problem(walls=walls)
    points, cells, cell_type = output_mesh(body.mesh)
    mesh_info = {"cells": int(body.mesh.nelements), "element_type": type(body.mesh).__name__,
                 "cell_type": cell_type, "dofs": int(problem.size),
                 "vertices": int(body.mesh.p.shape[1]),
                 "volumes": sorted(spec.regions.volumes), "surfaces": sorted(
                     spec.regions.surfaces)}
    return Scene("mesh", problem, ramp, points, cells, cell_type, info={
        "problems": [problem], "spec": spec, "body": body, "walls": walls,
        "mesh": mesh_info, "warnings": warnings_out})


# ----------------------------------------------------------------------------- critical point
def load_tolerance(case, load) -> float:
    """A quarter of ``analysis.critical_tolerance`` (K) as a load-parameter tolerance, at the
    steepest point of T(s) in the range (ds/dT smallest): the temperature accuracy then holds
    wherever the crossing lies."""
    T_low = load.T_reference
    T_high = min(load.T_final, load.T_NI - 0.02) if load.T_final > load.T_reference else T_low
    if not T_high > T_low:
        T_low, T_high = min(load.T_reference, load.T_final), max(load.T_reference,
                                                                 load.T_final)
    samples = np.linspace(T_low, T_high, 41)
    slopes = [abs(load.load_parameter_at(T + 0.01) - load.load_parameter_at(T - 0.01)) / 0.02
              for T in samples]
    return 0.25 * case.analysis.critical_tolerance * min(s for s in slopes if s > 0)


# Newton iterations of the critical search's corrector from a neighbouring point's state
# before it hands over to load control from the path (ScreenedPathStability.correct).  Next
# to the knee of the tetrahedral valve's imperfect path the corrector either converges in
# 2-4 iterations or wanders for all 25 (96 s at 105k unknowns)
CORRECTOR_ITERATIONS = 8


def class_stage(path, path_label: str | None, class_problems: dict, solvers
                ) -> ScreenedPathStability:
    """:func:`lce_cli.analysis.critical.class_stage` with the path's own class label (the
    model without symmetry planes calls its one class ``first_mode``); ``path_label`` None:
    the path's class is not asked."""
    from lce_cli.solver.stability import lowest_eigenpairs

    views = {path_label: path} if path_label is not None else {}
    views.update({label: SubspacePath(path, problem)
                  for label, problem in class_problems.items()})

    unsymmetric = bool(getattr(path, "unsymmetric", False)) and getattr(
        path, "stability", "symmetric") == "full"

    def lowest(tangent, mass, shift, start=None, factorization=None):
        if unsymmetric:
            return lowest_real_eigenpair(tangent, mass, shift, start)
        values, vectors = lowest_eigenpairs(tangent, mass, 1, shift, start=start,
                                            factorization=factorization)
        return float(values[0]), vectors[:, 0]

    return ScreenedPathStability(
        path, views, lambda x, a, b, keep=None: solvers.advance(path, x, a, b, callback=keep),
        lambda x, s: solvers.newton(path, x, s, max_iterations=CORRECTOR_ITERATIONS), lowest,
        class_predictor(), step=solvers.step, share_reference=not unsymmetric)


class ScreenedPathStability(PathStability):
    """:class:`PathStability` whose linearised predictions are screened, and whose fundamental
    path states are kept by load parameter.

    Why: linearised buckling about the reference state extrapolates the tangent linearly in
    s; a body whose stiffness changes without a compressive prestress (a free sheet bending
    into an arc, a stress-free growth) gets a spurious early prediction, and the critical
    search then walks from it in steps of 1 % of the load range (~100 path solves and
    eigen-solves: 290 s measured on a 27k-unknown sheet).  Here a prediction counts only if
    the class's lowest eigenvalue there has at least halved from the reference value; else the
    path is scanned on from it in nominal load steps (1 / temperature.steps) for a sign change,
    and the class is predicted at the first negative point (inf if none up to s_max: the final
    verification still checks it).  The path state at a load parameter is computed once (the
    fundamental path is unique), so the prediction's check costs the refinement nothing."""

    def __init__(self, *args, step: float, s_max: float = 1.0, **kwargs):
        super().__init__(*args, **kwargs)
        self.step, self.s_max = step, s_max
        self._states: dict[float, np.ndarray] = {}
        # every state load control converged to on the way (its cut-back steps): a later
        # solve toward a nearby target starts from the nearest one below it
        self._passed: dict[float, np.ndarray] = {}
        solve = self._solve
        self._solve = lambda state, s_from, s_to: solve(state, s_from, s_to, self._keep)
        self._eigen: dict[tuple[str, float], tuple[float, np.ndarray]] = {}
        self.screened: dict[str, str] = {}
        self.linear: dict[str, float] = {}  # the raw linearised predictions

    def advance(self, state, s_from: float, s_to: float):
        """The path state at s_to, from the path state passed nearest below it (Why: next to
        an imperfect knee load control reaches a target in 5-8 cut-back steps, and the
        critical search's next target lies between the same points: from the highest of
        them it is one step; measured on the tetrahedral valve, 60 s per repeated solve)."""
        key = float(s_to)
        if key not in self._states:
            nearer = [k for k in self._passed if s_from < k < key] if s_from < key else []
            if nearer:
                s_from = max(nearer)
                state = self._passed[s_from]
            self._states[key] = super().advance(state, s_from, s_to)
        return self._states[key]

    def _keep(self, step: int, s: float, state, info=None) -> None:
        if step > 0:
            self._passed[float(s)] = state.copy()

    def correct(self, guess, s: float):
        """Newton at s from ``guess``; where it fails (close to a critical point the tangent
        is nearly singular, and on a mesh without an exact symmetry the path is an
        imperfect one that bends away there), load control with cut-back from the nearest
        kept path state below s."""
        from lce_cli.solver.errors import ConvergenceError

        try:
            return super().correct(guess, s)
        except ConvergenceError:
            below = [k for k in self._states if k < s]
            if below:
                start = max(below)
                return self.advance(self._states[start], start, s)
            return self.advance(self.path.initial_state(), 0.0, s)

    def eigen(self, label: str, state, s: float, **shared):
        key = (label, float(s))
        # the reference state (s = 0) and the kept path states are each one equilibrium
        known = s == 0.0 or self._states.get(float(s)) is state
        if known and key in self._eigen:
            return self._eigen[key]
        value = super().eigen(label, state, s, **shared)
        if known:
            self._eigen[key] = value
        return value

    def predict(self, label: str, state, s: float, **shared) -> float:
        predicted = super().predict(label, state, s, **shared)
        self.linear[label] = predicted
        if not 0.0 < predicted <= self.s_max:
            return predicted
        state0 = self.path.initial_state()
        mu0, _ = self.eigen(label, state0, 0.0)
        x = self.advance(state0, 0.0, predicted)
        mu, _ = self.eigen(label, x, predicted)
        if mu < 0.5 * mu0:
            return predicted
        current = predicted
        while current < self.s_max:
            following = min(current + self.step, self.s_max)
            x = self.advance(x, current, following)
            mu, _ = self.eigen(label, x, following)
            current = following
            if mu < 0:
                self.screened[label] = (f"class {label}: the linearised prediction at s ="
                                        f" {predicted:.4g} was far off (the eigenvalue there"
                                        f" {mu / mu0:.2f} of its reference value); the path"
                                        f" scan finds the sign change before s = {current:.4g}")
                return current
        self.screened[label] = (f"class {label}: the linearised prediction at s ="
                                f" {predicted:.4g} is not confirmed (no sign change of the"
                                " lowest eigenvalue on the path scanned from it in nominal"
                                " steps)")
        return math.inf


def critical_point(body: MeshBody, case, load, labels: list[str] | None = None,
                   recorder=None, title: str = "critical search") -> dict:
    """T_critical over the body's parity classes (or only ``labels``); with a ``recorder``,
    each path solve and eigen-solve of the search shows on its progress bar."""
    classes = body.classes()
    walls = body.walls()
    # the divergence criterion on the full tangent (unsymmetric with a follower pressure)
    path = body.problem(classes[0], walls=walls, stability="full")
    wanted = [c for c in classes[1:] if labels is None or c.label in labels]
    class_problems = {c.label: body.problem(c, walls=walls, stability_only=True,
                                            stability="full") for c in wanted}
    keep = labels is None or classes[0].label in labels
    stage = class_stage(path, classes[0].label if keep else None, class_problems,
                        PathSolvers.from_case(case))
    if recorder is not None:
        def report(what: str, s: float) -> None:
            recorder.stage(f"{title}: {what} at T={load.temperature_at(s):.2f} degC"
                           f" ({stage.solves} solves, {stage.eigensolves} eigen-solves)",
                           min(s, 1.0))

        stage.report = report
    result = first_critical(stage, s_max=1.0, tolerance=load_tolerance(case, load))
    # T_critical_linear: linearised buckling about the reference state, as predicted (the
    # screening may have discarded it as a starting point: then a note says so)
    s_linear = min(stage.linear.values(), default=math.inf)
    return {
        "T_critical": load.temperature_at(result.load_parameter) if result.found else math.nan,
        "s_critical": result.load_parameter if result.found else math.nan,
        "T_critical_linear": load.temperature_at(s_linear) if s_linear <= 1.0 else math.nan,
        "critical_mode": result.label, "mode": result.mode, "state": result.state,
        "result": result, "classes": {c.label: c for c in classes}, "body": body,
        "views": stage.views, "path": path,
        "problems": [path, *class_problems.values()],
        "dofs": path.size, "cells": body.mesh.nelements,
        "solves": result.solves, "eigensolves": result.eigensolves,
        "screened": dict(stage.screened),
    }


CRITICAL_QUANTITIES = ("T_critical", "T_critical_linear", "T_critical_refined",
                       "T_critical_coarse", "T_critical_error_estimate")


def _number(value) -> float:
    return math.nan if value is None else float(value)


def critical_stage(scene: Scene, case, recorder, checks: Checks, quantities: dict) -> dict:
    """T_critical over every class, its error estimate on the refined mesh, checkpointed
    (``critical``: the quantities, the class table, the mode and the critical state)."""
    body: MeshBody = scene.info["body"]
    load = scene.load
    point = recorder.resume_point("critical")
    if point is not None and point["data"].get("done"):
        critical = resumed_critical(body, case, point)
        quantities.update({k: _number(v) for k, v in point["data"]["quantities"].items()})
        return critical
    recorder.stage("critical point (all symmetry classes)", 0.0)
    critical = critical_point(body, case, load, recorder=recorder)
    critical["class_table"] = class_table(critical["result"], load.temperature_at)
    label = critical["critical_mode"]
    quantities["T_critical"] = critical["T_critical"]
    quantities["T_critical_linear"] = critical["T_critical_linear"]
    for name in ("T_critical_refined", "T_critical_coarse", "T_critical_error_estimate"):
        quantities[name] = math.nan
    scene.info["problems"] += critical["problems"]
    for text in critical["screened"].values():
        checks.note(text)
    if label is None:
        checks.note(f"no instability up to T_final = {load.temperature_at(1.0):.2f} degC: the"
                    " lowest eigenvalue of every symmetry class"
                    f" ({', '.join(critical['views'])}) stays positive")
        if math.isfinite(critical["T_critical_linear"]):
            checks.note(f"the linearised prediction T_critical_linear ="
                        f" {critical['T_critical_linear']:.3f} degC (buckling about the"
                        " reference state) is not confirmed along the path")
    else:
        error_estimate(scene, case, recorder, checks, quantities, critical)
    from lce_cli.solver import linear

    linear.clear_cache()  # the refined mesh's analyses are not used again
    release_assemblers(scene.info.get("problems", []))
    mode = critical["mode"] if critical["mode"] is not None else np.zeros(0)
    state = critical["state"] if critical["state"] is not None else np.zeros(0)
    recorder.checkpoint("critical", 0, critical["s_critical"] if label else 1.0,
                        np.concatenate([mode, state]), 0.0, {
                            "done": True, "quantities": {k: quantities[k]
                                                         for k in CRITICAL_QUANTITIES},
                            "critical_mode": label, "class_table": critical["class_table"],
                            "s_critical": critical["s_critical"], "mode_size": int(mode.size),
                            "solves": critical["solves"],
                            "eigensolves": critical["eigensolves"],
                            "companion_dofs": critical.get("companion_dofs")})
    return critical


def error_estimate(scene: Scene, case, recorder, checks: Checks, quantities: dict,
                   critical: dict) -> None:
    """T_critical of the critical class on a companion mesh -> T_critical_error_estimate, the
    run mesh value's error by Richardson with order p: the file read at refinement k - 1
    (when k >= 2: |T - T_coarse| / (2^p - 1)), else the uniformly refined mesh while it has at
    most ERROR_ESTIMATE_MAX_UNKNOWNS unknowns (|T_refined - T| 2^p / (2^p - 1)), else none."""
    body: MeshBody = scene.info["body"]
    spec: MeshSceneSpec = scene.info["spec"]
    label, load = critical["critical_mode"], scene.load
    ratio = 2.0**ERROR_ESTIMATE_ORDER
    recorder.enter("critical point on the refined mesh")
    if spec.mesh_file is not None and spec.refinement >= 2:
        from lce_cli.mesh_input import read_mesh

        recorder.stage("critical point on the coarser mesh (error estimate)", 0.0)
        coarse_regions = read_mesh(spec.mesh_file, unit_scale=spec.unit_scale,
                                   refinement=spec.refinement - 1)
        coarse = critical_point(body.on(coarse_regions), case, load, labels=[label],
                                recorder=recorder, title="coarser mesh (error estimate)")
        scene.info["problems"] += coarse["problems"]
        quantities["T_critical_coarse"] = coarse["T_critical"]
        quantities["T_critical_error_estimate"] = abs(
            critical["T_critical"] - coarse["T_critical"]) / (ratio - 1.0)
        critical["companion_dofs"] = coarse["dofs"]
        return
    unknowns = estimated_refined_size(body)
    if unknowns > ERROR_ESTIMATE_MAX_UNKNOWNS:
        checks.note(f"no error estimate for T_critical: the refined mesh would have"
                    f" ~{unknowns} unknowns (more than {ERROR_ESTIMATE_MAX_UNKNOWNS}); with"
                    " mesh.refinement >= 2 the estimate uses the file at refinement k - 1")
        return
    recorder.stage("critical point on the refined mesh (error estimate)", 0.0)
    refined = critical_point(body.refined(), case, load, labels=[label], recorder=recorder,
                             title="refined mesh (error estimate)")
    scene.info["problems"] += refined["problems"]
    quantities["T_critical_refined"] = refined["T_critical"]
    quantities["T_critical_error_estimate"] = abs(
        refined["T_critical"] - critical["T_critical"]) * ratio / (ratio - 1.0)
    critical["companion_dofs"] = refined["dofs"]


def estimated_refined_size(body: MeshBody) -> int:
    """Unknowns of the uniformly refined model: 2^dim elements per element, and the
    displacement nodes grow by the same factor asymptotically."""
    return int(body.assembler.size * 2**body.dim)


def resumed_critical(body: MeshBody, case, point: dict) -> dict:
    """The critical stage from its checkpoint: the body's class problems rebuilt (cheap), the
    numbers, the mode and the critical state read back."""
    data = point["data"]
    classes = body.classes()
    walls = body.walls()
    path = body.problem(classes[0], walls=walls, stability="full")
    views = {classes[0].label: path}
    views.update({c.label: SubspacePath(path, body.problem(c, walls=walls, stability_only=True,
                                                           stability="full"))
                  for c in classes[1:]})
    label = data["critical_mode"]
    vector = np.asarray(point["state"])
    size = int(data.get("mode_size", 0))
    return {"T_critical": _number(data["quantities"]["T_critical"]),
            "T_critical_linear": _number(data["quantities"]["T_critical_linear"]),
            "s_critical": _number(data["s_critical"]), "critical_mode": label,
            "mode": vector[:size] if label else None, "state": vector[size:] if label else None,
            "classes": {c.label: c for c in classes}, "body": body, "views": views,
            "path": path, "problems": [path], "class_table": data["class_table"],
            "dofs": path.size, "cells": body.mesh.nelements, "solves": data["solves"],
            "eigensolves": data["eigensolves"],
            "companion_dofs": data.get("companion_dofs")}


# ----------------------------------------------------------------------------- post-buckling
def _mode_component(parity_class: ParityClass, mode_u: np.ndarray, dim: int) -> int:
    """The component the mode deflects: the axis of an antisymmetric plane along which the
    mode is largest (a mode antisymmetric about the mid-width plane deflects across it), else
    the mode's largest component."""
    largest = np.abs(mode_u.reshape(-1, dim)).max(axis=0)
    axes = [p.axis for p, parity in zip(parity_class.planes, parity_class.parities,
                                        strict=True) if parity < 0 and p.axis < dim]
    if axes:
        return max(axes, key=lambda a: largest[a])
    return int(np.argmax(largest))


def reduced(problem: FEProblem, displacement: np.ndarray) -> np.ndarray:
    """The free-unknown vector of a full displacement field (pressures zero)."""
    state = np.zeros(problem.size)
    mapped = np.flatnonzero(problem.mapping[: problem.assembler.n_u] >= 0)
    state[problem.mapping[mapped]] = displacement[mapped]
    return state


class PostBuckling:
    """The post-buckling model: the critical body mirrored across the planes the critical mode
    is antisymmetric about, the mode and the critical state carried onto it, the mode's
    amplitude measure (its projection along its dominant component, relative to the critical
    state) and the imperfect body (the paper's route: the mode as the imperfection)."""

    def __init__(self, case, critical: dict, load):
        body: MeshBody = critical["body"]
        label = critical["critical_mode"]
        self.found = label is not None
        parity_class = critical["classes"].get(label) if self.found else None
        self.parity_class = parity_class
        self.antisymmetric = antisymmetric_planes(parity_class)
        dim = body.dim
        mode = np.zeros((body.basis.N, dim))
        base = np.zeros((body.basis.N, dim))
        if self.found:
            view = critical["views"][label]
            source = getattr(view, "stability_problem", view)
            s_c = critical["s_critical"]
            mode = source.full_state(critical["mode"], s_c)[: body.assembler.n_u].reshape(-1, dim)
            base = critical["path"].full_state(critical["state"], s_c)[
                : body.assembler.n_u].reshape(-1, dim)
        perfect = body
        for plane in [p for p in body.planes if p.name in self.antisymmetric]:
            side = geometry.side_of(perfect.mesh, plane)
            mirrored = perfect.mirrored(plane)
            source_points, target_points = perfect.basis.doflocs, mirrored.basis.doflocs
            mode = geometry.mirror_values(source_points, mode, target_points, plane, side, -1,
                                          perfect.scale)
            base = geometry.mirror_values(source_points, base, target_points, plane, side, 1,
                                          perfect.scale)
            perfect = mirrored
        self.perfect, self.planes = perfect, perfect.planes
        self.component = _mode_component(parity_class, mode.ravel(), dim) if self.found else 0
        weights = mode[:, self.component]
        largest = np.abs(weights).max() if self.found else 0.0
        if largest > 0:
            sign = np.sign(weights[np.argmax(np.abs(weights))])
            mode, weights = mode * sign / largest, weights * sign / largest
        self._weights, self._norm = weights, float(weights @ weights) or 1.0
        self.critical_displacement = base.ravel()
        self.mode_u = mode.ravel() * case.analysis.branch  # amplitude(mode_u) = branch
        self.vertex_mode = perfect.vertex_field(self.mode_u.reshape(-1, dim))
        extents = device_extents(perfect)
        self.imperfection = case.analysis.imperfection * float(extents.min())
        self.imperfect = perfect.imperfect(self.imperfection * self.vertex_mode) \
            if self.found and self.imperfection > 0 else perfect
        self.s_critical = critical["s_critical"]
        self.load = load
        self.span = float(extents.max())

    def amplitude(self, u_full: np.ndarray) -> float:
        """Projection of u - u_critical onto the mode's dominant component (1 for the mode)."""
        du = (np.asarray(u_full)[: self.critical_displacement.size]
              - self.critical_displacement).reshape(-1, self.perfect.dim)[:, self.component]
        return float(self._weights @ du / self._norm)

    def target(self, s: float) -> float:
        """The expected buckled amplitude, an elastica-like guess (2 L / pi) sqrt(d eps)
        with L the model's largest extent and d eps the eigen-strain change since
        T_critical: only the scale the branch switch aims at and verifies against (half)."""
        change = np.abs(np.linalg.eigvalsh(self.load.eigen_stretch_at(s))
                        - np.linalg.eigvalsh(self.load.eigen_stretch_at(self.s_critical)))
        return 2.0 * self.span / math.pi * math.sqrt(float(change.max()))

    def follow(self, case, problem, callback, events: Events, resume: dict | None = None):
        return follow_buckled(
            problem, PathSolvers.from_case(case), callback, self.s_critical,
            case.analysis.branch * reduced(problem, self.mode_u),
            lambda x, s: self.amplitude(problem.full_state(x, s)[: problem.assembler.n_u]),
            self.target, case.analysis.branch, events, resume=resume)


def device_extents(body: MeshBody) -> np.ndarray:
    """Bounding-box extents of the whole device: the body's, doubled across each symmetry
    plane it keeps (the device is the body and its mirror images)."""
    extents = geometry.extent(body.mesh).astype(float)
    for plane in body.planes:
        extents[plane.axis] = 2.0 * float(np.abs(body.mesh.p[plane.axis]
                                                 - plane.position).max())
    return extents


def _resume_of(point: dict | None) -> dict | None:
    if point is None:
        return None
    data = point["data"]
    return {"state": point["state"], "s": point["load_parameter"],
            "next_step": point["step_size"] or None, "phase": data["phase"],
            "switch": data["switch"], "count": point["step"]}


# ----------------------------------------------------------------------------- quantities
def stress_extremes(problem: FEProblem, full: np.ndarray, s: float) -> dict[str, float]:
    from lce_cli.material.neo_hookean import von_mises

    sigma = cauchy_at_points(problem, full, s)
    principal = np.linalg.eigvalsh(np.moveaxis(sigma.reshape(3, 3, -1), -1, 0))
    return {"max_von_mises": float(von_mises(sigma).max()),
            "max_principal_stress": float(principal[:, -1].max()),
            "min_principal_stress": float(principal[:, 0].min())}


def reactions(body: MeshBody, problem: FEProblem, full: np.ndarray, s: float) -> dict:
    """Support forces of the clamps and prescribed displacements on the body, summed per
    region and component (N; N/m in 2D): the full residual f_int - f_ext at their dofs (what
    the support must add for equilibrium; + along the axis pushes the body that way)."""
    boundaries = [b for b in body.spec.boundaries if b.kind in ("clamp", "displacement")
                  and b.region in body.regions.surfaces]
    if not boundaries:
        return {}
    n_u, dim = body.assembler.n_u, body.dim
    vector = body.assembler.residual(full, problem.fields(s))[:n_u]
    for term in problem.extra_terms:
        vector = vector + term.residual(full[:n_u], s)
    forces = vector.reshape(-1, dim)
    out = {}
    for boundary in boundaries:
        nodes = body.nodes_of(boundary.region)
        total = forces[nodes].sum(axis=0)
        for c in range(dim):
            out[f"reaction_{boundary.region}_{AXES[c]}"] = float(total[c])
    return out


def path_values(body: MeshBody, problem: FEProblem, walls, full: np.ndarray, s: float,
                post: PostBuckling | None = None) -> dict[str, float]:
    """The scene's quantities at one state (``path/<name>``)."""
    dim, n_u = body.dim, body.assembler.n_u
    u = full[:n_u].reshape(-1, dim)
    component = post.component if post is not None and post.found else None
    values = {"max_displacement": float(np.linalg.norm(u, axis=1).max()),
              "max_deflection": float(np.abs(u[:, component]).max() if component is not None
                                      else np.abs(u).max())}
    if post is not None and post.found:
        values["buckling_amplitude"] = post.amplitude(full[:n_u])
    stats = [w.statistics(full, s) for w in walls]
    measure = "contact_area" if dim == 3 else "contact_length"
    values.update({
        "contact_force": float(sum(st["contact_force"] for st in stats)),
        "max_contact_pressure": max((st["max_contact_pressure"] for st in stats), default=0.0),
        measure: float(sum(st["contact_measure"] for st in stats)),
        "max_penetration": max((st["max_penetration"] for st in stats), default=0.0),
        "penetration_per_size": max((st["max_penetration_at_penalty_points"]
                                     / w.element_size for st, w in zip(stats, walls,
                                                                       strict=True)),
                                    default=0.0),
    })
    if walls:
        values["clearance"] = min(float(w.gap(full[:n_u], s).min()) for w in walls)
    for term in body.pressures:
        values[f"pressure_force_{term.region}"] = float(np.linalg.norm(term.force(full, s)))
    values.update(stress_extremes(problem, full, s))
    values.update(reactions(body, problem, full, s))
    return values


class Track:
    """Running extremes and events along the recorded path."""

    def __init__(self):
        self.data = {"peak_von_mises": 0.0, "max_principal_stress": -math.inf,
                     "min_principal_stress": math.inf, "max_penetration": 0.0,
                     "max_penetration_per_size": 0.0, "in_contact": False,
                     "max_amplitude": 0.0, "T_first_contact": math.nan}
        self.values: dict = {}
        self.s = 0.0

    def update(self, values: dict, s: float, events: Events, temperature: float) -> None:
        d = self.data
        d["peak_von_mises"] = max(d["peak_von_mises"], values["max_von_mises"])
        d["max_principal_stress"] = max(d["max_principal_stress"],
                                        values["max_principal_stress"])
        d["min_principal_stress"] = min(d["min_principal_stress"],
                                        values["min_principal_stress"])
        d["max_penetration"] = max(d["max_penetration"], values["max_penetration"])
        d["max_penetration_per_size"] = max(d["max_penetration_per_size"],
                                            values["penetration_per_size"])
        d["max_amplitude"] = max(d["max_amplitude"], abs(values.get("buckling_amplitude", 0.0)))
        touching = values["contact_force"] > 0
        if touching != d["in_contact"]:
            events.add("contact" if touching else "lift_off", s,
                       f"in contact from the step at T = {temperature:.3f} degC" if touching
                       else f"lift-off at T = {temperature:.3f} degC")
        d["in_contact"] = touching
        self.values, self.s = values, s


def _refine_contact(problem, walls, point_a, point_b, load, options, tolerance: float,
                    iterations: int = 8) -> float:
    """The temperature where the wall-free path's clearance reaches zero (Illinois between a
    point before and a point after first contact; each evaluation a Newton solve), to
    ``tolerance`` (K) in temperature: the bracket's width or the last correction.

    Why the tolerance: each solve lies where the wall-free beam snaps through its soft mode,
    8-25 Newton iterations on the tetrahedral valve, and a clearance converged to 1e-9 took
    eight of them (three minutes at 105k unknowns) for a temperature already known to 0.003
    K after two.  A solve that fails (or needs more than 10 iterations: a regular solve here
    takes 3-9) ends the search at the best estimate so far."""
    from lce_cli.solver.errors import ConvergenceError
    from lce_cli.solver.newton import newton

    options = {**options, "max_iterations": min(10, options.get("max_iterations", 10))}

    def clearance(state, s):
        full = problem.full_state(state, s)
        return min(float(w.gap(full[: problem.assembler.n_u], s).min()) for w in walls)

    (s_a, x_a), (s_b, x_b) = point_a, point_b
    try:
        x_b = newton(problem, x_b, s_b, **options).state
    except ConvergenceError:
        return load.temperature_at(s_b)
    c_a, c_b = clearance(x_a, s_a), clearance(x_b, s_b)
    if not c_a > 0 > c_b:
        return load.temperature_at(s_b)
    s_new = s_b - c_b * (s_b - s_a) / (c_b - c_a)
    for _ in range(iterations):
        if abs(load.temperature_at(s_b) - load.temperature_at(s_a)) < tolerance:
            break
        guess = x_a + (s_new - s_a) / (s_b - s_a) * (x_b - x_a)
        try:
            x_new = newton(problem, guess, s_new, **options).state
        except ConvergenceError:
            break
        c_new = clearance(x_new, s_new)
        if abs(c_new) < 1e-9 * max(abs(c_a), abs(c_b)):
            return load.temperature_at(s_new)
        if c_new > 0:
            s_a, x_a, c_a = s_new, x_new, c_new
            c_b *= 0.5
        else:
            s_b, x_b, c_b = s_new, x_new, c_new
        previous, s_new = s_new, s_b - c_b * (s_b - s_a) / (c_b - c_a)
        if abs(load.temperature_at(s_new) - load.temperature_at(previous)) < tolerance:
            break
    return load.temperature_at(s_new)  # the secant of the last bracket


class GuardedClassWatch(ClassWatch):
    """:class:`ClassWatch` whose location of a secondary crossing may fail (Newton at a state
    interpolated inside the inertia bracket, far along a contact path) without ending the
    run: the crossing is then reported at the bracket's end, with a note."""

    def _locate(self, label, watch):
        from lce_cli.solver.errors import SolverError

        try:
            return super()._locate(label, watch)
        except SolverError:
            self.unlocated.append(label)
            return None

    @property
    def unlocated(self) -> list[str]:
        if not hasattr(self, "_unlocated"):
            self._unlocated: list[str] = []
        return self._unlocated


def buckled_path(case, post: PostBuckling, recorder, scene: Scene, events: Events) -> dict:
    """The post-buckling path with the walls, recorded and checkpointed (``path``), the other
    classes watched by inertia, first contact located on the wall-free twin problem."""
    from lce_cli.solver.linear import inertia

    load, body = scene.load, post.imperfect
    walls = body.walls()
    problem = body.problem(walls=walls)
    free = body.problem() if walls else None
    scene.info["problems"].append(problem)
    scene.problem = problem
    solvers = PathSolvers.from_case(case)
    classes = body.classes()
    watch = GuardedClassWatch(problem, {c.label: body.problem(c, walls=walls,
                                                              stability_only=True)
                                 for c in classes[1:]}, inertia,
                       lambda x, s: solvers.newton(problem, x, s), load_tolerance(case, load))
    track = Track()
    point = recorder.resume_point("path")
    last: dict = {"point": None}
    if point is not None:
        saved = point["data"]
        track.data.update(saved["track"])
        for kind, at, text in saved["events"]:
            events.add(kind, at, text)
        watch.restore(saved["watch"], point["load_parameter"], point["state"])
        last["point"] = (point["load_parameter"], point["state"]) if not track.data[
            "in_contact"] else None
    options = newton_options(case)

    def callback(step, s, state, info):
        full = problem.full_state(state, s)
        T = load.temperature_at(s)
        values = path_values(body, problem, walls, full, s, post)
        values["unstable_directions"] = watch(s, state, info)
        if (free is not None and values["contact_force"] > 0
                and not math.isfinite(track.data["T_first_contact"])):
            track.data["T_first_contact"] = (
                _refine_contact(free, walls, last["point"], (s, state), load, options,
                                0.25 * case.analysis.critical_tolerance)
                if last["point"] is not None else T)
        track.update(values, s, events, T)
        last["point"] = (s, state.copy()) if values["contact_force"] == 0 else None
        recorder.record(step, s, state, values, info, problem=problem)
        recorder.checkpoint("path", step, s, state, info.get("next_step", 0.0), {
            "phase": info["phase"], "switch": info["switch"], "events": events.items,
            "watch": watch.state(), "track": track.data})

    recorder.enter("post-buckling path", start=0.0)
    switch = post.follow(case, problem, callback, events, resume=_resume_of(point))
    secondary = watch.first_secondary()
    result = {"switch": switch, "track": track, "walls": walls, "problem": problem,
              "T_secondary": math.nan, "secondary_mode": None,
              "most_unstable": watch.most_unstable}
    if secondary is not None:
        result["T_secondary"] = load.temperature_at(secondary[0])
        result["secondary_mode"] = secondary[1]
        events.add("secondary_bifurcation", secondary[0],
                   f"the followed branch loses stability at T = {result['T_secondary']:.3f}"
                   f" degC (secondary bifurcation, class {secondary[1]}); the path beyond it"
                   " is the unstable continuation"
                   + (" (located to the step only: Newton failed inside the bracket)"
                      if secondary[1] in watch.unlocated else ""))
    return result


def heating_path(case, scene: Scene, recorder, events: Events) -> dict:
    """No critical point: the heating path on the user's body (walls in), checkpointed as
    ``heating``."""
    body: MeshBody = scene.info["body"]
    walls = scene.info["walls"]
    problem = scene.problem
    free = body.problem() if walls else None
    track = Track()
    load = scene.load
    last: dict = {"point": None}
    options = newton_options(case)

    def quantities(state, s):
        values = path_values(body, problem, walls, problem.full_state(state, s), s)
        T = load.temperature_at(s)
        if (free is not None and values["contact_force"] > 0
                and not math.isfinite(track.data["T_first_contact"])):
            track.data["T_first_contact"] = (
                _refine_contact(free, walls, last["point"], (s, state), load, options,
                                0.25 * case.analysis.critical_tolerance)
                if last["point"] is not None else T)
        last["point"] = (s, state.copy()) if values["contact_force"] == 0 else None
        track.update(values, s, events, T)
        return values

    recorder.enter("heating path")
    follow_heating(scene, case, recorder, quantities, stage="heating")
    return {"switch": None, "track": track, "walls": walls, "problem": problem,
            "T_secondary": math.nan, "secondary_mode": None, "most_unstable": None}


UNITS = {"max_displacement": "m", "max_deflection": "m", "max_von_mises": "Pa",
         "max_principal_stress": "Pa", "min_principal_stress": "Pa", "contact_force": "N",
         "max_contact_pressure": "Pa", "contact_area": "m^2", "contact_length": "m",
         "max_penetration": "m", "buckling_amplitude": "m",
         "T_critical_error_estimate": "K", "critical_mode": "1"}


def _units(quantities: dict, dim: int) -> dict[str, str]:
    units = {name: "degC" for name in quantities if name.startswith("T_")}
    units.update({k: v for k, v in UNITS.items() if k in quantities})
    if dim == 2:
        units.update({k: v for k, v in {"contact_force": "N/m", "contact_area": "m"}.items()
                      if k in quantities})
    for name in quantities:
        if name.startswith("reaction_") or name.startswith("pressure_force_"):
            units[name] = "N" if dim == 3 else "N/m"
    return units


def _quantities_so_far(recorder) -> dict:
    own = getattr(recorder, "quantities", None)
    return own if isinstance(own, dict) else {}


def analyse(scene: Scene, case, recorder) -> SceneResult:
    """Critical point over every class (+ refined-mesh error estimate) -> post-buckling path
    with the walls (or the heating path when nothing buckles) -> the run's checks."""
    import warnings

    body: MeshBody = scene.info["body"]
    load, checks, events = scene.load, Checks(), Events()
    for text in scene.info.get("warnings", []):
        warnings.warn(text, stacklevel=2)
        checks.note(text)
    for text in body.notes:
        checks.note(text)
    if body.unsymmetric:
        checks.note("a follower pressure makes the tangent unsymmetric: Newton factorizes it by"
                    " LU (no LDL^T); the critical point is a real eigenvalue of the tangent"
                    " through zero (divergence; a complex pair, flutter, is not a static"
                    " instability and is not sought), and the post-buckling branch switch and"
                    " class watch use the tangent's symmetric part (exact for a conservative"
                    " pressure: a closed surface or a face whose edge is held)")
    quantities: dict = _quantities_so_far(recorder)
    recorder.plan([("critical point", 2.0), ("critical point on the refined mesh", 2.0),
                   ("post-buckling path", 4.0), ("heating path", 4.0)])
    recorder.enter("critical point")
    critical = critical_stage(scene, case, recorder, checks, quantities)
    for text in body.notes:
        checks.note(text)
    label = critical["critical_mode"]
    extra = {"critical_mode": label, "stability_classes": critical["class_table"],
             "symmetry_planes": [p.name for p in body.planes],
             "stability_cost": {"solves": critical["solves"],
                                "eigensolves": critical["eigensolves"],
                                "dofs": critical["dofs"],
                                "companion_dofs": critical.get("companion_dofs")},
             "mesh_regions": {k: scene.info["mesh"][k] for k in ("volumes", "surfaces")}}
    dim = body.dim
    numbers = dict(quantities)
    if getattr(case.analysis, "stop_after", "none") == "critical":
        checks.note("stopped after the critical point (analysis.stop_after: critical): no"
                    " post-buckling, contact, XDMF or plots")
        return SceneResult(numbers, _units(numbers, dim), {},
                           {**extra, "stopped_after": "critical", **checks.summary_extra()})
    if label is not None:
        post = PostBuckling(case, critical, load)
        recorder.set_mesh(*output_mesh(post.perfect.mesh))
        recorder.write_mode(0, {"displacement": post.vertex_mode}, {
            "T_critical": critical["T_critical"], "load_parameter": critical["s_critical"],
            "critical_mode": label,
            "normalisation": "largest displacement along the mode's component = branch"})
        outcome = buckled_path(case, post, recorder, scene, events)
        for text in post.perfect.notes + post.imperfect.notes:
            checks.note(text)
        extra.update(post_buckling_planes=[p.name for p in post.planes],
                     mirrored_across=sorted(post.antisymmetric),
                     imperfection_amplitude=post.imperfection,
                     mode_component=AXES[post.component])
    else:
        post = None
        outcome = heating_path(case, scene, recorder, events)
    track = outcome["track"]
    final = track.values
    measure = "contact_area" if dim == 3 else "contact_length"
    numbers.update(
        T_final=load.temperature_at(track.s),
        max_displacement=final.get("max_displacement", math.nan),
        max_deflection=final.get("max_deflection", math.nan),
        max_von_mises=track.data["peak_von_mises"],
        max_principal_stress=track.data["max_principal_stress"],
        min_principal_stress=track.data["min_principal_stress"],
        contact_force=final.get("contact_force", 0.0),
        max_contact_pressure=final.get("max_contact_pressure", 0.0),
        max_penetration=track.data["max_penetration"],
        T_first_contact=track.data["T_first_contact"],
        T_secondary=outcome["T_secondary"])
    numbers[measure] = final.get(measure, 0.0)
    if "buckling_amplitude" in final:
        numbers["buckling_amplitude"] = final["buckling_amplitude"]
    numbers.update({k: v for k, v in final.items()
                    if k.startswith("reaction_") or k.startswith("pressure_force_")})
    if post is not None:
        postbuckling_checks(checks, T_reached=numbers["T_final"],
                            T_final=load.temperature_at(1.0), switch=outcome["switch"],
                            T_critical=critical["T_critical"],
                            max_amplitude=track.data["max_amplitude"],
                            imperfection=post.imperfection, branch=case.analysis.branch,
                            most_unstable=outcome["most_unstable"])
    else:
        checks.at_least("reached_final_temperature", numbers["T_final"],
                        load.temperature_at(1.0) - 1e-6, "the path must reach"
                        " temperature.final")
    if outcome["walls"]:
        checks.at_most("penetration", track.data["max_penetration_per_size"],
                       PENETRATION_LIMIT, "wall penetration at the penalty points over the"
                       " contact facets' size: raise the wall's penalty")
    for text in events.texts():
        checks.note(text)
    extra.update(secondary_mode=outcome["secondary_mode"], events=events.texts(),
                 penalty=[w.penalty for w in outcome["walls"]], **checks.summary_extra())
    return SceneResult(numbers, _units(numbers, dim), {}, extra)
