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

**Imperfect paths.**  All of this assumes a perfect bifurcation: the fundamental path goes
straight through s_c and on (unstable), mu_c changes sign there.  On a mesh that is not exactly
symmetric (an unstructured mesh of a symmetric device) the bifurcation is imperfect: the path
deflects along the mode like 1 / (1 - s / s_c); a Newton solve at a trial point just past s_c
fails (the straight predictor is far from the buckled branch), or lands on the stable
buckled branch (mu positive again) or on the unstable complementary one (mu negative), and
secant or Illinois steps between such points locate nothing.  Two signs mark it: a solve (path
or eigen-solve) that fails at a trial point, or the lowest eigenvalue rising with s between
two positive values once it has halved from the reference value (a perfect path's falls
there).  Then the search stops and fits instead (``march`` in :func:`first_critical`): near
an imperfect pitchfork every equilibrium, whatever branch Newton found it on, has

    mu = mu_perfect(s) + C a^2 + ...,   a = phi^T M x  (the state's amplitude along the mode)

to leading order (Koiter), with mu_perfect locally linear, so the zero of the fitted
alpha + beta s over the four points nearest to it is the perfect crossing; points are added
by load control from the highest stable point below, halfway to the estimate, until leaving
any one of the four out moves it by less than ``tolerance`` (on the tetrahedral microvalve
the points of the aborted secant already agree to 3e-7 in s, the tolerance being 2e-5).  A
class whose mode is not on the path's space (no amplitude: a parity class of a path solved on
its symmetric subspace, which is perfect) is fitted by a line through its stable points below
the first that rose or was negative.  The result is marked ``imperfect`` (also where a perfect
path's solves fail past s_c: the crossing is then extrapolated too) with the extrapolation
distance from the state reported, the path's amplitude along the mode below it and a
Southwell estimate (a = s_c a / s - a0 through the two highest points) as an independent
check.  A perfect problem meets neither sign, and its search is the one above, call for call
(its numbers to the last digit).

**Screening on a coarse mesh.**  A scene with an error estimate solves the search on a
coarser companion mesh anyway; run there over every class first, it tells which classes the
fine mesh must search at all (:func:`screened_classes`).  A class is screened out when, on
the coarse mesh, it has no crossing, its prediction lies at least
``SCREEN_PREDICTION_FACTOR`` times beyond the first crossing, and its lowest eigenvalue at
that crossing is still at least ``SCREEN_EIGENVALUE_FRACTION`` of its value at the reference
state: to become critical on the fine mesh its eigenvalue would have to fall four times as
far as the coarse mesh says.  The fine search then runs over the rest, and
:func:`screening_holds` checks the premise afterwards (the first crossing moved by at most
``SCREEN_TRUST`` of itself between the meshes, ten times less than the margin); where it
does not hold, the fine mesh searches every class.  On the 3D valve seven of its eight
classes are screened out (coarse eigenvalue ratios 0.50-1.00 at the crossing, predictions
1.9-9 times it).  The coarse crossings also start the fine secants (``starts`` of
:func:`first_critical`): the crossing moves little between the meshes (0.027 K on the 3D
valve), and the first trial from there is the zero of the quadratic through mu0, its slope
at s = 0 (v0^T K_sigma v0, a by-product of the prediction) and the start
(:func:`quadratic_crossing`), so one more point ends the secant, where the one from the
linearised prediction (0.07 K below) needed two: the fine search's path solves 3 -> 2,
eigen-solves 5 -> 4, the same criterion ending both.

:func:`locate_crossing` is the one sign-change routine of the package (Illinois regula falsi
on a scalar function of the load parameter, each evaluation a Newton solve of the path).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lce_cli.solver import linear
from lce_cli.solver.errors import LinearSolverError, SolverError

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


def quadratic_crossing(mu0: float, slope: float, s1: float, mu1: float,
                       s_max: float) -> float | None:
    """The zero nearest ``s1`` in (0, s_max] of mu(s) = mu0 + slope s + c s^2 through
    (s1, mu1): the first trial of a secant started at s1 (a coarser mesh's crossing) that
    knows mu and its slope at s = 0.  Why: mu(s) bends, and the plain secant from (0, mu0)
    lands 0.0016 K off on the 3D valve where this lands 0.0003 K off (then one more point
    ends the secant); None without a finite slope or a real zero in range."""
    if not (math.isfinite(slope) and s1 > 0 and math.isfinite(mu1)):
        return None
    curvature = (mu1 - mu0 - slope * s1) / s1**2
    discriminant = slope**2 - 4.0 * curvature * mu0
    if discriminant < 0:
        return None
    # the cancellation-free pair (q / c, mu0 / q): the zero near -mu0 / slope stays exact as
    # the curvature vanishes
    q = -0.5 * (slope + math.copysign(math.sqrt(discriminant), slope))
    roots = [mu0 / q] if q != 0 else []
    if curvature != 0:
        roots.append(q / curvature)
    inside = [r for r in roots if 0.0 < r <= s_max]
    return min(inside, key=lambda r: abs(r - s1)) if inside else None


# ----------------------------------------------------------------------------- classes
@dataclass
class ClassStability:
    """What is known of one parity class along the path."""

    label: str
    predicted: float = math.inf          # linearised buckling load parameter
    eigenvalue_reference: float = math.nan
    crossing: float = math.inf            # located load parameter of the sign change
    eigenvalue_at_critical: float = math.nan
    imperfect: bool = False               # crossing fitted, not located (module docstring)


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
    # an imperfect bifurcation (module docstring): ``load_parameter`` is the perfect crossing
    # fitted to the points about it; ``state``/``mode`` (and the class's
    # ``eigenvalue_at_critical``, then positive) those of the highest stable path point solved
    # below it, at ``state_load_parameter``; ``extrapolation`` = load_parameter minus that
    imperfect: bool = False
    state_load_parameter: float = math.nan   # == load_parameter for a located crossing
    extrapolation: float = 0.0
    extrapolation_change: float = 0.0        # largest move of the fit leaving one point out
    imperfection_reason: str = ""            # what showed the path to be imperfect
    # (s, a): the path's amplitude along the mode (a = phi^T M x, phi M-normalised, the mode
    # of the lowest fitted point) at the stable points solved up to the state reported; empty
    # where the mode lives on another space than the path (a parity class of a symmetric path)
    amplitudes: list[tuple[float, float]] = field(default_factory=list)
    southwell: float = math.nan              # s_c from a = s_c (a / s) - a0 (two highest points)

    @property
    def found(self) -> bool:
        return math.isfinite(self.load_parameter)

    @property
    def amplification(self) -> float:
        """(a / s) at the highest of ``amplitudes`` over (a / s) at the lowest (s > 0): 1 on
        a linear path, (s_c - s_low) / (s_c - s_high) for an imperfect pitchfork."""
        points = [(s, a) for s, a in self.amplitudes if s > 0]
        if len(points) < 2 or points[0][1] == 0:
            return math.nan
        (s_low, a_low), (s_high, a_high) = points[0], points[-1]
        return abs((a_high / s_high) / (a_low / s_low))


class PathStability:
    """The fundamental path and the class views of its stability.

    ``path``: the problem solved along the path (the fully symmetric class), with
    ``initial_state()``.  ``views``: ``{label: view}`` where ``view.stability_tangent(state,
    s)`` / ``view.stability_mass()`` give class ``label``'s pencil at a path state (e.g. a
    :class:`SubspacePath`; a view without them is its own tangent and
    mass, as the fundamental class, ``path`` itself).
    ``solve(state, s_from, s_to)`` advances the path (load control with cut-back);
    ``lowest(tangent, mass, shift, start)`` the lowest eigenpair above ``shift``, ARPACK
    started from ``start`` (None: no guess); ``linear_buckling(view, state, s)`` the
    linearised buckling load parameter, or a
    :class:`~lce_cli.solver.stability.LinearBuckling` (its ``start_slope`` then kept in
    ``slopes``: the quadratic start of :func:`first_critical`).  ``share_reference``: both
    also take the keywords of :meth:`reference` (one factorization of K0 per class at the
    reference state).
    """

    def __init__(self, path, views: dict[str, Any], solve: Callable, newton: Callable,
                 lowest: Callable, linear_buckling: Callable, share_reference: bool = False):
        self.path, self.views = path, views
        self._solve, self._newton = solve, newton
        self._lowest, self._linear_buckling = lowest, linear_buckling
        self.solves = 0
        self.eigensolves = 0
        self.shift: dict[str, float | None] = {label: None for label in views}
        self._modes: dict[str, np.ndarray] = {}  # the last mode per class (eigen's start)
        # d mu / ds at the reference state per class, where :meth:`predict` learnt it
        self.slopes: dict[str, float] = {}
        # :meth:`reference` shares K0's factorization between the eigen-solve and the
        # prediction: ``lowest`` then takes ``factorization=`` and ``linear_buckling``
        # ``factorization=`` and ``start=`` keywords
        self.share_reference = share_reference
        # report(what, s): called before each path solve and eigen-solve, so a long search
        # (minutes on a 100k-unknown mesh) can show where it is; None: silent
        self.report: Callable[[str, float], None] | None = None

    def _announce(self, what: str, s: float) -> None:
        if self.report is not None:
            self.report(what, float(s))

    # -- counted primitives
    def advance(self, state, s_from: float, s_to: float):
        self.solves += 1
        self._announce("path solve", s_to)
        return self._solve(state, s_from, s_to)

    def correct(self, guess, s: float):
        self.solves += 1
        self._announce("path solve", s)
        return self._newton(guess, s)

    def eigen(self, label: str, state, s: float, **shared) -> tuple[float, np.ndarray]:
        """The class's lowest eigenpair at (state, s), its Krylov space started from the
        class's last mode (a search's points lie close together: the mode barely moves).
        ``shared``: ``tangent`` and ``factorization`` of it at shift 0 (:meth:`reference`)."""
        self.eigensolves += 1
        self._announce(f"eigen-solve ({label})", s)
        view = self.views[label]
        shared = dict(shared)
        tangent = shared.pop("tangent", None)
        if tangent is None:
            tangent = stability_tangent(view, state, s)
        shift = 0.0 if shared.get("factorization") is not None else self.shift[label]
        value, mode = self._lowest(tangent, stability_mass(view), shift,
                                   self._modes.get(label), **shared)
        self._modes[label] = mode
        return value, mode

    def predict(self, label: str, state, s: float, **shared) -> float:
        """The class's linearised buckling load parameter (inf: none); where the predictor
        gives it (a :class:`~lce_cli.solver.stability.LinearBuckling`), the slope of the
        lowest eigenvalue there is kept in ``slopes``."""
        self.eigensolves += 1
        try:
            result = self._linear_buckling(self.views[label], state, s, **shared)
        except SolverError:  # no positive multiplier: the prestress does not destabilise
            return math.inf
        slope = getattr(result, "start_slope", math.nan)
        if math.isfinite(slope):
            self.slopes[label] = slope
        return float(getattr(result, "load_parameter", result))

    def reference(self, label: str, state) -> tuple[float, float]:
        """(mu0, predicted) of a class at the stress-free state ``state`` (s = 0): its lowest
        eigenvalue and its linearised buckling load parameter.  Both need K0^{-1} (shift-invert
        Lanczos at shift 0, which lies below the spectrum of a class stable there, and
        Arnoldi on K0^{-1} K_sigma): one assembly and factorization of K0 serve both, and
        Arnoldi starts from the lowest mode of (K0, M), which lies close to the buckling
        mode.  Where K0 does not factorize (a rigid-body mode left free: the eigen-solve then
        says so) each makes its own, as before."""
        shared: dict[str, Any] = {}
        if self.share_reference:
            tangent = stability_tangent(self.views[label], state, 0.0)
            try:
                factorization = linear.factorize(tangent)
            except LinearSolverError:
                factorization = None
            if factorization is not None:
                mu0, mode0 = self.eigen(label, state, 0.0, tangent=tangent,
                                        factorization=factorization)
                shared = {"factorization": factorization, "start": mode0, "tangent": tangent}
        if not shared:
            mu0, _ = self.eigen(label, state, 0.0)
        if not mu0 > 0:
            return mu0, math.inf
        # every eigenvalue met later lies above this shift (the prestress lowers mu from
        # mu0), the prediction's own check of its point included (the mesh scene's: with
        # the default shift, next to zero there, the tetrahedral valve's tangent minus it
        # was too nearly singular to solve)
        self.shift[label] = -0.5 * mu0
        return mu0, self.predict(label, state, 0.0, **shared)


class _Beyond(Exception):
    """A trial point past the knee of an imperfect path: its solve failed (``mu`` None), or
    its lowest eigenvalue rose above that of a point below it."""

    def __init__(self, s: float, mu: float | None, reason: str):
        super().__init__(reason)
        self.s, self.mu, self.reason = s, mu, reason


@dataclass
class _Imperfect:
    s_state: float
    extrapolation: float
    change: float
    reason: str
    amplitudes: list[tuple[float, float]]
    southwell: float


def first_critical(stability: PathStability, s_max: float, tolerance: float,
                   order: Sequence[str] | None = None, max_march: int = 16,
                   starts: dict[str, float] | None = None) -> CriticalResult:
    """The first sign change of the lowest eigenvalue over all classes on (0, s_max].

    On an imperfect path (module docstring) the crossing is fitted with at most
    ``max_march`` further path solves, and the result says so (``imperfect``).  ``starts``:
    per class, a load parameter near its crossing known from elsewhere (a coarser mesh's
    crossing): its secant starts there instead of at the linearised prediction (module
    docstring).  Raises :class:`SolverError` only for a class unstable at the reference
    state, or when no point beyond the reference can be solved at all."""
    labels = list(order or stability.views)
    state0 = stability.path.initial_state()
    info = {label: ClassStability(label) for label in labels}
    for label in labels:
        mu0, predicted = stability.reference(label, state0)
        if not mu0 > 0:
            raise SolverError(f"class {label!r} is not stable at the stress-free reference state"
                              f" (lowest eigenvalue {mu0:.3e}): a rigid-body mode is not"
                              " removed by the supports")
        info[label].eigenvalue_reference = mu0  # (the shift -mu0 / 2 is set: reference)
        info[label].predicted = predicted

    # every (s, mu) evaluated per class: a rise of mu with s near a crossing marks an
    # imperfect path
    records: dict[str, list[tuple[float, float]]] = {label: [] for label in labels}
    # every point solved per class, (s, mu, state, mode): the march starts from them
    solved: dict[str, list[tuple[float, float, Any, Any]]] = {label: [] for label in labels}

    def checked(label, s, mu):
        """Record (s, mu); :class:`_Beyond` if mu rose with s between two positive values, the
        lower already under half the reference value (near a crossing: a perfect path's
        lowest eigenvalue falls monotonically there)."""
        near = 0.5 * info[label].eigenvalue_reference
        for s_i, mu_i in records[label]:
            if s_i < s and 0 < mu_i < mu and mu_i < near:
                records[label].append((s, mu))
                raise _Beyond(s, mu, f"the lowest eigenvalue rose from {mu_i:.4g} at s ="
                                     f" {s_i:.6g} to {mu:.4g} at s = {s:.6g}")
            if s_i > s and 0 < mu < mu_i and mu < near:
                records[label].append((s, mu))
                raise _Beyond(s_i, mu_i, f"the lowest eigenvalue rose from {mu:.4g} at s ="
                                         f" {s:.6g} to {mu_i:.4g} at s = {s_i:.6g}")
        records[label].append((s, mu))

    def evaluator(label):
        """evaluate(s, start) for the secant and Illinois steps: a Newton solve of the path
        from the start's state, an eigen-solve; a failure or a rise is :class:`_Beyond`."""
        def evaluate(s, start):
            try:
                state = stability.correct(start[1], s)
                mu, mode = stability.eigen(label, state, s)
            except SolverError as error:
                raise _Beyond(s, None, f"the solve at s = {s:.6g} failed"
                                       f" ({type(error).__name__}: {error})") from error
            solved[label].append((s, mu, state, mode))
            checked(label, s, mu)
            return mu, (s, state, mode)
        return evaluate

    def projector(label, point):
        """x -> phi^T M x (phi: ``point``'s mode, M-normalised), or None where the class's
        mode does not live on the path's space (a class view of a symmetric path)."""
        _, _, state, mode = point
        if mode is None or state is None:
            return None
        try:
            mass = stability_mass(stability.views[label])
        except (SolverError, AttributeError, TypeError):
            return None
        if mass.shape[0] != mode.size or mode.size != np.asarray(state).size:
            return None
        weighted = mass @ mode
        norm = float(mode @ weighted)
        if not norm > 0:
            return None
        weighted = weighted / math.sqrt(norm)
        return lambda x: float(weighted @ x)

    def amplitude(label, chosen):
        """:func:`projector` on the mode of the lowest of ``chosen`` (the farthest below the
        knee: the mode tilts toward the path's own deformation as the amplitude grows, and
        phi^T M x would then read that deformation as amplitude)."""
        lowest = min((p for p in chosen if p[3] is not None), key=lambda p: p[0], default=None)
        return projector(label, lowest) if lowest is not None else None

    def koiter_fit(chosen, project):
        """The zero of the perfect part of mu = alpha + beta s + C a^2 (least squares over
        ``chosen``; without an amplitude, of the line alpha + beta s), or None."""
        s = np.array([p[0] for p in chosen])
        mu = np.array([p[1] for p in chosen])
        middle, width = 0.5 * (s.max() + s.min()), s.max() - s.min()
        if not width > 0:
            return None
        columns = [np.ones(s.size), (s - middle) / width]
        if project is not None:
            a2 = np.array([project(p[2]) ** 2 for p in chosen])
            if a2.max() > 0 and s.size > 2:
                columns.append(a2 / a2.max())
        matrix = np.column_stack(columns)
        if np.linalg.matrix_rank(matrix) < matrix.shape[1]:
            return None
        alpha, beta = np.linalg.lstsq(matrix, mu, rcond=None)[0][:2]
        if not (np.isfinite(alpha) and beta < 0):
            return None
        return float(middle - alpha / beta * width)

    def koiter_estimate(label, points, guess):
        """(crossing, spread, chosen): :func:`koiter_fit` over the four points nearest to the
        guess (iterated: the nearest to the estimate), ``spread`` the largest move of the
        estimate when one of them is left out (inf with fewer than four: no check)."""
        crossing, chosen = None, []
        for _ in range(5):
            nearest = sorted(points, key=lambda p: (abs(p[0] - guess), p[0]))[:4]
            if len(nearest) < 2:
                return None, math.inf, nearest
            project = amplitude(label, nearest)
            estimate = koiter_fit(nearest, project)
            if estimate is None:
                return crossing, math.inf, chosen
            same = [id(p) for p in nearest] == [id(p) for p in chosen]
            crossing, chosen = estimate, nearest
            if same:
                break
            guess = estimate
        spread = math.inf
        if len(chosen) >= 4:
            project = amplitude(label, chosen)
            subsets = [koiter_fit(chosen[:i] + chosen[i + 1:], project) for i in range(4)]
            if all(value is not None for value in subsets):
                spread = max(abs(value - crossing) for value in subsets)
        return crossing, spread, chosen

    def march(label, beyond: _Beyond):
        """The crossing of an imperfect path, from the points about it (module docstring).

        Near an imperfect pitchfork every equilibrium (the path bending through its knee, the
        buckled branch, the unstable one Newton finds from a far start) has a lowest eigenvalue
        mu = mu_perfect(s) + C a^2 to leading order in the mode amplitude a, with mu_perfect
        locally linear: the perfect crossing is the zero of the fitted alpha + beta s
        (:func:`koiter_estimate` over the four points nearest to it, whatever branch they lie
        on).  While leaving one of them out moves the estimate by ``tolerance`` or more, or
        none of them is a stable point below it, a further point is solved by load control
        from the highest stable point below the estimate, halfway to it (never at or past a
        point whose solve failed); at most ``max_march`` of them, then the estimate that moved
        least is kept."""
        failed = [beyond.s] if beyond.mu is None else []
        reference = (0.0, info[label].eigenvalue_reference, state0, None)
        points = [p for p in solved[label] if p[0] > 0]
        guess = min(points, key=lambda p: abs(p[1]))[0] if points else math.nan
        estimates: list[tuple[float, float, list]] = []  # (crossing, spread, chosen)
        evaluations = 0
        measured = None  # whether the mode amplitude can be measured (a mode on the path)

        def usable():
            """Without an amplitude the knee cannot be fitted: then only the stable points
            below it (mu falling in s, below the first that rose or was negative)."""
            if measured:
                return points
            kept = []
            for point in sorted(points, key=lambda p: p[0]):
                if not (0 < point[1] < (kept[-1][1] if kept else math.inf)):
                    break
                kept.append(point)
            return kept

        while True:
            if measured is None:
                probe = next((p for p in points if p[3] is not None), None)
                if probe is not None:
                    measured = projector(label, probe) is not None
            candidates = usable()
            fitted = [reference] + candidates if len(candidates) < 3 else candidates
            crossing = None
            if len(fitted) >= 2:
                if not math.isfinite(guess):
                    guess = fitted[-1][0]
                crossing, spread, chosen = koiter_estimate(label, fitted, guess)
            if crossing is not None:
                guess = crossing
                estimates.append((crossing, spread, chosen))
                # done once consistent, and with a stable point of the path below the crossing
                # among the four (else one is solved: the state reported, the amplitudes)
                if spread < tolerance and any(0 < p[1] and p[0] < crossing for p in chosen):
                    break
            if evaluations >= max_march:
                break
            bound = min(failed + [s_max])
            if not measured:  # never past a point that rose or was negative either
                bound = min([bound] + [p[0] for p in points if p not in candidates])
            target = min(crossing, bound) if crossing is not None else bound
            below = [p for p in [reference] + candidates if 0 < p[1] and p[0] < target]
            base = max(below, key=lambda p: p[0])
            if target - base[0] < tolerance:
                break
            s = base[0] + 0.5 * (target - base[0])
            evaluations += 1
            try:
                x = stability.advance(base[2], base[0], s)
                mu, mode = stability.eigen(label, x, s)
            except SolverError:
                failed.append(s)
                continue
            records[label].append((s, mu))
            solved[label].append((s, mu, x, mode))
            points.append((s, mu, x, mode))
        if not estimates:
            if not points:
                raise SolverError(f"class {label!r}: no point of the path beyond the reference"
                                  f" state could be solved ({beyond.reason})")
            return None  # mu does not fall toward a crossing about the points solved
        crossing, spread, chosen = min(reversed(estimates), key=lambda e: e[1])
        if crossing > s_max:
            return None
        # the state reported: the highest stable point at or below the crossing
        below = [p for p in points if p[0] <= crossing and p[1] > 0] or \
            sorted(points, key=lambda p: abs(p[0] - crossing))[:1]
        s_state, mu_state, state, mode = max(below, key=lambda p: p[0])
        project = amplitude(label, chosen)
        path = sorted([p for p in points if p[1] > 0 and p[0] <= s_state], key=lambda p: p[0])
        amplitudes = [(p[0], project(p[2])) for p in path] if project is not None else []
        southwell = math.nan
        if len(amplitudes) >= 2:
            (s1, a1), (s2, a2) = amplitudes[-2], amplitudes[-1]
            denominator = a2 / s2 - a1 / s1
            if denominator != 0:
                southwell = (a2 - a1) / denominator
        info[label].imperfect = True
        return crossing, mu_state, state, mode, _Imperfect(
            s_state, crossing - s_state, spread, beyond.reason, amplitudes, southwell)

    def crossing_in(label, low, high):
        """Locate class ``label``'s crossing between two evaluated points."""
        return locate_crossing(evaluator(label), low, high, tolerance)

    def refine(label, limit, deferred):
        """Secant from the reference and the prediction (or the class's start: ``starts``);
        where it strays, the class's point there goes into ``deferred`` (the bracket walk,
        :func:`walk`, is only needed if no other class crosses first); the march from below
        where the path shows itself imperfect.  The secant searches (0, ``limit``]."""
        start = (starts or {}).get(label, math.nan)
        given = 0.0 < start <= limit
        s_pred = start if given else min(info[label].predicted, limit)
        mu0 = info[label].eigenvalue_reference
        try:
            x_pred = stability.advance(state0, 0.0, s_pred)
            mu_pred, mode_pred = stability.eigen(label, x_pred, s_pred)
        except SolverError as error:
            where = "start" if given else "prediction"
            return march(label, _Beyond(
                s_pred, None, f"the path solve to the {where} s = {s_pred:.6g} failed"
                              f" ({type(error).__name__}: {error})"))
        records[label].append((s_pred, mu_pred))
        solved[label].append((s_pred, mu_pred, x_pred, mode_pred))
        evaluate = evaluator(label)
        try:
            found = None
            first = (0.0, mu0, (0.0, state0, None))
            second = (s_pred, mu_pred, (s_pred, x_pred, mode_pred))
            # from a start the secant stops at a quarter of the tolerance: its first trial lies
            # close (no extra point on the 3D valve), and its last point then lies as close to
            # the crossing as the prediction route's three (0.0026 K at the full tolerance on
            # a 0.2 mm high valve, against 0.0003 K)
            stop = 0.25 * tolerance if given else tolerance
            trial = quadratic_crossing(mu0, stability.slopes.get(label, math.nan), s_pred,
                                       mu_pred, limit) if given else None
            if trial is not None and abs(trial - s_pred) >= stop:
                mu_trial, payload = evaluate(trial, second[2])
                first, second = second, (trial, mu_trial, payload)
            if given or math.isfinite(info[label].predicted):
                found = secant_crossing(evaluate, first, second, stop, limit)
            if found is not None:
                s, mu, (_, state, mode) = found
                if mode is None:
                    mu, mode = stability.eigen(label, state, s)
                return s, mu, state, mode, None
        except _Beyond as beyond:
            return march(label, beyond)
        deferred[label] = (s_pred, mu_pred, x_pred, mode_pred)
        return None

    def walk(label, near, limit):
        """:func:`bracket` from a deferred class's point; the march where the path shows
        itself imperfect."""
        try:
            return bracket(label, near, limit)
        except _Beyond as beyond:
            return march(label, beyond)

    def bracket(label, near, limit):
        """Walk from a known point to a sign change (steps of 3 % of it, up to ``limit``),
        then Illinois."""
        step = max(0.03 * near[0], 0.01 * s_max)
        s, mu, x, mode = near
        if mu > 0:
            while mu > 0:
                if s >= limit:
                    return None
                s_new = min(s + step, limit)
                try:
                    x_new = stability.advance(x, s, s_new)
                    mu_new, mode_new = stability.eigen(label, x_new, s_new)
                except SolverError as error:
                    raise _Beyond(s_new, None, f"the path solve to s = {s_new:.6g} failed"
                                               f" ({type(error).__name__}: {error})") from error
                solved[label].append((s_new, mu_new, x_new, mode_new))
                checked(label, s_new, mu_new)
                low = (s, mu, (s, x, mode))
                s, mu, x, mode = s_new, mu_new, x_new, mode_new
            high = (s, mu, (s, x, mode))
        else:
            high = (s, mu, (s, x, mode))
            low = (0.0, info[label].eigenvalue_reference, (0.0, state0, None))
        s_c, mu_c, (_, state, mode) = crossing_in(label, low, high)
        if mode is None:
            mu_c, mode = stability.eigen(label, state, s_c)
        return s_c, mu_c, state, mode, None

    candidates = sorted(labels, key=lambda label: info[label].predicted)
    result = None
    tried: set[str] = set()

    def limit():
        """How far a candidate is searched: s_max, or once a crossing is found 1.5 times it
        (as far as the candidates are looked at: a later candidate crossing above the
        crossing found cannot be the first, and the verification below checks every class
        there anyway; a near one is still located)."""
        return s_max if result is None else min(s_max, 1.5 * result[0])

    # Candidates in the order of their predictions, each by its secant; one whose secant
    # strays is deferred, and walked to its sign change (3 % steps) only if no candidate
    # crossed by its secant.  Why: the additive valve's twist class (predicted inside the
    # range, never crossing up to T_final) was walked to s_max, 75 path solves and
    # eigen-solves (11 of the run's 14.3 s), and the 0.6 mm wide valve's, predicted
    # first, 45 of them before the sideways class's secant found the crossing.
    deferred: dict[str, tuple] = {}
    for label in candidates:
        if info[label].predicted > s_max * 1.5 and result is None:
            break
        if result is not None and info[label].predicted > result[0] * 1.5:
            break
        tried.add(label)
        found = refine(label, limit(), deferred)
        if found is None:
            continue
        if result is None or found[0] < result[0]:
            result = (found[0], label, found[2], found[3], found[1], found[4])
        info[label].crossing = found[0]
    for label, near in deferred.items():
        if result is not None:
            tried.discard(label)  # the verification judges it at the crossing found
            continue
        found = walk(label, near, limit())
        if found is None:
            continue
        result = (found[0], label, found[2], found[3], found[1], found[4])
        info[label].crossing = found[0]
    # verification at the candidate (or at s_max when nothing was found); an extrapolated
    # crossing's state is that of its highest path point, checked at its own load parameter
    for _ in range(len(labels)):
        s_check = (result[0] if result[5] is None else result[5].s_state) \
            if result is not None else s_max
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
            imperfect = None
            try:
                s_c, mu_c, (_, state, mode_c) = crossing_in(label, low, high)
            except _Beyond as beyond:
                marched = march(label, beyond)
                if marched is None:
                    continue
                s_c, mu_c, state, mode_c, imperfect = marched
            if mode_c is None:
                mu_c, mode_c = stability.eigen(label, state, s_c)
            info[label].crossing = s_c
            if result is None or s_c < result[0]:
                result = (s_c, label, state, mode_c, mu_c, imperfect)
    if result is None:
        return CriticalResult(math.inf, None, None, None, info, stability.solves,
                              stability.eigensolves)
    s_c, label, state, mode, mu_c, imperfect = result
    info[label].eigenvalue_at_critical = mu_c
    if imperfect is None:
        return CriticalResult(s_c, label, state, mode, info, stability.solves,
                              stability.eigensolves, state_load_parameter=s_c)
    return CriticalResult(s_c, label, state, mode, info, stability.solves,
                          stability.eigensolves, imperfect=True,
                          state_load_parameter=imperfect.s_state,
                          extrapolation=imperfect.extrapolation,
                          extrapolation_change=imperfect.change,
                          imperfection_reason=imperfect.reason,
                          amplitudes=imperfect.amplitudes, southwell=imperfect.southwell)


# screening (module docstring): margins a class must clear on the coarse mesh to skip the fine
# search, and the largest relative move of the first crossing between the meshes for which
# that margin is trusted
SCREEN_PREDICTION_FACTOR = 1.5
SCREEN_EIGENVALUE_FRACTION = 0.25
SCREEN_TRUST = 0.05


def screened_classes(coarse: CriticalResult) -> list[str]:
    """The classes the fine mesh need not search, judged on a coarse mesh's ``coarse``
    result (module docstring): none where the coarse mesh found no crossing (the fine mesh
    must then show "no instability" in every class itself)."""
    if not coarse.found:
        return []
    s_c = coarse.load_parameter
    screened = []
    for label, info in coarse.classes.items():
        ratio = info.eigenvalue_at_critical / info.eigenvalue_reference \
            if info.eigenvalue_reference > 0 else math.nan
        if (label != coarse.label and not math.isfinite(info.crossing)
                and info.predicted >= SCREEN_PREDICTION_FACTOR * s_c
                and math.isfinite(ratio) and ratio >= SCREEN_EIGENVALUE_FRACTION):
            screened.append(label)
    return screened


def screening_holds(fine: CriticalResult, coarse: CriticalResult) -> bool:
    """True if a fine search over the unscreened classes confirms the coarse mesh's premise:
    it found a crossing, within ``SCREEN_TRUST`` (relative) of the coarse one."""
    return fine.found and coarse.found and abs(fine.load_parameter - coarse.load_parameter) \
        <= SCREEN_TRUST * abs(fine.load_parameter)


def class_stage(path, class_problems: dict[str, Any], solvers, keep_path: bool = True
                ) -> PathStability:
    """The stage of a model whose classes differ only in constraints: the path in the fully
    symmetric class (``path``, labelled 'fundamental'), every other class a view of its own
    problem at the path's state (``tangent_at_full``).  ``solvers``: a
    :class:`~lce_cli.analysis.path.PathSolvers`."""
    from lce_cli.solver.stability import lowest_eigenpairs

    views: dict[str, Any] = {"fundamental": path} if keep_path else {}
    for label, problem in class_problems.items():
        views[label] = ClassView(path, problem)

    def lowest(tangent, mass, shift, start=None, factorization=None):
        values, vectors = lowest_eigenpairs(tangent, mass, 1, shift, start=start,
                                            factorization=factorization)
        return float(values[0]), vectors[:, 0]

    return PathStability(path, views, lambda x, a, b: solvers.advance(path, x, a, b),
                         lambda x, s: solvers.newton(path, x, s), lowest, class_predictor(),
                         share_reference=True)


def class_predictor() -> Callable[..., Any]:
    """``predict(view, state, s)``: the linearised buckling of a class view (a
    :class:`~lce_cli.solver.stability.LinearBuckling`), the views of one path sharing its
    prestress increment (:func:`lce_cli.solver.stability.views_buckling`)."""
    from lce_cli.solver.stability import views_buckling

    return views_buckling()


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
