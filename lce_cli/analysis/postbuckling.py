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
                  stability_tolerance: float = 1e-6) -> SwitchResult:
    """Step from ``(state_below, s_below)`` onto the buckled branch at ``s_above``.

    ``newton(guess, s) -> state``; ``lowest(state, s) -> (mu, mu_scale)`` the lowest eigenvalue
    of the post-buckling model and a reference magnitude (mu at the reference state) for the
    tolerance; ``amplitude_of(state) -> a`` the mode's amplitude in the same units as
    ``target(s)`` (the expected amplitude, e.g. the elastica's) along ``direction`` (a state
    increment moving the amplitude by 1).  Tries: the requested side, the other side, then half
    the step on each side.
    """
    attempts: list[str] = []
    current = amplitude_of(state_below)
    best = None
    trials = [(s_above, branch), (s_above, -branch)]
    middle = s_below + 0.5 * (s_above - s_below)
    trials += [(middle, branch), (middle, -branch)]
    for s_try, side in trials:
        wanted = side * max(target(s_try), 0.0)
        guess = state_below + (wanted - current) * direction
        try:
            state = newton(guess, s_try)
        except SolverError as error:
            attempts.append(f"side {side:+d} at s={s_try:.6g}: Newton failed ({error})")
            continue
        amplitude = amplitude_of(state)
        mu, scale = lowest(state, s_try)
        grown = abs(amplitude) >= 0.5 * abs(wanted) and amplitude * side > 0
        stable = mu >= -stability_tolerance * abs(scale)
        attempts.append(f"side {side:+d} at s={s_try:.6g}: amplitude {amplitude:.4g} (expected"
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
                   events: Events, temperature_at: Callable[[float], float]):
    """Load control from ``s_start`` to ``s_end``; at a step cut below its minimum (a limit
    point, a snap) hand over to pseudo-arclength from the last converged state.  The callback
    sees every converged point once, with a running step index."""
    last = {"state": state, "s": s_start, "count": 0}

    def record(step, s, x, info):
        if step == 0:
            return  # each solver's start point is the caller's (or the last recorded) state
        last["count"] += 1
        last["state"], last["s"] = x, s
        callback(last["count"], s, x, info)

    try:
        return load_control(problem, state, s_start, s_end, callback=record)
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
        self._previous = None

    def __call__(self, s: float, state: np.ndarray) -> int | None:
        counts = self._inertia(self._tangent_of(state, s))
        if counts is None:
            self.counts.append((s, None))
            return None
        if self.reference is None:
            self.reference = counts[1]
        unstable = counts[1] - self.reference
        if (self.bracket is None and self._previous is not None
                and self._previous[2] is not None and unstable != self._previous[2]):
            self.bracket = (self._previous, (s, state.copy(), unstable))
        self.counts.append((s, unstable))
        self._previous = (s, state.copy(), unstable)
        return unstable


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
