"""The symmetric indefinite LDL^T of lce_cli.solver.linear on real u-p tangents.

Expected values come from independent routes: the general LU (SuperLU / PARDISO mtype 11), a
dense solve, and the dense eigenvalues (numpy ``eigvalsh``) for every inertia count.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from lce_cli.config import load_case
from lce_cli.scenes import microvalve
from lce_cli.solver import linear
from lce_cli.solver.errors import LinearSolverError
from lce_cli.solver.newton import newton

PARDISO = pytest.mark.skipif(not linear.pardiso_available(), reason="pypardiso not importable")
BACKENDS = ["scipy"] + (["pardiso"] if linear.pardiso_available() else [])


@pytest.fixture(scope="module")
def beam():
    """The 3D microvalve at refinement 1 (1223 unknowns, mixed Q2/P1disc: displacements and
    element pressures, symmetric indefinite) and its tangent, mass and spectrum at s = 0.5."""
    case = load_case({"scene": "microvalve", "mesh": {"refinement": 1}})
    problem = microvalve.build(case).problem
    state = problem.initial_state()
    tangent = sp.csr_matrix(problem.tangent(state, 0.5))
    eigenvalues = np.linalg.eigvalsh(tangent.toarray())
    return problem, state, tangent, eigenvalues


def test_the_model_tangent_is_a_symmetric_saddle_point(beam):
    problem, _, tangent, eigenvalues = beam
    assert abs(tangent - tangent.T).max() <= 1e-12 * abs(tangent).max()
    n_p = problem.assembler.n_p
    # the pressures' negative directions, plus the coarse beam's buckled ones at s = 0.5
    assert n_p > 0 and np.sum(eigenvalues < 0) >= n_p


@pytest.mark.parametrize("backend", BACKENDS)
def test_ldlt_and_lu_give_the_same_solution(beam, backend):
    _, _, tangent, _ = beam
    rhs = np.random.default_rng(3).standard_normal((tangent.shape[0], 2))
    ldlt = linear.factorize(tangent, backend=backend)
    lu = linear.factorize(tangent, backend=backend, symmetric=False)
    assert ldlt.symmetric and not lu.symmetric
    expected = np.linalg.solve(tangent.toarray(), rhs)
    scale = np.linalg.norm(expected)
    for solve in (ldlt, lu):
        assert np.linalg.norm(solve(rhs) - expected) <= 1e-9 * scale
    assert np.linalg.norm(ldlt(rhs) - lu(rhs)) <= 1e-9 * scale
    assert np.linalg.norm(ldlt(rhs[:, 1]) - lu(rhs[:, 1])) <= 1e-9 * scale


def _shifts(eigenvalues: np.ndarray, picks) -> list[tuple[float, int]]:
    """Shifts midway between consecutive eigenvalues, each with its exact negative count."""
    return [(0.5 * (eigenvalues[k - 1] + eigenvalues[k]), k) for k in picks]


@pytest.mark.parametrize("pardiso", [False] + ([True] if linear.pardiso_available() else []))
def test_inertia_counts_are_exact_against_eigvalsh(beam, monkeypatch, pardiso):
    """inertia(K - sigma I) for shifts between the pressures' negative eigenvalues and into the
    displacement spectrum: the counts equal the number of eigenvalues below sigma."""
    problem, _, tangent, eigenvalues = beam
    monkeypatch.setattr(linear, "_PARDISO_AVAILABLE", pardiso)
    n_p, size = problem.assembler.n_p, tangent.shape[0]
    identity = sp.identity(size, format="csr")
    for sigma, below in _shifts(eigenvalues, (n_p // 2, n_p, n_p + 1, n_p + 7)):
        positive, negative, perturbed = linear.inertia(tangent - sigma * identity)
        assert (positive, negative, perturbed) == (size - below, below, 0), sigma


@pytest.mark.parametrize("backend", BACKENDS)
def test_the_factorization_carries_the_same_inertia(beam, backend):
    problem, _, tangent, eigenvalues = beam
    sigma, below = _shifts(eigenvalues, (problem.assembler.n_p + 3,))[0]
    shifted = tangent - sigma * sp.identity(tangent.shape[0], format="csr")
    solve = linear.factorize(shifted, backend=backend)
    assert solve.inertia == (tangent.shape[0] - below, below, 0)
    # free only where the factorization is an LDL^T; SuperLU's comes from a dense LDL^T
    assert solve.ldlt_inertia == (solve.inertia if backend == "pardiso" else None)
    assert linear.factorize(shifted, backend=backend, symmetric=False).inertia is None


@PARDISO
def test_a_reused_analysis_gives_the_fresh_answers(beam):
    """Phase 22 under the analysis of another matrix with the same pattern: the same solution
    (to round-off) and the same inertia as a factorization with its own analysis."""
    problem, state, tangent, _ = beam
    other = problem.tangent(state, 0.9)
    rhs = np.random.default_rng(4).standard_normal(tangent.shape[0])
    linear.clear_cache()
    fresh = linear.factorize(tangent, backend="pardiso")
    expected, counts = fresh(rhs), fresh.inertia
    del fresh
    linear.clear_cache()
    linear.factorize(other, backend="pardiso")  # the pattern is analysed with other values
    before = dict(linear.STATS)
    reused = linear.factorize(tangent, backend="pardiso")
    assert linear.STATS["analyses"] == before["analyses"]
    assert linear.STATS["analysis_reuses"] == before["analysis_reuses"] + 1
    assert reused.inertia == counts
    np.testing.assert_allclose(reused(rhs), expected, rtol=0, atol=1e-10 * np.abs(expected).max())
    assert linear.inertia(tangent) == counts
    assert linear.STATS["analyses"] == before["analyses"]


@PARDISO
def test_many_live_factorizations_of_one_pattern_stay_distinct(beam):
    """More live factorizations of one pattern than a handle has factor slots: each keeps its
    own factor (the old and new Newton tangents, a bordered solve beside an eigen-solve)."""
    _, _, tangent, _ = beam
    rhs = np.ones(tangent.shape[0])
    base = linear.factorize(tangent, backend="pardiso")(rhs)
    factors = [(k, linear.factorize(k * tangent, backend="pardiso"))
               for k in range(1, linear._MAX_FACTORS + 3)]
    for k, solve in factors:
        np.testing.assert_allclose(k * solve(rhs), base, rtol=1e-10, atol=1e-14)


@PARDISO
def test_without_matching_the_pressure_pivots_are_perturbed():
    """Why weighted matching and scaling are on: PARDISO's mtype -2 without them perturbs zero
    pressure pivots of the default 3D microvalve's tangent (8431 unknowns: 96 of them, and the
    negative count is then wrong), with them it perturbs none."""
    case = load_case({"scene": "microvalve", "mesh": {"refinement": 2}})
    problem = microvalve.build(case).problem
    tangent = problem.tangent(problem.initial_state(), 0.5)
    csr = linear._as_square_csr(tangent)
    pattern, _, upper = linear._symmetric_parts(csr)
    counts = {}
    for matching in (0, 1):
        handle = linear._Pardiso(-2, pattern.size, pattern.upper_ia, pattern.upper_ja, 1)
        handle.iparm[10] = handle.iparm[12] = matching
        handle.analyse(upper)
        counts[matching] = handle.factor(upper)[1][2]
    assert counts[0] > 0 and counts[1] == 0


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_singular_saddle_point_is_refused_and_its_inertia_flagged(backend):
    """[[K, B^T], [B, 0]] with two equal rows of B: singular.  factorize raises on both
    backends (PARDISO: perturbed pivots, judged by SuperLU); inertia reports perturbed > 0."""
    rng = np.random.default_rng(8)
    a = rng.standard_normal((30, 30))
    B = rng.standard_normal((6, 30)) * 1e-3
    B[5] = B[4]
    matrix = sp.csr_matrix(np.block([[a @ a.T + 30 * np.eye(30), B.T],
                                     [B, np.zeros((6, 6))]]))
    with pytest.raises(LinearSolverError):
        linear.factorize(matrix, backend=backend)
    positive, negative, perturbed = linear.inertia(matrix)
    assert perturbed >= 1 and positive + negative == 36
    assert 5 <= negative <= 6  # five independent constraints, the sixth pivot's sign unknown


@PARDISO
def test_a_perturbed_pivot_under_a_reused_analysis_earns_a_fresh_analysis():
    """Same pattern, first regular then singular values: the singular one is re-analysed on its
    own values before it is judged (and still refused)."""
    rng = np.random.default_rng(9)
    a = rng.standard_normal((30, 30))
    B = rng.standard_normal((6, 30)) * 1e-3
    regular = np.block([[a @ a.T + 30 * np.eye(30), B.T], [B, np.zeros((6, 6))]])
    singular = regular.copy()
    singular[35, :30] = singular[34, :30]
    singular[:30, 35] = singular[:30, 34]
    linear.clear_cache()
    linear.factorize(sp.csr_matrix(regular), backend="pardiso")
    before = linear.STATS["analyses"]
    with pytest.raises(LinearSolverError):
        linear.factorize(sp.csr_matrix(singular), backend="pardiso")
    assert linear.STATS["analyses"] == before + 1


def test_an_unsymmetric_matrix_takes_the_lu_route():
    matrix = sp.csr_matrix(np.array([[4.0, 1.0, 0.0], [0.5, 3.0, 1.0], [0.0, 2.0, 5.0]]))
    solve = linear.factorize(matrix)
    assert not solve.symmetric and solve.inertia is None
    np.testing.assert_allclose(matrix @ solve(np.ones(3)), np.ones(3), rtol=1e-12)


def test_newton_reports_the_inertia_of_its_last_factorization(beam):
    problem, state, _, _ = beam
    result = newton(problem, state, 0.5, rtol=1e-10)
    assert result.converged
    if linear.solver_name(size=problem.size) == "pardiso":
        expected = linear.inertia(problem.tangent(result.state, 0.5))
        assert result.inertia == expected
    else:
        assert result.inertia is None


@PARDISO
def test_threads_sharing_a_pattern_get_their_own_answers(beam):
    """Two threads factorizing and solving matrices of one pattern at once (a sweep's dask
    workers may be threads; the cached handles are shared): each gets its own solution."""
    from concurrent.futures import ThreadPoolExecutor

    _, _, tangent, _ = beam
    rhs = np.ones(tangent.shape[0])
    expected = linear.factorize(tangent, backend="pardiso")(rhs)

    def work(k: float):
        return [k * linear.factorize(k * tangent, backend="pardiso")(rhs) for _ in range(5)]

    with ThreadPoolExecutor(2) as pool:
        for result in pool.map(work, (1.0, 2.0, 3.0, 4.0)):
            for x in result:
                np.testing.assert_allclose(x, expected, rtol=1e-10, atol=1e-14)


@PARDISO
def test_zero_pruned_variants_of_a_pattern_share_its_analysis(beam):
    """SciPy's sums drop exact zeros, so a path meets its tangent's pattern less a few entries
    (and, once, plus a few): each variant is factorized under the analysis of the pattern
    that contains it, with the same answers as its own dense solve."""
    _, _, tangent, _ = beam
    rng = np.random.default_rng(11)
    rhs = rng.standard_normal(tangent.shape[0])
    linear.clear_cache()
    linear.factorize(tangent, backend="pardiso")
    analyses = linear.STATS["analyses"]
    coo = sp.triu(tangent, k=1).tocoo()
    for _ in range(3):  # drop three symmetric pairs of off-diagonal entries
        pick = rng.choice(coo.nnz, 3, replace=False)
        lil = tangent.tolil()
        for i, j in zip(coo.row[pick], coo.col[pick], strict=True):
            lil[i, j] = lil[j, i] = 0.0
        variant = sp.csr_matrix(lil)
        variant.eliminate_zeros()  # the assembly's explicit zeros go too
        assert variant.nnz <= tangent.nnz - 6
        x = linear.factorize(variant, backend="pardiso")(rhs)
        expected = np.linalg.solve(variant.toarray(), rhs)
        np.testing.assert_allclose(x, expected, rtol=0, atol=1e-9 * np.abs(expected).max())
    assert linear.STATS["analyses"] == analyses
    # a variant with entries outside the pattern: one new (united) analysis, then shared
    extra = tangent.tolil()
    i, j = 0, tangent.shape[0] - 1
    assert j not in tangent.indices[tangent.indptr[i]:tangent.indptr[i + 1]]
    extra[i, j] = extra[j, i] = 1e-3 * abs(tangent).max()
    extra = sp.csr_matrix(extra)
    x = linear.factorize(extra, backend="pardiso")(rhs)
    expected = np.linalg.solve(extra.toarray(), rhs)
    np.testing.assert_allclose(x, expected, rtol=0, atol=1e-9 * np.abs(expected).max())
    assert linear.STATS["analyses"] == analyses + 1
    linear.factorize(tangent, backend="pardiso")
    assert linear.STATS["analyses"] == analyses + 1


@PARDISO
def test_another_matrix_of_the_same_size_keeps_a_pattern_of_its_own(beam):
    """A matrix that only shares the size and the entry count of a cached pattern (the
    bilayer's AS and SA class tangents) is not merged into it: their union is a denser
    matrix (49 % more entries there, twice the factor) that neither of them is.  Expected:
    its own analysis, an LDL^T the size of its own pattern's, and then its own variants
    reuse it while the first pattern's factorizations keep reusing theirs."""
    _, _, tangent, _ = beam
    n = tangent.shape[0]
    rhs = np.random.default_rng(5).standard_normal(n)
    permutation = np.random.default_rng(3).permutation(n)
    other = sp.csr_matrix(tangent[permutation][:, permutation])  # same size, same nnz
    other.sort_indices()
    linear.clear_cache()
    linear.factorize(tangent, backend="pardiso")
    first, _ = linear._pattern_of(tangent)
    analyses = linear.STATS["analyses"]
    x = linear.factorize(other, backend="pardiso")(rhs)
    np.testing.assert_allclose(x, np.linalg.solve(other.toarray(), rhs), rtol=0,
                               atol=1e-9 * np.abs(x).max())
    second, _ = linear._pattern_of(other)
    assert second is not first
    assert second.indices.size == other.nnz  # its own symmetric pattern, not a union
    assert linear.STATS["analyses"] == analyses + 1
    linear.factorize(tangent, backend="pardiso")
    linear.factorize(other, backend="pardiso")
    assert linear.STATS["analyses"] == analyses + 1


def test_a_symmetric_pattern_is_its_own_master_with_the_general_routes_arrays(beam):
    """A structurally symmetric matrix (every FE tangent) becomes a master pattern directly,
    its mirror positions taken from the one transpose that showed the symmetry.  Expected:
    the same PARDISO storage, entry sources and mirrors as the general construction from the
    symmetric closure, and nothing missing."""
    _, _, tangent, _ = beam
    linear.clear_cache()
    fast, data = linear._pattern_of(tangent)
    assert data is tangent.data or np.array_equal(data, tangent.data)
    closure = linear._closure_csr(tangent)
    general = linear._Pattern(closure.shape[0], closure.indptr, closure.indices)
    for name in ("upper_ia", "upper_ja", "upper_entries", "upper_mirror", "upper_row_counts",
                 "indices"):
        np.testing.assert_array_equal(getattr(fast, name), getattr(general, name), err_msg=name)
    assert fast.upper_slots is None and general.upper_slots is None


def test_an_unsymmetric_pattern_takes_the_closure(beam):
    """A pattern that is not structurally symmetric (an explicit zero at (0, j) without its
    mirror) still gets the symmetric closure as its master: one entry more than it has, and
    the LDL^T solves as the dense solve of the matrix."""
    _, _, tangent, _ = beam
    n = tangent.shape[0]
    j = n - 1
    assert j not in tangent.indices[tangent.indptr[0]:tangent.indptr[1]]
    coo = tangent.tocoo()
    unsymmetric = sp.csr_matrix((np.append(coo.data, 0.0), (np.append(coo.row, 0),
                                                            np.append(coo.col, j))),
                                shape=(n, n))
    unsymmetric.sort_indices()
    assert unsymmetric.nnz == tangent.nnz + 1
    linear.clear_cache()
    pattern, _ = linear._pattern_of(unsymmetric)
    assert pattern.indices.size == tangent.nnz + 2  # the closure adds the mirror (j, 0)
    rhs = np.random.default_rng(2).standard_normal(n)
    x = linear.factorize(unsymmetric, backend="pardiso" if linear.pardiso_available()
                         else "scipy")(rhs)
    np.testing.assert_allclose(x, np.linalg.solve(tangent.toarray(), rhs), rtol=0,
                               atol=1e-9 * np.abs(x).max())


@PARDISO
def test_a_tangent_nobody_holds_is_let_go_before_the_numeric_factorization(beam, monkeypatch):
    """Newton's ``factorize(problem.tangent(...))``: the matrix is freed before PARDISO's
    numeric phase (its values are 290 MB at 205k unknowns); one the caller holds is kept."""
    import weakref

    _, _, tangent, _ = beam
    alive = []
    refs = []
    original = linear._pardiso_ldlt

    def spy(pattern, upper):
        alive.append(refs[-1]() is not None)
        return original(pattern, upper)

    monkeypatch.setattr(linear, "_pardiso_ldlt", spy)

    def temporary():
        matrix = sp.csr_matrix(tangent, copy=True)
        refs.append(weakref.ref(matrix))
        return matrix

    rhs = np.random.default_rng(3).standard_normal(tangent.shape[0])
    solve = linear.factorize(temporary(), backend="pardiso")
    held = temporary()
    solve_held = linear.factorize(held, backend="pardiso")
    assert alive == [False, True]
    expected = spla_solve(tangent, rhs)
    for x in (solve(rhs), solve_held(rhs)):
        assert np.linalg.norm(x - expected) <= 1e-9 * np.linalg.norm(expected)


@PARDISO
def test_a_let_go_tangent_is_rebuilt_for_the_perturbed_pivot_fallback(beam, monkeypatch):
    """Where PARDISO reports perturbed pivots the SuperLU fallback needs A: rebuilt from the
    scaled upper copy when the caller let it go, it gives the held matrix's solution."""
    _, _, tangent, _ = beam
    original = linear._pardiso_ldlt

    def perturbed(pattern, upper):
        handle, slot, (positive, negative, _) = original(pattern, upper)
        return handle, slot, (positive, negative, 1)

    monkeypatch.setattr(linear, "_pardiso_ldlt", perturbed)
    rhs = np.random.default_rng(4).standard_normal(tangent.shape[0])
    rebuilt = linear.factorize(sp.csr_matrix(tangent, copy=True), backend="pardiso")
    held = linear.factorize(tangent, backend="pardiso")
    assert rebuilt.backend == held.backend
    expected = spla_solve(tangent, rhs)
    for x in (rebuilt(rhs), held(rhs)):
        assert np.linalg.norm(x - expected) <= 1e-9 * np.linalg.norm(expected)


def spla_solve(matrix, rhs):
    from scipy.sparse.linalg import spsolve

    return spsolve(sp.csc_matrix(matrix), rhs)
