"""run_case: the data flow of one run, one stage per line.

    case -> scene (mesh, regions, constraints) -> analysis (solver on the abstract problem)
         -> results.h5 step by step -> summary.json -> results.xdmf -> plots
"""

from __future__ import annotations

import logging
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from lce_cli.model import cauchy_at_points, cell_means, cell_pressure, vertex_displacement


class Recorder:
    """Writes one converged step (path scalars and fields) and advances the progress bar.

    One bar for the whole run. A scene announces its stages with relative weights,
    ``plan([("critical point", 1), ("path without the wall", 3), ...])``, and opens each with
    ``enter(name)``; ``record(step, s, ...)`` and ``stage(text, s)`` then map the load parameter
    ``s`` in [0, 1] into the current stage's share of the bar. The fraction shown never
    decreases (a path that restarts at s = 0 is a new stage, not a step back) and the time
    estimate is the whole run's average rate, so it settles instead of jumping. Stages that
    ``run_case`` appends (``"plots"``) are kept at the end of any plan. A scene that plans
    nothing runs in one stage, ``"analysis"``.
    """

    DEFAULT_STAGE = "analysis"
    TOTAL = 1000  # bar resolution: 0.1 %

    def __init__(self, writer, scene, case, quiet: bool = True,
                 tail: tuple[tuple[str, float], ...] = ()):
        self.writer, self.scene, self.fields = writer, scene, set(case.output.fields)
        self.steps = 0
        self.progress = None
        # stages run_case adds after the scene's own, as shares of the whole bar
        self._tail = tuple((str(name), float(share)) for name, share in tail)
        self._stages: list[tuple[str, float, float]] = []  # (name, start, width) in [0, 1]
        self._current: int | None = None
        self._start_parameter = 0.0
        self._fraction = 0.0
        self.plan([(self.DEFAULT_STAGE, 1.0)])
        self.enter(self.DEFAULT_STAGE)
        if not quiet:
            from tqdm import tqdm

            # smoothing=0: the estimate is elapsed / fraction over the whole run
            self.progress = tqdm(total=self.TOTAL, delay=1.0, leave=True, smoothing=0.0,
                                 desc=self._description(), bar_format=(
                                     "{desc}: {percentage:3.0f}%|{bar}| {elapsed}<{remaining}"
                                     " {postfix}"))

    # -- progress -------------------------------------------------------------------------
    @property
    def fraction(self) -> float:
        """How much of the whole run is done, in [0, 1]; never decreases."""
        return self._fraction

    @property
    def stage_names(self) -> list[str]:
        """The planned stages, in order (the tail stages last)."""
        return [name for name, _start, _width in self._stages]

    @property
    def current_stage(self) -> str | None:
        return None if self._current is None else self._stages[self._current][0]

    def plan(self, stages) -> None:
        """Announce the run's stages: ``[(name, relative weight), ...]`` in the order run.

        The tail stages of ``run_case`` (``"plots"``) keep their share of the bar unless the
        plan names them (then its weight is used). Planning again replaces the stages; what is
        done stays done (the bar does not go back).
        """
        stages = [(str(name), float(weight)) for name, weight in stages]
        if not stages or any(not weight >= 0 for _name, weight in stages):
            raise ValueError(f"plan needs (name, weight >= 0) pairs, got {stages!r}")
        names = [name for name, _weight in stages]
        if len(set(names)) != len(names):
            raise ValueError(f"stage names must be distinct, got {names}")
        own = sum(weight for _name, weight in stages) or 1.0
        tail = [(name, share) for name, share in self._tail if name not in names]
        tail_share = min(sum(share for _name, share in tail), 0.5)
        widths = [(name, (1.0 - tail_share) * weight / own) for name, weight in stages]
        widths += [(name, share) for name, share in tail]
        self._stages, position = [], 0.0
        for name, width in widths:
            self._stages.append((name, position, width))
            position += width
        current = self.current_stage
        self._current = None
        if current in self.stage_names:
            self._current = self.stage_names.index(current)

    def enter(self, name: str, start: float = 0.0) -> None:
        """Begin stage ``name`` of the plan; ``start`` is the load parameter it starts from
        (a path resumed at s_critical maps [s_critical, 1] onto the stage). An unplanned name
        only changes the label."""
        if name in self.stage_names:
            self._current = self.stage_names.index(name)
            self._start_parameter = min(max(float(start), 0.0), 1.0)
            self._advance(self._stages[self._current][1])
        if self.progress is not None:
            self.progress.set_description_str(self._description(name), refresh=False)
            self.progress.set_postfix_str("", refresh=True)

    def _description(self, name: str | None = None) -> str:
        return f"lce {self.scene.name}: {name or self.current_stage or ''}".rstrip(": ")

    def _stage_fraction(self, load_parameter: float | None) -> float:
        if self._current is None or load_parameter is None:
            return self._fraction
        _name, start, width = self._stages[self._current]
        s0 = self._start_parameter
        local = (float(load_parameter) - s0) / (1.0 - s0) if s0 < 1.0 else 1.0
        if not local == local:  # NaN
            return self._fraction
        return start + width * min(max(local, 0.0), 1.0)

    def _advance(self, fraction: float) -> None:
        self._fraction = max(self._fraction, min(max(fraction, 0.0), 1.0))
        if self.progress is not None:
            self.progress.n = int(round(self.TOTAL * self._fraction))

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
        self._advance(self._stage_fraction(load_parameter))
        if self.progress is not None:
            postfix = f"T={temperature:.2f} degC step {step}"
            if info and "iterations" in info:
                postfix += f" newton {info['iterations']}"
            self.progress.set_postfix_str(postfix)
            self.progress.refresh()

    def stage(self, text: str, load_parameter: float | None = None) -> None:
        """Show what a long run is doing between recorded steps (e.g. a critical point);
        ``load_parameter`` moves the bar within the current stage."""
        self._advance(self._stage_fraction(load_parameter))
        if self.progress is None:
            return
        self.progress.set_postfix_str(text)
        self.progress.refresh()

    def above_bar(self):
        """A context in which to print lines without breaking the bar (redrawn below)."""
        import contextlib

        if self.progress is None:
            return contextlib.nullcontext()
        from tqdm import tqdm

        return tqdm.external_write_mode(file=self.progress.fp)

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

    def close(self, completed: bool = False) -> None:
        """Close the bar (idempotent); ``completed`` fills it: the run is done."""
        if completed:
            self._advance(1.0)
        if self.progress is not None:
            self.progress.refresh()
            self.progress.close()
            self.progress = None


PLOTS_SHARE = 0.05  # of the progress bar, when the scene's plan does not weigh "plots"


def _warning_lines(caught) -> list[str]:
    """One line per distinct warning: its message, the category named unless UserWarning."""
    lines = []
    for entry in caught or []:
        text = " ".join(str(entry.message).split())
        if entry.category is not UserWarning:
            text = f"{entry.category.__name__}: {text}"
        if text not in lines:
            lines.append(text)
    return lines


def _log_warning(message: str) -> None:
    logging.getLogger("lce_cli").warning(message)


def _solve_seconds() -> float | None:
    from lce_cli.solver import linear

    stats = getattr(linear, "STATS", None)
    if stats is None:
        return None
    return float(stats.get("factor_seconds", 0.0) + stats.get("solve_seconds", 0.0))


def run_case(case: Any, out: str | Path | None = None, overrides=None,
             quiet: bool = True, on_warning=None) -> dict[str, Any]:
    """Run one case end to end and return the summary (also written to OUT/summary.json).

    ``case`` is a path to a YAML case, a dict, or a validated ``Case``.  Raises ``CaseError``
    for bad input, ``SolverError`` for a numerical failure (results written so far are kept
    and summary.json records the failure).  Warnings of the analysis are recorded in the
    summary (``warnings``) and passed, one line each, to ``on_warning(message)`` (default:
    the ``lce_cli`` logger); the CLI prints them as ``lce: warning: ...``.
    """
    from lce_cli import __version__
    from lce_cli.config import Case, load_case
    from lce_cli.results import ResultsWriter, write_summary, write_xdmf
    from lce_cli.scenes import get_scene
    from lce_cli.solver.linear import preferred_backend as linear_backend

    started = time.perf_counter()
    solve_start = _solve_seconds() or 0.0
    source = str(case) if isinstance(case, (str, Path)) else None
    if not isinstance(case, Case):
        case = load_case(case, overrides)
    out = Path(out) if out is not None else Path("out") / case.scene
    scene_module = get_scene(case.scene)
    scene = scene_module.build(case)
    problem = scene.problem
    mesh_info = {"cells": int(problem.assembler.n_elements), "dofs": int(problem.size),
                 "element": "Q2/P1disc" if problem.assembler.pressure_per_element else "Q2",
                 "model": case.model, **scene.info.get("mesh", {})}
    outcome, failure, caught = None, None, []
    with ResultsWriter(out, case.resolved(), scene.points, scene.cells, scene.cell_type,
                       scene=case.scene) as writer:
        recorder = Recorder(writer, scene, case, quiet,
                            tail=(("plots", PLOTS_SHARE),) if case.output.plots else ())
        try:
            with linear_backend(case.analysis.linear_solver), \
                    warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                outcome = scene_module.analyse(scene, case, recorder)
        except Exception as error:  # keep what was written, record why, re-raise
            failure = error
        finally:
            if outcome is None:
                recorder.close()
        messages = _warning_lines(caught)
        with recorder.above_bar():
            for message in messages:
                (on_warning or _log_warning)(message)
        if outcome is not None:
            writer.set_units(outcome.units)
    total = time.perf_counter() - started
    solve_seconds = _solve_seconds()
    assembly = sum(p.timing["assembly"] for p in scene.info.get("problems", [problem]))
    timing = {"total": total, "assembly": assembly,
              "solve": (solve_seconds - solve_start) if solve_seconds is not None
              else total - assembly}
    common = dict(scene=case.scene, convention=case.lce.convention, mesh=mesh_info,
                  timing=timing, version=__version__)
    provenance = {"case_file": source, "overrides": [str(o) for o in overrides or []]
                  if not isinstance(overrides, dict) else overrides, "warnings": messages}
    if failure is not None:
        write_summary(out, quantities={}, units={}, reference={},
                      extra={"status": "failed", "error": str(failure), **provenance},
                      **common)
        raise failure
    write_summary(out, quantities=outcome.quantities, units=outcome.units,
                  reference=outcome.reference,
                  extra={"status": "ok", **outcome.extra, **provenance}, **common)
    try:
        if case.output.xdmf:
            write_xdmf(out)
        if case.output.plots:
            from lce_cli.post.plots import draw

            recorder.enter("plots")
            draw(out)
    finally:
        recorder.close(completed=True)
    from lce_cli.results import read_summary

    return read_summary(out)
