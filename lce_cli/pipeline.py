"""run_case: the data flow of one run, one stage per line.

    case -> scene (mesh, regions, constraints) -> analysis (solver on the abstract problem)
         -> results.h5 step by step -> summary.json -> results.xdmf -> plots
"""

from __future__ import annotations

import logging
import os
import signal
import sys
import threading
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from lce_cli.interrupts import RunInterrupted  # noqa: F401 (its home is interrupts)
from lce_cli.model import cauchy_at_points, cell_means, cell_pressure, vertex_displacement
from lce_cli.solver.errors import SolverError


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
        self.steps = int(getattr(writer, "n_steps", 0))  # a resumed run continues the numbering
        self.progress = None
        # What a scene knows so far: run_case writes these to summary.json if the run fails or
        # is interrupted, so a critical temperature computed before a later failure is kept.
        self.quantities: dict[str, Any] = {}
        self.units: dict[str, str] = {}
        self.reached: float | None = None  # the largest load parameter recorded
        self.guard: InterruptGuard | None = None  # run_case's signal handling
        self.resuming = bool(getattr(writer, "resumed", False))
        self._resume_points = writer.checkpoints() if self.resuming else {}
        if self.resuming:  # the path the interrupted run had recorded counts for this one
            self.reached = writer.largest_recorded("load_parameter")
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
        self.reached = max(float(load_parameter), self.reached if self.reached is not None
                           else -np.inf)
        self._advance(self._stage_fraction(load_parameter))
        if self.progress is not None:
            postfix = f"T={temperature:.2f} degC step {step}"
            if info and "iterations" in info:
                postfix += f" newton {info['iterations']}"
            self.progress.set_postfix_str(postfix)
            self.progress.refresh()
        self.stop_if_interrupted()

    def stage(self, text: str, load_parameter: float | None = None) -> None:
        """Show what a long run is doing between recorded steps (e.g. a critical point);
        ``load_parameter`` moves the bar within the current stage."""
        self.stop_if_interrupted()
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

    # -- tables, modes and the output mesh: scenes write through the recorder --------------
    def write_array(self, name: str, values, attrs=None) -> None:
        self.writer.write_array(name, values, attrs)

    def write_mode(self, index: int, fields, attrs=None) -> None:
        self.writer.write_mode(index, fields, attrs)

    def set_mesh(self, points, cells, cell_type: str) -> None:
        """The output mesh, when the analysis chooses the model (before any step is written)."""
        self.writer.replace_mesh(points, cells, cell_type)
        self.scene.points, self.scene.cells, self.scene.cell_type = points, cells, cell_type

    # -- interrupts and resume --------------------------------------------------------------
    def stop_if_interrupted(self) -> None:
        """Raise :class:`RunInterrupted` if SIGINT/SIGTERM arrived: called after each recorded
        step (and by ``stage``), so the step in progress is finished and written first. A
        scene with a long stretch between records may call it at its own safe points."""
        if self.guard is not None:
            self.guard.check()

    def checkpoint(self, stage: str, step: int, load_parameter: float, state: np.ndarray,
                   step_size: float, data: dict | None = None) -> None:
        """Store the restart point of ``stage`` (``checkpoint/<stage>`` in results.h5): the
        converged ``state`` at ``load_parameter``, the next ``step_size``, the stage's own
        ``step`` counter and ``data`` (JSON: what the stage has found so far, e.g. a
        critical temperature, or ``{"done": true, ...}`` once it finished). Call it right
        after recording the step it belongs to; ``--resume`` continues from the last one."""
        self.writer.checkpoint(stage, step, load_parameter, state, step_size, data)

    def resume_point(self, stage: str) -> dict | None:
        """The last checkpoint of ``stage`` when the run was started with ``--resume`` (keys
        step, load_parameter, state, step_size, data), else None: start the stage afresh.
        Path steps written after the run's last checkpoint have been dropped, so recording
        from the returned point continues ``path/`` without a gap or a repeat."""
        point = self._resume_points.get(stage)
        return None if point is None else dict(point)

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


def _solver_counts(start: dict | None = None) -> dict[str, int]:
    """Factorizations, linear solves and inertia counts of the run (the sparse solver's
    counters since ``start``): what a speed figure is made of besides seconds."""
    from lce_cli.solver import linear

    stats = getattr(linear, "STATS", None) or {}
    start = start or {}
    return {name: int(stats.get(name, 0) - start.get(name, 0))
            for name in ("factorizations", "solves", "inertias")}


def _solve_seconds() -> float | None:
    from lce_cli.solver import linear

    stats = getattr(linear, "STATS", None)
    if stats is None:
        return None
    return float(stats.get("factor_seconds", 0.0) + stats.get("solve_seconds", 0.0))


class IncompleteRun(SolverError):
    """The analysis returned without reaching temperature.final (e.g. it ran out of
    analysis.max_steps): a numerical failure, not a result at whatever temperature it got to."""


class InterruptGuard:
    """SIGINT/SIGTERM handling of one run (context manager; main thread only).

    While ``defer`` is set (the analysis, whose steps must not be torn in half) the first
    signal is only noted, and ``check()`` (``Recorder.stop_if_interrupted``, after each written
    step) raises :class:`RunInterrupted`; a second signal, or one outside the analysis, raises
    at once. The previous handlers are restored on exit.
    """

    def __init__(self) -> None:
        self.signum: int | None = None
        self.defer = False
        self._previous: dict[int, Any] = {}

    def __enter__(self) -> InterruptGuard:
        if threading.current_thread() is threading.main_thread():
            for signum in (signal.SIGINT, signal.SIGTERM):
                try:
                    self._previous[signum] = signal.signal(signum, self._handle)
                except (ValueError, OSError):
                    pass
        return self

    def __exit__(self, *exc_info: Any) -> None:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)
        self._previous.clear()

    def _handle(self, signum: int, frame: Any) -> None:
        first = self.signum is None
        if first:
            self.signum = signum
        if not (first and self.defer):
            raise RunInterrupted(signum)

    def check(self) -> None:
        if self.signum is not None:
            raise RunInterrupted(self.signum)


def _write_interrupted(out: Path, interrupted: RunInterrupted, source: str | None,
                       overrides: Any, reached: dict | None, fields: dict,
                       provenance: dict) -> None:
    """summary.json of an interrupted run (``fields``: what it has of quantities, timing,
    scene), with the command that resumes it (also kept on ``interrupted``)."""
    from lce_cli.results import write_summary

    interrupted.resume_command = _resume_command(source, out, overrides)
    write_summary(out, **fields, extra={
        "status": "interrupted", "error": str(interrupted), "reached": reached,
        "resume": interrupted.resume_command, **provenance})


FINAL_TOLERANCE = 1e-9  # load parameter short of 1 that still counts as the final temperature


def _resume_command(source: str | None, out: Path, overrides: Any) -> str:
    import shlex

    parts = ["lce", "run", shlex.quote(source or "CASE"), "-o", shlex.quote(str(out))]
    items = overrides.items() if isinstance(overrides, dict) else None
    for item in ([f"{k}={v}" for k, v in items] if items is not None else list(overrides or [])):
        parts += ["--set", shlex.quote(str(item))]
    return " ".join([*parts, "--resume"])


FINISHED_STATUSES = ("ok", "warning")  # summary.json statuses of a run that reached its end


def peak_memory_bytes() -> int | None:
    """This process's peak resident memory so far (bytes; None where the platform does not
    say): what a user must have free for the run, factorizations included."""
    try:
        import resource
    except ImportError:  # Windows
        return None
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return int(peak if sys.platform == "darwin" else peak * 1024)  # macOS: bytes; Linux: KiB


def run_case(case: Any, out: str | Path | None = None, overrides=None,
             quiet: bool = True, on_warning=None, *, resume: bool = False) -> dict[str, Any]:
    """Run one case end to end and return the summary (also written to OUT/summary.json).

    ``case`` is a path to a YAML case, a dict, or a validated ``Case``.  Raises ``CaseError``
    for bad input, ``OutputFolderError`` for an output folder that cannot be used (a file,
    read-only, or locked by another run), ``SolverError`` for a numerical failure (results
    written so far are kept and summary.json records ``status: failed``, the reason and every
    quantity the scene had put in ``recorder.quantities``; a path that ends short of
    ``temperature.final`` is such a failure, :class:`IncompleteRun`), and
    :class:`RunInterrupted` after SIGINT/SIGTERM (``status: interrupted``). Warnings of the
    input and the analysis are recorded in the summary (``warnings``) and passed, one line
    each, to ``on_warning(message)`` (default: the ``lce_cli`` logger).

    The run owns OUT: it holds ``OUT/.lce.lock`` while it writes and first removes what an
    earlier run wrote there (``lce_cli.results.folder``). ``resume=True`` instead reopens
    OUT/results.h5 and lets the scene continue from its checkpoints
    (``Recorder.resume_point``); a finished run (``status`` ok or warning) is returned as it is.
    """
    from lce_cli.config import Case, load_case
    from lce_cli.results import folder

    started = time.perf_counter()
    source = str(case) if isinstance(case, (str, Path)) else None
    if not isinstance(case, Case):
        case = load_case(case, overrides)
    out = folder.prepare(Path(out) if out is not None else Path("out") / case.scene)
    with folder.FolderLock(out), InterruptGuard() as guard:
        return _run_in_folder(case, out, source, overrides, quiet, on_warning, resume, guard,
                              started)


def _run_in_folder(case: Any, out: Path, source: str | None, overrides: Any, quiet: bool,
                   on_warning: Any, resume: bool, guard: InterruptGuard,
                   started: float) -> dict[str, Any]:
    from lce_cli.results import folder, read_summary

    solve_start = _solve_seconds() or 0.0
    warn = on_warning or _log_warning
    if resume and (out / "summary.json").is_file():
        try:
            previous = read_summary(out)
        except (OSError, ValueError):
            previous = None
        # finished (its own checks passed or said warning): nothing to resume.  A finished
        # "warning" run resumed from its last checkpoint used to overwrite its summary with a
        # path that never left that checkpoint (T_final = T_reference on the tet valve)
        if isinstance(previous, dict) and previous.get("status") in FINISHED_STATUSES:
            return previous
    if not resume:
        folder.clear_earlier_run(out)
    users_files = folder.folder_files(out) - {p.name for p in folder.earlier_run_files(out)}
    try:
        return _run_scene(case, out, source, overrides, quiet, warn, resume, guard, started,
                          solve_start)
    except RunInterrupted as interrupted:
        if not (out / "summary.json").is_file():
            # stopped while the scene was being built, before the run's first summary: the
            # folder still says what happened (a sweep's point killed at its start)
            from lce_cli import __version__ as version

            _write_interrupted(out, interrupted, source, overrides, None,
                               dict(quantities={}, units={}, reference={}, timing={},
                                    scene=case.scene, convention=case.lce.convention,
                                    version=version, mesh={}), {})
        raise
    finally:
        folder.write_manifest(out, users_files)


def _run_scene(case: Any, out: Path, source: str | None, overrides: Any, quiet: bool, warn: Any,
               resume: bool, guard: InterruptGuard, started: float,
               solve_start: float) -> dict[str, Any]:
    """Build, analyse, write: the stages of one run inside its locked folder."""
    from lce_cli import __version__ as version
    from lce_cli.results import ResultsWriter, read_summary, write_summary, write_xdmf
    from lce_cli.results.folder import OutputFolderError
    from lce_cli.scenes import get_scene
    from lce_cli.solver import linear
    from lce_cli.solver.linear import preferred_backend as linear_backend

    counts_start = dict(getattr(linear, "STATS", {}))
    for message in case.warnings:
        warn(message)
    scene_module = get_scene(case.scene)
    scene = scene_module.build(case)
    problem = scene.problem
    mesh_info = {"cells": int(problem.assembler.n_elements), "dofs": int(problem.size),
                 "element": getattr(problem.assembler, "element_name", None)
                 or ("Q2/P1disc" if problem.assembler.pressure_per_element else "Q2"),
                 "model": case.model, **scene.info.get("mesh", {})}
    provenance = {"case_file": source, "overrides": [str(o) for o in overrides or []]
                  if not isinstance(overrides, dict) else overrides,
                  "warnings": list(case.warnings)}
    base = dict(scene=case.scene, convention=case.lce.convention, mesh=mesh_info,
                version=version)
    outcome, failure, interrupted, caught, messages = None, None, None, [], []
    try:
        writer = ResultsWriter(out, case.resolved(), scene.points, scene.cells,
                               scene.cell_type, scene=case.scene, resume=resume)
    except ValueError as error:  # --resume on a file of another case
        raise OutputFolderError(str(error), out) from None
    with writer:
        # marks the folder as a run in progress: after kill -9 summary.json says "running"
        write_summary(out, quantities={}, units={}, reference={}, timing={}, **base,
                      extra={"status": "running", "pid": os.getpid(), **provenance})
        recorder = Recorder(writer, scene, case, quiet,
                            tail=(("plots", PLOTS_SHARE),) if case.output.plots else ())
        recorder.guard = guard
        guard.defer = True
        try:
            with linear_backend(case.analysis.linear_solver), \
                    warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                outcome = scene_module.analyse(scene, case, recorder)
        except RunInterrupted as error:
            interrupted = error
        except KeyboardInterrupt:  # a SIGINT that reached Python without our handler
            interrupted = RunInterrupted(signal.SIGINT)
        except Exception as error:  # keep what was written, record why, re-raise
            failure = error
        finally:
            guard.defer = False
            if outcome is None:
                recorder.close()
        messages = list(case.warnings) + _warning_lines(caught)
        with recorder.above_bar():
            for message in messages[len(case.warnings):]:
                warn(message)
        if outcome is not None:
            writer.set_units(outcome.units)
    total = time.perf_counter() - started
    solve_seconds = _solve_seconds()
    assembly = sum(p.timing["assembly"] for p in scene.info.get("problems", [problem]))
    timing = {"total": total, "assembly": assembly,
              "solve": (solve_seconds - solve_start) if solve_seconds is not None
              else total - assembly, **_solver_counts(counts_start),
              "peak_memory_bytes": peak_memory_bytes()}
    common = dict(**base, timing=timing)
    provenance["warnings"] = messages
    partial = dict(quantities=dict(recorder.quantities), units=dict(recorder.units),
                   reference={})
    reached = None
    if recorder.reached is not None:
        reached = {"load_parameter": recorder.reached,
                   "temperature": scene.load.temperature_at(recorder.reached)}
    if interrupted is not None:
        _write_interrupted(out, interrupted, source, overrides, reached,
                           {**partial, **common}, provenance)
        raise interrupted
    if failure is not None:
        write_summary(out, **partial, **common, extra={
            "status": "failed", "error": str(failure), "reached": reached, **provenance})
        raise failure
    if reached is not None and reached["load_parameter"] < 1.0 - FINAL_TOLERANCE:
        reason = (f"the path stopped at {reached['temperature']:.6g} °C (load parameter "
                  f"{reached['load_parameter']:.6g}), short of temperature.final "
                  f"{case.temperature.final:.6g} °C, after {recorder.steps} steps "
                  f"(analysis.max_steps {case.analysis.max_steps}, analysis.min_step "
                  f"{case.analysis.min_step:g})")
        write_summary(out, quantities={**recorder.quantities, **outcome.quantities},
                      units={**recorder.units, **outcome.units}, reference=outcome.reference,
                      **common, extra={**outcome.extra, "status": "failed", "error": reason,
                                       "reached": reached, **provenance})
        raise IncompleteRun(reason)
    write_summary(out, quantities=outcome.quantities, units=outcome.units,
                  reference=outcome.reference,
                  extra={"status": "ok", **outcome.extra, **provenance}, **common)
    # a run stopped on purpose before any path (analysis.stop_after) has nothing to draw
    early = bool(outcome.extra.get("stopped_after"))
    try:
        if case.output.xdmf and not early:
            write_xdmf(out)
        if case.output.plots and not early:
            from lce_cli.post.plots import draw

            recorder.enter("plots")
            draw(out)
    finally:
        recorder.close(completed=True)
    return read_summary(out)
