"""Post-buckling: a branch switch that verifies itself, and a path that passes its events.

Branch switch.  Past a bifurcation at s_c the stable buckled branch turns sharply away from the
near-straight one; a load step across s_c from the near-straight state converges to the
*unstable* near-straight equilibrium.  So the path stops just below s_c and the first step
beyond starts from the state plus the mode scaled to the expected amplitude (the elastica's).
That is only a guess: the result counts as the buckled branch if (a) its amplitude is of the
expected order (at least half the target) and (b) it is stable (lowest eigenvalue of the
post-buckling model not negative).  Otherwise the switch is tried on the other side, then with
a smaller step; every attempt is reported.

Events.  Load control cannot pass a limit point (the load parameter must turn back): a step
cut below its minimum hands the path over to pseudo-arclength from the last converged state,
which follows the branch through the turn to ``load_end``.  A secondary bifurcation (the
followed branch loses stability without a limit point) shows as a change of the tangent's
inertia (Sylvester: the number of negative pivots of an LDL^T, which cannot miss a mode far
below a Lanczos shift); it is bracketed step by step and located by :func:`locate_crossing` on
the lowest eigenvalue.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from lce_cli.analysis.critical import locate_crossing
from lce_cli.solver.errors import SolverError, StepTooSmallError


@dataclass
class SwitchResult:
    state: np.ndarray | None
    load_parameter: float
    amplitude: float
    eigenvalue: float
    ok: bool
    attempts: list[str] = field(default_factory=list)


def switch_branch(newton: Callable, lowest: Callable, amplitude_of: Callable,
                  state_below: np.ndarray, s_below: float, s_above: float,
                  direction: np.ndarray, target: Callable[[float], float], branch: int = 1,
                  stability_tolerance: float = 1e-6,
                  continuation: Callable | None = None) -> SwitchResult:
    """Step from ``(state_below, s_below)`` onto the buckled branch at ``s_above``.

    ``newton(guess, s) -> state``; ``lowest(state, s) -> (mu, mu_scale)`` the lowest eigenvalue
    of the post-buckling model and a reference magnitude (mu at the reference state) for the
    tolerance; ``amplitude_of(state) -> a`` the mode's amplitude in the same units as
    ``target(s)`` (the expected amplitude, e.g. the elastica's) along ``direction`` (a state
    increment moving the amplitude by 1).  Tries: the requested side; then
    ``continuation(state_below, s_below, s_above) -> state`` (pseudo-arclength through the
    knee: an imperfect structure's stable branch is connected to its pre-buckling path, so
    small arclength steps follow it where a jump from a predictor can land elsewhere); then the
    other side, then half the step on each side.
    """
    attempts: list[str] = []
    current = amplitude_of(state_below)
    best = None
    middle = s_below + 0.5 * (s_above - s_below)
    trials = [(s_above, branch, "jump"), (s_above, branch, "arclength"),
              (s_above, -branch, "jump"), (middle, branch, "jump"), (middle, -branch, "jump")]
    for s_try, side, how in trials:
        wanted = side * max(target(s_try), 0.0)
        if how == "arclength" and continuation is None:
            continue
        try:
            if how == "arclength":
                state = continuation(state_below, s_below, s_try)
            else:
                state = newton(state_below + (wanted - current) * direction, s_try)
        except SolverError as error:
            attempts.append(f"side {side:+d} at s={s_try:.6g} ({how}): failed ({error})")
            continue
        amplitude = amplitude_of(state)
        mu, scale = lowest(state, s_try)
        grown = abs(amplitude) >= 0.5 * abs(wanted) and amplitude * side > 0
        stable = mu >= -stability_tolerance * abs(scale)
        attempts.append(f"side {side:+d} at s={s_try:.6g} ({how}): amplitude {amplitude:.4g}"
                        f" (expected"
                        f" {wanted:.4g}), lowest eigenvalue {mu:.4g}"
                        f" -> {'buckled branch' if grown and stable else 'rejected'}")
        candidate = SwitchResult(state, s_try, amplitude, mu, grown and stable, attempts)
        if grown and stable:
            return candidate
        if best is None:
            best = candidate
    if best is None:
        return SwitchResult(None, s_below, current, math.nan, False, attempts)
    best.attempts = attempts
    return best


@dataclass
class Events:
    """What happened along a path, in order: (kind, load parameter, text)."""

    items: list[tuple[str, float, str]] = field(default_factory=list)

    def add(self, kind: str, load_parameter: float, text: str) -> None:
        self.items.append((kind, float(load_parameter), text))

    def of(self, kind: str) -> list[tuple[str, float, str]]:
        return [e for e in self.items if e[0] == kind]

    def texts(self) -> list[str]:
        return [text for _, _, text in self.items]


def follow_through(problem, state: np.ndarray, s_start: float, s_end: float, *,
                   callback: Callable, load_control: Callable, arclength: Callable,
                   events: Events, temperature_at: Callable[[float], float],
                   initial_step: float | None = None):
    """Load control from ``s_start`` to ``s_end``; at a step cut below its minimum (a limit
    point, a snap) hand over to pseudo-arclength from the last converged state.  The callback
    sees every converged point once, with a running step index.  ``initial_step``: the first
    load step (a resumed path continues with the step it had planned)."""
    last = {"state": state, "s": s_start, "count": 0}

    def record(step, s, x, info):
        if step == 0:
            return  # each solver's start point is the caller's (or the last recorded) state
        last["count"] += 1
        last["state"], last["s"] = x, s
        callback(last["count"], s, x, info)

    try:
        if initial_step is None:
            return load_control(problem, state, s_start, s_end, callback=record)
        return load_control(problem, state, s_start, s_end, callback=record,
                            initial_step=initial_step)
    except StepTooSmallError as error:
        events.add("limit_point", last["s"], f"load control could not pass"
                   f" T = {temperature_at(last['s']):.3f} degC ({error}); continued by"
                   " pseudo-arclength")
    previous = {"s": last["s"]}

    def watch(step, s, x, info):
        if s < previous["s"] - 1e-12 and not events.of("load_turns_back"):
            events.add("load_turns_back", previous["s"], "the load parameter turns back at"
                       f" T = {temperature_at(previous['s']):.3f} degC (limit point)")
        previous["s"] = s
        record(step, s, x, info)

    return arclength(problem, last["state"], last["s"], callback=watch)


class InertiaWatch:
    """Negative directions of a problem's tangent at every converged step, beyond those of the
    first watched state (the pressure multipliers' own), and the first bracket of a change."""

    def __init__(self, tangent_of: Callable, inertia: Callable):
        self._tangent_of, self._inertia = tangent_of, inertia
        self.reference: int | None = None
        self.counts: list[tuple[float, int | None]] = []
        self.bracket = None
        self._previous = None   # (s, state, unstable) of the last watched step
        self._previous_exact = True  # its count is of its own state (not Newton's iterate)
        self._earlier = None    # the step before it (a bracket may move back to it)
        self._own_untrusted = False  # this watch's own last count had perturbed pivots

    def _own(self, state: np.ndarray, s: float) -> tuple | None:
        counts = self._inertia(self._tangent_of(state, s))
        self._own_untrusted = counts is not None and counts[2] > 0
        return counts

    def __call__(self, s: float, state: np.ndarray, newton_inertia: tuple | None = None,
                 lag: int | None = None) -> int | None:
        """Count at (s, state).  ``newton_inertia``/``lag``: the counts of the LDL^T Newton
        made for this state and how many updates before it (:class:`NewtonResult`).

        Newton's counts are those of an iterate near the state (``lag`` updates before it;
        a factorization kept while Newton contracts is older), so they screen: the same
        count as the step before is taken (saves a tangent and a factorization per step: 3.6
        s on a 105k-unknown model, and on the 3D valve, whose Newton keeps its factorization
        for 2-5 updates, 25 of its 100 class counts), a different one is checked by the
        state's own count.  A change so confirmed right after a screened count is checked
        there too: if the step before already had it, the bracket is the step before that
        (an eigenvalue that crossed between an iterate and its converged state shows one
        step late in the screen, never earlier: the bracket then still holds the sign
        change the eigenvalue search needs).  Where Newton's had perturbed pivots and this
        watch's own count had them too the last time (pivots intrinsic to the matrix family:
        the quadratic tetrahedra's ~1e-4 of them at every state at 105k unknowns), the count
        here would be untrusted again and is not computed."""
        untrusted = newton_inertia is not None and newton_inertia[2] > 0
        exact = True
        if newton_inertia is not None and untrusted and self._own_untrusted:
            counts = newton_inertia
        elif newton_inertia is not None and not untrusted and lag is not None:
            counts, exact = newton_inertia, False
        else:
            counts = self._own(state, s)
        previous = self._previous
        known = previous is not None and previous[2] is not None
        if (not exact and counts is not None and known and self.reference is not None
                and counts[1] - self.reference != previous[2]):
            counts, exact = self._own(state, s), True  # the screen saw a change: check it
        if counts is None or counts[2] > 0:  # no LDL^T, or perturbed pivots: count untrusted
            self._step(s, state, None, exact)
            return None
        if self.reference is None:
            self.reference = counts[1]
        unstable = counts[1] - self.reference
        if self.bracket is None and known and unstable != previous[2]:
            low = previous
            if not self._previous_exact:
                # the step before was screened: its own count says whether it changed already
                own = self._own(previous[1], previous[0])
                if own is not None and own[2] == 0 and own[1] - self.reference == unstable:
                    self.counts[-1] = (previous[0], unstable)
                    earlier = self._earlier
                    if earlier is not None and earlier[2] is not None \
                            and earlier[2] != unstable:
                        self.bracket = (earlier, (previous[0], previous[1].copy(), unstable))
                        low = None
            if low is not None:
                self.bracket = (low, (s, state.copy(), unstable))
        self._step(s, state, unstable, exact)
        return unstable

    def _step(self, s: float, state: np.ndarray, unstable: int | None, exact: bool) -> None:
        self.counts.append((s, unstable))
        self._earlier = self._previous
        self._previous = (s, state.copy(), unstable)
        self._previous_exact = exact


def locate_secondary(watch: InertiaWatch, newton: Callable, lowest: Callable,
                     tolerance: float) -> tuple[float, float] | None:
    """The load parameter (and eigenvalue) where the followed branch's lowest eigenvalue
    crosses zero inside the inertia bracket; None without a bracket."""
    if watch.bracket is None:
        return None
    (s_a, x_a, _), (s_b, x_b, _) = watch.bracket
    mu_a, mu_b = lowest(x_a, s_a), lowest(x_b, s_b)
    if mu_a * mu_b > 0:  # Lanczos missed the mode (far below its shift): the bracket end
        return s_b, mu_b

    def evaluate(s, start):
        fraction = (s - s_a) / (s_b - s_a)
        state = newton(x_a + fraction * (x_b - x_a), s)
        return lowest(state, s), state

    s, mu, _ = locate_crossing(evaluate, (s_a, mu_a, x_a), (s_b, mu_b, x_b), tolerance)
    return s, mu


def lowest_eigenvalue_of(problem, view=None) -> Callable:
    """``lowest(state, s) -> (mu, mu_reference)``: the lowest eigenvalue of the problem's
    tangent (or of a class ``view``'s pencil at the problem's state), with the shift below
    the reference state's value (computed once), ARPACK started from the last mode
    (:data:`lce_cli.solver.stability.WARM_KRYLOV`)."""
    from lce_cli.solver.stability import lowest_eigenpairs, stability_mass, stability_tangent

    view = problem if view is None else view
    reference: dict[str, float] = {}
    last: dict[str, np.ndarray] = {}  # the last mode: each later solve starts from it

    def lowest(state, s):
        if "mu" not in reference:
            values, vectors = lowest_eigenpairs(
                stability_tangent(view, problem.initial_state(), 0.0), stability_mass(view), 1)
            reference["mu"] = float(values[0])
            last["mode"] = vectors[:, 0]
        values, vectors = lowest_eigenpairs(stability_tangent(view, state, s),
                                            stability_mass(view), 1,
                                            -0.5 * abs(reference["mu"]), start=last["mode"])
        last["mode"] = vectors[:, 0]
        return float(values[0]), reference["mu"]

    return lowest


def follow_buckled(problem, solvers, callback: Callable, s_critical: float,
                   direction: np.ndarray, amplitude_of: Callable, target: Callable,
                   branch: int, events: Events, resume: dict | None = None) -> dict:
    """The heating path (s from 0 to 1) through a bifurcation at ``s_critical`` onto the
    verified buckled branch, then to the end through its events; returns the switch's report.

    The path stops a quarter step short of the critical point (closer, an imperfect
    structure's tangent is nearly singular and Newton wanders: 19 iterations for one step
    measured on the microvalve), switches at a quarter step past it
    (:func:`switch_branch`; ``direction`` moves ``amplitude_of(state, s)`` by +1, ``target(s)``
    the expected amplitude) and continues by :func:`follow_through`.  Without a critical point
    in (0, 1) it is the plain path.  ``callback(k, s, state, info)`` sees every point once;
    ``info`` carries what a restart needs: ``phase`` ('path', 'below' the switch, 'buckled'),
    ``switch`` (the report, once made) and ``next_step``.  ``resume``: such a point (keys
    state, s, next_step, phase, switch, count) to continue from instead of the reference.
    """
    temperature_at = problem.load.temperature_at
    crossing = 0.0 < s_critical < 1.0
    phase = {"name": "below" if crossing else "path", "switch": None}
    count = {"k": 0}

    def counted(_step, s, state, info):
        info = {**(info or {}), "phase": phase["name"], "switch": phase["switch"]}
        callback(count["k"], s, state, info)
        count["k"] += 1

    def through(state, s, first_step):
        if s < 1.0:
            follow_through(problem, state, s, 1.0, callback=counted,
                           load_control=solvers.load_control, arclength=solvers.arclength,
                           events=events, temperature_at=temperature_at,
                           initial_step=first_step)

    if resume is None:
        state, s, first_step = solvers.newton(problem, problem.initial_state(), 0.0), 0.0, None
        counted(0, 0.0, state, {})
    else:
        state, s, first_step = resume["state"], resume["s"], resume.get("next_step")
        phase.update(name=resume["phase"], switch=resume.get("switch"))
        count["k"] = int(resume["count"]) + 1
    if phase["name"] == "path":
        through(state, s, first_step)
        return {"ok": True, "attempts": []}
    if phase["name"] == "below":
        s_below = max(s_critical - 0.25 * solvers.step, 0.5 * s_critical)
        if s < s_below:
            state = solvers.load_control(
                problem, state, s, s_below, initial_step=first_step,
                callback=lambda k, t, x, i: counted(k, t, x, i) if k else None).final_state
        s_above = min(s_critical + 0.25 * solvers.step, 1.0)
        switch = switch_branch(
            lambda guess, t: solvers.newton(problem, guess, t), lowest_eigenvalue_of(problem),
            lambda x: amplitude_of(x, s_above), state, s_below, s_above, direction, target,
            branch, continuation=lambda x, a, b: solvers.arclength_to(problem, x, a, b))
        if switch.state is None:
            from lce_cli.solver.errors import ConvergenceError

            raise ConvergenceError("branch switch: Newton failed on every attempt: "
                                   + "; ".join(switch.attempts))
        phase["name"] = "buckled"
        phase["switch"] = {"ok": bool(switch.ok), "attempts": switch.attempts,
                           "amplitude": float(switch.amplitude),
                           "eigenvalue": float(switch.eigenvalue),
                           "load_parameter": float(switch.load_parameter)}
        state, s, first_step = switch.state, switch.load_parameter, None
        counted(0, s, state, {})
    through(state, s, first_step)
    return phase["switch"]


class ClassWatch:
    """The followed branch's stability in every parity class of the post-buckling model.

    A secondary mode may break a symmetry the post-buckling model keeps (the beam pressed on
    a wall snaps antisymmetrically about mid-span, or buckles along its height), so the
    inertia of each class's tangent at the branch's state is counted at every step
    (``class_problems``: the model's problems of the other classes, on the same mesh, walls
    included).  The first change in a class is located at once on its lowest eigenvalue
    (``newton(guess, s)``, to ``tolerance`` in s), so the watch's state is a few numbers that a
    checkpoint can hold (:meth:`state`, :meth:`restore`).  A change bracketed above a crossing
    already located cannot be the first one; its bracket is kept (``later``), not located.
    """

    OWN = "post-buckling model"  # the followed problem's own view

    def __init__(self, problem, class_problems: dict[str, object], inertia: Callable,
                 newton: Callable, tolerance: float):
        from lce_cli.analysis.critical import ClassView
        from lce_cli.solver.stability import stability_tangent

        self.problem, self._newton, self._tolerance = problem, newton, tolerance
        self.views = {self.OWN: problem}
        self.views.update({label: ClassView(problem, other)
                           for label, other in class_problems.items()})
        self.watches = {label: InertiaWatch(
            lambda x, s, v=view: stability_tangent(v, x, s), inertia)
            for label, view in self.views.items()}
        self.located: dict[str, float] = {}  # class -> load parameter of its crossing
        # class -> (s_a, s_b]: a crossing bracketed after one already located (not located)
        self.later: dict[str, tuple[float, float]] = {}

    def __call__(self, s: float, state: np.ndarray, info: dict | None = None) -> float:
        """Negative directions summed over the classes (NaN without an LDL^T).  ``info``: the
        continuation's record of the step (``inertia``, ``inertia_lag`` of Newton's last
        LDL^T: the post-buckling model's own count, :meth:`InertiaWatch.__call__`)."""
        info = info or {}
        counts = []
        for label, watch in self.watches.items():
            if label == self.OWN:
                counts.append(watch(s, state, info.get("inertia"), info.get("inertia_lag")))
            else:
                counts.append(watch(s, state))
            if (watch.bracket is not None and label not in self.located
                    and label not in self.later):
                low, high = watch.bracket[0][0], watch.bracket[1][0]
                if self.located and min(self.located.values()) <= low:
                    # this class crosses inside (low, high], after a crossing already
                    # located: it cannot be the first, and locating it (Newton solves in
                    # contact) cost 16 of the 3D valve's 63 s
                    self.later[label] = (float(low), float(high))
                else:
                    found = self._locate(label, watch)
                    self.located[label] = found[0] if found is not None else s
                watch.bracket = "located"  # the bracket's states are no longer needed
        known = [c for c in counts if c is not None]
        return float(sum(known)) if known else math.nan

    def _locate(self, label: str, watch: InertiaWatch) -> tuple[float, float] | None:
        """The crossing inside ``watch``'s bracket (:func:`locate_secondary`)."""
        lowest = lowest_eigenvalue_of(self.problem, self.views[label])
        return locate_secondary(watch, self._newton, lambda x, t, f=lowest: f(x, t)[0],
                                self._tolerance)

    @property
    def most_unstable(self) -> int | None:
        counts = [c for w in self.watches.values() for _, c in w.counts if c is not None]
        return max(counts) if counts else None

    def first_secondary(self) -> tuple[float, str] | None:
        """(load parameter, class label) of the earliest located crossing, or None."""
        if not self.located:
            return None
        label = min(self.located, key=self.located.get)
        return self.located[label], label

    def state(self) -> dict:
        """What a checkpoint keeps: per class the reference count, the counts so far and the
        located crossing."""
        return {"located": dict(self.located),
                "later": {k: list(v) for k, v in self.later.items()}, "classes": {
            label: {"reference": w.reference, "counts": [[float(a), b] for a, b in w.counts]}
            for label, w in self.watches.items()}}

    def restore(self, data: dict, s: float, state: np.ndarray) -> None:
        """Continue from a checkpoint taken at (s, state) after the watch's last step."""
        self.located = {k: float(v) for k, v in data.get("located", {}).items()}
        self.later = {k: (float(v[0]), float(v[1])) for k, v in data.get("later", {}).items()}
        for label, saved in data.get("classes", {}).items():
            watch = self.watches.get(label)
            if watch is None:
                continue
            watch.reference = saved["reference"]
            watch.counts = [(a, b) for a, b in saved["counts"]]
            last = watch.counts[-1][1] if watch.counts else None
            watch._previous = (s, np.array(state, copy=True), last)
            watch._previous_exact, watch._earlier = True, None
            if label in self.located or label in self.later:
                watch.bracket = "located"
