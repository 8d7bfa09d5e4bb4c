"""Full Newton-Raphson for R(state, load_parameter) = 0 at a fixed load parameter.

Convergence test
----------------
``||R_k|| <= max(atol, rtol * reference_norm)`` with

    reference_norm = max(||R(state_0, s)||, ||dR/ds(state_0, s)|| * 1.0)

Why two terms: in continuation the initial residual of a step is the *out-of-balance force* of the
predictor, which becomes tiny for small steps (or zero when restarting from equilibrium); a
tolerance relative to it alone would demand ever tighter absolute equilibrium as steps shrink.
``dR/ds * 1.0`` is the force that a unit change of the load parameter produces, i.e. a scale of
the applied loads themselves, so ``rtol`` reads as "residual small compared with the loading".
The first term keeps the test meaningful for problems whose load derivative vanishes (pure
displacement-free residuals, or a problem solved at fixed load). ``atol`` is a floor for round-off.

Scale: every norm is the problem's own ``norm`` when it has one. :class:`lce_cli.model.FEProblem`
divides by its force scale (max shear modulus times the body's cross-section), so ``atol`` is
relative to the problem's forces: an absolute 1e-12 N floor would accept a 1 µm cube's
residual (forces ~1e-8 N) at 1e-4 of its load, leaving a stretch error of ~3e-5.

Tangent reuse
-------------
With ``reuse_tangent`` (the continuation default) the factorization is kept for the next
iteration while the residual contracts by at least ``reuse_contraction`` per iteration; a
slower contraction refactorizes at the current iterate.  Near a converged path a 3D
factorization costs 50-100 solves, and a predictor-corrector step typically contracts by
1e-3 per iteration with the step's first tangent, so reuse saves most factorizations without
losing the tolerance (convergence is tested on the true residual every iteration).  A
problem with an ``active_set(state, s)`` (the penalty points in contact with a wall) keeps a
factorization only while that set is the one it was made with: across a change of the contact
zone the kept tangent lacks or holds the wrong penalty terms, and its updates stalled the 3D
valve's contact steps for 2-4 iterations each (5-7 iterations a step against 3-4).

Failure
-------
:class:`ConvergenceError` is raised on a non-finite residual, on divergence (the residual exceeds
``divergence_factor * reference_norm``, or grows for ``max_growth`` consecutive iterations), on
the iteration limit, on a cycle (a residual norm met before: :func:`repeats`), on a jump (an
update that throws a converging solve 1e3-fold back: :func:`jumps`), and when the
tangent cannot be factorized (the underlying
:class:`LinearSolverError` is chained) — so continuation can simply cut its step back.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from . import linear
from .errors import ConvergenceError, LinearSolverError


@dataclass
class NewtonResult:
    """Outcome of :func:`newton`.

    ``residual_norms[k]`` is ||R|| after k updates (``[0]`` is the initial residual), so
    quadratic convergence shows as the exponent roughly doubling per entry.

    ``inertia``: (positive, negative, perturbed) of the last tangent Newton factorized, read
    off its LDL^T at no cost (``None`` where that factorization is no LDL^T: SuperLU, or no
    factorization was needed).  ``inertia_lag``: how many Newton updates lie between the
    iterate it was factorized at and ``state`` (1: the last iterate but one, within one
    update of the solution; more where the factorization was reused).  A stability watch
    can take the count at lag 1 (a count changing between two steps then brackets a critical
    point); from an older iterate (the predictor, which may lie on the unstable side of a
    knee) it cannot.

    ``load_velocity``: with ``newton(..., load_velocity=True)``, d state / d s = -K^{-1} dR/ds
    at the solution, solved with the last factorization Newton made (one solve, no new
    factorization): the tangent predictor of the next continuation step.  ``None`` when no
    factorization was made (the guess was already converged) or it was not asked for.
    """

    state: np.ndarray
    iterations: int
    residual_norms: list[float] = field(default_factory=list)
    converged: bool = True
    inertia: tuple[int, int, int] | None = None
    load_velocity: np.ndarray | None = None
    inertia_lag: int | None = None


def problem_norm(problem) -> Callable[[np.ndarray], float]:
    """The problem's own ``norm(vector)`` if it provides one, else the Euclidean norm."""
    custom = getattr(problem, "norm", None)
    if callable(custom):
        return lambda vector: float(custom(vector))
    return lambda vector: float(np.linalg.norm(vector))


def reference_norm(problem, state: np.ndarray, load_parameter: float,
                   residual: np.ndarray | None = None) -> float:
    """max(||R(state, s)||, ||dR/ds(state, s)||): the force scale of the convergence test."""
    norm = problem_norm(problem)
    if residual is None:
        residual = np.asarray(problem.residual(state, load_parameter), dtype=float)
    load_force = np.asarray(problem.load_derivative(state, load_parameter), dtype=float) * 1.0
    return max(norm(residual), norm(load_force))


def cycling(norms: list[float], new_norm: float) -> bool:
    """Is Newton stuck in a cycle?  The new residual is no smaller than the last one and the
    residual has not halved over two iterations: the signature of a penalty contact whose
    active set toggles between two states (a Gauss point in and out of contact), where full
    steps alternate between the same two residuals forever."""
    return len(norms) >= 2 and new_norm >= norms[-1] and new_norm > 0.5 * norms[-2]


def repeats(norms: list[float], new_norm: float, relative: float = 1e-5) -> bool:
    """Has Newton come back to an earlier iterate?  The new residual norm equals one met two
    or more iterations ago to ``relative``: full steps then retrace the same states.  Measured
    on the tetrahedral valve's first contact step: from the 8th of 25 iterations a period-5
    cycle whose norms repeat to 3e-4, 4e-6, 7e-8 (a limit cycle closing in), so the solve can
    only fail, and failing at the 14th lets the caller cut its step 11 iterations earlier.
    Equal norms to 1e-5 of distinct states are not met in practice."""
    return new_norm > 0 and any(abs(new_norm - old) <= relative * new_norm
                                for old in norms[:-1])


# a residual this many times the smallest of the solve, after at least two updates, ends it
JUMP_FACTOR = 1e3


def jumps(norms: list[float], new_norm: float, factor: float = JUMP_FACTOR) -> bool:
    """Did an update throw a converging solve far back?  After two or more updates the new
    residual norm exceeds ``factor`` times the smallest so far (the backtracking found
    no shorter step that lowers it).  Measured on the tetrahedral valve pressed on its walls
    (105k unknowns): 1.6e-3, 2.3e-4, 2.3e-4, then 1.6 (a contact zone flipping), and 21
    damped iterations creeping down to 1.3e-3 until the limit, 104 s; the half step then
    converged in 5.  The first update is exempt: from a predictor clear of a wall it may
    press into it before Newton sees the contact, and then converges."""
    return len(norms) >= 2 and new_norm > factor * min(norms)


def backtrack(residual_of, norm, state: np.ndarray, increment: np.ndarray, old_norm: float,
              full: tuple, halvings: int = 6) -> tuple:
    """The first of the steps 1/2, 1/4, ... of ``increment`` that lowers the residual norm
    (a backtracking line search, used only to break a cycle); the full step if none does."""
    fraction = 1.0
    for _ in range(halvings):
        fraction *= 0.5
        trial = state + fraction * increment
        residual = residual_of(trial)
        trial_norm = norm(residual)
        if trial_norm < old_norm:
            return trial, residual, trial_norm
    return full


def newton(problem, state: np.ndarray, load_parameter: float, *, rtol: float = 1e-9,
           atol: float = 1e-12, max_iterations: int = 25, divergence_factor: float = 1e6,
           max_growth: int = 4, reference: float | None = None,
           raise_on_failure: bool = True, reuse_tangent: bool = False,
           reuse_contraction: float = 0.1, load_velocity: bool = False,
           residual: np.ndarray | None = None,
           jump_factor: float | None = JUMP_FACTOR) -> NewtonResult:
    """Solve ``R(state, load_parameter) = 0`` for ``state`` by full Newton (tangent every step).

    Parameters
    ----------
    problem: object with ``residual``, ``tangent``, ``load_derivative`` (see ``docs/internals.md``).
    state: initial guess (not modified).
    load_parameter: the fixed load parameter s.
    rtol, atol: converged when ``||R|| <= max(atol, rtol * reference)``.
    max_iterations: number of Newton updates allowed.
    divergence_factor, max_growth: divergence criteria (see module docstring).
    reference: override the force scale (continuation passes one per path to keep the
        tolerance consistent along it); default ``max(||R0||, ||dR/ds||)``.
    raise_on_failure: if False, return ``NewtonResult(converged=False)`` instead of raising.
    reuse_tangent, reuse_contraction: keep the factorization while the residual contracts by
        at least ``reuse_contraction`` per iteration (module docstring).
    load_velocity: also return d state / d s at the solution (:class:`NewtonResult`).
    residual: R(state, load_parameter) if the caller has it already (a predictor chosen by
        its residual), so it is not assembled twice.
    jump_factor: the factor of :func:`jumps` (None: an update may throw the solve back).

    Returns :class:`NewtonResult`; raises :class:`ConvergenceError` on failure.
    """
    norm = problem_norm(problem)
    state = np.array(state, dtype=float, copy=True)
    if residual is None:
        residual = problem.residual(state, load_parameter)
    residual = np.asarray(residual, dtype=float)
    residual_norms = [norm(residual)]
    if reference is None:
        reference = reference_norm(problem, state, load_parameter, residual)
    tolerance = max(atol, rtol * reference)
    solve = None
    factorized_at = 0  # the iteration whose tangent ``solve`` factorized
    # the problem's active set (contact points) where ``solve`` was factorized: a kept
    # factorization of another active set is no longer the tangent's (module docstring)
    active_set = getattr(problem, "active_set", None) if reuse_tangent else None
    factorized_set = None

    def fail(reason: str) -> NewtonResult:
        message = (f"Newton failed at load parameter {load_parameter:.6g}: {reason} "
                   f"(residual norms {', '.join(f'{r:.2e}' for r in residual_norms)}; "
                   f"tolerance {tolerance:.2e})")
        if raise_on_failure:
            raise ConvergenceError(message, residual_norms, state)
        return NewtonResult(state, len(residual_norms) - 1, residual_norms, converged=False,
                            inertia=counts())

    def counts():
        return getattr(solve, "ldlt_inertia", None)

    def converged(iterations: int) -> NewtonResult:
        velocity = None
        if load_velocity and solve is not None:
            try:
                velocity = solve(-np.asarray(problem.load_derivative(state, load_parameter),
                                             dtype=float))
            except LinearSolverError:
                velocity = None
        lag = iterations - factorized_at + 1 if solve is not None else None
        return NewtonResult(state, iterations, residual_norms, converged=True,
                            inertia=counts(), load_velocity=velocity, inertia_lag=lag)

    if not np.isfinite(residual_norms[0]):
        return fail("non-finite initial residual")
    growth = 0
    for iteration in range(1, max_iterations + 1):
        if residual_norms[-1] <= tolerance:
            return converged(iteration - 1)
        contracting = (len(residual_norms) >= 2
                       and residual_norms[-1] <= reuse_contraction * residual_norms[-2])
        current_set = None
        if solve is not None and reuse_tangent and contracting and active_set is not None:
            current_set = active_set(state, load_parameter)
            contracting = current_set == factorized_set
        try:
            if solve is None or not (reuse_tangent and contracting):
                solve = linear.factorize(problem.tangent(state, load_parameter))
                factorized_at = iteration
                if active_set is not None:
                    factorized_set = current_set if current_set is not None else \
                        active_set(state, load_parameter)
            increment = solve(-residual)
        except LinearSolverError as error:
            result = fail(f"tangent not factorizable ({error})")
            return result
        trial = state + increment
        residual = np.asarray(problem.residual(trial, load_parameter), dtype=float)
        trial_norm = norm(residual)
        if cycling(residual_norms, trial_norm):
            trial, residual, trial_norm = backtrack(
                lambda x: np.asarray(problem.residual(x, load_parameter), dtype=float), norm,
                state, increment, residual_norms[-1], (trial, residual, trial_norm))
        state = trial
        repeated = repeats(residual_norms, trial_norm)
        jumped = jump_factor is not None and jumps(residual_norms, trial_norm, jump_factor)
        residual_norms.append(trial_norm)
        if not np.isfinite(residual_norms[-1]) or not np.all(np.isfinite(state)):
            return fail("non-finite residual")
        if repeated:
            return fail("the residual norms repeat (a cycle: a penalty contact's active set"
                        " toggling between the same states)")
        if jumped:
            return fail(f"an update raised the residual {jump_factor:.0e}-fold above the"
                        " smallest one of this solve (a contact zone flipping)")
        if residual_norms[-1] > divergence_factor * max(reference, residual_norms[0]):
            return fail("residual diverged")
        growth = growth + 1 if residual_norms[-1] > residual_norms[-2] else 0
        if growth >= max_growth:
            return fail(f"residual grew {growth} consecutive iterations")
    if residual_norms[-1] <= tolerance:
        return converged(max_iterations)
    return fail(f"no convergence in {max_iterations} iterations")
