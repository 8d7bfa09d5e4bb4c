"""A sign change of a smooth scalar function of the load parameter, by Illinois steps.

The one routine behind every located crossing (critical points in every class, secondary
bifurcations, the solver's :func:`~lce_cli.solver.stability.locate_critical`): each evaluation
is expensive (a Newton solve of the path and an eigen-solve), so a bracketing method that
converges superlinearly and never leaves its interval is worth more than one that needs fewer
assumptions.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from .errors import SolverError


def locate_crossing(evaluate: Callable[[float, Any], tuple[float, Any]],
                    lower: tuple[float, float, Any], upper: tuple[float, float, Any],
                    tolerance: float, max_evaluations: int = 40) -> tuple[float, float, Any]:
    """The load parameter where a smooth scalar f(s) changes sign inside a bracket.

    ``evaluate(s, start) -> (f, payload)`` computes f at s (typically: a Newton solve of the
    path from ``start``, the payload of the nearer bracket end, then an eigen-solve) and
    returns whatever the caller needs later (state, mode) as the payload.  ``lower`` and
    ``upper`` are ``(s, f, payload)`` with f of opposite signs.  Illinois steps (regula falsi
    that halves the retained end's value when the same end is kept twice) converge
    superlinearly and never leave the bracket.  Returns ``(s, f, payload)`` of the evaluated
    point with the smallest |f| once the bracket is narrower than ``tolerance``.
    """
    (s_a, f_a, p_a), (s_b, f_b, p_b) = lower, upper
    if f_a * f_b > 0:
        raise SolverError(f"locate_crossing: no sign change between s={s_a:.6g} (f={f_a:.3e})"
                          f" and s={s_b:.6g} (f={f_b:.3e})")
    best = min([(s_a, f_a, p_a), (s_b, f_b, p_b)], key=lambda point: abs(point[1]))
    true_f = {s_a: f_a, s_b: f_b}
    kept = 0
    for _ in range(max_evaluations):
        if abs(s_b - s_a) <= tolerance or f_a == 0 or f_b == 0:
            break
        trial = s_b - f_b * (s_b - s_a) / (f_b - f_a)
        low, high = min(s_a, s_b), max(s_a, s_b)
        margin = 1e-3 * (high - low)
        trial = min(max(trial, low + margin), high - margin)
        start = p_a if abs(trial - s_a) < abs(trial - s_b) else p_b
        f, payload = evaluate(trial, start)
        true_f[trial] = f
        if abs(f) < abs(best[1]):
            best = (trial, f, payload)
        if f * f_b < 0:
            s_a, f_a, p_a = s_b, f_b, p_b
            s_b, f_b, p_b = trial, f, payload
            kept = 0
        else:
            s_b, f_b, p_b = trial, f, payload
            if kept == -1:
                f_a *= 0.5
            kept = -1
    ends = [(s_a, true_f.get(s_a, f_a), p_a), (s_b, true_f.get(s_b, f_b), p_b), best]
    return min(ends, key=lambda point: abs(point[1]))




def root_in(function: Callable[[float], float], low: float, high: float,
            tolerance: float = 1e-14) -> float:
    """The root of a cheap smooth scalar function with a sign change on [low, high], by the
    same Illinois steps (:func:`locate_crossing`): the scenes' analytic references (Euler
    temperatures, first touch) need no more, and ``scipy.optimize.brentq`` would cost a run
    0.2 s of imports."""
    s, _, _ = locate_crossing(lambda s, _start: (function(s), None),
                              (low, function(low), None), (high, function(high), None),
                              tolerance, max_evaluations=200)
    return float(s)
