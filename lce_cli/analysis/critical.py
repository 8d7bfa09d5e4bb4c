"""Critical points along the heating path, in every parity class.

Along the fundamental path (solved in the fully symmetric class) the stability of the
structure is the lowest eigenvalue mu_c(s) of ``K v = mu M v`` in each parity class c
(:mod:`lce_cli.analysis.symmetry`); the first load parameter where any mu_c crosses zero is
the critical point, and the class names the mode.  The cost is kept down in three moves:

1. **Predict** every class by linearised buckling about the reference state (one
   factorization and one Arnoldi solve per class: ABAQUS *BUCKLE).  A class whose prestress
   does not destabilise it (tension) has no prediction.
2. **Refine** the class with the earliest prediction: a secant on mu_c(s) started from the
   reference state and the prediction (mu is smooth and nearly linear in s), guarded by a
   bracket with Illinois steps (:func:`locate_crossing`) when the secant strays.
3. **Verify** at the refined point that every other class is still stable (one eigen-solve
   each).  A class already negative there crossed first; it is located in its own bracket and
   the check repeats.  If no prediction lies in range, the path is solved to the end and every
   class is checked there: all positive is the answer "no instability up to T_final".

:func:`locate_crossing` is the one sign-change routine of the package (Illinois regula falsi
on a scalar function of the load parameter, each evaluation a Newton solve of the path).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lce_cli.solver.errors import SolverError

# ----------------------------------------------------------------------------- sign changes
# the one sign-change routine (Illinois), shared with the solver's locate_critical
from lce_cli.solver.roots import locate_crossing  # noqa: E402
from lce_cli.solver.stability import stability_mass, stability_tangent


def secant_crossing(evaluate: Callable[[float, Any], tuple[float, Any]],
                    first: tuple[float, float, Any], second: tuple[float, float, Any],
                    tolerance: float, s_max: float, max_evaluations: int = 8
                    ) -> tuple[float, float, Any] | None:
    """Secant iteration on f(s) from two points (need not bracket the root): two or three
    evaluations when f is nearly linear.  None if it leaves (0, s_max] or stalls; the caller
    then brackets and calls :func:`locate_crossing`."""
    points = [first, second]
    for _ in range(max_evaluations):
        (s_a, f_a, _), (s_b, f_b, p_b) = points[-2], points[-1]
        if f_b == f_a:
            return None
        trial = s_b - f_b * (s_b - s_a) / (f_b - f_a)
        if not 0.0 < trial <= s_max:
            return None
        if abs(trial - s_b) < tolerance:
            return s_b, f_b, p_b
        f, payload = evaluate(trial, p_b)
        points.append((trial, f, payload))
    return None


# ----------------------------------------------------------------------------- classes
@dataclass
class ClassStability:
    """What is known of one parity class along the path."""

    label: str
    predicted: float = math.inf          # linearised buckling load parameter
    eigenvalue_reference: float = math.nan
    crossing: float = math.inf            # located load parameter of the sign change
    eigenvalue_at_critical: float = math.nan


@dataclass
class CriticalResult:
    """The first crossing over all classes (``load_parameter`` inf: none up to s_max)."""

    load_parameter: float
    label: str | None
    state: np.ndarray | None
    mode: np.ndarray | None
    classes: dict[str, ClassStability] = field(default_factory=dict)
    solves: int = 0
    eigensolves: int = 0

    @property
    def found(self) -> bool:
        return math.isfinite(self.load_parameter)


class PathStability:
    """The fundamental path and the class views of its stability.

    ``path``: the problem solved along the path (the fully symmetric class), with
    ``initial_state()``.  ``views``: ``{label: view}`` where ``view.stability_tangent(state,
    s)`` / ``view.stability_mass()`` give class ``label``'s pencil at a path state (e.g. a
    :class:`SubspacePath`; a view without them is its own tangent and
    mass, as the fundamental class, ``path`` itself).
    ``solve(state, s_from, s_to)`` advances the path (load control with cut-back).
    """

    def __init__(self, path, views: dict[str, Any], solve: Callable, newton: Callable,
                 lowest: Callable, linear_buckling: Callable):
        self.path, self.views = path, views
        self._solve, self._newton = solve, newton
        self._lowest, self._linear_buckling = lowest, linear_buckling
        self.solves = 0
        self.eigensolves = 0
        self.shift: dict[str, float | None] = {label: None for label in views}

    # -- counted primitives
    def advance(self, state, s_from: float, s_to: float):
        self.solves += 1
        return self._solve(state, s_from, s_to)

    def correct(self, guess, s: float):
        self.solves += 1
        return self._newton(guess, s)

    def eigen(self, label: str, state, s: float) -> tuple[float, np.ndarray]:
        self.eigensolves += 1
        view = self.views[label]
        return self._lowest(stability_tangent(view, state, s), stability_mass(view),
                            self.shift[label])

    def predict(self, label: str, state, s: float) -> float:
        self.eigensolves += 1
        try:
            return float(self._linear_buckling(self.views[label], state, s))
        except SolverError:  # no positive multiplier: the prestress does not destabilise
            return math.inf


def first_critical(stability: PathStability, s_max: float, tolerance: float,
                   order: Sequence[str] | None = None) -> CriticalResult:
    """The first sign change of the lowest eigenvalue over all classes on (0, s_max]."""
    labels = list(order or stability.views)
    state0 = stability.path.initial_state()
    info = {label: ClassStability(label) for label in labels}
    for label in labels:
        mu0, _ = stability.eigen(label, state0, 0.0)
        if not mu0 > 0:
            raise SolverError(f"class {label!r} is not stable at the stress-free reference state"
                              f" (lowest eigenvalue {mu0:.3e}): a rigid-body mode is not"
                              " removed by the supports")
        info[label].eigenvalue_reference = mu0
        # every eigenvalue met later lies above this shift (the prestress lowers mu from mu0)
        stability.shift[label] = -0.5 * mu0
        info[label].predicted = stability.predict(label, state0, 0.0)

    def crossing_in(label, low, high):
        """Locate class ``label``'s crossing between two evaluated points."""
        def evaluate(s, start):
            state = stability.correct(start[1], s)
            mu, mode = stability.eigen(label, state, s)
            return mu, (s, state, mode)
        return locate_crossing(evaluate, low, high, tolerance)

    def refine(label):
        """Secant from the reference and the prediction; bracket + Illinois if it strays."""
        s_pred = min(info[label].predicted, s_max)
        mu0 = info[label].eigenvalue_reference
        x_pred = stability.advance(state0, 0.0, s_pred)
        mu_pred, mode_pred = stability.eigen(label, x_pred, s_pred)

        def evaluate(s, start):
            state = stability.correct(start[1], s)
            mu, mode = stability.eigen(label, state, s)
            return mu, (s, state, mode)

        found = None
        if math.isfinite(info[label].predicted):
            found = secant_crossing(evaluate, (0.0, mu0, (0.0, state0, None)),
                                    (s_pred, mu_pred, (s_pred, x_pred, mode_pred)),
                                    tolerance, s_max)
        if found is not None:
            s, mu, (_, state, mode) = found
            if mode is None:
                mu, mode = stability.eigen(label, state, s)
            return s, mu, state, mode
        return bracket(label, (s_pred, mu_pred, x_pred, mode_pred))

    def bracket(label, near):
        """Walk from a known point to a sign change (steps of 3 % of it), then Illinois."""
        step = max(0.03 * near[0], 0.01 * s_max)
        s, mu, x, mode = near
        if mu > 0:
            while mu > 0:
                if s >= s_max:
                    return None
                s_new = min(s + step, s_max)
                x_new = stability.advance(x, s, s_new)
                mu_new, mode_new = stability.eigen(label, x_new, s_new)
                low = (s, mu, (s, x, mode))
                s, mu, x, mode = s_new, mu_new, x_new, mode_new
            high = (s, mu, (s, x, mode))
        else:
            high = (s, mu, (s, x, mode))
            low = (0.0, info[label].eigenvalue_reference, (0.0, state0, None))
        s_c, mu_c, (_, state, mode) = crossing_in(label, low, high)
        if mode is None:
            mu_c, mode = stability.eigen(label, state, s_c)
        return s_c, mu_c, state, mode

    candidates = sorted(labels, key=lambda label: info[label].predicted)
    result = None
    tried: set[str] = set()
    for label in candidates:
        if info[label].predicted > s_max * 1.5 and result is None:
            break
        if result is not None and info[label].predicted > result[0] * 1.5:
            break
        tried.add(label)
        found = refine(label)
        if found is None:
            continue
        if result is None or found[0] < result[0]:
            result = (found[0], label, found[2], found[3], found[1])
        info[label].crossing = found[0]
    # verification at the candidate (or at s_max when nothing was found)
    for _ in range(len(labels)):
        s_check = result[0] if result is not None else s_max
        state_check = result[2] if result is not None else stability.advance(state0, 0.0, s_max)
        earlier = []
        for label in labels:
            if result is not None and label == result[1]:
                continue
            mu, mode = stability.eigen(label, state_check, s_check)
            if result is None:
                info[label].eigenvalue_at_critical = mu
            if mu < 0 and label not in tried:
                earlier.append((label, mu, mode))
            elif result is not None:
                info[label].eigenvalue_at_critical = mu
        if not earlier:
            break
        for label, mu, mode in earlier:
            tried.add(label)
            low = (0.0, info[label].eigenvalue_reference, (0.0, state0, None))
            high = (s_check, mu, (s_check, state_check, mode))
            s_c, mu_c, (_, state, mode_c) = crossing_in(label, low, high)
            if mode_c is None:
                mu_c, mode_c = stability.eigen(label, state, s_c)
            info[label].crossing = s_c
            if result is None or s_c < result[0]:
                result = (s_c, label, state, mode_c, mu_c)
    if result is None:
        return CriticalResult(math.inf, None, None, None, info, stability.solves,
                              stability.eigensolves)
    s_c, label, state, mode, mu_c = result
    info[label].eigenvalue_at_critical = mu_c
    return CriticalResult(s_c, label, state, mode, info, stability.solves,
                          stability.eigensolves)


def class_stage(path, class_problems: dict[str, Any], solvers, keep_path: bool = True
                ) -> PathStability:
    """The stage of a model whose classes differ only in constraints: the path in the fully
    symmetric class (``path``, labelled 'fundamental'), every other class a view of its own
    problem at the path's state (``tangent_at_full``).  ``solvers``: a
    :class:`~lce_cli.analysis.path.PathSolvers`."""
    from lce_cli.solver.stability import linear_buckling, lowest_eigenpairs

    views: dict[str, Any] = {"fundamental": path} if keep_path else {}
    for label, problem in class_problems.items():
        views[label] = ClassView(path, problem)

    def lowest(tangent, mass, shift):
        values, vectors = lowest_eigenpairs(tangent, mass, 1, shift)
        return float(values[0]), vectors[:, 0]

    return PathStability(path, views, lambda x, a, b: solvers.advance(path, x, a, b),
                         lambda x, s: solvers.newton(path, x, s), lowest,
                         lambda view, x, s: linear_buckling(view, x, s).load_parameter)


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

    def __init__(self, path, stability,
                 to_full: Callable[[np.ndarray, float], np.ndarray] | None = None):
        self.path_problem, self.stability_problem = path, stability
        self.to_full = to_full or path.full_state
        self.size = path.size
        self.residual = path.residual
        self.tangent = path.tangent
        self.load_derivative = path.load_derivative
        self.mass = path.mass
        self.initial_state = path.initial_state
        if callable(getattr(path, "norm", None)):
            # the path problem's own (force-scaled) norm: Newton's tolerances on the subspace
            # are then relative to the structure's forces, as on the full problem
            self.norm = path.norm

    def stability_tangent(self, state: np.ndarray, load_parameter: float):
        return self.stability_problem.tangent_at_full(self.to_full(state, load_parameter),
                                                      load_parameter)

    def stability_mass(self):
        return self.stability_problem.mass()


ClassView = SubspacePath  # a parity class seen from the path (same mesh: to_full is full_state)


def class_table(result: CriticalResult, temperature_at: Callable[[float], float]) -> dict:
    """Per class: its linearised prediction, its located crossing (°C, None if none up to
    T_final) and its lowest eigenvalue at the critical point, for summary.json."""
    return {label: {
        "T_linear": temperature_at(info.predicted) if info.predicted <= 1 else None,
        "T_crossing": temperature_at(info.crossing) if info.crossing <= 1 else None,
        "eigenvalue_at_critical": info.eigenvalue_at_critical}
        for label, info in result.classes.items()}
