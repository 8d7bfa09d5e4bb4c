"""The critical-point stage on an imperfect bifurcation (lce_cli.analysis.critical).

Toy: a Koiter-type two-dof model, a stiff path coordinate u (u = s on the perfect path) and a
mode amplitude a, with the energy

    V(u, a; s) = K/2 (u - s)^2 + 1/2 (k - p u - q u^2) a^2 + c/4 a^4 - e u a.

With e = 0 the path is a = 0, u = s and the lowest eigenvalue of the tangent (M = I) is
k - p s - q s^2: a perfect supercritical pitchfork at the analytic root s_c of that quadratic,
which linearised buckling about s = 0 predicts late (k / p).  With e > 0 the load-proportional
force e u on the mode makes the bifurcation imperfect, as a mesh without an exact symmetry
does: the path deflects like a ~ e s / (k - p s - q s^2), and past a knee of width ~ e^(2/3)
about s_c Newton from the straight predictor either finds no solution or a branch whose lowest
eigenvalue is of either sign, so no sign change of mu along the path marks s_c.

Why these tests: the stage must not die when a trial point past the knee fails (the stage
here can make every solve with |a| above a threshold fail, as Newton does on the unstructured
tetrahedral microvalve), must detect the imperfect case and fit the perfect crossing to the
points about the knee, and must leave the perfect case exactly as it was (the numbers of the
previous implementation are pinned below).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse as sp

from lce_cli.analysis.critical import PathStability, first_critical
from lce_cli.solver.continuation import load_control
from lce_cli.solver.errors import ConvergenceError, SolverError
from lce_cli.solver.newton import newton
from lce_cli.solver.stability import linear_buckling, lowest_eigenpairs

K, k, p, q, c = 50.0, 1.0, 1.0, 0.5, 1.0
S_C = (-p + math.sqrt(p * p + 4 * q * k)) / (2 * q)  # 0.7320508: the perfect critical point


class Pitchfork:
    """The toy above with the Problem protocol of lce_cli.solver (dofs [u, a])."""

    size = 2

    def __init__(self, e: float):
        self.e = e

    def residual(self, x, s):
        u, a = x
        stiffness = k - p * u - q * u * u
        return np.array([K * (u - s) - 0.5 * (p + 2 * q * u) * a * a - self.e * a,
                         stiffness * a + c * a**3 - self.e * u])

    def tangent(self, x, s):
        u, a = x
        coupling = -(p + 2 * q * u) * a - self.e
        return sp.csr_matrix([[K - q * a * a, coupling],
                              [coupling, k - p * u - q * u * u + 3 * c * a * a]])

    def load_derivative(self, x, s):
        return np.array([-K, 0.0])

    def mass(self):
        return sp.identity(2, format="csr")

    def initial_state(self):
        return np.zeros(2)


class Embedded(Pitchfork):
    """The path's class seen on a larger space (a third, stiff dof): the mode then does not
    live on the path's space, so no amplitude is measured and the extrapolation is linear."""

    def stability_tangent(self, x, s):
        return sp.block_diag([self.tangent(x, s), sp.csr_matrix([[10.0]])], format="csr")

    def stability_mass(self):
        return sp.identity(3, format="csr")


class Stiff(Pitchfork):
    """A second class, perfect, critical at u = 2 (beyond the search): the verification."""

    def stability_tangent(self, x, s):
        return sp.csr_matrix(np.diag([2.0 - x[0], 10.0]))

    def stability_mass(self):
        return sp.identity(2, format="csr")


def stage(e: float, fail_above: float | None = None, fail_from: float | None = None,
          embedded: bool = False, stiff: bool = False, newton_options: dict | None = None):
    """The stage of the toy (class "mode": the path itself, or ``embedded``; ``stiff`` adds
    a second class; ``newton_options`` for every Newton solve).  ``fail_above``: a path
    solve that ends with |a| above it raises ConvergenceError (Newton from the straight
    predictor does not reach the buckled branch); ``fail_from``: every solve at s >= it fails."""
    problem = Pitchfork(e)

    def guarded(state, s):
        if fail_from is not None and s >= fail_from:
            raise ConvergenceError(f"no convergence at s={s:.6g} (test)")
        if fail_above is not None and abs(state[1]) > fail_above:
            raise ConvergenceError(f"no convergence at s={s:.6g} (test: |a| = {state[1]:.3g})")
        return state

    def solve(state, s_from, s_to):
        run = load_control(problem, state, s_from, s_to, initial_step=s_to - s_from or 1.0,
                           min_step=1e-6, keep_states=False, newton_options=newton_options)
        return guarded(run.final_state, s_to)

    def correct(guess, s):
        return guarded(newton(problem, guess, s, **(newton_options or {})).state, s)

    def lowest(tangent, mass, shift, start=None):
        values, vectors = lowest_eigenpairs(tangent, mass, 1, shift)
        return float(values[0]), vectors[:, 0]

    views = {"mode": Embedded(e) if embedded else problem}
    if stiff:
        views["stiff"] = Stiff(e)
    return PathStability(problem, views, solve, correct, lowest,
                         lambda view, x, s: linear_buckling(view, x, s).load_parameter)


TOLERANCE = 1e-5
# the search as it was before imperfect paths were handled (commit 2c1b28d), on stage(0.0)
PERFECT = {"load_parameter": 0.7320506804317222, "solves": 5, "eigensolves": 7,
           "eigenvalue": 2.2020800410915697e-07}


def test_perfect_pitchfork_is_the_previous_search_call_for_call():
    result = first_critical(stage(0.0), s_max=2.0, tolerance=TOLERANCE)
    assert not result.imperfect
    assert result.load_parameter == PERFECT["load_parameter"]
    assert (result.solves, result.eigensolves) == (PERFECT["solves"], PERFECT["eigensolves"])
    assert result.classes["mode"].eigenvalue_at_critical == PERFECT["eigenvalue"]
    assert result.state_load_parameter == result.load_parameter
    assert result.load_parameter == pytest.approx(S_C, abs=TOLERANCE / 10)  # 1.3e-7
    assert result.classes["mode"].predicted == pytest.approx(k / p, rel=1e-6)  # late


def _amplitude_at_critical(e: float) -> float:
    """|a| on the imperfect path at s_c to leading order: c a^3 = e s_c."""
    return (e * S_C / c) ** (1 / 3)


# (e, failure) -> the error bound on s_c.  Measured (tolerance 1e-5): at most 3.6e-6 for
# e <= 1e-5 (the amplitude at s_c up to 0.02 of the nonlinearity's scale sqrt(k / c) = 1)
# whatever fails; 1.2e-4 at e = 1e-4 where every solve past s_c + 1e-4 fails (the fit
# then sees the knee from below only).  Leading-order Koiter: the error is the fit's neglect
# of O(a^4) and of the path's own curvature, which the tolerance's test (leave one point
# out) does not see, hence bounds above the tolerance for the larger imperfections.
CASES = [
    (1e-6, {}, 2 * TOLERANCE),
    (1e-5, {}, 2 * TOLERANCE),
    (1e-4, {}, 5 * TOLERANCE),
    (1e-6, {"fail_above": 0.5}, 2 * TOLERANCE),
    (1e-5, {"fail_above": 0.5}, 2 * TOLERANCE),
    (1e-4, {"fail_above": 0.5}, 5 * TOLERANCE),
    (1e-6, {"fail_from": S_C + 1e-4}, 2 * TOLERANCE),
    (1e-5, {"fail_from": S_C + 1e-4}, 2 * TOLERANCE),
    (1e-4, {"fail_from": S_C + 1e-4}, 20 * TOLERANCE),
    (1e-5, {"fail_from": S_C - 1e-3}, 2 * TOLERANCE),
]


@pytest.mark.parametrize("e, failure, bound", CASES)
def test_imperfect_pitchfork_critical_point_from_below(e, failure, bound):
    failure = {key: value * _amplitude_at_critical(e) if key == "fail_above" else value
               for key, value in failure.items()}
    toy = stage(e, **failure)
    result = first_critical(toy, s_max=2.0, tolerance=TOLERANCE)  # never raises
    assert result.found and result.label == "mode"
    assert result.imperfect and result.classes["mode"].imperfect
    assert abs(result.load_parameter - S_C) <= bound
    reason = result.imperfection_reason
    # an injected failure is named; without one the knee shows as a rise of the lowest
    # eigenvalue, or as a Newton solve from a point past it that an update throws back
    # (newton.jumps: at e = 1e-6 the corrector from beyond the knee stalls at 1e-5, then
    # jumps to 1e-1), which the march treats alike
    if failure:
        assert "failed" in reason, reason
    else:
        assert "rose" in reason or "raised the residual" in reason, reason
    # the state reported is an equilibrium below the crossing, with its stable mode
    s_state = result.state_load_parameter
    assert s_state <= result.load_parameter
    assert result.extrapolation == pytest.approx(result.load_parameter - s_state)
    assert np.linalg.norm(toy.path.residual(result.state, s_state)) < 1e-6
    assert result.classes["mode"].eigenvalue_at_critical > 0
    assert abs(result.mode[1]) > 0.99 * np.linalg.norm(result.mode)  # along a
    # the path's amplitude along the mode grows faster than s toward s_c (1 / (s_c - s))
    assert len(result.amplitudes) >= 2 and result.amplification > 1.5
    assert result.southwell == pytest.approx(S_C, abs=3e-3)


def test_newton_failing_past_the_knee_is_survived():
    # the search as it was (commit 2c1b28d) raised ConvergenceError at the secant trial
    # s = 0.732144 here (measured); now that failure marks the knee
    e = 1e-5
    failing = stage(e, fail_above=0.5 * _amplitude_at_critical(e))
    result = first_critical(failing, s_max=2.0, tolerance=TOLERANCE)
    assert result.imperfect and abs(result.load_parameter - S_C) < 2 * TOLERANCE
    assert "ConvergenceError" in result.imperfection_reason
    assert "0.732144" in result.imperfection_reason


def test_stable_buckled_branch_rise_is_detected_without_failures():
    # Newton converges everywhere here; past the knee it lands on branches whose lowest
    # eigenvalue is positive again: the search as it was returned s_c - 3.4e-4 (34
    # tolerances; its eigenvalue there 9e-4 > 0: no crossing at all), measured
    # (an update that throws the solve back is let through here, newton's jump_factor None:
    # with it Newton fails past the knee instead, 3.4e-6 off, which the other cases test)
    result = first_critical(stage(1e-5, newton_options={"jump_factor": None}), s_max=2.0,
                            tolerance=TOLERANCE)
    assert result.imperfect and "rose" in result.imperfection_reason
    assert abs(result.load_parameter - S_C) < 2 * TOLERANCE


def test_perfect_path_whose_solves_fail_past_the_critical_point():
    # a perfect path (no knee) on which Newton fails from s_c + 1e-4 on: the crossing is
    # extrapolated from the points below it (the linear part of the fit)
    result = first_critical(stage(0.0, fail_from=S_C + 1e-4), s_max=2.0, tolerance=TOLERANCE)
    assert result.imperfect
    assert abs(result.load_parameter - S_C) < TOLERANCE
    assert result.amplitudes and all(a == 0.0 for _, a in result.amplitudes)


@pytest.mark.parametrize("failure", [{"fail_from": S_C + 1e-4}, {"fail_from": S_C - 1e-3}])
def test_class_on_another_space_extrapolates_linearly(failure):
    # a class whose mode is not on the path's space (no amplitude): the stable points
    # below, a linear fit; measured 5.5e-6 on the perfect path, 5.5e-6 at e = 1e-6
    for e in (0.0, 1e-6):
        result = first_critical(stage(e, embedded=True, **failure), s_max=2.0,
                                tolerance=TOLERANCE)
        assert result.imperfect and result.amplitudes == []
        assert math.isnan(result.southwell)
        assert abs(result.load_parameter - S_C) < TOLERANCE


def test_other_classes_are_verified_at_the_reported_state():
    e = 1e-5
    result = first_critical(stage(e, stiff=True), s_max=2.0, tolerance=TOLERANCE)
    assert result.label == "mode" and result.imperfect
    assert abs(result.load_parameter - S_C) < 2 * TOLERANCE
    stiff = result.classes["stiff"]
    # the stiff class's pencil diag(2 - u, 10) at the reported state (u ~ s_state)
    assert stiff.eigenvalue_at_critical == pytest.approx(2.0 - result.state[0], rel=1e-8)
    assert not stiff.imperfect and stiff.crossing == math.inf


def test_nothing_solvable_beyond_the_reference_is_an_error():
    with pytest.raises(SolverError, match="no point of the path beyond the reference"):
        first_critical(stage(1e-5, fail_from=1e-12), s_max=2.0, tolerance=TOLERANCE)


def test_no_instability_is_still_an_answer():
    # the toy up to s = 0.5 < s_c: no crossing, nothing imperfect (the path is smooth there)
    result = first_critical(stage(1e-5), s_max=0.5, tolerance=TOLERANCE)
    assert not result.found and not result.imperfect
