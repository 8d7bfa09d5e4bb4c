"""run_case: the data flow of one run, one stage per line.

    case -> scene (mesh, regions, constraints) -> analysis (solver on the abstract problem)
         -> results.h5 step by step -> summary.json -> results.xdmf -> plots
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from lce_cli.model import cauchy_at_points, cell_means, cell_pressure, vertex_displacement


class Recorder:
    """Writes one converged step (path scalars and fields) and advances the progress bar."""

    def __init__(self, writer, scene, case, quiet: bool = True):
        self.writer, self.scene, self.fields = writer, scene, set(case.output.fields)
        self.steps = 0
        self.progress = None
        if not quiet:
            from tqdm import tqdm

            self.progress = tqdm(total=100, unit="%", delay=1.0, leave=True,
                                 desc=f"lce {scene.name}", bar_format=(
                                     "{desc}: {percentage:3.0f}%|{bar}| {elapsed}<{remaining}"
                                     " {postfix}"))

    def record(self, step: int, load_parameter: float, state: np.ndarray,
               path_values: dict[str, float], info: dict | None = None, *,
               problem=None, fields: bool = True) -> None:
        problem = problem or self.scene.problem
        temperature = self.scene.load.temperature_at(load_parameter)
        values = {"temperature": temperature, "load_parameter": load_parameter, **path_values}
        point_fields, cell_fields = {}, {}
        if fields:
            point_fields, cell_fields = self.state_fields(problem, state, load_parameter)
        self.writer.write_step(self.steps, values, point_fields, cell_fields)
        self.steps += 1
        if self.progress is not None:
            self.progress.n = int(round(100 * min(max(load_parameter, 0.0), 1.0)))
            postfix = f"T={temperature:.2f} degC step {step}"
            if info and "iterations" in info:
                postfix += f" newton {info['iterations']}"
            self.progress.set_postfix_str(postfix)
            self.progress.refresh()

    def stage(self, text: str, load_parameter: float | None = None) -> None:
        """Show what a long run is doing between recorded steps (e.g. a critical point)."""
        if self.progress is None:
            return
        if load_parameter is not None:
            self.progress.n = int(round(100 * min(max(load_parameter, 0.0), 1.0)))
        self.progress.set_postfix_str(text)
        self.progress.refresh()

    def state_fields(self, problem, state, load_parameter):
        full = problem.full_state(state, load_parameter)
        point_fields, cell_fields = {}, {}
        if "displacement" in self.fields:
            point_fields["displacement"] = vertex_displacement(problem, full)
        if "pressure" in self.fields:
            cell_fields["pressure"] = cell_pressure(problem, full)
        if "stress" in self.fields:
            sigma = cell_means(problem, cauchy_at_points(problem, full, load_parameter))
            from lce_cli.material.neo_hookean import von_mises

            cell_fields["von_mises"] = von_mises(sigma)
            voigt = [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)]
            cell_fields["stress"] = np.stack([sigma[i, j] for i, j in voigt], axis=1)
        return point_fields, cell_fields

    def close(self):
        if self.progress is not None:
            self.progress.n = self.progress.total if self.progress.n >= 99 else self.progress.n
            self.progress.close()


def _solve_seconds() -> float | None:
    from lce_cli.solver import linear

    stats = getattr(linear, "STATS", None)
    if stats is None:
        return None
    return float(stats.get("factor_seconds", 0.0) + stats.get("solve_seconds", 0.0))


def run_case(case: Any, out: str | Path | None = None, overrides=None,
             quiet: bool = True) -> dict[str, Any]:
    """Run one case end to end and return the summary (also written to OUT/summary.json).

    ``case`` is a path to a YAML case, a dict, or a validated ``Case``.  Raises ``CaseError``
    for bad input, ``SolverError`` for a numerical failure (results written so far are kept
    and summary.json records the failure).
    """
    from lce_cli import __version__
    from lce_cli.config import Case, load_case
    from lce_cli.results import ResultsWriter, write_summary, write_xdmf
    from lce_cli.scenes import get_scene
    from lce_cli.solver.linear import preferred_backend as linear_backend

    started = time.perf_counter()
    solve_start = _solve_seconds() or 0.0
    if not isinstance(case, Case):
        case = load_case(case, overrides)
    out = Path(out) if out is not None else Path("out") / case.scene
    scene_module = get_scene(case.scene)
    scene = scene_module.build(case)
    problem = scene.problem
    mesh_info = {"cells": int(problem.assembler.n_elements), "dofs": int(problem.size),
                 "element": "Q2/P1disc" if problem.assembler.pressure_per_element else "Q2",
                 "model": case.model, **scene.info.get("mesh", {})}
    outcome, failure = None, None
    with ResultsWriter(out, case.resolved(), scene.points, scene.cells, scene.cell_type,
                       scene=case.scene) as writer:
        recorder = Recorder(writer, scene, case, quiet)
        try:
            with linear_backend(case.analysis.linear_solver):
                outcome = scene_module.analyse(scene, case, recorder)
        except Exception as error:  # keep what was written, record why, re-raise
            failure = error
        finally:
            recorder.close()
    total = time.perf_counter() - started
    solve_seconds = _solve_seconds()
    assembly = sum(p.timing["assembly"] for p in scene.info.get("problems", [problem]))
    timing = {"total": total, "assembly": assembly,
              "solve": (solve_seconds - solve_start) if solve_seconds is not None
              else total - assembly}
    common = dict(scene=case.scene, convention=case.lce.convention, mesh=mesh_info,
                  timing=timing, version=__version__)
    if failure is not None:
        write_summary(out, quantities={}, units={}, reference={},
                      extra={"status": "failed", "error": str(failure)}, **common)
        raise failure
    write_summary(out, quantities=outcome.quantities, units=outcome.units,
                  reference=outcome.reference, extra={"status": "ok", **outcome.extra},
                  **common)
    if case.output.xdmf:
        write_xdmf(out)
    if case.output.plots:
        from lce_cli.post.plots import draw

        draw(out)
    from lce_cli.results import read_summary

    return read_summary(out)
