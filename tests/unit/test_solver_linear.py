"""lce_cli.solver.linear: both backends give the same answers; singular matrices raise."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from lce_cli.solver import linear
from lce_cli.solver.errors import LinearSolverError

BACKENDS = ["scipy"] + (["pardiso"] if linear.pardiso_available() else [])


def laplacian_2d(n: int) -> sp.csr_matrix:
    one_d = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(n, n))
    return sp.csr_matrix(sp.kron(sp.eye(n), one_d) + sp.kron(one_d, sp.eye(n)))


def saddle_point(n_u: int = 30, n_p: int = 8, seed: int = 0) -> sp.csr_matrix:
    """[[K, B^T], [B, 0]] with K SPD and B full rank: symmetric indefinite, like u-p tangents."""
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((n_u, n_u))
    stiffness = a @ a.T + n_u * np.eye(n_u)
    constraint = rng.standard_normal((n_p, n_u)) * 1e-3  # badly scaled, like SI-unit FE blocks
    return sp.csr_matrix(np.block([[stiffness, constraint.T],
                                   [constraint, np.zeros((n_p, n_p))]]))


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("matrix", [laplacian_2d(20), saddle_point()], ids=["laplace", "saddle"])
def test_solution_matches_dense(backend, matrix):
    rng = np.random.default_rng(1)
    rhs = rng.standard_normal((matrix.shape[0], 3))
    solve = linear.factorize(matrix, backend=backend)
    expected = np.linalg.solve(matrix.toarray(), rhs)
    np.testing.assert_allclose(solve(rhs), expected, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(solve(rhs[:, 0]), expected[:, 0], rtol=1e-10, atol=1e-12)


@pytest.mark.skipif(not linear.pardiso_available(), reason="pypardiso not importable")
def test_backends_agree_and_env_var_forces(monkeypatch):
    matrix = saddle_point(60, 12, seed=3)
    rhs = np.random.default_rng(2).standard_normal(matrix.shape[0])
    monkeypatch.setenv(linear.ENV_VARIABLE, "scipy")
    assert linear.solver_name() == "scipy"
    x_scipy = linear.factorize(matrix)(rhs)
    monkeypatch.setenv(linear.ENV_VARIABLE, "pardiso")
    assert linear.solver_name() == "pardiso"
    solve = linear.factorize(matrix)
    assert solve.backend == "pardiso"
    x_pardiso = solve(rhs)
    assert np.linalg.norm(x_pardiso - x_scipy) <= 1e-10 * np.linalg.norm(x_scipy)


def test_independent_factorizations_do_not_interfere():
    """pypardiso caches one matrix per instance: two live factorizations must stay distinct."""
    first, second = laplacian_2d(10), laplacian_2d(10) * 3.0
    solve_first, solve_second = linear.factorize(first), linear.factorize(second)
    rhs = np.ones(first.shape[0])
    np.testing.assert_allclose(solve_first(rhs), 3.0 * solve_second(rhs), rtol=1e-12)
    np.testing.assert_allclose(first @ solve_first(rhs), rhs, atol=1e-10)


def test_copy_protects_factorization():
    matrix = laplacian_2d(6)
    solve = linear.factorize(matrix)
    expected = solve(np.ones(36))
    matrix.data[:] *= 2.0
    np.testing.assert_allclose(solve(np.ones(36)), expected)


@pytest.mark.parametrize("backend", BACKENDS)
def test_singular_raises(backend):
    exactly_singular = np.array([[1.0, 2.0], [2.0, 4.0]])
    nearly_singular = np.array([[1.0, 2.0], [2.0, 4.0 + 1e-15]])
    one_d_neumann = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(50, 50)).tolil()
    one_d_neumann[0, 0] = one_d_neumann[-1, -1] = 1.0  # constant vector in the kernel
    for matrix in (exactly_singular, nearly_singular, one_d_neumann):
        with pytest.raises(LinearSolverError):
            linear.factorize(matrix, backend=backend)(np.ones(matrix.shape[0]))
    with pytest.raises(LinearSolverError):
        linear.factorize(sp.csr_matrix((3, 3)), backend=backend)


def test_bad_backend_name():
    with pytest.raises(ValueError):
        linear.solver_name("mumps")


def test_preferred_backend_applies_inside_the_block_only(monkeypatch):
    monkeypatch.delenv(linear.ENV_VARIABLE, raising=False)
    assert linear.solver_name(size=100) == "scipy"  # auto: small -> SuperLU
    expected = "pardiso" if linear.pardiso_available() else "scipy"
    with linear.preferred_backend("pardiso"):
        assert linear.solver_name(size=100) == expected
        with linear.preferred_backend("scipy"):
            assert linear.solver_name(size=10**6) == "scipy"
        assert linear.factorize(laplacian_2d(5)).backend == expected
    assert linear.solver_name(size=100) == "scipy"
    with linear.preferred_backend("auto"):
        assert linear.solver_name(size=100) == "scipy"
    monkeypatch.setenv(linear.ENV_VARIABLE, "scipy")  # the environment overrides the case
    with linear.preferred_backend("pardiso"):
        assert linear.solver_name(size=100) == "scipy"
    with pytest.raises(ValueError, match="unknown linear solver 'mumps'"):
        with linear.preferred_backend("mumps"):
            pass


def test_preferred_pardiso_without_mkl_falls_back_with_a_warning(monkeypatch):
    monkeypatch.delenv(linear.ENV_VARIABLE, raising=False)
    monkeypatch.setattr(linear, "_PARDISO_AVAILABLE", False)
    monkeypatch.setattr(linear, "_fallback_warned", False)
    with pytest.warns(RuntimeWarning, match="pypardiso is not available"):
        with linear.preferred_backend("pardiso"):
            assert linear.solver_name(size=10**6) == "scipy"


@pytest.mark.skipif(not linear.pardiso_available(), reason="pypardiso not importable")
def test_direct_pardiso_lu_matches_pypardiso():
    """The ctypes LU route (mtype 11, phases 11/22/33 by hand) returns what pypardiso's own
    PyPardisoSolver.solve returns, for 1 and k right-hand sides."""
    matrix = saddle_point(80, 10, seed=5)
    scaled, _, _ = linear._equilibrate(linear._as_square_csr(matrix))
    solver = linear._new_pardiso_solver()
    solver.factorize(scaled)
    rhs = (np.ones(scaled.shape[0]), np.arange(2.0 * scaled.shape[0]).reshape(-1, 2))
    reference = [np.asarray(solver.solve(scaled, b)).reshape(b.shape) for b in rhs]
    linear._free(solver)
    direct = linear._lu_pardiso(scaled)
    for b, expected in zip(rhs, reference, strict=True):
        np.testing.assert_allclose(direct(b), expected, rtol=1e-12)


def saddle_with_spectrum(n_u: int, n_p: int, negative: int, seed: int = 7) -> sp.csr_matrix:
    """[[A, B^T], [B, 0]], A with ``negative`` eigenvalues ~ -1e14 and the rest 1e9..1e12 (a
    film mode far below a soft positive spectrum), B full rank and badly scaled."""
    rng = np.random.default_rng(seed)
    q, _ = np.linalg.qr(rng.standard_normal((n_u, n_u)))
    values = np.concatenate([-np.logspace(14, 15, negative), np.logspace(9, 12, n_u - negative)])
    A = (q * values) @ q.T
    B = rng.standard_normal((n_p, n_u)) * 1e-3
    return sp.csr_matrix(np.block([[A, B.T], [B, np.zeros((n_p, n_p))]]))


@pytest.mark.parametrize("negative", [0, 1, 3])
@pytest.mark.parametrize("pardiso", [False] + ([True] if linear.pardiso_available() else []))
def test_inertia_counts_the_constrained_negative_directions(monkeypatch, negative, pardiso):
    """Sylvester: inertia([[A, B^T], [B, 0]]) = inertia(A on ker B) + (n_p, n_p) split, i.e.
    negatives = n_p + negative eigenvalues of A on the kernel (here A's own, being far from
    the coupling's scale).  PARDISO's LDL^T (where installed) and the dense fallback agree."""
    monkeypatch.setattr(linear, "_PARDISO_AVAILABLE", pardiso)
    positive, negatives, perturbed = linear.inertia(saddle_with_spectrum(60, 12, negative))
    assert (positive, negatives) == (60 - negative, 12 + negative)
    assert perturbed == 0


def test_inertia_sees_a_mode_the_shift_invert_lanczos_misses():
    from lce_cli.solver.stability import lowest_eigenpairs

    matrix = saddle_with_spectrum(80, 10, 1)
    mass = sp.block_diag([sp.eye(80), sp.csr_matrix((10, 10))], format="csr")
    values, _ = lowest_eigenpairs(matrix, mass, 1, shift=0.0)
    assert values[0] > 0  # the value nearest the shift, not the lowest (documented limitation)
    assert linear.inertia(matrix)[1] == 10 + 1


def _perturbed_inverse(matrix: np.ndarray, size: float, rank: int = 2, seed: int = 3):
    """x -> (A + E)^-1 x with E a symmetric rank-``rank`` error of norm ``size`` times A's
    smallest singular value, so ||I - A (A + E)^-1|| ~ ``size``: what a factorization with
    perturbed pivots applies."""
    rng = np.random.default_rng(seed)
    vectors, _ = np.linalg.qr(rng.standard_normal((matrix.shape[0], rank)))
    error = size * np.linalg.svd(matrix, compute_uv=False).min() * (vectors @ vectors.T)
    perturbed = np.linalg.inv(matrix + error)
    return lambda rhs: perturbed @ rhs


@pytest.mark.parametrize("matrix", [laplacian_2d(8), saddle_point()], ids=["laplace", "saddle"])
def test_refinement_removes_a_perturbed_pivot_error(matrix):
    """A low-rank error of the factorization (||I - A P^-1|| ~ 1e-3): each refinement step
    gains about that factor, so the relative residual reaches the target in a few steps, and the
    solution is A's to the conditioning's accuracy."""
    dense = matrix.toarray()
    rhs = np.random.default_rng(2).standard_normal(dense.shape[0])
    approximate = _perturbed_inverse(dense, 1e-3)
    first = np.linalg.norm(rhs - dense @ approximate(rhs)) / np.linalg.norm(rhs)
    assert first > 1e-9  # the unrefined solve misses the target
    x, relative = linear.refine_solution(lambda v: dense @ v, approximate, rhs, target=1e-11)
    assert relative <= 1e-11
    assert relative == pytest.approx(np.linalg.norm(rhs - dense @ x) / np.linalg.norm(rhs))
    expected = np.linalg.solve(dense, rhs)
    assert np.linalg.norm(x - expected) <= 1e-10 * np.linalg.cond(dense) * np.linalg.norm(
        expected)


def test_refinement_stops_where_it_stops_gaining():
    """An approximation too poor to contract (P^-1 = 3 A^-1: I - A P^-1 = -2 I): refinement
    returns the best iterate it had, with its true residual, instead of running on."""
    dense = laplacian_2d(6).toarray()
    rhs = np.random.default_rng(4).standard_normal(dense.shape[0])
    inverse = np.linalg.inv(dense)

    def approximate(v):
        return 3.0 * (inverse @ v)

    calls = []

    def apply(v):
        calls.append(1)
        return dense @ v

    x, relative = linear.refine_solution(apply, approximate, rhs, target=1e-14, steps=20)
    assert len(calls) == 2  # the first solve and one correction, which doubled the residual
    assert relative == pytest.approx(np.linalg.norm(rhs - dense @ x) / np.linalg.norm(rhs))
    assert relative == pytest.approx(2.0, rel=1e-9)  # ||b - A (3 A^-1 b)|| = 2 ||b||
