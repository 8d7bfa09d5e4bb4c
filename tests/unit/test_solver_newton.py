"""lce_cli.solver.newton: quadratic convergence, typed failure."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from lce_cli.solver.errors import ConvergenceError
from lce_cli.solver.newton import newton, reference_norm


class CubicSprings:
    """R(x, s) = A x + x**3 - s f: two coupled hardening springs (smooth, unique root)."""

    size = 2

    def __init__(self) -> None:
        self.stiffness = np.array([[2.0, -1.0], [-1.0, 2.0]])
        self.force = np.array([1.0, 2.0])

    def residual(self, state, load_parameter):
        return self.stiffness @ state + state**3 - load_parameter * self.force

    def tangent(self, state, load_parameter):
        return sp.csr_matrix(self.stiffness + np.diag(3.0 * state**2))

    def load_derivative(self, state, load_parameter):
        return -self.force

    def mass(self):
        return sp.eye(2, format="csr")


class Arctangent:
    """R(x) = atan(x) - 0: Newton from |x0| > 1.39 diverges (classic example)."""

    size = 1

    def residual(self, state, load_parameter):
        return np.arctan(state)

    def tangent(self, state, load_parameter):
        return sp.csr_matrix(np.diag(1.0 / (1.0 + state**2)))

    def load_derivative(self, state, load_parameter):
        return np.zeros(1)

    def mass(self):
        return sp.eye(1, format="csr")


def test_quadratic_convergence():
    problem = CubicSprings()
    result = newton(problem, np.zeros(2), 3.0, rtol=1e-14, atol=1e-300)
    assert result.converged
    np.testing.assert_allclose(problem.residual(result.state, 3.0), 0.0, atol=1e-12)
    norms = np.array(result.residual_norms)
    assert len(norms) == result.iterations + 1
    # in the asymptotic range the error squares: log r_{k+1} ~ 2 log r_k (rate >= 1.8)
    tail = norms[norms < 1.0]
    tail = tail[tail > 1e-13]  # above round-off
    assert len(tail) >= 3
    rates = np.log(tail[2:] / tail[1:-1]) / np.log(tail[1:-1] / tail[:-2])
    assert np.all(rates > 1.8), rates


def test_reference_norm_uses_load_scale():
    problem = CubicSprings()
    # at equilibrium the residual vanishes; the force scale |f| remains
    assert reference_norm(problem, np.zeros(2), 0.0) == pytest.approx(np.sqrt(5.0))
    # starting at the solution converges in zero iterations
    solution = newton(problem, np.zeros(2), 1.0).state
    assert newton(problem, solution, 1.0).iterations == 0


def test_divergence_raises_typed_error():
    class NoRoot(Arctangent):  # R = x^2 + 1 has no real root: Newton must fail, typed
        def residual(self, state, load_parameter):
            return state**2 + 1.0

        def tangent(self, state, load_parameter):
            return sp.csr_matrix(np.array([[2.0 * state[0] + 1e-3]]))

    with pytest.raises(ConvergenceError) as info:
        newton(NoRoot(), np.array([2.0]), 0.0)
    assert len(info.value.residual_norms) >= 2
    # full Newton on arctan diverges from x0 = 2 (|x| grows: 2, -3.5, 13.9, ...); the
    # backtracking that breaks a non-decreasing residual brings it back into the basin
    assert newton(Arctangent(), np.array([2.0]), 0.0).converged
    assert newton(Arctangent(), np.array([1.0]), 0.0).converged


def test_backtracking_breaks_a_two_cycle():
    """A residual whose full Newton steps cycle between two points (sign(x) sqrt|x|: the
    step from x lands at -x) converges once the cycle is damped."""
    class Cycle(Arctangent):
        def residual(self, state, load_parameter):
            return np.sign(state) * np.sqrt(np.abs(state))

        def tangent(self, state, load_parameter):
            return sp.csr_matrix(np.array([[0.5 / np.sqrt(abs(state[0]))]]))

    result = newton(Cycle(), np.array([1.0]), 0.0, atol=1e-6, max_iterations=60,
                    raise_on_failure=False)
    assert result.converged and abs(result.state[0]) < 1e-10


def test_iteration_limit_and_no_raise():
    result = newton(CubicSprings(), np.zeros(2), 50.0, max_iterations=2, raise_on_failure=False)
    assert not result.converged and result.iterations == 2
    with pytest.raises(ConvergenceError):
        newton(CubicSprings(), np.zeros(2), 50.0, max_iterations=2)


def test_singular_tangent_is_convergence_error():
    class Flat(Arctangent):
        def tangent(self, state, load_parameter):
            return sp.csr_matrix(np.zeros((1, 1)))

    with pytest.raises(ConvergenceError):
        newton(Flat(), np.array([1.0]), 0.0)


class Kinked(Arctangent):
    """R(x) = x for |x| <= 1 and 1e3 x beyond (a stiff contact-like branch); the tangent is
    exact beyond 1 but misleading inside (0.9, and 0.001 within 0.05 of the root), so an
    update from near the root flies out to the stiff branch, from where one exact step
    lands on the root."""

    def residual(self, state, load_parameter):
        x = state[0]
        return np.array([x if abs(x) <= 1.0 else 1e3 * x])

    def tangent(self, state, load_parameter):
        x = abs(state[0])
        slope = 1e3 if x > 1.0 else (0.9 if x > 0.05 else 1e-3)
        return sp.csr_matrix(np.array([[slope]]))


def test_an_update_that_throws_a_converging_solve_back_ends_it():
    """From 0.8: residuals 0.8, 0.089, 0.0099, then 9.9e3 (a million-fold jump after two
    updates; no backtracking step lowers it): the solve fails there, though one more step
    would land on the root, because on a contact path such a jump was followed by 21
    creeping iterations (the module's ``jumps``)."""
    result = newton(Kinked(), np.array([0.8]), 0.0, atol=1e-8, raise_on_failure=False)
    assert not result.converged and result.iterations == 3
    assert result.residual_norms[-1] > 1e3 * min(result.residual_norms[:-1])
    with pytest.raises(ConvergenceError, match="raised the residual"):
        newton(Kinked(), np.array([0.8]), 0.0, atol=1e-8)


def test_a_first_update_may_jump():
    """From 0.01 the first update flies to -10 (residual 1e4, a million times the start's),
    then lands on the root: the first update is exempt (a predictor clear of a wall that
    Newton pushes into it)."""
    result = newton(Kinked(), np.array([0.01]), 0.0, atol=1e-8)
    assert result.converged and result.iterations == 2 and abs(result.state[0]) < 1e-8


def test_root_in_finds_the_sign_change_to_the_tolerance():
    """The scenes' analytic references (Euler temperatures) use root_in instead of brentq;
    its roots against closed forms."""
    import math

    from lce_cli.solver.roots import root_in

    assert abs(root_in(math.cos, 0.0, 3.0) - math.pi / 2) < 1e-13
    assert abs(root_in(lambda x: x**3 - 2.0, 0.0, 2.0) - 2.0 ** (1 / 3)) < 1e-13
    assert abs(root_in(lambda s: math.exp(s) - 1.5, -1.0, 1.0) - math.log(1.5)) < 1e-13


class StringOnAWall:
    """A taut hardening string of n nodes under the load s f against a penalty wall at
    x = 0.1: R = K x + x^3 - s f + penalty max(0, x - wall), with the penalty's tangent
    term only where a node touches.  Records its residual and tangent calls."""

    def __init__(self, hook: bool, n: int = 40, penalty: float = 1e4, wall: float = 0.1):
        self.size, self.penalty, self.wall = n, penalty, wall
        self.stiffness = sp.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)],
                                  [-1, 0, 1]) * n**2
        self.force = 2.0 * np.ones(n)
        self.calls: list[tuple[str, np.ndarray]] = []
        if not hook:
            self.active_set = None

    def residual(self, state, load_parameter):
        self.calls.append(("residual", np.array(state)))
        return (self.stiffness @ state + state**3 - load_parameter * self.force
                + self.penalty * np.maximum(0.0, state - self.wall))

    def tangent(self, state, load_parameter):
        self.calls.append(("tangent", np.array(state)))
        return sp.csr_matrix(self.stiffness + sp.diags(
            3.0 * state**2 + self.penalty * (state > self.wall)))

    def load_derivative(self, state, load_parameter):
        return -self.force

    def active_set(self, state, load_parameter):
        return (state > self.wall).tobytes()


def _reused_across_a_change(problem: StringOnAWall) -> int:
    """Updates solved with a factorization made at another active set: an update from
    iterate x uses the last tangent assembled before the residual at x + dx."""
    factorized, previous, count = None, None, 0
    for kind, state in problem.calls:
        if kind == "tangent":
            factorized = state
            continue
        if previous is not None and factorized is not None and not np.array_equal(
                factorized > problem.wall, previous > problem.wall):
            count += 1
        previous = state
    return count


def test_a_kept_factorization_is_dropped_when_the_active_set_changes():
    """A continuation step s = 0.8 -> 1.0 from the converged state: the contact zone grows
    from 14 to 16 nodes.  With the hook no update is solved with a factorization of another
    active set; without it (the same solve otherwise) one is, and it costs an iteration."""
    start = newton(StringOnAWall(hook=True), np.zeros(40), 0.8, rtol=1e-13, atol=1e-300).state
    hooked, blind = StringOnAWall(hook=True), StringOnAWall(hook=False)
    results = [newton(p, start, 1.0, rtol=1e-13, atol=1e-300, reuse_tangent=True)
               for p in (hooked, blind)]
    for problem, result in zip((hooked, blind), results, strict=True):
        assert result.converged
        assert np.linalg.norm(problem.residual(result.state, 1.0)) < 1e-9
    np.testing.assert_allclose(results[0].state, results[1].state, rtol=1e-9)
    assert np.count_nonzero(start > hooked.wall) < np.count_nonzero(results[0].state > 0.1)
    assert _reused_across_a_change(hooked) == 0
    assert _reused_across_a_change(blind) > 0
    assert results[0].iterations < results[1].iterations
