"""lowest_eigenpairs when shift-invert Lanczos does not converge: it must fall back (a moved
shift with a wider Krylov space, then the dense pencil) and, when nothing is left, raise a
SolverError that says what failed, never ARPACK's own ArpackNoConvergence.

Expected values: the dense generalized eigenvalues of the same pencil (scipy.linalg.eigh),
an independent route."""

import numpy as np
import pytest
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from lce_cli.solver import stability
from lce_cli.solver.errors import SolverError


def _pencil(size=120, seed=3):
    """A symmetric positive definite K (a 1D Laplacian plus a random diagonal) and an SPD M."""
    rng = np.random.default_rng(seed)
    main = 2.0 + rng.uniform(0.0, 1.0, size)
    K = sp.diags([main, -np.ones(size - 1), -np.ones(size - 1)], [0, -1, 1], format="csr")
    M = sp.diags(rng.uniform(0.5, 1.5, size), format="csr")
    return K, M


def _expected(K, M, count):
    return la.eigh(K.toarray(), M.toarray(), eigvals_only=True)[:count]


def _failing_eigsh(fail_when):
    real = spla.eigsh
    calls = []

    def eigsh(*args, **kwargs):
        calls.append(kwargs)
        if fail_when(kwargs):
            raise spla.ArpackNoConvergence("forced by the test", np.zeros(0), np.zeros((0, 0)))
        return real(*args, **kwargs)

    return eigsh, calls


def test_a_moved_shift_recovers_the_lowest_eigenvalues(monkeypatch):
    K, M = _pencil()
    eigsh, calls = _failing_eigsh(lambda kwargs: "ncv" not in kwargs)  # only the first try
    monkeypatch.setattr(stability.spla, "eigsh", eigsh)
    values, vectors = stability.lowest_eigenpairs(K, M, 3)
    assert len(calls) == 2 and calls[1]["sigma"] < calls[0]["sigma"]
    assert np.allclose(values, _expected(K, M, 3), rtol=1e-9)
    residual = K @ vectors - (M @ vectors) * values
    assert np.abs(residual).max() < 1e-8 * np.abs(K @ vectors).max()


def test_dense_fallback_when_lanczos_never_converges(monkeypatch):
    K, M = _pencil()
    eigsh, calls = _failing_eigsh(lambda kwargs: True)
    monkeypatch.setattr(stability.spla, "eigsh", eigsh)
    values, _ = stability.lowest_eigenpairs(K, M, 2)
    assert len(calls) == 2
    assert np.allclose(values, _expected(K, M, 2), rtol=1e-10)


def test_clear_solver_error_beyond_the_dense_limit(monkeypatch):
    K, M = _pencil()
    K = K - 2.5 * M  # some eigenvalues negative: the message reports the inertia
    eigsh, _ = _failing_eigsh(lambda kwargs: True)
    monkeypatch.setattr(stability.spla, "eigsh", eigsh)
    monkeypatch.setattr(stability, "_DENSE_FALLBACK_LIMIT", 50)
    with pytest.raises(SolverError, match="did not converge on 120 unknowns") as error:
        stability.lowest_eigenpairs(K, M, 1, shift=0.0)
    assert not isinstance(error.value, spla.ArpackNoConvergence)
    negative = int(np.sum(_expected(K, M, 120) < 0))
    assert negative > 0
    if stability.linear.inertia(K) is not None:
        assert f"{negative} negative pivots" in str(error.value)
