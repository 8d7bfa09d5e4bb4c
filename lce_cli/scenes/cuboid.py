"""Cuboid (paper Fig. 1b): a free block heated uniformly; its stretches must follow eq. 1.

The body is free, so rigid motions are removed without restraining the eigen-stretch: for a
director along a coordinate axis G is diagonal and the three coordinate planes through the
origin are symmetry planes (u_n = 0); for any other director G has shear terms a symmetry plane
would resist, so the origin is fixed and the three rotations are locked by ties
u_y(a,0,0) = u_x(0,a,0) (and likewise), which a symmetric stretch satisfies.  The solution is
then homogeneous, F = G, and stress-free: a patch test of the whole chain.  In plane strain the
out-of-plane stretch is held at 1, so the block is not stress-free there (reported).
"""

from __future__ import annotations

import numpy as np
from skfem import MeshHex, MeshQuad

from lce_cli.forms.mixed import MixedAssembler
from lce_cli.model import (
    Constraints,
    FEProblem,
    Region,
    cauchy_at_points,
    mean_deformation_gradient,
)
from lce_cli.scenes.base import (
    Scene,
    SceneResult,
    follow_heating,
    inverse_bulk_modulus,
    output_mesh,
    shear_modulus,
    thermal_load,
)

AXES = "xyz"


def _is_axis_aligned(director) -> bool:
    return int(np.count_nonzero(np.abs(np.asarray(director)) > 1e-14)) == 1


def build(case) -> Scene:
    size = case.geometry.size
    divisions = 2 * case.mesh.refinement
    kinematics = case.model
    coords = np.linspace(0.0, size, divisions + 1)
    if kinematics == "3d":
        mesh = MeshHex.init_tensor(coords, coords, coords)
    else:
        mesh = MeshQuad.init_tensor(coords, coords)
    load = thermal_load(case)
    if kinematics == "plane_stress":
        from lce_cli.config import CaseError

        if case.lce.nu < 0.5:
            raise CaseError(f"{case.lce.nu!r}: plane_stress is for the incompressible LCE;"
                            " allowed: 0.5", key="lce.nu")
    if kinematics != "3d" and abs(load.director[2]) > 1e-14 and abs(load.director[2]) < 1 - 1e-14:
        from lce_cli.config import CaseError

        raise CaseError(f"{list(load.director)}: a 2D model needs the director in the x-y plane"
                        " or along z", key="lce.director")
    assembler = MixedAssembler(mesh, kinematics)
    dim = assembler.dim
    region = Region("lce", np.arange(mesh.nelements),
                    shear_modulus(case.lce.E, case.lce.nu),
                    inverse_bulk_modulus(case.lce.E, case.lce.nu))
    x = assembler.basis.doflocs
    if _is_axis_aligned(load.director[:dim]) or np.allclose(load.director[:dim], 0):
        # a tolerance relative to the block (np.isclose's default atol of 1e-8 m puts every
        # node of a cube below ~50 nm on a symmetry plane)
        fixed = np.concatenate([dim * np.flatnonzero(np.isclose(x[d], 0.0, rtol=0.0,
                                                                atol=1e-9 * size)) + d
                                for d in range(dim)])
        constraints = Constraints(assembler.n_u, fixed)
    else:
        def node(point):
            return int(np.argmin(np.linalg.norm(x.T - np.asarray(point), axis=1)))

        origin = node([0.0] * dim)
        corners = [node([size if j == i else 0.0 for j in range(dim)]) for i in range(dim)]
        fixed = dim * origin + np.arange(dim)
        slaves, masters = [], []
        for i in range(dim):
            for j in range(i + 1, dim):
                slaves.append(dim * corners[i] + j)  # u_j at the corner on axis i
                masters.append(dim * corners[j] + i)  # = u_i at the corner on axis j
        constraints = Constraints(assembler.n_u, fixed, np.array(slaves), np.array(masters))
    problem = FEProblem(assembler, [region], load, constraints)
    points, cells, cell_type = output_mesh(mesh)
    return Scene("cuboid", problem, load, points, cells, cell_type)


def stretches(scene: Scene, state: np.ndarray, load_parameter: float) -> dict[str, float]:
    problem = scene.problem
    full = problem.full_state(state, load_parameter)
    F = mean_deformation_gradient(problem, full)
    dim = F.shape[0]
    values = {f"stretch_{AXES[i]}": float(F[i, i]) for i in range(dim)}
    if dim == 2:
        if problem.assembler.kinematics == "plane_stress":
            resp = problem.assembler.point_response(full, problem.fields(load_parameter))
            values["stretch_z"] = float(np.mean(resp.thickness_stretch))
        else:
            values["stretch_z"] = 1.0
    sigma = cauchy_at_points(problem, full, load_parameter)
    values["max_stress"] = float(np.abs(sigma).max())
    return values


def analytic_stretches(load, load_parameter: float) -> dict[str, float]:
    G = load.eigen_stretch_at(load_parameter)
    return {f"stretch_{AXES[i]}": float(G[i, i]) for i in range(3)}


def analyse(scene: Scene, case, recorder) -> SceneResult:
    """The heating path under load control (checkpointed: ``--resume`` continues it), then the
    run's own checks: a free block must follow eq. 1 exactly and stay stress-free (except in
    plane strain, whose held out-of-plane stretch stresses it)."""
    from lce_cli.analysis.checks import Checks

    final: dict[str, float] = {}
    reached = {"s": 0.0}

    def quantities(state, load_parameter):
        final.update(stretches(scene, state, load_parameter))
        reached["s"] = load_parameter
        return dict(final)

    follow_heating(scene, case, recorder, quantities)
    reference = analytic_stretches(scene.load, reached["s"])
    quantities_out = dict(final)
    quantities_out["T_final"] = scene.load.temperature_at(reached["s"])
    quantities_out["stretch_error"] = max(
        abs(quantities_out[k] - reference[k]) for k in reference
        if not (k == "stretch_z" and case.model == "plane_strain"))
    checks = Checks()
    checks.at_least("reached_final_temperature", quantities_out["T_final"],
                    scene.load.temperature_at(1.0) - 1e-6, "the path must reach temperature.final")
    if case.model != "plane_strain":
        checks.at_most("stretch_error", quantities_out["stretch_error"], 1e-9,
                       "a free block's stretches must follow eq. 1")
        checks.at_most("stress_free", quantities_out["max_stress"] / case.lce.E, 1e-9,
                       "a free block must stay stress-free (max |Cauchy stress| / E)")
    else:
        checks.note("plane strain holds the out-of-plane stretch at 1: the block is stressed"
                    " and stretch_z is not compared with eq. 1")
    units = {k: "1" for k in quantities_out}
    units.update(max_stress="Pa", T_final="degC")
    reference["max_stress"] = 0.0
    reference["stretch_error"] = 0.0
    return SceneResult(quantities_out, units, reference, checks.summary_extra())
