"""The assembled consistent tangent of every kinematics and material against central finite
differences of the assembled residual, on small distorted meshes at a random state."""

import numpy as np
import pytest
from skfem import MeshHex, MeshQuad

from lce_cli.forms.mixed import MixedAssembler
from lce_cli.material.thermo import ThermalLoad
from lce_cli.model import Constraints, FEProblem, Region


def _distorted(mesh, amplitude, seed=0):
    rng = np.random.default_rng(seed)
    p = mesh.p.copy()
    interior = np.all((p > p.min(axis=1, keepdims=True) + 1e-12)
                      & (p < p.max(axis=1, keepdims=True) - 1e-12), axis=0)
    p[:, ~interior] += 0.0
    p[:, interior] += amplitude * rng.uniform(-1, 1, size=(p.shape[0], interior.sum()))
    return type(mesh)(p, mesh.t)


def _problem(kinematics, director, convention, film, order=2, displacement_only=False):
    if kinematics == "3d":
        mesh = _distorted(MeshHex.init_tensor(*(np.linspace(0, 1, 3),) * 3), 0.1)
    else:
        mesh = _distorted(MeshQuad.init_tensor(np.linspace(0, 1, 4), np.linspace(0, 1, 3)), 0.08)
    assembler = MixedAssembler(mesh, kinematics, order=order, displacement_only=displacement_only)
    load = ThermalLoad(0.26, 0.5, 80.5, 52.4, 80.5, tuple(director), convention)
    ne = mesh.nelements
    half = np.arange(ne) < ne // 2
    inv_bulk = 0.0 if not displacement_only else 1 / 50.0
    regions = [Region("lce", np.flatnonzero(half), 1.0, inv_bulk, True)]
    if film:
        regions.append(Region("film", np.flatnonzero(~half), 30.0, 1 / 80.0, False))
    else:
        regions.append(Region("lce2", np.flatnonzero(~half), 1.0, inv_bulk, True))
    dim = assembler.dim
    fixed = np.flatnonzero(np.isclose(assembler.basis.doflocs[0], 0.0))
    fixed = (dim * fixed[:, None] + np.arange(dim)).ravel()
    return FEProblem(assembler, regions, load, Constraints(assembler.n_u, fixed))


CASES = [
    ("3d", (0.3, 0.2, 1.0), "multiplicative", False),
    ("3d", (1.0, 0.0, 0.0), "additive", True),
    ("plane_strain", (1.0, 0.0, 0.0), "multiplicative", True),
    ("plane_strain", (0.6, 0.8, 0.0), "additive", False),
    ("generalized_plane_strain", (1.0, 0.0, 0.0), "multiplicative", True),
    ("plane_stress", (0.0, 0.0, 1.0), "multiplicative", False),
    ("plane_stress", (1.0, 0.0, 0.0), "additive", False),
]


@pytest.mark.parametrize("kinematics,director,convention,film", CASES)
def test_tangent_matches_finite_differences(kinematics, director, convention, film):
    problem = _problem(kinematics, director, convention, film)
    rng = np.random.default_rng(3)
    state = 0.03 * rng.standard_normal(problem.size)
    load_parameter = 0.6
    K = problem.tangent(state, load_parameter).toarray()
    assert np.allclose(K, K.T, atol=1e-12 * np.abs(K).max()), "tangent must be symmetric"
    step = 1e-6
    K_fd = np.empty_like(K)
    for j in range(problem.size):
        e = np.zeros(problem.size)
        e[j] = step
        K_fd[:, j] = (problem.residual(state + e, load_parameter)
                      - problem.residual(state - e, load_parameter)) / (2 * step)
    # central differences are O(step^2) ~ 1e-12 relative; round-off ~ 1e-10 / step
    assert np.abs(K - K_fd).max() <= 1e-7 * np.abs(K).max()


@pytest.mark.parametrize("kinematics", ["3d", "plane_strain"])
def test_residual_is_gradient_of_energy(kinematics):
    problem = _problem(kinematics, (1.0, 0.0, 0.0), "multiplicative", True)
    rng = np.random.default_rng(4)
    state = 0.03 * rng.standard_normal(problem.size)
    R = problem.residual(state, 0.4)
    step = 1e-6
    for j in rng.choice(problem.size, 8, replace=False):
        e = np.zeros(problem.size)
        e[j] = step
        dE = (problem.energy(state + e, 0.4) - problem.energy(state - e, 0.4)) / (2 * step)
        assert np.isclose(dE, R[j], atol=1e-8 * np.abs(R).max())


def test_displacement_only_tangent_matches_finite_differences():
    problem = _problem("plane_strain", (1.0, 0.0, 0.0), "multiplicative", False, order=1,
                       displacement_only=True)
    rng = np.random.default_rng(5)
    state = 0.03 * rng.standard_normal(problem.size)
    K = problem.tangent(state, 0.5).toarray()
    K_fd = np.empty_like(K)
    for j in range(problem.size):
        e = np.zeros(problem.size)
        e[j] = 1e-6
        K_fd[:, j] = (problem.residual(state + e, 0.5) - problem.residual(state - e, 0.5)) / 2e-6
    assert np.abs(K - K_fd).max() <= 1e-7 * np.abs(K).max()


def test_load_derivative_matches_finite_difference():
    problem = _problem("3d", (0.3, 0.2, 1.0), "additive", False)
    state = 0.01 * np.random.default_rng(6).standard_normal(problem.size)
    d = problem.load_derivative(state, 0.3)
    h = 1e-4
    fd = (problem.residual(state, 0.3 + h) - problem.residual(state, 0.3 - h)) / (2 * h)
    assert np.allclose(d, fd, atol=1e-6 * np.abs(d).max())
