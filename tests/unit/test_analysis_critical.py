"""The critical-point stage on toy problems with known answers (lce_cli.analysis.critical).

Toy: a path coordinate u0 = s and, per parity class i, a mode whose stiffness along the path is
k_i - p_i u0 - q_i u0^2.  Class i is critical where that vanishes (a quadratic's root), while
linearised buckling about s = 0 predicts k_i / p_i: with q_i > 0 the prediction is late, so the
stage must find the earlier crossing by its verification step.
"""

import math

import numpy as np
import pytest
import scipy.sparse as sp

from lce_cli.analysis.critical import PathStability, first_critical, locate_crossing
from lce_cli.solver.continuation import load_control
from lce_cli.solver.newton import newton
from lce_cli.solver.stability import linear_buckling, lowest_eigenpairs


class Path:
    size = 1

    def residual(self, state, s):
        return np.array([state[0] - s])

    def tangent(self, state, s):
        return sp.csr_matrix([[1.0]])

    def load_derivative(self, state, s):
        return np.array([-1.0])

    def mass(self):
        return sp.csr_matrix([[1.0]])

    def initial_state(self):
        return np.zeros(1)


class ClassView(Path):
    """The path's problem with class i's stability pencil (two dofs: a stiffer partner mode
    keeps the eigenproblem non-trivial)."""

    def __init__(self, k, p, q):
        self.k, self.p, self.q = k, p, q

    def stability_tangent(self, state, s):
        u0 = state[0]
        return sp.csr_matrix(np.diag([self.k - self.p * u0 - self.q * u0**2, 10.0 + u0]))

    def stability_mass(self):
        return sp.identity(2, format="csr")


def root(k, p, q):
    if q == 0:
        return k / p if p > 0 else math.inf
    disc = p * p + 4 * q * k
    return (-p + math.sqrt(disc)) / (2 * q)


def _stage(classes):
    path = Path()
    views = {label: ClassView(*kpq) for label, kpq in classes.items()}

    def solve(state, s_from, s_to):
        return load_control(path, state, s_from, s_to, initial_step=s_to - s_from or 1.0,
                            min_step=1e-6, keep_states=False).final_state

    def lowest(K, M, shift, start=None):
        values, vectors = lowest_eigenpairs(K, M, 1, shift)
        return float(values[0]), vectors[:, 0]

    return PathStability(path, views, solve, lambda x, s: newton(path, x, s).state, lowest,
                         lambda view, x, s: linear_buckling(view, x, s).load_parameter)


def test_first_crossing_over_classes_with_a_late_linear_prediction():
    classes = {"a": (1.0, 1.0, 0.0), "b": (2.0, 1.0, 1.5), "tension": (1.0, -1.0, 0.0)}
    result = first_critical(_stage(classes), s_max=3.0, tolerance=1e-10)
    expected = min(root(*kpq) for kpq in classes.values())  # b: 0.8685
    assert result.label == "b"
    assert result.load_parameter == pytest.approx(expected, abs=1e-8)
    assert result.classes["a"].eigenvalue_at_critical > 0
    assert result.classes["tension"].predicted == math.inf
    assert result.classes["b"].predicted == pytest.approx(2.0, rel=1e-6)  # linear: k/p


def test_prediction_in_range_is_refined_by_the_secant():
    classes = {"a": (1.0, 1.0, 0.2), "b": (3.0, 1.0, 0.0)}
    stage = _stage(classes)
    result = first_critical(stage, s_max=3.0, tolerance=1e-10)
    assert result.label == "a"
    assert result.load_parameter == pytest.approx(root(1.0, 1.0, 0.2), abs=1e-8)


def test_no_instability_is_an_answer():
    classes = {"a": (1.0, 1.0, 0.0), "tension": (1.0, -1.0, 0.0)}
    result = first_critical(_stage(classes), s_max=0.5, tolerance=1e-10)
    assert not result.found and result.label is None
    assert result.classes["a"].eigenvalue_at_critical == pytest.approx(0.5, rel=1e-8)


def test_rigid_mode_at_reference_is_an_error():
    from lce_cli.solver.errors import SolverError

    with pytest.raises(SolverError, match="rigid-body mode"):
        first_critical(_stage({"free": (0.0, 1.0, 0.0)}), s_max=1.0, tolerance=1e-8)


@pytest.mark.parametrize("function, bracket, expected", [
    (lambda s: s**3 - 2.0, (0.0, 3.0), 2.0 ** (1 / 3)),
    (lambda s: math.exp(s) - 5.0, (0.0, 4.0), math.log(5.0)),
    (lambda s: math.tanh(20 * (s - 0.3)), (0.0, 1.0), 0.3),
])
def test_locate_crossing_scalar(function, bracket, expected):
    calls = []

    def evaluate(s, start):
        calls.append(s)
        return function(s), s

    a, b = bracket
    s, f, _ = locate_crossing(evaluate, (a, function(a), a), (b, function(b), b), 1e-12)
    assert s == pytest.approx(expected, abs=1e-9)
    assert len(calls) < 40


def test_a_later_candidate_that_never_crosses_is_searched_only_near_the_first_crossing():
    """Class 'stiffening' is predicted at 1.2 (inside 1.5 times class 'a''s crossing at 1, so
    it is refined), but its stiffness 1.2 - s + 0.5 s^2 never vanishes.  Expected: 'a' at
    s = 1; the search of 'stiffening' stops at 1.5 (under 20 path solves), where walking
    on to s_max = 3 in 3 % steps took 52."""
    classes = {"a": (1.0, 1.0, 0.0), "stiffening": (1.2, 1.0, -0.5)}
    result = first_critical(_stage(classes), s_max=3.0, tolerance=1e-10)
    assert result.label == "a"
    assert result.load_parameter == pytest.approx(1.0, abs=1e-8)
    assert math.isinf(result.classes["stiffening"].crossing)
    assert result.solves <= 20


def test_a_first_candidate_whose_secant_strays_waits_for_the_others():
    """Class 'stiff' is predicted first (s = 1) but its stiffness 1 - s + 0.6 s^2 never
    vanishes; class 'b' crosses at 1.1 and its secant finds it.  Expected: 'b' at 1.1, 'stiff'
    judged at that crossing by the verification (positive there), in under 20 path solves;
    walking 'stiff' to s_max = 3 first took about 70."""
    classes = {"stiff": (1.0, 1.0, -0.6), "b": (1.1, 1.0, 0.0)}
    result = first_critical(_stage(classes), s_max=3.0, tolerance=1e-10)
    assert result.label == "b"
    assert result.load_parameter == pytest.approx(1.1, abs=1e-8)
    assert result.classes["stiff"].eigenvalue_at_critical > 0
    assert result.solves <= 20



def test_quadratic_crossing_is_the_zero_of_the_quadratic_through_its_data():
    """mu(s) = mu0 + slope s + c s^2 through (s1, mu1): exact on a quadratic, the zero
    nearest s1, None without a real zero in range or without a slope."""
    from lce_cli.analysis.critical import quadratic_crossing

    def mu(s):
        return 2.0 - 3.0 * s + 0.5 * s * s  # zeros 3 -+ sqrt(5): 0.7639, 5.2361

    assert quadratic_crossing(2.0, -3.0, 0.9, mu(0.9), 10.0) == pytest.approx(3 - math.sqrt(5))
    assert quadratic_crossing(2.0, -3.0, 5.0, mu(5.0), 10.0) == pytest.approx(3 + math.sqrt(5))
    assert quadratic_crossing(2.0, -3.0, 0.9, mu(0.9), 0.5) is None  # both zeros beyond s_max
    assert quadratic_crossing(2.0, -1.0, 0.5, 1.5, 10.0) == pytest.approx(2.0)  # a line
    assert quadratic_crossing(2.0, math.nan, 0.5, 1.0, 10.0) is None
    assert quadratic_crossing(2.0, 1.0, 0.5, 3.0, 10.0) is None  # rising: no zero ahead


def test_a_started_secant_finds_the_same_crossing_with_fewer_solves():
    """``starts`` (a coarser mesh's crossing) starts a class's secant there: on the toy, whose
    mu(s) is quadratic, the quadratic first trial (mu0, the prediction's slope v0^T K_sigma v0,
    the start) is exact, so the search needs fewer path solves than from the prediction and
    ends at the same crossing."""
    classes = {"b": (2.0, 1.0, 1.5)}
    exact = root(*classes["b"])

    def staged():
        stage = _stage(classes)
        stage._linear_buckling = lambda view, x, s: linear_buckling(
            view, x, s, start=np.array([1.0, 0.0]))  # the lowest mode at s = 0
        return stage

    from_prediction = staged()
    plain = first_critical(from_prediction, s_max=3.0, tolerance=1e-8)
    from_start = staged()
    started = first_critical(from_start, s_max=3.0, tolerance=1e-8,
                             starts={"b": 1.02 * exact})
    assert from_start.slopes["b"] == pytest.approx(-classes["b"][1], rel=1e-6)  # d mu/ds at 0
    assert started.load_parameter == pytest.approx(exact, abs=1e-8)
    assert plain.load_parameter == pytest.approx(exact, abs=1e-8)
    assert started.solves < plain.solves
