"""Continuation on problems with closed-form equilibrium paths.

Von Mises (two-bar) truss: half-span a, rise h, bar stiffness k = EA/L0, apex deflection w
(downwards), vertical load P = s * 1. Bar length L(w) = sqrt(a^2 + (h - w)^2), L0 = L(0); the
potential 2 * k (L - L0)^2 / 2 - P w gives the equilibrium

    R(w, s) = f(w) - s,   f(w) = 2 k (h - w) (L0 / L - 1).

With z = h - w, df/dz = 2 k (L0 a^2 / L^3 - 1) = 0 gives the limit points in closed form:
L* = (L0 a^2)^(1/3), z* = +-sqrt(L*^2 - a^2), P_lim = f(h - z*) = 2 k z* (L0 / L* - 1),
and symmetrically -P_lim at w = h + z*.

Snap-back: the same truss loaded through a soft vertical spring k_s (top displacement v, force
P = s at the top): R = [f(w) - k_s (v - w), k_s (v - w) - s]. Path: s = f(w), v = w + f(w)/k_s.
dv/dw = 1 + f'(w)/k_s vanishes where f'(w) = -k_s, which exists when k_s < -min f' =
2 k (L0/a - 1): both the load (at the truss limit points) and the displacement v reverse.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse as sp

from lce_cli.solver.continuation import arclength, load_control
from lce_cli.solver.errors import StepTooSmallError

HALF_SPAN, RISE, STIFFNESS = 1.0, 0.5, 1.0
REST_LENGTH = math.hypot(HALF_SPAN, RISE)


def truss_force(w):
    length = np.sqrt(HALF_SPAN**2 + (RISE - w) ** 2)
    return 2.0 * STIFFNESS * (RISE - w) * (REST_LENGTH / length - 1.0)


def truss_stiffness(w):
    length = np.sqrt(HALF_SPAN**2 + (RISE - w) ** 2)
    return -2.0 * STIFFNESS * (REST_LENGTH * HALF_SPAN**2 / length**3 - 1.0)  # df/dw = -df/dz


def limit_point() -> tuple[float, float]:
    """(w*, P_lim) of the first limit point, from df/dz = 0."""
    critical_length = (REST_LENGTH * HALF_SPAN**2) ** (1.0 / 3.0)
    z = math.sqrt(critical_length**2 - HALF_SPAN**2)
    return RISE - z, 2.0 * STIFFNESS * z * (REST_LENGTH / critical_length - 1.0)


class VonMisesTruss:
    size = 1

    def residual(self, state, load_parameter):
        return np.array([truss_force(state[0]) - load_parameter])

    def tangent(self, state, load_parameter):
        return sp.csr_matrix([[truss_stiffness(state[0])]])

    def load_derivative(self, state, load_parameter):
        return np.array([-1.0])

    def mass(self):
        return sp.eye(1, format="csr")


class TrussWithSpring:
    """state = (w, v): truss apex and the top of the soft spring carrying the load."""

    size = 2

    def __init__(self, spring: float) -> None:
        self.spring = spring

    def residual(self, state, load_parameter):
        w, v = state
        spring_force = self.spring * (v - w)
        return np.array([truss_force(w) - spring_force, spring_force - load_parameter])

    def tangent(self, state, load_parameter):
        ks = self.spring
        return sp.csr_matrix([[truss_stiffness(state[0]) + ks, -ks], [-ks, ks]])

    def load_derivative(self, state, load_parameter):
        return np.array([0.0, -1.0])

    def mass(self):
        return sp.eye(2, format="csr")


def sign_changes(values) -> int:
    steps = np.sign(np.diff(values))
    steps = steps[steps != 0]
    return int(np.count_nonzero(np.diff(steps)))


def test_limit_point_formula_is_a_maximum():
    w_star, load_limit = limit_point()
    assert truss_stiffness(w_star) == pytest.approx(0.0, abs=1e-12)
    assert truss_force(w_star) == pytest.approx(load_limit, rel=1e-12)
    grid = np.linspace(0.0, RISE, 20001)
    assert truss_force(grid).max() == pytest.approx(load_limit, rel=1e-7)


def test_load_control_cannot_pass_limit_point():
    w_star, load_limit = limit_point()
    problem = VonMisesTruss()
    try:
        path = load_control(problem, np.zeros(1), 0.0, 1.5 * load_limit,
                            initial_step=0.1 * load_limit, min_step=1e-4 * load_limit,
                            max_step=0.1 * load_limit)
    except StepTooSmallError as error:
        # stalls just below the limit load
        assert error.load_parameter == pytest.approx(load_limit, rel=2e-3)
        assert error.load_parameter <= load_limit
        return
    # otherwise it must have jumped to the far (stiffening) branch: a jump in w across the
    # unstable part, never a point on the descending branch
    deflections = np.array([s[0] for s in path.states])
    beyond = np.array(path.load_parameters) > load_limit
    assert np.all(deflections[beyond] > RISE + math.sqrt(RISE**2))
    assert np.max(np.diff(deflections)) > RISE


def test_load_control_below_limit_matches_curve():
    _, load_limit = limit_point()
    points = []
    path = load_control(VonMisesTruss(), np.zeros(1), 0.0, 0.8 * load_limit,
                        initial_step=0.05 * load_limit, min_step=1e-6, max_step=0.2 * load_limit,
                        callback=lambda step, s, state, info: points.append((step, s, state[0])))
    assert path.status == "completed" and path.load_parameters[-1] == 0.8 * load_limit
    assert [p[0] for p in points] == list(range(len(points)))
    for _, load, w in points:
        assert truss_force(w) == pytest.approx(load, abs=1e-6 * load_limit)
    assert np.all(np.diff(path.step_sizes[1:-1]) >= 0)  # steps grew (quick convergence)


def test_arclength_traces_both_limit_points():
    w_star, load_limit = limit_point()
    problem = VonMisesTruss()
    path = arclength(problem, np.zeros(1), 0.0, step_size=0.05, max_steps=400, max_step=0.05,
                     stop=lambda s, state: state[0] > 2.0 * RISE + 0.05)
    assert path.status == "stopped"
    loads = np.array(path.load_parameters)
    deflections = np.array([s[0] for s in path.states])
    assert np.all(np.diff(deflections) > 0)  # the apex goes through monotonically
    np.testing.assert_allclose(truss_force(deflections), loads, atol=1e-6 * load_limit)
    assert loads[deflections < RISE].max() == pytest.approx(load_limit, rel=1e-2)
    assert loads.min() == pytest.approx(-load_limit, rel=1e-2)
    assert sign_changes(loads) == 2
    # the maximum sits where the analytic limit point is
    assert deflections[np.argmax(loads)] == pytest.approx(w_star, abs=0.05)


def test_arclength_load_end_lands_exactly():
    _, load_limit = limit_point()
    path = arclength(VonMisesTruss(), np.zeros(1), 0.0, step_size=0.05, load_end=0.5 * load_limit,
                     max_step=0.05)
    assert path.status == "completed"
    assert path.load_parameters[-1] == 0.5 * load_limit
    assert truss_force(path.states[-1][0]) == pytest.approx(0.5 * load_limit, rel=1e-6)


def test_arclength_snap_back():
    spring = 0.1
    assert spring < 2.0 * STIFFNESS * (REST_LENGTH / HALF_SPAN - 1.0)  # snap-back exists
    problem = TrussWithSpring(spring)
    path = arclength(problem, np.zeros(2), 0.0, step_size=0.05, max_steps=2000, max_step=0.05,
                     stop=lambda s, state: state[0] > 2.0 * RISE + 0.05)
    assert path.status == "stopped"
    states = np.array(path.states)
    w, v, loads = states[:, 0], states[:, 1], np.array(path.load_parameters)
    np.testing.assert_allclose(loads, truss_force(w), atol=1e-7)
    np.testing.assert_allclose(v, w + truss_force(w) / spring, atol=1e-6)
    assert sign_changes(loads) == 2  # load reverses at both limit points
    assert sign_changes(v) == 2  # and the loaded point moves back: snap-back
    _, load_limit = limit_point()
    assert loads[w < RISE].max() == pytest.approx(load_limit, rel=1e-2)


def test_arclength_recovers_from_oversized_first_step():
    """A first step 10x too large: rejected and halved until trustworthy, path still traced."""
    _, load_limit = limit_point()
    problem = VonMisesTruss()
    sizes = []
    path = arclength(problem, np.zeros(1), 0.0, step_size=0.5, max_steps=400, max_step=0.5,
                     min_step=1e-8,
                     callback=lambda step, s, state, info: sizes.append(info["step_size"]),
                     stop=lambda s, state: state[0] > 2.0 * RISE + 0.05)
    assert path.step_backs >= 1
    assert sizes[1] <= 0.5 / 2  # the first accepted step was halved at least once
    assert path.status == "stopped"
    loads = np.array(path.load_parameters)
    deflections = np.array([s[0] for s in path.states])
    np.testing.assert_allclose(truss_force(deflections), loads, atol=1e-6 * load_limit)
    assert sign_changes(loads) == 2  # both limit points passed, none skipped
    assert loads[deflections < RISE].max() == pytest.approx(load_limit, rel=0.1)


def test_stop_and_direction():
    _, load_limit = limit_point()
    path = arclength(VonMisesTruss(), np.zeros(1), 0.0, step_size=0.02, max_steps=100,
                     direction=-1, stop=lambda s, state: s < -0.5 * load_limit)
    assert path.status == "stopped"
    assert path.load_parameters[1] < 0 and path.states[1][0] < 0  # pulled upwards
    assert path.load_parameters[-1] < -0.5 * load_limit


def test_bordered_system_falls_back_when_tangent_is_singular():
    """At an exact limit point K is singular but the bordered matrix is not."""
    from lce_cli.solver.continuation import _Bordered

    tangent = sp.csr_matrix(np.array([[1.0, 1.0], [1.0, 1.0]]))  # singular
    load_derivative = np.array([1.0, -1.0])
    border, corner = np.array([1.0, 0.0]), 2.0
    system = _Bordered(tangent, load_derivative, border, corner)
    assert system.tangent_solve is None  # used the bordered factorization
    rhs, rhs_constraint = np.array([1.0, 2.0]), 3.0
    x, y = system.solve(rhs, rhs_constraint)
    full = np.block([[tangent.toarray(), load_derivative[:, None]],
                     [border[None, :], np.array([[corner]])]])
    np.testing.assert_allclose(np.append(x, y), np.linalg.solve(full, np.append(rhs, 3.0)))
    regular = _Bordered(sp.eye(2, format="csr") * 2.0, load_derivative, border, corner)
    assert regular.tangent_solve is not None
    x, y = regular.solve(rhs, rhs_constraint)
    full[:2, :2] = 2.0 * np.eye(2)
    np.testing.assert_allclose(np.append(x, y), np.linalg.solve(full, np.append(rhs, 3.0)))


def test_load_control_stops_after_max_steps():
    """A cubic spring: R(u, s) = u + u^3 - s; max_steps ends the path early with its status."""

    class Cubic:
        size = 1

        def residual(self, u, s):
            return np.array([u[0] + u[0] ** 3 - s])

        def tangent(self, u, s):
            return sp.csr_matrix([[1 + 3 * u[0] ** 2]])

        def load_derivative(self, u, s):
            return np.array([-1.0])

        def mass(self):
            return sp.identity(1, format="csr")

    path = load_control(Cubic(), np.zeros(1), 0.0, 1.0, initial_step=0.1, min_step=1e-6,
                        max_step=0.1, max_steps=3)
    assert path.status == "max_steps" and path.steps == 3
    assert path.load_parameters[-1] == pytest.approx(0.3)
    u = path.final_state[0]
    assert u + u**3 == pytest.approx(0.3, abs=1e-9)


def test_load_control_lands_exactly_on_load_end():
    """Ten steps of 0.1 sum to 1 - 1.1e-16 in floating point (asserted below); the path must
    still end at load_end itself (scenes key their report states by it)."""
    assert sum([0.1] * 10) != 1.0

    class Spring:
        size = 1

        def residual(self, state, load_parameter):
            return state - load_parameter

        def tangent(self, state, load_parameter):
            return sp.eye(1, format="csr")

        def load_derivative(self, state, load_parameter):
            return np.array([-1.0])

    seen = []
    result = load_control(Spring(), np.zeros(1), 0.0, 1.0, initial_step=0.1, max_step=0.1,
                          min_step=1e-9, callback=lambda step, s, x, info: seen.append(s))
    assert result.status == "completed"
    assert seen[-1] == 1.0 and len(seen) == 11


class SlowSpring:
    """R(x, s) = x + x^3 - 10 s with a tangent 1.25 times too stiff: Newton contracts only
    by 0.2 per iteration, so a step's iteration count grows with its initial residual."""

    size = 1

    def residual(self, state, load_parameter):
        return state + state**3 - 10.0 * load_parameter

    def tangent(self, state, load_parameter):
        return sp.csr_matrix(np.array([[1.25 * (1.0 + 3.0 * state[0] ** 2)]]))

    def load_derivative(self, state, load_parameter):
        return np.array([-10.0])

    def mass(self):
        return sp.eye(1, format="csr")


def test_a_slow_step_halves_the_next_one():
    """After a step that took slow_iterations or more Newton iterations the next one is half
    of it, down to an eighth of max_step (here every step is slow: without the floor the
    path would crawl in ever smaller steps); every point is still an equilibrium
    (x + x^3 = 10 s to the tolerance)."""
    path = load_control(SlowSpring(), np.zeros(1), 0.0, 1.0, initial_step=0.5, min_step=1e-6,
                        max_step=0.5, slow_iterations=8,
                        newton_options={"rtol": 1e-12, "reuse_tangent": False})
    assert path.status == "completed"
    slow = [k for k in range(1, len(path.iterations) - 1) if path.iterations[k] >= 8]
    assert slow, path.iterations
    for k in slow:
        if path.load_parameters[k + 1] < 1.0:  # the last step may be shortened to land on 1
            assert path.step_sizes[k + 1] == pytest.approx(max(0.5 * path.step_sizes[k],
                                                              0.5 / 8.0))
    for s, x in zip(path.load_parameters, path.states, strict=True):
        assert x[0] + x[0] ** 3 == pytest.approx(10.0 * s, abs=1e-9)
