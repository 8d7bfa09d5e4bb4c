"""What every scene shares: materials from the case, the thermal load, the output mesh, the
heating path under load control, and the record of one converged step."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from lce_cli.material.thermo import ThermalLoad
from lce_cli.model import FEProblem


@dataclass
class Scene:
    """A built scene: the problem the solvers see plus what the output needs."""

    name: str
    problem: FEProblem
    load: ThermalLoad
    points: np.ndarray  # output (linear) mesh
    cells: np.ndarray
    cell_type: str
    info: dict = field(default_factory=dict)


@dataclass
class SceneResult:
    quantities: dict[str, float]
    units: dict[str, str]
    reference: dict[str, float] = field(default_factory=dict)
    extra: dict = field(default_factory=dict)


class SubspacePath:
    """A fundamental path solved on a reduced problem, with stability posed elsewhere.

    The perfect structure's path keeps a symmetry its buckling mode breaks; solving the path
    on the subspace that keeps it (a symmetric half, an x-invariant column) means Newton cannot
    drift into the mode through round-off.  Stability is the spectrum of another problem on
    the same mesh (the antisymmetric half, the periodic cell) at the same full state:
    ``residual``/``tangent``/``load_derivative``/``mass`` are the path problem's,
    ``stability_tangent``/``stability_mass`` the other's (the solver's optional hooks).
    ``to_full(state, s)`` maps a path state to the full dof vector of the stability problem.
    """

    def __init__(self, path: FEProblem, stability: FEProblem,
                 to_full: Callable[[np.ndarray, float], np.ndarray] | None = None):
        self.path_problem, self.stability_problem = path, stability
        self.to_full = to_full or path.full_state
        self.size = path.size
        self.residual = path.residual
        self.tangent = path.tangent
        self.load_derivative = path.load_derivative
        self.mass = path.mass
        self.initial_state = path.initial_state

    def stability_tangent(self, state: np.ndarray, load_parameter: float):
        return self.stability_problem.tangent_at_full(self.to_full(state, load_parameter),
                                                      load_parameter)

    def stability_mass(self):
        return self.stability_problem.mass()


def shear_modulus(E: float, nu: float) -> float:
    return E / (2.0 * (1.0 + nu))


def inverse_bulk_modulus(E: float, nu: float) -> float:
    """1/kappa; 0 for the incompressible nu = 0.5 (the pressure is then a multiplier)."""
    return 0.0 if nu >= 0.5 else 3.0 * (1.0 - 2.0 * nu) / E


def thermal_load(case, director=None) -> ThermalLoad:
    lce, temperature = case.lce, case.temperature
    return ThermalLoad(
        alpha=lce.alpha, beta=lce.beta, T_NI=lce.T_NI,
        T_reference=temperature.reference, T_final=temperature.final,
        director=tuple(director if director is not None else lce.director),
        convention=lce.convention,
    )


def output_mesh(mesh) -> tuple[np.ndarray, np.ndarray, str]:
    """Points, cells (VTK node order) and cell type of the linear mesh, via meshio."""
    from skfem.io.meshio import to_meshio

    converted = to_meshio(mesh)
    block = converted.cells[0]
    return converted.points, block.data, block.type


def dofs_at(problem: FEProblem, predicate: Callable[[np.ndarray], np.ndarray],
            components) -> np.ndarray:
    """Full displacement dof numbers of the nodes where ``predicate(coords)`` holds."""
    assembler = problem.assembler if hasattr(problem, "assembler") else problem
    nodes = np.flatnonzero(predicate(assembler.basis.doflocs))
    return (assembler.dim * nodes[:, None] + np.asarray(components)[None, :]).ravel()


def newton_options(case) -> dict:
    """The case's Newton settings (analysis.rtol/atol/max_newton_iterations/reuse_tangent)."""
    a = case.analysis
    return {"rtol": a.rtol, "atol": a.atol, "max_iterations": a.max_newton_iterations,
            "reuse_tangent": a.reuse_tangent}


def follow_heating(scene: Scene, case, recorder, quantities: Callable[[np.ndarray, float], dict],
                   stop=None):
    """Load control from the reference (s = 0) to the final temperature (s = 1)."""
    from lce_cli.solver.continuation import load_control

    analysis = case.analysis
    initial_step = 1.0 / case.temperature.steps

    def callback(step, load_parameter, state, info):
        recorder.record(step, load_parameter, state, quantities(state, load_parameter), info)

    return load_control(
        scene.problem, scene.problem.initial_state(), 0.0, 1.0,
        initial_step=initial_step, min_step=analysis.min_step, max_step=initial_step * 4,
        callback=callback, stop=stop, keep_states=False, max_steps=analysis.max_steps,
        newton_options=newton_options(case),
    )
