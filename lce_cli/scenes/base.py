"""What every scene shares: materials from the case, the thermal load, the output mesh, the
heating path under load control, and the record of one converged step."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from lce_cli.analysis.critical import SubspacePath  # noqa: F401 (re-export)
from lce_cli.analysis.path import newton_options  # noqa: F401 (re-export)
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


# skfem's linear hexahedron numbers its vertices otherwise than VTK (skfem.io.meshio's
# HEX_MAPPING[:8]); the other linear cells share VTK's order
_VTK_CELLS = {"MeshTri1": ("triangle", None), "MeshQuad1": ("quad", None),
              "MeshTet1": ("tetra", None), "MeshHex1": ("hexahedron", [0, 3, 6, 2, 1, 5, 7, 4])}


def output_mesh(mesh) -> tuple[np.ndarray, np.ndarray, str]:
    """Points, cells (VTK node order) and cell type of the linear mesh, as skfem's
    ``to_meshio`` gives them (tested against it), without importing meshio (0.1-0.2 s of a
    run's start-up) for the common cells."""
    known = _VTK_CELLS.get(type(mesh).__name__)
    if known is None:
        from skfem.io.meshio import to_meshio

        converted = to_meshio(mesh)
        block = converted.cells[0]
        return converted.points, block.data, block.type
    cell_type, order = known
    cells = mesh.t if order is None else mesh.t[order]
    return np.ascontiguousarray(mesh.p.T), np.ascontiguousarray(cells.T), cell_type


def release_assemblers(problems) -> None:
    """Drop the caches of the problems' assemblers (a stage whose models are done)."""
    for problem in problems:
        release = getattr(getattr(problem, "assembler", None), "release_caches", None)
        if release is not None:
            release()


def dofs_at(problem: FEProblem, predicate: Callable[[np.ndarray], np.ndarray],
            components) -> np.ndarray:
    """Full displacement dof numbers of the nodes where ``predicate(coords)`` holds."""
    assembler = problem.assembler if hasattr(problem, "assembler") else problem
    nodes = np.flatnonzero(predicate(assembler.basis.doflocs))
    return (assembler.dim * nodes[:, None] + np.asarray(components)[None, :]).ravel()




def record_and_checkpoint(recorder, record: Callable, stage: str, step: int, s: float,
                          state: np.ndarray, step_size: float, data: dict, info=None) -> None:
    """``record(step, s, state, info)`` then ``recorder.checkpoint(stage, ...)``.  A signal
    noted during the step is raised by the recorder right after it writes the step
    (``RunInterrupted``): the step is then checkpointed before the run stops, so a resume
    continues after it instead of computing it again."""
    from lce_cli.interrupts import RunInterrupted

    written = getattr(recorder, "steps", None)
    try:
        record(step, s, state, info if info is not None else {})
    except RunInterrupted:
        if written is not None and recorder.steps > written:  # the step is in results.h5
            recorder.checkpoint(stage, step, s, state, step_size, data)
        raise
    recorder.checkpoint(stage, step, s, state, step_size, data)


def checkpointed_load_control(problem, state: np.ndarray, s_start: float, s_end: float, *,
                              recorder, stage: str, record: Callable, initial_step: float,
                              max_step: float, data: Callable[[], dict] | dict | None = None,
                              step_offset: int = 0, recorded: bool = False, monitor=None,
                              **options):
    """:func:`lce_cli.solver.continuation.load_control` from ``s_start`` to ``s_end`` whose
    every converged point is recorded (``record(step, s, state, info)``) and then
    checkpointed as ``stage`` (``recorder.checkpoint``: the state, the load parameter, the step
    load control takes next and ``data()``), so ``--resume`` continues from it.

    ``step_offset`` numbers the points after earlier segments; ``recorded`` says the start
    point is already recorded (a later segment, or a resumed one): its step 0 is then neither
    recorded nor checkpointed again.  ``monitor(step, s, state, info)`` sees every new point
    before it is recorded.  A resumed segment restarts with ``initial_step`` = the
    checkpoint's step size and without the secant predictor of the two last points (the first
    step's predictor is the Euler tangent), so it converges to the uninterrupted path's
    equilibria within the Newton tolerance, not bit for bit."""
    from lce_cli.solver.continuation import load_control

    def callback(step, s, x, info):
        if step == 0 and recorded:
            return
        if monitor is not None:
            monitor(step_offset + step, s, x, info)
        # load control reports the step it takes next; after the start point, the first one
        record_and_checkpoint(recorder, record, stage, step_offset + step, s, x,
                              info.get("next_step") or initial_step,
                              data() if callable(data) else dict(data or {}), info)

    return load_control(problem, state, s_start, s_end, initial_step=initial_step,
                        max_step=max_step, callback=callback, **options)


def follow_heating(scene: Scene, case, recorder, quantities: Callable[[np.ndarray, float], dict],
                   stop=None, stage: str = "heating"):
    """Load control from the reference (s = 0) to the final temperature (s = 1), every step
    recorded and checkpointed as ``stage``.  With ``--resume`` it continues from the stage's
    checkpoint (state, load parameter, step size; the steps before it count against
    ``analysis.max_steps``); ``quantities`` is evaluated at the restart point, unrecorded, so
    a scene's closures know the state a finished stage ended in.  Returns load control's
    :class:`PathResult`, or None when the resumed stage had nothing left to do."""
    analysis = case.analysis
    initial_step = 1.0 / case.temperature.steps
    max_step = initial_step * 4
    state, s_start, step_size, offset = scene.problem.initial_state(), 0.0, initial_step, 0
    point = recorder.resume_point(stage)
    if point is not None:
        state, s_start = point["state"], point["load_parameter"]
        step_size, offset = point["step_size"], point["step"]
        quantities(state, s_start)
        if offset >= analysis.max_steps or (stop is not None and stop(s_start, state)):
            return None

    def record(step, load_parameter, x, info):
        recorder.record(step, load_parameter, x, quantities(x, load_parameter), info)

    return checkpointed_load_control(
        scene.problem, state, s_start, 1.0, recorder=recorder, stage=stage, record=record,
        initial_step=step_size, max_step=max_step, step_offset=offset,
        recorded=point is not None, data=lambda: {"done": bool(recorder.reached == 1.0)},
        min_step=analysis.min_step, stop=stop, keep_states=False,
        max_steps=analysis.max_steps - offset, newton_options=newton_options(case),
    )
