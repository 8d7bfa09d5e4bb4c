"""Microvalve (paper Figs. 2-3): a clamped LCE beam heated until it buckles into a channel wall.

Geometry: length L along x between the clamps, width b along y (the channel's direction: the
beam buckles across it), height H along z (the director).  Heating shortens the beam along the
director and lengthens it across, so the clamps compress it along x until it buckles sideways.

Modelling no more than the scene needs (each reduction is exact for the quantity it serves):

* Mid-span symmetry (x = L/2: u_x = 0) and mid-height symmetry (z = H/2: u_z = 0, 3D only)
  hold on the fundamental path and for the first (sideways, symmetric about mid-span) mode.
* The fundamental path is also symmetric about the mid-width plane y = b/2, while the sideways
  mode is antisymmetric about it.  At a y-symmetric state the tangent splits exactly into the
  symmetric and antisymmetric blocks, so the path is solved on the half width with symmetric
  conditions (u_y = 0 on y = b/2) and the stability eigenproblem is posed on the same half
  width with antisymmetric conditions (u_x = u_z = 0 there).  Newton then cannot drift into the
  mode through round-off (the trap of a perfect full model, where the lowest eigenvalue is
  ~1e-10 near the critical point), and each eigen-solve costs half.
* Post-buckling and contact break the y-symmetry: they are solved on the full width (still
  with the two other symmetries), with the first mode mirrored onto it as a geometric
  imperfection of amplitude A0 = imperfection x b (the paper's route, A0/b = 2.5e-3).
* `model: plane_stress` is the length-width plane with the incompressible thickness stretch
  eliminated exactly; the director is then the plane's normal.

Critical temperatures reported: `T_critical_euler` (clamped Euler strut with the case's
convention: eps_c = pi^2 b^2 / (3 L^2), eps the across-director eigen-strain),
`T_critical_linear` (linearised buckling about the reference state), `T_critical` (the lowest
eigenvalue of the antisymmetric tangent block crossing zero along the path, refined by a
secant iteration to a quarter of `analysis.critical_tolerance`), with
`T_critical_error_estimate` from the same calculation on the mesh of refinement k - 1
(Richardson with the observed order `ORDER_GRADED`).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq
from skfem import MeshHex, MeshQuad

from lce_cli.forms.mixed import MixedAssembler
from lce_cli.model import (
    Constraints,
    FEProblem,
    Region,
    cauchy_at_points,
)
from lce_cli.scenes.base import (
    Scene,
    SceneResult,
    SubspacePath,
    inverse_bulk_modulus,
    newton_options,
    output_mesh,
    shear_modulus,
    thermal_load,
)

# observed convergence order of T_critical on graded 3D meshes (2.31 measured by `make study`;
# 0.89 on uniform meshes, see docs/microvalve_study.md): turns a two-mesh difference into an
# error estimate (at refinement 2 it predicts 0.0069 K against the measured 0.0068 K)
ORDER_GRADED = 2.3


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


def divisions(case) -> dict[str, int]:
    """Elements along the half length, the full width and the half height."""
    k = case.mesh.refinement
    return {"x": 8 * k, "y": 2 * k, "z": 2 * k}


def _mesh(case, half_width: bool, counts: dict[str, int] | None = None):
    g = case.geometry
    counts = counts or divisions(case)
    x = graded_nodes(g.length / 2, counts["x"], case.mesh.grading)
    ny = counts["y"] // 2 if half_width else counts["y"]
    y = np.linspace(0.0, g.width / 2 if half_width else g.width, max(ny, 1) + 1)
    if case.model != "3d":
        return MeshQuad.init_tensor(x, y)
    z = np.linspace(0.0, g.height / 2, counts["z"] + 1)
    return MeshHex.init_tensor(x, y, z)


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


# ----------------------------------------------------------------------------- problems
def _problem(case, mesh, kind: str, load=None, walls=None) -> FEProblem:
    """``kind``: 'symmetric' / 'antisymmetric' (half width) or 'full' (full width)."""
    g = case.geometry
    assembler = MixedAssembler(mesh, case.model)
    dim = assembler.dim
    x = assembler.basis.doflocs
    tol = 1e-9 * g.length

    def dofs(mask, components):
        nodes = np.flatnonzero(mask)
        return (dim * nodes[:, None] + np.asarray(components)[None, :]).ravel()

    clamp_components = [0, 1] if (case.clamp == "free_height" and dim == 3) else list(range(dim))
    fixed = [dofs(x[0] < tol, clamp_components), dofs(np.abs(x[0] - g.length / 2) < tol, [0])]
    if dim == 3:
        fixed.append(dofs(np.abs(x[2] - g.height / 2) < tol, [2]))
    mid_width = np.abs(x[1] - g.width / 2) < tol
    if kind == "symmetric":
        fixed.append(dofs(mid_width, [1]))
    elif kind == "antisymmetric":
        fixed.append(dofs(mid_width, [c for c in range(dim) if c != 1]))
    fixed = np.unique(np.concatenate(fixed))
    region = Region("lce", np.arange(mesh.nelements), shear_modulus(case.lce.E, case.lce.nu),
                    inverse_bulk_modulus(case.lce.E, case.lce.nu))
    return FEProblem(assembler, [region], load or thermal_load(case),
                     Constraints(assembler.n_u, fixed), extra_terms=walls)


def SymmetricPath(symmetric: FEProblem, antisymmetric: FEProblem) -> SubspacePath:
    """The fundamental path on the y-symmetric half, stability on the antisymmetric half."""
    return SubspacePath(symmetric, antisymmetric)


# ----------------------------------------------------------------------------- analytic
def euler_critical_temperature(case, load=None) -> float:
    """Clamped-clamped Euler strut: eps_c = pi^2 b^2 / (3 L^2) in the across-director
    eigen-strain of the case's convention (additive: the paper's 66.1 degC)."""
    load = load or thermal_load(case)
    strain_critical = euler_strain(case)
    s_star = brentq(lambda s: load.eigen_strain_across(s) - strain_critical, 0.0, 1.0)
    return load.temperature_at(s_star)


def elastica_deflection(case, load, load_parameter: float, strain_critical: float) -> float:
    """Midspan deflection of the clamped elastica, delta = (2L/pi) sqrt(eps - eps_c)."""
    eps = load.eigen_strain_across(load_parameter)
    return 2 * case.geometry.length / math.pi * math.sqrt(max(eps - strain_critical, 0.0))


# ----------------------------------------------------------------------------- stability
def critical_point(case, counts=None, load=None) -> dict:
    """T_critical_linear and T_critical (refined) on the y-symmetric half model.

    Cost control: linearised buckling about the reference state (one factorization and an
    Arnoldi solve) predicts s_lin; the path goes there in one load step (the fundamental path
    is nearly linear) and a secant iteration on the lowest eigenvalue of the antisymmetric
    block, started from the reference state, converges in two or three more Newton solves
    and eigen-solves.  If it strays, a bracket with Illinois refinement takes over.
    """
    from lce_cli.solver.continuation import load_control
    from lce_cli.solver.stability import linear_buckling, lowest_eigenpairs

    load = load or thermal_load(case)
    mesh = _mesh(case, half_width=True, counts=counts)
    symmetric = _problem(case, mesh, "symmetric", load)
    antisymmetric = _problem(case, mesh, "antisymmetric", load)
    path = SymmetricPath(symmetric, antisymmetric)
    options = newton_options(case)
    counters = {"solves": 0, "eigensolves": 0}
    state0 = path.initial_state()
    linear = linear_buckling(path, state0, 0.0)
    counters["eigensolves"] += 1
    s_lin = linear.load_parameter
    result = {"T_critical_linear": load.temperature_at(s_lin) if s_lin <= 1 else math.nan,
              "s_linear": s_lin, "problems": [symmetric, antisymmetric],
              "dofs": symmetric.size, "cells": mesh.nelements}
    if not s_lin <= 1.0:
        result.update(T_critical=math.nan, s_critical=math.nan, mode=None)
        return result

    mu_scale = {"shift": None}

    def mu_at(state, s):
        counters["eigensolves"] += 1
        values, vectors = lowest_eigenpairs(path.stability_tangent(state, s),
                                            path.stability_mass(), 1, mu_scale["shift"])
        return float(values[0]), vectors[:, 0]

    def solve_to(state, s_from, s_to):
        run = load_control(path, state, s_from, s_to, initial_step=abs(s_to - s_from),
                           min_step=case.analysis.min_step, newton_options=options,
                           keep_states=False)
        counters["solves"] += run.steps + 1
        return run.final_state

    T_guess = load.temperature_at(s_lin)
    ds_dT = abs(load.load_parameter_at(min(T_guess + 0.01, load.T_NI))
                - load.load_parameter_at(T_guess - 0.01)) / 0.02
    tolerance = 0.25 * case.analysis.critical_tolerance * ds_dT
    mu_0, _ = mu_at(state0, 0.0)
    mu_scale["shift"] = -0.5 * abs(mu_0)  # below every eigenvalue met from here to s_critical
    point = _secant_critical(path, state0, mu_0, s_lin, tolerance, mu_at, solve_to, options,
                             counters)
    if point is None:  # fall back to a bracket and Illinois (robust, a few more solves)
        point = _bracket_critical(path, state0, s_lin, tolerance, mu_at, solve_to, options,
                                  counters)
    if point is None:
        result.update(T_critical=math.nan, s_critical=math.nan, mode=None)
        return result
    s_critical, state, mode = point
    result.update(T_critical=load.temperature_at(s_critical), s_critical=s_critical, mode=mode,
                  state=state, antisymmetric=antisymmetric, symmetric=symmetric, **counters)
    return result


def _secant_critical(path, state0, mu_0, s_lin, tolerance, mu_at, solve_to, options, counters):
    """Secant iteration on mu(s), the lowest eigenvalue of the stability block, started from
    the reference state and the linearised prediction: mu(s) is smooth and nearly linear
    (exactly linear in the linearised theory), so two or three Newton solves and eigen-solves
    reach the tolerance.  Returns (s, state, mode) or None if it leaves [0, 1] or stalls."""
    from lce_cli.solver.errors import SolverError
    from lce_cli.solver.newton import newton

    try:
        state = solve_to(state0, 0.0, s_lin)
        mu, mode = mu_at(state, s_lin)
        points = [(0.0, state0, mu_0), (s_lin, state, mu)]
        for _ in range(8):
            (s_a, x_a, mu_a), (s_b, x_b, mu_b) = points[-2], points[-1]
            if mu_b == mu_a:
                return None
            s_next = s_b - mu_b * (s_b - s_a) / (mu_b - mu_a)
            if not 0.0 < s_next <= 1.0:
                return None
            if abs(s_next - s_b) < tolerance:
                return s_next, x_b, mode
            predictor = x_b + (s_next - s_b) / (s_b - s_a) * (x_b - x_a)
            x_next = newton(path, predictor, s_next, **options).state
            counters["solves"] += 1
            mu_next, mode = mu_at(x_next, s_next)
            points.append((s_next, x_next, mu_next))
    except SolverError:
        return None
    return None


def _bracket_critical(path, state0, s_lin, tolerance, mu_at, solve_to, options, counters):
    """Bracket the crossing with steps of 3 % of s_lin from 0.97 s_lin, then Illinois."""
    from lce_cli.solver.stability import locate_critical

    step = 0.03 * s_lin
    s_a = min(0.97 * s_lin, 1.0)
    state_a = solve_to(state0, 0.0, s_a)
    mu_a, _ = mu_at(state_a, s_a)
    while mu_a <= 0 and s_a > step:  # the nonlinear path buckles earlier than predicted
        s_new = s_a - step
        state_a, s_a = solve_to(state_a, s_a, s_new), s_new
        mu_a, _ = mu_at(state_a, s_a)
    s_b, state_b, mu_b = s_a, state_a, mu_a
    while mu_b > 0:
        if s_b >= 1.0:
            return None
        s_a, state_a, mu_a = s_b, state_b, mu_b
        s_new = min(s_b + step, 1.0)
        state_b, s_b = solve_to(state_b, s_b, s_new), s_new
        mu_b, _ = mu_at(state_b, s_b)
    point = locate_critical(path, [(s_a, state_a), (s_b, state_b)], load_tolerance=tolerance,
                            newton_options=options, eigenvalues=(mu_a, mu_b),
                            mass=path.stability_mass())
    counters["solves"] += point.solves
    counters["eigensolves"] += point.eigensolves
    return point.load_parameter, point.state, point.mode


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
def mirrored_mode(case, half_problem: FEProblem, mode_state: np.ndarray, load_parameter: float,
                  full_problem: FEProblem) -> np.ndarray:
    """The antisymmetric half-width mode mirrored onto the full width: the full displacement
    vector (n_u) of ``full_problem``; u_y is even about y = b/2, the other components odd."""
    g = case.geometry
    half, whole = half_problem.assembler, full_problem.assembler
    dim = half.dim
    u_half = half_problem.full_state(mode_state, load_parameter)[: half.n_u].reshape(-1, dim)
    points = whole.basis.doflocs.T.copy()
    mirrored = points[:, 1] > g.width / 2 + 1e-12 * g.width
    source = points.copy()
    source[mirrored, 1] = g.width - source[mirrored, 1]
    # exact node matching: the full mesh is the half mesh and its mirror image
    scale = np.array([g.length, g.width, g.height])[:dim]
    key_half = {tuple(np.round(p / scale, 9)): i for i, p in enumerate(half.basis.doflocs.T)}
    index = np.array([key_half[tuple(np.round(p / scale, 9))] for p in source])
    result = u_half[index].copy()
    sign = np.where(np.arange(dim) == 1, 1.0, -1.0)
    result[mirrored] *= sign
    return result.ravel()


def reduced(problem: FEProblem, displacement: np.ndarray) -> np.ndarray:
    """The free-unknown vector of a full displacement field (pressures zero)."""
    state = np.zeros(problem.size)
    mapped = np.flatnonzero(problem.mapping[: problem.assembler.n_u] >= 0)
    state[problem.mapping[mapped]] = displacement[mapped]
    return state


def _walls(case, problem: FEProblem, which: list[str], perfect_mesh):
    """Penalty walls on the beam's side faces: at y = -gap (toward -y) and y = b + gap.
    The faces are picked on the perfect mesh (same topology): the imperfection moves them."""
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
        wall = PenaltyWall(basis, facet_indices, normal[:dim], offset, penalty=1.0)
        wall.penalty = resolve_penalty(case.contact.penalty, case.lce.E, wall.element_size)
        wall.side = side
        walls.append(wall)
    return walls


def _imperfect_mesh(mesh, vertex_mode: np.ndarray, amplitude: float):
    return type(mesh)(mesh.p + amplitude * vertex_mode.T, mesh.t)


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


# ----------------------------------------------------------------------------- the scene
PAPER = {"T_critical_euler": 66.1, "T_critical_linear": 66.6, "T_critical": 67.0}


def build(case) -> Scene:
    _check_model(case)
    load = thermal_load(case)
    full_mesh = _mesh(case, half_width=False)
    problem = _problem(case, full_mesh, "full", load)
    points, cells, cell_type = output_mesh(full_mesh)
    return Scene("microvalve", problem, load, points, cells, cell_type,
                 info={"full_mesh": full_mesh, "problems": [problem]})


def _path_options(case):
    return dict(initial_step=1.0 / case.temperature.steps, min_step=case.analysis.min_step,
                max_step=1.0 / case.temperature.steps, newton_options=newton_options(case),
                keep_states=False, max_steps=case.analysis.max_steps)


def _follow(case, problem, callback, stop=None):
    from lce_cli.solver.continuation import arclength, load_control

    if case.analysis.method == "arclength":
        return arclength(problem, problem.initial_state(), 0.0, load_end=1.0,
                         step_size=1.0 / case.temperature.steps, callback=callback, stop=stop,
                         max_steps=case.analysis.max_steps, rtol=case.analysis.rtol,
                         atol=case.analysis.atol, keep_states=False)
    return load_control(problem, problem.initial_state(), 0.0, 1.0, callback=callback, stop=stop,
                        **_path_options(case))


def _follow_buckled(case, problem, callback, critical: dict, mode_u: np.ndarray,
                    strain_critical: float):
    """The heating path through the bifurcation onto the buckled branch.

    With a small imperfection the stable buckled branch turns sharply at T_critical, and a
    load step across it converges to the nearby unstable near-straight equilibrium (deflected
    against the imperfection).  So the path is followed up to just below the critical load,
    then the first step beyond it starts from the mode scaled to the elastica amplitude
    (2L/pi) sqrt(eps - eps_c) (branch switching; with imperfection 0 it is exactly route (b)),
    and load control continues from there on the buckled branch.
    """
    from lce_cli.solver.newton import newton

    s_critical = critical.get("s_critical", math.nan)
    if not (0.0 < s_critical < 1.0):
        return _follow(case, problem, callback)
    from lce_cli.solver.continuation import load_control

    options = _path_options(case)
    offset = {"steps": 0}

    def shifted(step, s, state, info):
        callback(step + offset["steps"], s, state, info)

    # stop a quarter step short of the critical point: closer, the imperfect structure's
    # tangent is nearly singular and Newton wanders (measured: 19 iterations for one step)
    step = options["initial_step"]
    below = load_control(problem, problem.initial_state(), 0.0,
                         max(s_critical - 0.25 * step, 0.5 * s_critical),
                         callback=shifted, **options)
    offset["steps"] = below.steps
    s_next = min(s_critical + 0.25 * step, 1.0)
    state = below.final_state
    full = problem.full_state(state, below.load_parameters[-1])
    current = midspan_deflection(case, problem, full)
    # mode_u is normalised so that a unit amplitude moves mid-span by `branch` (+-1)
    amplitude = elastica_deflection(case, problem.load, s_next, strain_critical)
    predictor = state + (amplitude - case.analysis.branch * current) * reduced(problem, mode_u)
    solved = newton(problem, predictor, s_next, **options["newton_options"])
    offset["steps"] += 1
    callback(offset["steps"], s_next, solved.state, {"iterations": solved.iterations,
                                                    "step_size": s_next - s_critical})
    if s_next >= 1.0:
        return below

    def after_switch(k, s, x, info):
        if k > 0:  # point 0 is the branch-switched state, recorded above
            shifted(k, s, x, info)

    if case.analysis.method == "arclength":  # on the buckled branch, through any limit point
        from lce_cli.solver.continuation import arclength

        return arclength(problem, solved.state, s_next, load_end=1.0, step_size=step,
                         callback=after_switch, max_steps=case.analysis.max_steps,
                         rtol=case.analysis.rtol, atol=case.analysis.atol, keep_states=False)
    return load_control(problem, solved.state, s_next, 1.0, callback=after_switch, **options)


def analyse(scene: Scene, case, recorder) -> SceneResult:
    from lce_cli.solver.newton import newton

    load, g = scene.load, case.geometry
    quantities: dict[str, float] = {"T_critical_euler": euler_critical_temperature(case, load)}
    # --- critical temperatures, with a two-mesh error estimate
    recorder.stage("critical point (symmetric half model)", 0.0)
    fine = critical_point(case, load=load)
    recorder.stage("critical point on the coarser mesh (error estimate)", 0.0)
    coarse_counts, ratio = coarser(case)
    coarse = critical_point(case, counts=coarse_counts, load=load)
    scene.info["problems"] += fine["problems"] + coarse["problems"]
    quantities["T_critical_linear"] = fine["T_critical_linear"]
    quantities["T_critical"] = fine["T_critical"]
    quantities["T_critical_coarse"] = coarse["T_critical"]
    quantities["T_critical_error_estimate"] = abs(fine["T_critical"] - coarse["T_critical"]) / (
        ratio**ORDER_GRADED - 1.0)
    stability_cost = {"solves": fine.get("solves", 0), "eigensolves": fine.get("eigensolves", 0),
                      "dofs": fine["dofs"]}
    full_mesh = scene.info["full_mesh"]
    sides = []
    if case.contact.enabled:
        sides = ["minus", "plus"] if case.contact.walls == "both" else (
            ["plus"] if case.analysis.branch > 0 else ["minus"])
    perfect = scene.problem
    dim = perfect.assembler.dim
    if fine["mode"] is None:  # no buckling below the final temperature: perfect path only
        mode_u = np.zeros(perfect.assembler.n_u)
    else:
        mode_u = mirrored_mode(case, fine["antisymmetric"], fine["mode"], fine["s_critical"],
                               perfect)
        nodes = perfect.assembler.basis.doflocs
        midspan = np.flatnonzero(np.abs(nodes[0] - g.length / 2) < 1e-9 * g.length)
        mode_u *= case.analysis.branch / np.mean(mode_u[dim * midspan + 1])
    vertex_mode = mode_u.reshape(-1, dim)[perfect.assembler.basis.nodal_dofs[0]]
    if fine["mode"] is not None:
        recorder.writer.write_mode(0, {"displacement": vertex_mode}, {
            "T_critical": fine["T_critical"], "load_parameter": fine["s_critical"],
            "normalisation": "mean midspan u_y = branch (+-1)"})
    amplitude = case.analysis.imperfection * g.width
    imperfect = _imperfect_mesh(full_mesh, vertex_mode, amplitude)

    # --- the free path first (no walls), to report with- and without-contact deflections
    strain_critical = (load.eigen_strain_across(fine["s_critical"])
                       if fine["mode"] is not None else math.inf)
    free_curve: list[tuple[float, float]] = []
    touch: dict = {"last": None, "bracket": None}
    if sides:
        free = _problem(case, imperfect, "full", load)
        scene.info["problems"].append(free)
        free_walls = _walls(case, free, sides, full_mesh)  # measure only: not in the problem

        def free_clearance(full, s):
            return min(float(w.gap(full[: free.assembler.n_u], s).min()) for w in free_walls)

        def free_callback(step, s, state, info):
            recorder.stage(f"path without the wall: T={load.temperature_at(s):.2f} degC", s)
            full = free.full_state(state, s)
            free_curve.append((load.temperature_at(s), midspan_deflection(case, free, full)))
            point = (s, state.copy(), free_clearance(full, s))
            if touch["bracket"] is None and point[2] < 0 and touch["last"] is not None:
                touch["bracket"] = (touch["last"], point)
            touch["last"] = point

        _follow_buckled(case, free, free_callback, fine, mode_u, strain_critical)
        recorder.writer.write_array("free_path/temperature", np.array([c[0] for c in free_curve]))
        recorder.writer.write_array("free_path/midspan_deflection",
                                    np.array([c[1] for c in free_curve]))

    # --- the path with contact
    problem = _problem(case, imperfect, "full", load)
    walls = _walls(case, problem, sides, full_mesh)
    problem.extra_terms.extend(walls)
    scene.info["problems"].append(problem)
    track = {"peak_von_mises": 0.0, "min_axial_stress": 0.0}

    def clearance(full, s):
        return min((float(w.gap(full[: problem.assembler.n_u], s).min()) for w in walls),
                   default=math.inf)

    def callback(step, s, state, info):
        full = problem.full_state(state, s)
        T = load.temperature_at(s)
        values = {"midspan_deflection": midspan_deflection(case, problem, full),
                  "clearance": clearance(full, s)}
        if free_curve:
            temps, defl = np.array(free_curve).T
            values["midspan_deflection_free"] = float(np.interp(T, temps, defl))
        values["midspan_deflection_elastica"] = case.analysis.branch * elastica_deflection(
            case, load, s, strain_critical) if math.isfinite(strain_critical) else 0.0
        stats = [w.statistics(full, s) for w in walls]
        values["max_penetration"] = max((st["max_penetration"] for st in stats), default=0.0)
        values["max_penetration_at_penalty_points"] = max(
            (st["max_penetration_at_penalty_points"] for st in stats), default=0.0)
        values["max_contact_pressure"] = max((st["max_contact_pressure"] for st in stats),
                                             default=0.0)
        values["contact_force"] = sum(st["contact_force"] for st in stats)
        values["contact_length"] = _contact_length(case, walls, full, s)
        values.update(stress_extremes(problem, full, s))
        track["peak_von_mises"] = max(track["peak_von_mises"], values["max_von_mises"])
        track["min_axial_stress"] = min(track["min_axial_stress"], values["min_axial_stress"])
        if values["max_contact_pressure"] > 0:
            for w in walls:
                coords, pressure = w.pressure_profile(full, s)
                if pressure.max() > 0:
                    recorder.writer.write_array(
                        f"contact_pressure/step_{recorder.steps}_{w.side}",
                        np.column_stack([coords, pressure]),
                        {"temperature": T, "side": w.side, "columns": "X Y [Z] pressure",
                         "contact_length": values["contact_length"]})
        recorder.record(step, s, state, values, info, problem=problem)
        track["values"] = values

    _follow_buckled(case, problem, callback, fine, mode_u, strain_critical)
    final = track["values"]
    quantities.update(
        T_final=load.temperature_at(1.0),
        max_deflection=final["midspan_deflection"],
        max_contact_pressure=final["max_contact_pressure"],
        contact_length=final["contact_length"],
        max_penetration=final["max_penetration"],
        max_penetration_at_penalty_points=final["max_penetration_at_penalty_points"],
        max_von_mises=track["peak_von_mises"],
        min_axial_stress=track["min_axial_stress"],
    )
    if free_curve:
        quantities["max_deflection_free"] = free_curve[-1][1]
    # first contact: where the wall-free path's clearance reaches zero (identical to the
    # contact path until it touches, and smooth there, unlike the penalised clearance)
    quantities["T_first_contact"] = math.nan
    if touch["bracket"] is not None:
        quantities["T_first_contact"] = _refine_contact(
            free, free_clearance, *touch["bracket"], load, newton, newton_options(case))
    if sides and quantities["max_penetration"] > 0.02 * case.contact.gap:
        import warnings

        warnings.warn(f"max_penetration {quantities['max_penetration']:.3g} m exceeds 2 % of the"
                      " gap: raise contact.penalty", stacklevel=2)
    units = {name: "degC" for name in quantities if name.startswith("T_")}
    units.update(max_deflection="m", max_deflection_free="m", max_contact_pressure="Pa",
                 contact_length="m", max_penetration="m", max_von_mises="Pa",
                 max_penetration_at_penalty_points="m",
                 min_axial_stress="Pa", T_critical_error_estimate="K")
    units = {k: v for k, v in units.items() if k in quantities}
    reference = {"T_critical_euler": quantities["T_critical_euler"],
                 "T_critical": quantities["T_critical_euler"],
                 "T_critical_linear": quantities["T_critical_euler"]}
    if sides:
        eps_touch = (euler_strain(case) + (math.pi * case.contact.gap / (2 * g.length)) ** 2)
        try:
            s_touch = brentq(lambda s: load.eigen_strain_across(s) - eps_touch, 0.0, 1.0)
            reference["T_first_contact"] = load.temperature_at(s_touch)
        except ValueError:
            pass
    extra = {"paper": PAPER, "stability_cost": stability_cost,
             "mesh_divisions": divisions(case), "coarse_divisions": coarse_counts,
             "imperfection_amplitude": amplitude, "walls": sides,
             "penalty": [w.penalty for w in walls]}
    return SceneResult(quantities, units, reference, extra)


def euler_strain(case) -> float:
    """Critical compressive strain of the clamped Euler strut, pi^2 b^2 / (3 L^2)."""
    return math.pi**2 * case.geometry.width**2 / (3.0 * case.geometry.length**2)


def _contact_length(case, walls, full, s) -> float:
    """Extent D of the contact along the beam, on the finely sampled reference surface:
    the model is the half length (mirrored about mid-span) and, in 3D, the half height, so
    D = 2 x (contact length) in 2D and 2 x (contact area) / (H/2) in 3D (the mean over z)."""
    measure = sum(w.statistics(full, s)["contact_measure"] for w in walls)
    if case.model != "3d":
        return 2.0 * measure
    return 2.0 * measure / (case.geometry.height / 2)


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
