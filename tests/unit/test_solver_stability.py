"""lce_cli.solver.stability against closed-form and dense projected references.

Discrete Euler column: N rigid links of length l, rotational springs c at the clamped base and
at every joint, dead axial load P = p(s) at the free top; angles theta_i from the vertical.
V = c/2 [theta_1^2 + sum (theta_{i+1} - theta_i)^2] - P l sum (1 - cos theta_i), so on the
straight (fundamental) path theta = 0 the tangent is K(P) = c T - P l I with T the fixed-free
second-difference matrix, whose eigenvalues are 2 - 2 cos((2k - 1) pi / (2N + 1)). Hence
P_cr = c (2 - 2 cos(pi / (2N + 1))) / l exactly.
A linear constraint a.theta = 0 with a multiplier turns K into a saddle point; its critical
load is the lowest eigenvalue of c Z^T T Z / l, Z an orthonormal basis of ker a^T (dense).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg as la
import scipy.sparse as sp

from lce_cli.solver import stability
from lce_cli.solver.errors import SolverError


def fixed_free_second_difference(n: int) -> np.ndarray:
    matrix = 2.0 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    matrix[-1, -1] = 1.0
    return matrix


class EulerColumn:
    """Load P = load_factor * s**power; optional constraint rows (multipliers)."""

    def __init__(self, links: int, spring: float = 2.0, length: float = 0.5,
                 load_factor: float = 1.0, power: int = 1, constraints: np.ndarray | None = None):
        self.links, self.spring, self.length = links, spring, length
        self.load_factor, self.power = load_factor, power
        self.constraints = np.zeros((0, links)) if constraints is None else constraints
        self.size = links + self.constraints.shape[0]
        self.springs = spring * fixed_free_second_difference(links)

    def load(self, s):
        return self.load_factor * s**self.power

    def dload(self, s):
        return self.load_factor * self.power * s ** (self.power - 1)

    def residual(self, state, s):
        theta, pressure = state[: self.links], state[self.links:]
        force = self.springs @ theta - self.load(s) * self.length * np.sin(theta)
        force += self.constraints.T @ pressure
        return np.concatenate([force, self.constraints @ theta])

    def tangent(self, state, s):
        theta = state[: self.links]
        block = self.springs - self.load(s) * self.length * np.diag(np.cos(theta))
        n_p = self.constraints.shape[0]
        return sp.csr_matrix(np.block([[block, self.constraints.T],
                                       [self.constraints, np.zeros((n_p, n_p))]]))

    def load_derivative(self, state, s):
        theta = state[: self.links]
        return np.concatenate([-self.dload(s) * self.length * np.sin(theta),
                               np.zeros(self.constraints.shape[0])])

    def mass(self):
        diagonal = np.concatenate([np.ones(self.links), np.zeros(self.constraints.shape[0])])
        return sp.diags(diagonal, format="csr")

    def exact_critical_load(self) -> float:
        """P_cr (load, not s) from the closed form or the dense projection."""
        if self.constraints.shape[0] == 0:
            return self.spring * (2 - 2 * math.cos(math.pi / (2 * self.links + 1))) / self.length
        kernel = la.null_space(self.constraints)
        return la.eigvalsh(kernel.T @ self.springs @ kernel)[0] / self.length


def random_saddle_point(n_u: int, n_p: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((n_u, n_u))
    block = a + a.T + 2.0 * np.eye(n_u)  # indefinite
    constraint = rng.standard_normal((n_p, n_u))
    mass_u = np.diag(rng.uniform(0.5, 2.0, n_u))
    stiffness = np.block([[block, constraint.T], [constraint, np.zeros((n_p, n_p))]])
    mass = np.block([[mass_u, np.zeros((n_u, n_p))], [np.zeros((n_p, n_u)), np.zeros((n_p, n_p))]])
    kernel = la.null_space(constraint)
    reference = la.eigh(kernel.T @ block @ kernel, kernel.T @ mass_u @ kernel, eigvals_only=True)
    return stiffness, mass, reference


@pytest.mark.parametrize("n_u, n_p", [(90, 12), (20, 4)], ids=["arpack", "dense"])
def test_lowest_eigenpairs_saddle_point_vs_projected(n_u, n_p):
    stiffness, mass, reference = random_saddle_point(n_u, n_p)
    assert reference[0] < 0  # the constrained tangent is indefinite: shift must adapt
    values, vectors = stability.lowest_eigenpairs(sp.csr_matrix(stiffness), sp.csr_matrix(mass),
                                                  count=3)
    np.testing.assert_allclose(values, reference[:3], rtol=1e-8, atol=1e-10)
    for value, vector in zip(values, vectors.T, strict=True):
        residual = stiffness @ vector - value * (mass @ vector)
        assert np.linalg.norm(residual) <= 1e-7 * np.linalg.norm(stiffness) * np.linalg.norm(vector)
        assert vector @ mass @ vector == pytest.approx(1.0)


def test_lowest_eigenpairs_with_given_shift():
    stiffness, mass, reference = random_saddle_point(80, 10, seed=4)
    values, _ = stability.lowest_eigenpairs(stiffness, mass, count=2, shift=reference[0] - 1.0)
    np.testing.assert_allclose(values, reference[:2], rtol=1e-9)
    # a shift above the lowest eigenvalue is lowered automatically
    values, _ = stability.lowest_eigenpairs(stiffness, mass, count=2, shift=reference[3] + 0.1)
    np.testing.assert_allclose(values, reference[:2], rtol=1e-9)


@pytest.mark.parametrize("constrained", [False, True], ids=["column", "saddle"])
def test_linear_buckling_and_locate_critical_match_exact(constrained):
    links = 70  # > dense limit: ARPACK paths
    constraints = None
    if constrained:
        rng = np.random.default_rng(7)
        constraints = np.vstack([np.eye(links)[0], rng.standard_normal((2, links))])
    column = EulerColumn(links, constraints=constraints)
    exact = column.exact_critical_load()
    state = np.zeros(column.size)
    buckling = stability.linear_buckling(column, state, 0.0)
    assert buckling.load_parameter == pytest.approx(exact, rel=1e-6)
    # bracket on the fundamental path and refine
    critical = stability.locate_critical(column, [(0.5 * exact, state), (1.5 * exact, state)],
                                         load_tolerance=1e-9 * exact)
    assert critical.load_parameter == pytest.approx(exact, rel=1e-6)
    assert critical.load_parameter == pytest.approx(buckling.load_parameter, rel=1e-6)
    assert abs(critical.eigenvalue) < 1e-6 * column.spring
    # the modes agree (up to sign, both normalized)
    overlap = abs(critical.mode @ column.mass() @ buckling.mode)
    assert overlap == pytest.approx(1.0, abs=1e-6)
    assert critical.solves >= 1 and critical.eigensolves >= 3


def test_locate_critical_nonlinear_in_load_parameter():
    """P = s^3: mu(s) = c lambda_1 - l s^3 is nonlinear, Illinois needs several steps."""
    column = EulerColumn(8, power=3)
    exact_s = column.exact_critical_load() ** (1.0 / 3.0)
    state = np.zeros(column.size)
    critical = stability.locate_critical(column, [(0.2 * exact_s, state), (2.0 * exact_s, state)],
                                         load_tolerance=1e-10)
    assert critical.load_parameter == pytest.approx(exact_s, rel=1e-8)
    assert len(critical.history) > 4
    with pytest.raises(SolverError):
        stability.locate_critical(column, [(0.1 * exact_s, state), (0.5 * exact_s, state)])


@pytest.mark.parametrize("scheme, tolerance", [("central", 1e-9), ("forward", 1e-6)])
def test_linear_buckling_prestressed_state_and_eps(scheme, tolerance):
    """P = s^2 about s0: K(s0 + mu) ~ K0 - 2 l s0 mu I, so mu = (c lambda_1 - l s0^2)/(2 l s0).

    The finite-difference geometric stiffness is exact for central differences (quadratic
    load) and carries an O(eps / s0) error for forward ones."""
    column = EulerColumn(6, power=2)
    critical_load = column.exact_critical_load()  # = c lambda_1 / l in load units
    s0 = 0.5 * math.sqrt(critical_load)
    expected = s0 + (critical_load - s0**2) / (2.0 * s0)
    result = stability.linear_buckling(column, np.zeros(column.size), s0, scheme=scheme)
    assert result.load_parameter == pytest.approx(expected, rel=tolerance)
    assert result.step > 0
    # a step far too large (eps ~ s0) visibly spoils forward differences: the choice matters
    coarse = stability.linear_buckling(column, np.zeros(column.size), s0, scheme="forward",
                                       step=0.1 * s0)
    assert abs(coarse.load_parameter - expected) > 1e-3 * expected


def test_monitor_detects_crossing_along_load_control():
    from lce_cli.solver.continuation import load_control

    column = EulerColumn(70, constraints=None)
    exact = column.exact_critical_load()
    monitor = stability.monitor(column)
    path = load_control(column, np.zeros(column.size), 0.0, 2.0 * exact,
                        initial_step=0.13 * exact, min_step=1e-6, max_step=0.13 * exact,
                        callback=monitor, stop=monitor.stop)
    assert path.status == "stopped" and monitor.crossed
    (s_a, _), (s_b, _) = monitor.bracket
    assert s_a < exact <= s_b
    np.testing.assert_allclose(monitor.eigenvalues,
                               column.spring * (2 - 2 * math.cos(math.pi / 141))
                               - column.length * np.array(monitor.loads), atol=1e-8)
    critical = stability.locate_critical(column, monitor.bracket,
                                         eigenvalues=monitor.bracket_eigenvalues,
                                         load_tolerance=1e-9 * exact)
    assert critical.load_parameter == pytest.approx(exact, rel=1e-6)


def test_drift_check():
    rng = np.random.default_rng(0)
    mode = rng.standard_normal(10)
    symmetric_state = rng.standard_normal(10)
    symmetric_state -= (symmetric_state @ mode) / (mode @ mode) * mode  # orthogonal to the mode
    assert stability.drift_check(symmetric_state, mode) == pytest.approx(0.0, abs=1e-12)
    drifted = symmetric_state + 0.3 * mode
    assert stability.drift_check(drifted, mode) == pytest.approx(0.3)
    mass = sp.diags(rng.uniform(1, 2, 10))
    assert stability.drift_check(2.0 * mode, mode, mass) == pytest.approx(2.0)
    assert stability.drift_check(2.0 * mode, mode, mass, relative=True) == pytest.approx(1.0)


def test_slicing_finds_the_mode_far_below_that_shift_invert_at_zero_misses():
    """K = [[A, B^T], [B, 0]], M = diag(I, 0): the pencil's eigenvalues are those of A on ker B
    (computed here densely with a null-space basis).  One of them is ~ -1e14 beside a soft
    positive spectrum from 1e9: shift-invert at 0 returns a positive value, slicing the
    spectrum by inertia counts returns the true lowest."""
    from scipy.linalg import null_space

    from lce_cli.solver import linear
    from lce_cli.solver.stability import count_below, lowest_by_slicing, lowest_eigenpairs

    rng = np.random.default_rng(11)
    n_u, n_p = 70, 10
    q, _ = np.linalg.qr(rng.standard_normal((n_u, n_u)))
    A = (q * np.concatenate([[-3e14], np.logspace(9, 12, n_u - 1)])) @ q.T
    B = rng.standard_normal((n_p, n_u)) * 1e-3
    K = sp.csr_matrix(np.block([[A, B.T], [B, np.zeros((n_p, n_p))]]))
    M = sp.block_diag([sp.eye(n_u), sp.csr_matrix((n_p, n_p))], format="csr")
    N = null_space(B)
    exact = np.linalg.eigvalsh(N.T @ A @ N)
    reference = n_p  # the multipliers' negative pivots
    assert count_below(K, M, 0.0, reference) == int(np.sum(exact < 0)) >= 1
    near_zero, _ = lowest_eigenpairs(K, M, 1, shift=0.0)
    assert near_zero[0] > 0
    values, vectors = lowest_by_slicing(K, M, reference)
    assert values[0] == pytest.approx(exact[0], rel=1e-8)
    residual = K @ vectors[:, 0] - values[0] * (M @ vectors[:, 0])
    assert np.linalg.norm(residual) <= 1e-6 * abs(values[0]) * np.linalg.norm(vectors[:n_u, 0])
    assert linear.inertia(K)[1] == reference + 1


def test_shifted_pencil_keeps_the_stiffness_pattern_and_values():
    """K - sigma M on K's pattern (explicit zeros kept) equals SciPy's difference."""
    stiffness, mass, _ = random_saddle_point(40, 6, seed=3)
    K = sp.csr_matrix(stiffness)
    K.data[::7] = 0.0  # explicit zeros, which SciPy's difference would drop
    M = sp.csr_matrix(mass)
    shifted = stability.shifted_pencil(K, M, -2.5)
    np.testing.assert_array_equal(shifted.indices, K.indices)
    np.testing.assert_array_equal(shifted.indptr, K.indptr)
    np.testing.assert_allclose(shifted.toarray(), (K - (-2.5) * M).toarray(), rtol=0, atol=1e-14)
    again = stability.shifted_pencil(K, M, 1.5)  # the cached positions, another shift
    np.testing.assert_allclose(again.toarray(), (K - 1.5 * M).toarray(), rtol=0, atol=1e-14)
    outside = sp.csr_matrix(np.eye(K.shape[0]) + np.eye(K.shape[0], k=K.shape[0] - 1))
    sparse_k = sp.csr_matrix(np.diag(np.arange(1.0, K.shape[0] + 1)))
    np.testing.assert_allclose(stability.shifted_pencil(sparse_k, outside, 2.0).toarray(),
                               (sparse_k - 2.0 * outside).toarray())  # M outside K: difference


def test_views_buckling_shares_the_prestress_and_gives_the_same_load():
    """The class views of one path share its tangent: one prestress solve, the same loads."""
    column = EulerColumn(70)
    state = np.zeros(column.size)
    calls = []
    original = column.load_derivative

    def counted(x, s):
        calls.append(s)
        return original(x, s)

    column.load_derivative = counted
    predict = stability.views_buckling()
    first = predict(column, state, 0.0).load_parameter
    second = predict(column, state, 0.0).load_parameter
    assert len(calls) == 1
    assert first == second == pytest.approx(stability.linear_buckling(column, state, 0.0)
                                            .load_parameter, rel=1e-12)
