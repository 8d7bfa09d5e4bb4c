"""Path following for R(state, load_parameter) = 0: load control and pseudo-arclength.

Both report through ``callback(step, load_parameter, state, info)`` after each converged point
(step 0 is the equilibrium at the start, found by Newton from the given state) and end early when
``stop(load_parameter, state)`` returns True (e.g. first contact). ``info`` holds at least
``iterations`` (Newton iterations of that point) and ``step_size`` (the step that produced it).

* :func:`load_control` increments the load parameter; it cannot pass a limit point (the tangent
  becomes singular and Newton fails or jumps to a distant branch), which is why
* :func:`arclength` (Keller's pseudo-arclength) parametrises the path by its arc length in the
  scaled norm ``||(du, ds)||^2 = du.du + (load_scale * ds)^2`` and passes limit points and
  snap-backs.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp

from . import linear
from .errors import ConvergenceError, LinearSolverError, StepTooSmallError
from .newton import cycling, newton, problem_norm

logger = logging.getLogger(__name__)

Callback = Callable[[int, float, np.ndarray, dict], Any]
Stop = Callable[[float, np.ndarray], bool]


@dataclass
class PathResult:
    """The converged points of a path, in order (index 0 = the start).

    ``status`` is ``"completed"`` (load_end reached), ``"stopped"`` (``stop`` returned True) or
    ``"max_steps"``. ``step_backs`` counts halvings after failed corrector/Newton solves.
    ``states`` is empty when ``keep_states=False`` (large problems: use the callback).
    """

    load_parameters: list[float] = field(default_factory=list)
    states: list[np.ndarray] = field(default_factory=list)
    iterations: list[int] = field(default_factory=list)
    step_sizes: list[float] = field(default_factory=list)
    status: str = "completed"
    step_backs: int = 0
    load_scale: float | None = None
    final_state: np.ndarray | None = None

    @property
    def steps(self) -> int:
        """Number of converged points after the start."""
        return len(self.load_parameters) - 1


def _record(result: PathResult, step: int, load_parameter: float, state: np.ndarray,
            iterations: int, step_size: float, keep_states: bool,
            callback: Callback | None, extra: dict | None = None) -> None:
    result.load_parameters.append(float(load_parameter))
    result.iterations.append(int(iterations))
    result.step_sizes.append(float(step_size))
    result.final_state = state
    if keep_states:
        result.states.append(state.copy())
    if callback is not None:
        info = {"iterations": int(iterations), "step_size": float(step_size)}
        info.update(extra or {})
        callback(step, float(load_parameter), state, info)


def _euler_direction(problem, state: np.ndarray, load_parameter: float) -> np.ndarray | None:
    """d state / d load = -K^{-1} dR/ds, or None if the tangent is singular."""
    try:
        solve = linear.factorize(problem.tangent(state, load_parameter))
        return solve(-np.asarray(problem.load_derivative(state, load_parameter), dtype=float))
    except LinearSolverError:
        return None


def _predictor(problem, norm, state: np.ndarray, load: float, target: float,
               velocity: np.ndarray | None, previous_state: np.ndarray | None,
               previous_load: float | None) -> tuple[np.ndarray, np.ndarray | None]:
    """The guess of the next step at ``target``: the tangent or the secant extrapolation,
    whichever leaves the smaller residual (see :func:`load_control`); ``state`` itself if
    neither is available.  Returns (guess, its residual if it was assembled, else None)."""
    candidates = []
    if velocity is not None and np.all(np.isfinite(velocity)):
        candidates.append(state + (target - load) * velocity)
    if previous_state is not None:
        ratio = (target - load) / (load - previous_load)
        candidates.append(state + ratio * (state - previous_state))
    if not candidates:
        return state, None
    if len(candidates) == 1:
        return candidates[0], None
    residuals = [np.asarray(problem.residual(guess, target), dtype=float)
                 for guess in candidates]
    sizes = [norm(residual) for residual in residuals]
    best = int(np.argmin([size if np.isfinite(size) else math.inf for size in sizes]))
    return candidates[best], residuals[best]


def load_control(problem, state: np.ndarray, load_start: float, load_end: float, *,
                 initial_step: float, min_step: float, max_step: float | None = None,
                 callback: Callback | None = None, stop: Stop | None = None,
                 newton_options: dict | None = None, growth_factor: float = 1.5,
                 quick_iterations: int = 4, keep_states: bool = True,
                 max_steps: int | None = None, slow_iterations: int = 10) -> PathResult:
    """Increment the load parameter from ``load_start`` to ``load_end``.

    Step control: a failed Newton solve (:class:`ConvergenceError`) halves the step and retries
    from the last converged point; below ``min_step`` a :class:`StepTooSmallError` is raised.
    After a quick convergence (``<= quick_iterations``) the next step grows by ``growth_factor``
    up to ``max_step``; after a slow one (``>= slow_iterations``) it is halved, not below
    ``min_step`` nor an eighth of ``max_step`` (a path whose every step is slow must not
    crawl): Newton's iterations grow faster than the step on a path that bends (a
    contact zone spreading along the tetrahedral valve: steps of 0.05 of the range took 14
    and 12 iterations, 43 s each at 105k unknowns, steps of 0.025 there 5-8).  The last step
    is shortened to land exactly on ``load_end``.

    Predictor: of the secant through the previous two converged points (a linear
    extrapolation, free, exact on linear paths) and the Euler tangent ``-K^{-1} dR/ds`` at the
    last converged point (one solve with Newton's last factorization), the one with the
    smaller residual; for the first step the Euler tangent (one extra factorization) so that
    even a linear problem converges at once.  Why both: past a bifurcation the amplitude grows
    like sqrt(s - s_c) and in contact the path bends at every new contact point, where the
    secant overshoots (initial residuals 1e3 times a straight step's on the tetrahedral
    valve, 8-25 Newton iterations) and the tangent does not; next to a limit point the tangent
    is nearly singular and the secant is the safer one.  A problem with
    ``step_fraction(state, load, predictor, target)`` may shorten a step from its predictor
    (:meth:`lce_cli.model.FEProblem.step_fraction`: a predictor deep into a wall).

    Step sizes are magnitudes; the sign comes from ``load_end - load_start``. The path ends
    at ``load_end`` (status ``completed``), when ``stop`` says so (``stopped``: a quantity
    threshold such as first contact) or after ``max_steps`` converged steps (``max_steps``).
    """
    if initial_step <= 0 or min_step <= 0:
        raise ValueError("initial_step and min_step must be positive")
    max_step = math.inf if max_step is None else max_step
    options = dict(newton_options or {})
    direction = 1.0 if load_end >= load_start else -1.0
    result = PathResult()

    options["load_velocity"] = True
    norm = problem_norm(problem)
    limit = getattr(problem, "step_fraction", None)  # e.g. a predictor deep into a wall
    slowest_step = max_step / 8.0 if math.isfinite(max_step) else min_step
    start = newton(problem, state, load_start, **options)
    current_state, current_load = start.state, float(load_start)
    velocity = start.load_velocity
    _record(result, 0, current_load, current_state, start.iterations, 0.0, keep_states, callback)
    if stop is not None and stop(current_load, current_state):
        result.status = "stopped"
        return result
    previous_state: np.ndarray | None = None
    previous_load: float | None = None
    step_size = min(initial_step, max_step)
    step = 0
    tolerance = 1e-12 * max(1.0, abs(load_end))
    while direction * (load_end - current_load) > tolerance:
        remaining = abs(load_end - current_load)
        # a step that would leave a round-off remainder (ten steps of 0.1 sum to 1 - 1e-16)
        # lands on load_end itself, so the path's last point is exactly load_end
        this_step = remaining if step_size >= remaining - tolerance else step_size
        target = load_end if this_step == remaining else current_load + direction * this_step
        if velocity is None and previous_state is None:
            velocity = _euler_direction(problem, current_state, current_load)
        predictor, residual = _predictor(problem, norm, current_state, current_load, target,
                                         velocity, previous_state, previous_load)
        fraction = limit(current_state, current_load, predictor, target) if limit else 1.0
        if fraction < 1.0 and fraction * this_step >= min_step:
            this_step *= fraction
            target = current_load + direction * this_step
            predictor, residual = _predictor(problem, norm, current_state, current_load,
                                             target, velocity, previous_state, previous_load)
        try:
            solved = newton(problem, predictor, target, residual=residual, **options)
        except ConvergenceError as error:
            result.step_backs += 1
            step_size = this_step * 0.5
            logger.info("load step %.4g -> %.4g failed (%s); cutting step to %.3g",
                        current_load, target, error, step_size)
            if step_size < min_step:
                raise StepTooSmallError(
                    f"load control: step cut below min_step={min_step:g} at load parameter "
                    f"{current_load:.6g} (limit point or loss of equilibrium?)",
                    load_parameter=current_load, step_size=step_size) from error
            continue
        step += 1
        previous_state, previous_load = current_state, current_load
        current_state, current_load = solved.state, float(target)
        velocity = solved.load_velocity
        if solved.iterations <= quick_iterations and this_step >= step_size:
            step_size = min(step_size * growth_factor, max_step)
        elif solved.iterations >= slow_iterations:
            step_size = max(0.5 * this_step, min_step, slowest_step)
        # next_step: the step this loop takes next (a restart from this point uses it)
        _record(result, step, current_load, current_state, solved.iterations, this_step,
                keep_states, callback, {"next_step": step_size, "inertia": solved.inertia,
                                        "inertia_lag": solved.inertia_lag})
        if stop is not None and stop(current_load, current_state):
            result.status = "stopped"
            return result
        if max_steps is not None and step >= max_steps:
            result.status = "max_steps"
            return result
    result.status = "completed"
    return result


class _Bordered:
    """Solves with the bordered (arclength-extended) matrix ``[[K, f], [a^T, b]]``.

    Normally by two solves with the factorized K (``K x1 = r``, ``K x2 = f``); when K cannot be
    factorized (singular exactly at a limit point) the bordered matrix itself is factorized —
    it is regular at limit points, which is the point of the bordering.
    """

    def __init__(self, tangent, load_derivative: np.ndarray, border: np.ndarray,
                 corner: float) -> None:
        self.load_derivative = load_derivative
        self.border = border
        self.corner = corner
        self.tangent = tangent
        self.full_solve = None
        try:
            self.tangent_solve = linear.factorize(tangent)
            self.load_response = self.tangent_solve(load_derivative)  # K^{-1} f
            denominator = border @ self.load_response
            denominator = corner - denominator
            scale = abs(corner) + np.linalg.norm(border) * np.linalg.norm(self.load_response)
            if not np.isfinite(denominator) or abs(denominator) <= 1e-12 * scale:
                raise LinearSolverError("degenerate Schur complement of the bordered system")
            self.schur = denominator
        except LinearSolverError:
            self.tangent_solve = None
            size = tangent.shape[0]
            full = sp.bmat([[sp.csr_matrix(tangent), sp.csr_matrix(load_derivative.reshape(-1, 1))],
                            [sp.csr_matrix(border.reshape(1, -1)), sp.csr_matrix([[corner]])]],
                           format="csr")
            self.full_solve = linear.factorize(full)
            self.size = size

    def solve(self, rhs_state: np.ndarray, rhs_constraint: float) -> tuple[np.ndarray, float]:
        """Solve ``K x + f y = rhs_state``, ``a.x + b y = rhs_constraint``."""
        if self.tangent_solve is not None:
            x1 = self.tangent_solve(rhs_state)
            y = (rhs_constraint - self.border @ x1) / self.schur
            return x1 - y * self.load_response, float(y)
        solution = self.full_solve(np.concatenate([rhs_state, [rhs_constraint]]))
        return solution[:-1], float(solution[-1])


@dataclass
class _PathPoint:
    state: np.ndarray
    load_parameter: float
    tangent_state: np.ndarray  # unit tangent in the scaled norm: |t_u|^2 + (c t_s)^2 = 1
    tangent_load: float


def _normalized(tangent_state: np.ndarray, tangent_load: float,
                load_scale: float) -> tuple[np.ndarray, float]:
    length = math.sqrt(float(tangent_state @ tangent_state) + (load_scale * tangent_load) ** 2)
    return tangent_state / length, tangent_load / length


def _path_tangent(problem, point_state: np.ndarray, load_parameter: float,
                  previous: tuple[np.ndarray, float] | None, direction: float,
                  load_scale: float) -> tuple[np.ndarray, float]:
    """Unit path tangent at a point, oriented along the previous tangent (or ``direction``).

    With a previous tangent t0: solve ``K t_u + f t_s = 0``, ``t0_u.t_u + c^2 t0_s t_s = 1``,
    which keeps t.t0 > 0 and is regular at limit points (where K is singular, t_s -> 0).
    """
    tangent = problem.tangent(point_state, load_parameter)
    load_derivative = np.asarray(problem.load_derivative(point_state, load_parameter), dtype=float)
    if previous is None:
        response = -linear.factorize(tangent)(load_derivative)
        return _normalized(direction * response, direction, load_scale)
    border = previous[0]
    corner = load_scale**2 * previous[1]
    system = _Bordered(tangent, load_derivative, border, corner)
    tangent_state, tangent_load = system.solve(np.zeros(problem.size), 1.0)
    return _normalized(tangent_state, tangent_load, load_scale)


def arclength(problem, state: np.ndarray, load_parameter: float, *, step_size: float,
              load_end: float | None = None, max_steps: int | None = None,
              callback: Callback | None = None, stop: Stop | None = None,
              direction: float = +1.0, load_scale: float | None = None,
              min_step: float | None = None, max_step: float | None = None,
              target_iterations: int = 5, max_iterations: int = 12, rtol: float = 1e-9,
              atol: float = 1e-12, max_corrector_distance: float = 0.5,
              max_angle: float = 0.5, keep_states: bool = True) -> PathResult:
    """Pseudo-arclength continuation (Keller) from an (approximate) equilibrium.

    Each step solves, for (u, s), the extended system

        R(u, s) = 0,   t_u.(u - u_k) + c^2 t_s (s - s_k) = step_size

    (c = ``load_scale``, t the unit tangent at the last point) by Newton on the bordered matrix
    ``[[K, dR/ds], [t_u^T, c^2 t_s]]`` — two solves with the factorized K per iteration, or one
    factorization of the bordered matrix where K is singular. The predictor is
    ``(u_k, s_k) + step_size * t``; the tangent at the new point comes from the bordered system
    with the previous tangent as border row, which keeps its orientation through limit points
    (the load reverses) and snap-backs (the displacement reverses).

    Step control: after a converged step the step is scaled by ``sqrt(target_iterations /
    iterations)`` (Crisfield), clipped to [0.5, 2] and to ``[min_step, max_step]``; a failed
    corrector halves the step and retries from the last point (``StepTooSmallError`` below
    ``min_step``). A *converged* step is also rejected (and halved) when it is not trustworthy:
    the corrector moved farther than ``max_corrector_distance * step_size`` from the predictor,
    or the tangent turned by more than ``max_angle`` radians — both signal that the step
    overshot a sharp turn and may have jumped to a distant part of the path (skipping limit
    points) or to another branch.

    ``load_scale`` weighs the load parameter against the state in the arclength norm
    (its units: state per load). ``None`` chooses ``||du/ds||`` at the start, so that both
    contribute equally initially; a step of ``step_size`` then first raises the load by about
    ``step_size / (sqrt(2) * load_scale)`` (see ``PathResult.load_scale``).

    Termination: ``load_end`` (the first time the load parameter reaches it; that point is
    solved exactly at ``load_end`` by Newton), ``max_steps``, or ``stop``. ``direction`` (+1/-1)
    is the initial sense of the load parameter.
    """
    if load_end is None and max_steps is None and stop is None:
        raise ValueError("arclength needs load_end, max_steps or stop to terminate")
    if step_size <= 0:
        raise ValueError("step_size must be positive")
    min_step = step_size * 1e-6 if min_step is None else min_step
    max_step = step_size * 100.0 if max_step is None else max_step
    direction = 1.0 if direction >= 0 else -1.0
    newton_options = {"rtol": rtol, "atol": atol, "max_iterations": max_iterations}
    norm = problem_norm(problem)
    result = PathResult()

    start = newton(problem, state, load_parameter, **newton_options)
    current_state, current_load = start.state, float(load_parameter)
    if load_scale is None:
        response = _euler_direction(problem, current_state, current_load)
        load_scale = float(np.linalg.norm(response)) if response is not None else 1.0
        if not np.isfinite(load_scale) or load_scale == 0.0:
            load_scale = 1.0
    result.load_scale = load_scale
    _record(result, 0, current_load, current_state, start.iterations, 0.0, keep_states, callback,
            {"load_scale": load_scale})
    if stop is not None and stop(current_load, current_state):
        result.status = "stopped"
        return result
    tangent_state, tangent_load = _path_tangent(problem, current_state, current_load, None,
                                                direction, load_scale)
    step = 0
    size = min(step_size, max_step)
    while max_steps is None or step < max_steps:
        try:
            new_state, new_load, iterations, next_tangent = _corrector(
                problem, current_state, current_load, tangent_state, tangent_load, size,
                load_scale, newton_options, norm)
        except (ConvergenceError, LinearSolverError) as error:
            result.step_backs += 1
            size *= 0.5
            logger.info("arclength step from s=%.6g failed (%s); halving to %.3g",
                        current_load, error, size)
            if size < min_step:
                raise StepTooSmallError(
                    f"arclength: step cut below min_step={min_step:g} at load parameter "
                    f"{current_load:.6g}", load_parameter=current_load, step_size=size) from error
            continue
        if next_tangent is None:
            next_tangent = _path_tangent(problem, new_state, new_load,
                                         (tangent_state, tangent_load), direction, load_scale)
        distance = math.sqrt(
            float(np.sum((new_state - current_state - size * tangent_state) ** 2))
            + (load_scale * (new_load - current_load - size * tangent_load)) ** 2)
        cosine = float(next_tangent[0] @ tangent_state) + load_scale**2 * next_tangent[1] \
            * tangent_load
        if distance > max_corrector_distance * size or cosine < math.cos(max_angle):
            result.step_backs += 1
            logger.info("arclength step %.3g from s=%.6g rejected (corrector distance %.2g, "
                        "turn %.2g rad); halving", size, current_load, distance / size,
                        math.acos(max(-1.0, min(1.0, cosine))))
            size *= 0.5
            if size < min_step:
                raise StepTooSmallError(
                    f"arclength: step cut below min_step={min_step:g} at load parameter "
                    f"{current_load:.6g} (path turns too sharply)", load_parameter=current_load,
                    step_size=size)
            continue
        step += 1
        if load_end is not None and _crossed(current_load, new_load, load_end):
            # land exactly on load_end: Newton at fixed load from the interpolated state
            fraction = (load_end - current_load) / (new_load - current_load)
            guess = current_state + fraction * (new_state - current_state)
            final = newton(problem, guess, load_end, **newton_options)
            _record(result, step, load_end, final.state, final.iterations, size * fraction,
                    keep_states, callback, {"load_scale": load_scale})
            result.status = "completed"
            return result
        _record(result, step, new_load, new_state, iterations, size, keep_states, callback,
                {"load_scale": load_scale})
        if stop is not None and stop(new_load, new_state):
            result.status = "stopped"
            return result
        current_state, current_load = new_state, new_load
        tangent_state, tangent_load = next_tangent
        factor = math.sqrt(target_iterations / max(iterations, 1))
        size = min(max(size * min(max(factor, 0.5), 2.0), min_step), max_step)
    result.status = "max_steps"
    return result


def _crossed(previous_load: float, new_load: float, load_end: float) -> bool:
    return (previous_load - load_end) * (new_load - load_end) <= 0 and new_load != previous_load \
        and previous_load != load_end


def _corrector(problem, state: np.ndarray, load_parameter: float, tangent_state: np.ndarray,
               tangent_load: float, size: float, load_scale: float, newton_options: dict,
               norm) -> tuple[np.ndarray, float, int, tuple[np.ndarray, float] | None]:
    """Newton on the extended system from the tangent predictor.

    Returns (state, load, iterations, tangent at the solution or None). The new tangent reuses
    the factorization of the last iteration (taken one quadratic-convergence update before the
    solution), so it costs no extra factorization.
    """
    rtol, atol = newton_options["rtol"], newton_options["atol"]
    max_iterations = newton_options["max_iterations"]
    corner = load_scale**2 * tangent_load
    new_state = state + size * tangent_state
    new_load = load_parameter + size * tangent_load
    residual = np.asarray(problem.residual(new_state, new_load), dtype=float)
    load_derivative = np.asarray(problem.load_derivative(new_state, new_load), dtype=float)
    norms = [norm(residual)]
    tolerance = max(atol, rtol * max(norms[0], norm(load_derivative)))
    system = None
    growth = 0
    for iteration in range(max_iterations + 1):
        constraint = (tangent_state @ (new_state - state)
                      + corner * (new_load - load_parameter) - size)
        if norms[-1] <= tolerance and abs(constraint) <= 1e-10 * size:
            next_tangent = None
            if system is not None:
                tangent_new, load_new = system.solve(np.zeros(problem.size), 1.0)
                next_tangent = _normalized(tangent_new, load_new, load_scale)
            return new_state, new_load, iteration, next_tangent
        if iteration == max_iterations:
            break
        system = _Bordered(problem.tangent(new_state, new_load), load_derivative,
                           tangent_state, corner)
        state_update, load_update = system.solve(-residual, -constraint)
        trial_state, trial_load = new_state + state_update, new_load + load_update
        residual = np.asarray(problem.residual(trial_state, trial_load), dtype=float)
        trial_norm = norm(residual)
        if cycling(norms, trial_norm):  # a toggling contact set: damp the update
            fraction = 1.0
            for _ in range(6):
                fraction *= 0.5
                damped = (new_state + fraction * state_update, new_load + fraction * load_update)
                damped_residual = np.asarray(problem.residual(*damped), dtype=float)
                if norm(damped_residual) < norms[-1]:
                    (trial_state, trial_load), residual = damped, damped_residual
                    trial_norm = norm(residual)
                    break
        new_state, new_load = trial_state, trial_load
        load_derivative = np.asarray(problem.load_derivative(new_state, new_load), dtype=float)
        norms.append(trial_norm)
        if not np.isfinite(norms[-1]) or not np.isfinite(new_load):
            raise ConvergenceError("arclength corrector: non-finite residual", norms, new_state)
        if norms[-1] > 1e6 * max(norms[0], tolerance / rtol if rtol > 0 else norms[0]):
            raise ConvergenceError("arclength corrector diverged", norms, new_state)
        growth = growth + 1 if norms[-1] > norms[-2] else 0
        if growth >= 4:
            raise ConvergenceError("arclength corrector: residual keeps growing", norms,
                                   new_state)
    raise ConvergenceError(
        f"arclength corrector: no convergence in {max_iterations} iterations "
        f"(residual norms {', '.join(f'{r:.2e}' for r in norms)})", norms, new_state)
