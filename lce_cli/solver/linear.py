"""Sparse direct linear solves: factorize once, solve for many right-hand sides.

Newton, the bordered arclength system and the shift-invert eigensolver all need repeated solves
with one matrix, so the interface is ``solve = factorize(matrix); x = solve(b)``.

Backends
--------
* ``pardiso`` (Intel MKL PARDISO through :mod:`pypardiso`) when importable: multithreaded and much
  faster on 3D problems. Each factorization gets its *own* ``PyPardisoSolver`` instance, because
  pypardiso caches "the" factorized matrix by content (a copy or a hash) per instance; sharing the
  module-level solver across several live factorizations would silently refactorize or, with the
  hash, confuse matrices. The instance's MKL memory is released when the returned callable is
  garbage collected (``weakref.finalize``).
* ``scipy`` (:func:`scipy.sparse.linalg.splu`, SuperLU) otherwise; a one-time warning says it is
  slower.

``LCE_LINEAR_SOLVER=scipy|pardiso`` forces a backend (``pardiso`` raises if unavailable); the
``backend=`` argument of :func:`factorize` overrides the environment.

Both backends use a general (unsymmetric, mtype 11) LU with pivoting so they accept symmetric
indefinite saddle-point tangents (displacement + pressure multipliers) and give the same answers.

Singularity
-----------
The matrix is first equilibrated (row then column max scaling) so tests are unit independent.
SuperLU raises on an exactly zero pivot; a tiny pivot triggers a 1-norm condition estimate and a
condition number above 1e14 raises :class:`LinearSolverError`. PARDISO instead perturbs tiny
pivots (iparm(14) counts them) and returns a huge, wrong solution; when it perturbed any pivot the
matrix is handed to the SuperLU path, so both backends report a singular tangent the same way.
Non-finite solutions always raise.
"""

from __future__ import annotations

import contextlib
import copy
import logging
import os
import time
import warnings
import weakref
from collections.abc import Callable

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .errors import LinearSolverError

logger = logging.getLogger(__name__)

ENV_VARIABLE = "LCE_LINEAR_SOLVER"
_BACKENDS = ("pardiso", "scipy", "auto")
# On the equilibrated matrix: a pivot below _PIVOT_RATIO x the largest triggers a condition
# estimate, and a condition number above _CONDITION_LIMIT (~ 1/(45 eps)) means "singular to
# working precision": solutions would carry no correct digit in the near-null direction.
_PIVOT_RATIO = 1e-10
_CONDITION_LIMIT = 1e14

_fallback_warned = False

try:  # pragma: no cover - depends on the platform
    import pypardiso as _pypardiso

    _PARDISO_AVAILABLE = True
except Exception:  # ImportError, or OSError when mkl_rt cannot be loaded
    _pypardiso = None
    _PARDISO_AVAILABLE = False

Solve = Callable[[np.ndarray], np.ndarray]


def pardiso_available() -> bool:
    """True if pypardiso (MKL PARDISO) can be used on this machine."""
    return _PARDISO_AVAILABLE


# Below this many unknowns SuperLU wins (measured on the microvalve tangents, bench/): its
# factorization is within 2x of PARDISO's up to ~10k unknowns and every solve is 5-30x faster
# (PARDISO's solve phase costs 2-80 ms whatever the size, and the shift-invert eigen-solves and
# Newton iterations make many of them); at 27k unknowns PARDISO factorizes 2x faster.
PARDISO_MIN_SIZE = 20_000
STATS = {"factorizations": 0, "factor_seconds": 0.0, "solves": 0, "solve_seconds": 0.0}


_preferred: list[str] = []


@contextlib.contextmanager
def preferred_backend(name: str | None):
    """Within the block, :func:`factorize` without a ``backend`` argument uses ``name``
    (``"pardiso"``, ``"scipy"``; ``"auto"``/``None`` change nothing) unless
    ``$LCE_LINEAR_SOLVER`` says otherwise.  A case's ``analysis.linear_solver`` is applied
    this way.  ``"pardiso"`` where MKL is unavailable falls back to SuperLU with a warning (a
    case file should run everywhere), unlike an explicit ``backend="pardiso"``.

    Why a per-case choice: the size rule of ``auto`` was measured on beam-like meshes, whose
    separators are small; on a plate-like mesh (the bilayer quarter plate, ~150 nonzeros per
    row) SuperLU's factorization is 2-7x slower than PARDISO's already at 10k unknowns
    (10k: 0.82-1.76 s vs 0.42 s; 18k: 4.9 s vs 0.70 s) while the solves cost about the same.
    """
    name = (name or "auto").lower()
    if name not in _BACKENDS:
        raise ValueError(f"unknown linear solver {name!r}; use one of {_BACKENDS}")
    if name == "pardiso" and not _PARDISO_AVAILABLE:
        _warn_fallback_once()
        name = "scipy"
    _preferred.append(name)
    try:
        yield
    finally:
        _preferred.pop()


def solver_name(backend: str | None = None, size: int | None = None) -> str:
    """Name of the backend :func:`factorize` will use: ``"pardiso"`` or ``"scipy"``.

    Resolution order: the ``backend`` argument, then ``$LCE_LINEAR_SOLVER``, then the innermost
    :func:`preferred_backend`, then ``auto``: pardiso if importable and the matrix has at least
    ``PARDISO_MIN_SIZE`` unknowns (or its size is not given), else scipy.
    """
    requested = backend if backend is not None else os.environ.get(ENV_VARIABLE, "").strip()
    if not requested and _preferred and _preferred[-1] != "auto":
        return _preferred[-1]
    requested = requested.lower() if requested else ""
    if requested:
        if requested not in _BACKENDS:
            raise ValueError(
                f"unknown linear solver {requested!r} (from "
                f"{'argument' if backend is not None else ENV_VARIABLE}); use one of {_BACKENDS}"
            )
        if requested == "pardiso" and not _PARDISO_AVAILABLE:
            raise LinearSolverError("pardiso requested but pypardiso/MKL is not importable")
        if requested != "auto":
            return requested
    if size is not None and size < PARDISO_MIN_SIZE:
        return "scipy"
    return "pardiso" if _PARDISO_AVAILABLE else "scipy"


def _warn_fallback_once() -> None:
    global _fallback_warned
    if not _fallback_warned:
        _fallback_warned = True
        message = ("pypardiso is not available: using SciPy's SuperLU for sparse solves, which is "
                   "considerably slower on large 3D problems (pip install pypardiso)")
        logger.warning(message)
        warnings.warn(message, RuntimeWarning, stacklevel=3)


def _as_square_csr(matrix) -> sp.csr_matrix:
    if not sp.issparse(matrix):
        matrix = np.asarray(matrix, dtype=float)
        if matrix.ndim != 2:
            raise ValueError("factorize expects a 2D matrix")
    csr = sp.csr_matrix(matrix, dtype=np.float64)
    if csr.shape[0] != csr.shape[1]:
        raise ValueError(f"factorize expects a square matrix, got shape {csr.shape}")
    csr = csr.copy()  # private copy: the caller may mutate theirs
    csr.sum_duplicates()
    csr.sort_indices()
    if not np.all(np.isfinite(csr.data)):
        raise LinearSolverError("matrix has non-finite entries")
    return csr


def _equilibrate(csr: sp.csr_matrix) -> tuple[sp.csr_matrix, np.ndarray, np.ndarray]:
    """Row-then-column scaling by the largest magnitudes: ``scaled = diag(r) A diag(c)``.

    FE tangents in SI units mix wildly different scales (stiffness ~E*h, constraint blocks ~h^d),
    which would make pivot and conditioning tests meaningless; on the equilibrated matrix they are
    scale invariant, and both backends also get a better-conditioned system.  Computed on the
    CSR arrays directly (``reduceat``): a sparse ``abs().max()`` cost as much as a 2D solve.
    """
    size = csr.shape[0]
    counts = np.diff(csr.indptr)
    if np.any(counts == 0):
        raise LinearSolverError("matrix is singular: it has an empty (all-zero) row")
    magnitude = np.abs(csr.data)
    row_max = np.maximum.reduceat(magnitude, csr.indptr[:-1])
    if np.any(row_max == 0):
        raise LinearSolverError("matrix is singular: it has an empty (all-zero) row")
    row_scale = 1.0 / row_max
    rows = np.repeat(np.arange(size), counts)
    magnitude *= row_scale[rows]
    col_max = np.zeros(size)
    np.maximum.at(col_max, csr.indices, magnitude)
    if np.any(col_max == 0):
        raise LinearSolverError("matrix is singular: it has an empty (all-zero) column")
    col_scale = 1.0 / col_max
    data = csr.data * row_scale[rows] * col_scale[csr.indices]
    scaled = sp.csr_matrix((data, csr.indices, csr.indptr), shape=csr.shape)
    scaled.has_sorted_indices = csr.has_sorted_indices
    return scaled, row_scale, col_scale


def _wrap(scaled_solve: Callable[[np.ndarray], np.ndarray], row_scale: np.ndarray,
          col_scale: np.ndarray, backend: str) -> Solve:
    """Turn a solve with ``diag(r) A diag(c)`` into a solve with ``A``; check finiteness."""

    def solve(rhs: np.ndarray) -> np.ndarray:
        start = time.perf_counter()
        rhs = np.asarray(rhs, dtype=np.float64)
        if rhs.shape[0] != row_scale.size:
            raise ValueError(f"rhs has {rhs.shape[0]} rows, matrix has {row_scale.size}")
        if rhs.ndim == 1:
            x = col_scale * scaled_solve(row_scale * rhs)
        else:
            x = col_scale[:, None] * scaled_solve(row_scale[:, None] * rhs)
        if not np.all(np.isfinite(x)):
            raise LinearSolverError("linear solve produced non-finite values (singular matrix?)")
        STATS["solves"] += 1
        STATS["solve_seconds"] += time.perf_counter() - start
        return x

    solve.backend = backend  # type: ignore[attr-defined]
    return solve


def _factorize_scipy(scaled: sp.csr_matrix) -> Callable[[np.ndarray], np.ndarray]:
    """SuperLU of the equilibrated matrix; singular (to working precision) raises."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", spla.MatrixRankWarning)
            lu = spla.splu(scaled.tocsc())
    except (RuntimeError, spla.MatrixRankWarning) as error:
        raise LinearSolverError(f"matrix is singular (SuperLU: {error})") from error
    pivots = np.abs(lu.U.diagonal())
    if pivots.size and pivots.min() <= _PIVOT_RATIO * pivots.max():
        # a tiny pivot is only a hint; decide with a 1-norm condition estimate (Hager/Higham)
        inverse = spla.LinearOperator(scaled.shape, matvec=lu.solve,
                                      rmatvec=lambda v: lu.solve(v, trans="T"), dtype=float)
        condition = spla.norm(scaled, 1) * spla.onenormest(inverse)
        if not np.isfinite(condition) or condition > _CONDITION_LIMIT:
            raise LinearSolverError(
                f"matrix is singular to working precision (condition estimate {condition:.1e})")
    return lu.solve


_pardiso_prototype = None


def _new_pardiso_solver():
    """A fresh PyPardisoSolver (mtype 11) with its own PARDISO handle and parameters.

    ``PyPardisoSolver()`` searches for and loads mkl_rt on every construction (~0.2 s, it runs
    ``find_library``), which would dominate small Newton solves. We construct one prototype and
    shallow-copy it, replacing every per-instance mutable array (the handle ``pt``, ``iparm``,
    ``perm``) and the cached matrix, so instances share only the loaded library.
    """
    global _pardiso_prototype
    if _pardiso_prototype is None:
        _pardiso_prototype = _pypardiso.PyPardisoSolver(mtype=11)
    solver = copy.copy(_pardiso_prototype)
    solver.pt = np.zeros_like(_pardiso_prototype.pt)
    solver.iparm = np.zeros_like(_pardiso_prototype.iparm)
    solver.perm = np.zeros_like(_pardiso_prototype.perm)
    solver.factorized_A = sp.csr_matrix((0, 0))
    solver.mtype = 11
    solver.set_phase(13)
    return solver


def _factorize_pardiso(scaled: sp.csr_matrix) -> Callable[[np.ndarray], np.ndarray]:
    """PARDISO (own instance) of the equilibrated matrix.

    PARDISO does not fail on a singular matrix: it perturbs tiny pivots (iparm(14) counts them)
    and returns a huge wrong solution. If any pivot was perturbed we hand the verdict (and the
    solves) to SuperLU, so a singular tangent is reported identically by both backends.
    """
    solver = _new_pardiso_solver()
    try:
        solver.factorize(scaled)
    except Exception as error:  # PyPardisoError, ValueError on empty rows
        _free(solver)
        raise LinearSolverError(f"PARDISO factorization failed: {error}") from error
    if int(solver.get_iparm(14)) > 0:
        logger.debug("PARDISO perturbed %d pivots; re-checking with SuperLU",
                     int(solver.get_iparm(14)))
        _free(solver)
        return _factorize_scipy(scaled)

    direct = _phase33_caller(solver, scaled)

    def scaled_solve(rhs: np.ndarray) -> np.ndarray:
        try:
            if direct is not None:
                return direct(rhs)
            # `scaled` is the very matrix we factorized, so pypardiso's content check hits and it
            # runs the solve phase (33) only.
            return np.asarray(solver.solve(scaled, rhs)).reshape(rhs.shape)
        except Exception as error:
            raise LinearSolverError(f"PARDISO solve failed: {error}") from error

    # free the MKL factorization as soon as the solve callable is dropped
    weakref.finalize(scaled_solve, _free, solver)
    return scaled_solve


def _phase33_caller(solver, scaled: sp.csr_matrix) -> Callable[[np.ndarray], np.ndarray] | None:
    """A solve that calls PARDISO's solve phase (33) directly on the stored factorization.

    ``PyPardisoSolver.solve`` re-validates the matrix, compares it entry by entry with (or
    hashes it against) its stored copy and converts the index arrays to 1-based int32 on every
    call: measured on a 18k-unknown bilayer tangent (2.8M nonzeros) that was ~60 % of a 64 ms
    solve, which made the ~40 solves of a shift-invert eigen-solve cost more than the
    factorization.  Here the 1-based indices are built once; the stored copy of the matrix is
    dropped (it was only there for the check).  Returns ``None`` (use ``solver.solve``) if this
    pypardiso lacks the private members relied on.
    """
    if not all(hasattr(solver, name) for name in ("_mkl_pardiso", "_pt_type", "pt", "iparm",
                                                   "perm", "msglvl", "set_phase")):
        return None
    import ctypes

    size = scaled.shape[0]
    data = scaled.data
    ia = scaled.indptr.astype(np.int32) + 1
    ja = scaled.indices.astype(np.int32) + 1
    int_p, double_p = ctypes.POINTER(ctypes.c_int32), ctypes.POINTER(ctypes.c_double)
    solver.factorized_A = sp.csr_matrix((0, 0))

    def call(rhs: np.ndarray) -> np.ndarray:
        b = np.asfortranarray(rhs, dtype=np.float64)
        x = np.zeros_like(b)
        error = ctypes.c_int32(0)
        solver.set_phase(33)
        solver._mkl_pardiso(solver.pt.ctypes.data_as(ctypes.POINTER(solver._pt_type[0])),
                            ctypes.byref(ctypes.c_int32(1)), ctypes.byref(ctypes.c_int32(1)),
                            ctypes.byref(ctypes.c_int32(solver.mtype)),
                            ctypes.byref(ctypes.c_int32(33)), ctypes.byref(ctypes.c_int32(size)),
                            data.ctypes.data_as(double_p), ia.ctypes.data_as(int_p),
                            ja.ctypes.data_as(int_p), solver.perm.ctypes.data_as(int_p),
                            ctypes.byref(ctypes.c_int32(1 if b.ndim == 1 else b.shape[1])),
                            solver.iparm.ctypes.data_as(int_p),
                            ctypes.byref(ctypes.c_int32(solver.msglvl)),
                            b.ctypes.data_as(double_p), x.ctypes.data_as(double_p),
                            ctypes.byref(error))
        if error.value != 0:
            raise LinearSolverError(f"PARDISO solve failed (error {error.value})")
        return np.ascontiguousarray(x).reshape(rhs.shape)

    return call


def _free(solver) -> None:
    """Release the instance's PARDISO memory: phase -1 (everything of this handle; each
    factorization has its own handle).  Phase 0 frees only L and U and leaked ~50 MB of
    ordering and symbolic data per factorization on an 18k-unknown plate (RSS grew without
    bound over a path: 9.6 GB measured)."""
    try:
        solver.free_memory(everything=True)
    except Exception:  # pragma: no cover - best effort at interpreter shutdown
        pass


def factorize(matrix, backend: str | None = None) -> Solve:
    """Factorize a square sparse (or dense) matrix and return ``solve(rhs) -> x``.

    ``rhs`` may be a vector or a 2D array of right-hand sides (columns). The matrix is copied, so
    later changes to the caller's matrix do not affect the factorization.

    Raises :class:`LinearSolverError` if the matrix is singular (to working precision) or the
    factorization fails.
    """
    start = time.perf_counter()
    csr = _as_square_csr(matrix)
    name = solver_name(backend, csr.shape[0])
    scaled, row_scale, col_scale = _equilibrate(csr)
    if name == "pardiso":
        scaled_solve = _factorize_pardiso(scaled)
    else:
        if (backend is None and not os.environ.get(ENV_VARIABLE) and not _PARDISO_AVAILABLE
                and csr.shape[0] >= PARDISO_MIN_SIZE):
            _warn_fallback_once()
        scaled_solve = _factorize_scipy(scaled)
    STATS["factorizations"] += 1
    STATS["factor_seconds"] += time.perf_counter() - start
    solve = _wrap(scaled_solve, row_scale, col_scale, name)
    solve._keep = scaled_solve  # type: ignore[attr-defined]  # tie the factorization's lifetime
    return solve


_DENSE_INERTIA_LIMIT = 3000


def inertia(matrix) -> tuple[int, int, int] | None:
    """(positive, negative, perturbed) eigenvalue counts of a symmetric matrix (Sylvester's law
    of inertia on an LDL^T factorization), or ``None`` where no symmetric-indefinite
    factorization is available (no PARDISO and more than ``_DENSE_INERTIA_LIMIT`` unknowns).

    Why: shift-invert Lanczos returns the eigenvalues *nearest* its shift, so a mode whose
    eigenvalue jumps far below zero between two path steps (a film wrinkling at the element
    scale: -5e14 beside +6e9 measured on a bilayer strip) can go unseen; the number of negative
    pivots cannot.  The matrix is scaled symmetrically first (D A D has A's inertia).
    PARDISO: real symmetric indefinite (mtype -2, Bunch-Kaufman pivoting, weighted matching),
    iparm(22)/(23) the counts, iparm(14) the pivots it had to perturb (a count near a
    singular matrix is then uncertain).  Fallback: dense ``scipy.linalg.ldl``.
    """
    csr = _as_square_csr(matrix)
    size = csr.shape[0]
    magnitude = np.abs(csr)
    row_max = np.asarray(magnitude.max(axis=1).todense()).ravel()
    if np.any(row_max == 0):
        raise LinearSolverError("matrix has an empty row: inertia undefined (singular)")
    d = sp.diags(1.0 / np.sqrt(row_max))
    scaled = sp.csr_matrix(d @ csr @ d)
    if _PARDISO_AVAILABLE:
        upper = sp.triu(scaled, format="coo")
        # symmetric PARDISO storage needs every diagonal entry, zeros included
        rows = np.concatenate([upper.row, np.arange(size)])
        cols = np.concatenate([upper.col, np.arange(size)])
        data = np.concatenate([upper.data, np.zeros(size)])
        upper = sp.csr_matrix((data, (rows, cols)), shape=(size, size))
        upper.sum_duplicates()
        upper.sort_indices()
        solver = _new_pardiso_solver()
        solver.set_matrix_type(-2)
        solver.mtype = -2
        solver.iparm[:] = 0
        for index, value in ((0, 1), (1, 2), (9, 8), (10, 1), (12, 1), (20, 1), (34, 0)):
            solver.iparm[index] = value
        try:
            solver.factorize(upper)
            counts = (int(solver.iparm[21]), int(solver.iparm[22]), int(solver.iparm[13]))
        except Exception as error:  # PyPardisoError
            raise LinearSolverError(f"PARDISO LDL^T failed: {error}") from error
        finally:
            _free(solver)
        return counts
    if size > _DENSE_INERTIA_LIMIT:
        return None
    import scipy.linalg as la

    _, block_diagonal, _ = la.ldl(scaled.toarray())
    values = np.linalg.eigvalsh(block_diagonal)
    tiny = 1e-13 * np.abs(values).max()
    return (int(np.sum(values > tiny)), int(np.sum(values < -tiny)),
            int(np.sum(np.abs(values) <= tiny)))


def solve(matrix, rhs: np.ndarray, backend: str | None = None) -> np.ndarray:
    """One-shot convenience: ``factorize(matrix, backend)(rhs)``."""
    return factorize(matrix, backend)(rhs)
