"""Sparse direct linear solves: factorize once, solve for many right-hand sides.

Newton, the bordered arclength system and the shift-invert eigensolver all need repeated solves
with one matrix, so the interface is ``solve = factorize(matrix); x = solve(b)``.  The returned
:class:`Factorization` also says which backend made it (``solve.backend``) and, for a
symmetric matrix, its inertia (``solve.inertia``: positive, negative, perturbed pivot counts).

Symmetric matrices (the FE tangents, ``K - sigma M``): one LDL^T
---------------------------------------------------------------------
The tangents are symmetric to round-off (displacement + pressure multipliers: symmetric
indefinite), so they are factorized as symmetric indefinite LDL^T by PARDISO (``mtype -2``,
Bunch-Kaufman pivoting) with **weighted matching and scaling on** (iparm(11) = iparm(13) = 1).
Why these settings: without them ``mtype -2`` chooses its pivots inside supernodes only, and a
pressure row has a zero diagonal: on the default 3D microvalve tangent (8431 unknowns) it
perturbed 96 pivots and counted 1033 negative eigenvalues instead of 1026 (tested).  The
matching pairs each pressure with a displacement into a 2x2 pivot, and the perturbed-pivot count
iparm(14) is 0 on regular tangents.  That count is checked on every factorization: a perturbed
factorization is never trusted for a solve (the matrix goes to SuperLU, which decides "singular"
with a condition estimate, as for the unsymmetric route) and is reported in the inertia triple.

Against the general LU (``mtype 11``) it replaces, bench/bench_solver.py prints the figures on
the microvalve's tangents: with the analysis reused the factorization is about 2x faster at 8k
and 27k unknowns, solves cost about the same, and Sylvester's inertia comes for free -- the
stability test of a path (``inertia`` below) costs one numeric factorization, or none where
Newton has just made it (``NewtonResult.inertia``).

Symbolic analysis reuse.  PARDISO's phase 11 (fill-reducing ordering, matching, symbolic
factorization) depends only on the sparsity pattern (and, for the matching, on values of the
same kind); with it a first factorization costs 2-2.5x a numeric one (phase 22).  Along a path
the pattern hardly changes (Newton iterations, steps, each symmetry class's tangent in the
stability watch), so one PARDISO handle is kept per structurally symmetric *master* pattern,
and each pattern met (a *variant*: SciPy's sums drop exact zeros, so ``K - sigma M`` or a
tangent with a contact term lack a few entries) is mapped to the master containing it; every
later factorization runs the numeric phase 22 only, into one of the handle's ``maxfct`` factor
slots (several live factorizations of one pattern: the old and the new Newton tangent, the
bordered system's tangent next to an eigen-solve's shifted one).  A 3D microvalve run makes 20
analyses for 318 LDL^T factorizations.  The matching computed with the first values is kept;
if a later factorization with the reused analysis perturbs more pivots than the analysis's
own first factorization did, a fresh analysis on the current values is made (a new handle
that replaces the cached one) before it is judged.  (Quadratic tetrahedra with bubbles
perturb ~11 of 105k pivots under any analysis, and iterative refinement restores the
solutions to 1e-12: re-analysing each such factorization cost 3x its numeric phase.)

Backends
--------
* ``pardiso`` (Intel MKL PARDISO, called through ctypes on MKL's ``mkl_rt``, which the
  :mod:`pypardiso` dependency installs) where available: multithreaded, much faster in 3D.
* ``scipy`` (:func:`scipy.sparse.linalg.splu`, SuperLU) otherwise, with the same answers: the
  same solutions to round-off, and ``inertia`` from a dense LDL^T (:func:`scipy.linalg.ldl`)
  below ``DENSE_INERTIA_LIMIT`` unknowns, else ``None`` (unknown), computed only when asked.

``LCE_LINEAR_SOLVER=scipy|pardiso`` forces a backend (``pardiso`` raises if unavailable); the
``backend=`` argument of :func:`factorize` overrides the environment.

Unsymmetric matrices (the bordered arclength matrix, anything whose pattern or values are not
symmetric) take the general LU route: row-then-column equilibration, PARDISO ``mtype 11`` with
its own handle, or SuperLU.  They have no inertia (``None``).

Singularity
-----------
The matrix is first equilibrated (symmetric: a Ruiz sweep ``D A D``, which keeps the inertia;
unsymmetric, and SuperLU always: row then column max scaling) so tests are unit independent.
SuperLU raises on an exactly zero pivot; a tiny pivot triggers a 1-norm condition estimate and
a condition number above 1e14 raises :class:`LinearSolverError`.  PARDISO instead perturbs
tiny pivots (iparm(14) counts them) and returns a huge, wrong solution; when it perturbed any
pivot the matrix is handed to the SuperLU path, so both backends report a singular matrix the
same way.
Non-finite solutions always raise.
"""

from __future__ import annotations

import contextlib
import ctypes
import importlib.util
import logging
import os
import threading
import time
import warnings
import weakref
import zlib
from collections import OrderedDict
from collections.abc import Callable

import numpy as np
import scipy.sparse as sp

from .errors import LinearSolverError

logger = logging.getLogger(__name__)

ENV_VARIABLE = "LCE_LINEAR_SOLVER"
_BACKENDS = ("pardiso", "scipy", "auto")
# On the equilibrated matrix: a pivot below _PIVOT_RATIO x the largest triggers a condition
# estimate, and a condition number above _CONDITION_LIMIT (~ 1/(45 eps)) means "singular to
# working precision": solutions would carry no correct digit in the near-null direction.
_PIVOT_RATIO = 1e-10
_CONDITION_LIMIT = 1e14
# A matrix is taken as symmetric when, after the symmetric scaling (entries <= 1), no entry
# differs from its transpose by more than this: assembled tangents differ by ~1e-16, a truly
# unsymmetric matrix (a bordered system) by O(1).
_SYMMETRY_TOLERANCE = 1e-10
# Ruiz sweeps of the symmetric scaling (each halves the log of every row max's distance to 1):
# one is enough for a scale-invariant symmetry test and inertia; PARDISO scales by matching.
_RUIZ_SWEEPS = 1

_fallback_warned = False
# The pattern cache and the PARDISO handles it shares are process-wide: one lock serialises
# their use (ctypes releases the GIL during a PARDISO call, and a sweep's dask workers may be
# threads); a Python-level lock costs ~0.1 us beside milliseconds of a solve.
_LOCK = threading.RLock()

def _find_mkl():
    """MKL's runtime library (``mkl_rt``, installed with pypardiso's ``mkl`` dependency),
    loaded directly: importing pypardiso (0.25 s, its SciPy aliases) and constructing a
    PyPardisoSolver (0.2 s, ``find_library`` runs a subprocess) cost half a second of every
    run's start-up on a 2-core machine.  Looked for where pypardiso looks
    (``$PYPARDISO_MKL_RT``, then ``lib``/``Library/bin`` under the environment and the user
    base, shortest path first); ``None`` if not there, and then pypardiso's own search."""
    import glob
    import site
    import sys

    candidates = [os.environ["PYPARDISO_MKL_RT"]] if os.environ.get("PYPARDISO_MKL_RT") else []
    for base in (sys.prefix, site.USER_BASE or ""):
        candidates += sorted(glob.glob(f"{base}/lib/*mkl_rt*")
                             + glob.glob(f"{base}/Library/bin/*mkl_rt*"), key=len)
    for path in candidates:
        try:
            return ctypes.CDLL(path)
        except OSError:
            continue
    return None


try:  # pragma: no cover - depends on the platform
    if importlib.util.find_spec("pypardiso") is None:
        raise ImportError("pypardiso is not installed")
    _mkl_library = _find_mkl()
    if _mkl_library is None:
        import pypardiso as _pypardiso_module  # its own search for mkl_rt

        _mkl_library = _pypardiso_module.PyPardisoSolver(mtype=11).libmkl
    _PARDISO_AVAILABLE = True
except Exception:  # ImportError, or OSError when mkl_rt cannot be loaded
    _mkl_library = None
    _PARDISO_AVAILABLE = False

Solve = Callable[[np.ndarray], np.ndarray]


def pardiso_available() -> bool:
    """True if pypardiso (MKL PARDISO) can be used on this machine."""
    return _PARDISO_AVAILABLE


# ``auto``: SuperLU below this many unknowns, PARDISO from it on.  Re-measured for the
# symmetric LDL^T (bench/bench_solver.py, microvalve tangents, 2 cores, load ~1.5): a numeric
# factorization under a reused analysis beats SuperLU at every size measured (plane stress 567:
# 0.0006 s against 0.0017 s; 2159: 0.0029 against 0.0069; 3D 8431: 0.042 against 0.27; 27k:
# 0.27 against 2.5), a pattern's first one (with the analysis) only from ~8k (2159: 0.013
# against 0.007).  Along a path a pattern is factorized ~15 times (298 reuses for 20 analyses in
# the 3D microvalve), so PARDISO pays from ~1k; below, whole runs take the same time with
# either.  The LU rule measured before (20k) stays for unsymmetric matrices.
PARDISO_MIN_SIZE = 1_000
PARDISO_MIN_SIZE_UNSYMMETRIC = 20_000
DENSE_INERTIA_LIMIT = 3000
STATS = {"factorizations": 0, "factor_seconds": 0.0, "solves": 0, "solve_seconds": 0.0,
         "analyses": 0, "analysis_reuses": 0, "inertias": 0}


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


def solver_name(backend: str | None = None, size: int | None = None,
                symmetric: bool = True) -> str:
    """Name of the backend :func:`factorize` will use: ``"pardiso"`` or ``"scipy"``.

    Resolution order: the ``backend`` argument, then ``$LCE_LINEAR_SOLVER``, then the innermost
    :func:`preferred_backend`, then ``auto``: pardiso if importable and the matrix has at least
    ``PARDISO_MIN_SIZE`` unknowns (``PARDISO_MIN_SIZE_UNSYMMETRIC`` for an unsymmetric one; or
    its size is not given), else scipy.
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
    limit = PARDISO_MIN_SIZE if symmetric else PARDISO_MIN_SIZE_UNSYMMETRIC
    if size is not None and size < limit:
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
    if not csr.has_canonical_format:  # a private canonical copy; else nothing is changed in
        csr = csr.copy()              # place, and every route derives new value arrays, so
        csr.sum_duplicates()          # the caller may mutate theirs (copying a 27k tangent
        csr.sort_indices()            # cost 20 ms a factorization)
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


# ---------------------------------------------------------------------------------------------
# Sparsity patterns: cached structure shared by every matrix with the same pattern


class _Pattern:
    """A structurally symmetric CSR pattern and what the symmetric route derives from it,
    computed once: the upper triangle with every diagonal entry (PARDISO's symmetric storage
    needs the diagonal even where it is zero) as 1-based int32 arrays with the positions of
    the stored entries in it, and the PARDISO handle whose symbolic analysis is reused
    (``handle``, made on first use).  Index arrays are int32 (~14 bytes per stored entry:
    18 MB for the 8k-unknown 3D microvalve tangent; the row of an entry is a repeat of the
    row counts, not an array of its own).
    """

    def __init__(self, n: int, indptr: np.ndarray, indices: np.ndarray,
                 transpose: np.ndarray | None = None) -> None:
        """``transpose``: the position of every entry's mirror (the pattern is structurally
        symmetric), if the caller has it (:func:`_mirror_positions`)."""
        self.size = n
        self.indptr = np.asarray(indptr, dtype=np.int64)
        self.indices = np.asarray(indices, dtype=np.int32)
        nnz = self.indices.size
        counts = np.diff(self.indptr)
        entry_rows = np.repeat(np.arange(n, dtype=np.int32), counts)  # not kept: 4 B an entry
        self.empty_row = bool(np.any(counts == 0))
        self.handle: _Pardiso | None = None
        index = np.int32 if nnz < 2**31 else np.int64
        if transpose is None:
            transpose = _mirror_positions(n, self.indptr, self.indices)[0]
        transpose = transpose.astype(index, copy=False)
        # upper triangle plus the full diagonal (sorted by row, then column); the source of
        # every entry is its position in the full pattern's data, -1 for an added zero diagonal
        upper = np.flatnonzero(self.indices >= entry_rows)
        has_diagonal = np.zeros(n, dtype=bool)
        has_diagonal[entry_rows[self.indices == entry_rows]] = True
        missing = np.flatnonzero(~has_diagonal)
        rows = np.concatenate([entry_rows[upper], missing])
        cols = np.concatenate([self.indices[upper], missing])
        source = np.concatenate([upper, np.full(missing.size, -1)])
        if missing.size:  # else the upper entries are in CSR order already (sorted indices)
            order = np.lexsort((cols, rows))
            source, cols = source[order], cols[order]
        self.upper_size = source.size
        self.upper_ia = np.concatenate([[0], np.cumsum(np.bincount(rows, minlength=n))]
                                       ).astype(np.int32) + 1
        self.upper_ja = cols.astype(np.int32) + 1
        # the stored upper entries in CSR order, their mirrors, row counts, columns and slots
        # in PARDISO's array (None: the array is exactly these entries, the diagonal was
        # complete); only what a factorization needs is kept
        present = source >= 0
        self.upper_entries = source[present].astype(index)
        # the stored upper entries per row (their rows ascend: a repeat, not an index array)
        self.upper_row_counts = np.bincount(entry_rows[self.upper_entries], minlength=n)
        del entry_rows
        self.upper_cols = self.indices[self.upper_entries]
        self.upper_slots = None if missing.size == 0 else np.flatnonzero(present).astype(index)
        self.upper_mirror = transpose[self.upper_entries]

    def ones(self) -> sp.csr_matrix:
        return sp.csr_matrix((np.ones(self.indices.size), self.indices, self.indptr),
                             shape=(self.size, self.size))

    def locate(self, csr: sp.csr_matrix) -> np.ndarray | None:
        """The entries of this pattern that ``csr`` lacks, or None if ``csr`` has an entry
        outside it: an elementwise product of sparse stand-ins (a merge per row, O(nnz);
        a binary search of every entry cost 40 ms at 8k unknowns, and a path meets hundreds
        of variants)."""
        n = self.size
        if csr.shape[0] != n or csr.nnz > self.indices.size:
            return None
        positions = sp.csr_matrix((np.arange(1.0, self.indices.size + 1), self.indices,
                                   self.indptr), shape=(n, n))  # not kept: 12 bytes an entry
        ones = sp.csr_matrix((np.ones(csr.nnz), csr.indices, csr.indptr), shape=(n, n))
        common = positions.multiply(ones)
        if common.nnz != csr.nnz:
            return None
        kept = np.zeros(self.indices.size, dtype=bool)
        kept[np.asarray(common.tocsr().data, dtype=np.int64) - 1] = True
        return np.flatnonzero(~kept)

    def embed(self, csr: sp.csr_matrix, missing: np.ndarray) -> np.ndarray:
        """``csr``'s values on this pattern (zeros at ``missing``).  ``csr``'s pattern is
        this one less ``missing`` by construction: its variant key (size, nnz and CRC-32s of
        both index arrays) was located here."""
        if missing.size == 0:
            return csr.data
        kept = np.ones(self.indices.size, dtype=bool)
        kept[missing] = False
        data = np.zeros(self.indices.size)
        data[kept] = csr.data
        return data

    def scaled_upper(self, data: np.ndarray, scale: np.ndarray, check: bool = True
                     ) -> tuple[np.ndarray, float]:
        """PARDISO's upper storage of ``D A D`` and the largest ``|a_ij - a_ji| d_i d_j``,
        computed on the upper entries only (half the work of the full pattern);
        ``check=False``: no asymmetry (0.0), for a caller that reads the upper triangle only."""
        values = data[self.upper_entries]
        products = np.repeat(scale, self.upper_row_counts) * scale[self.upper_cols]
        asymmetry = (float(np.max(np.abs(values - data[self.upper_mirror]) * products))
                     if values.size and check else 0.0)
        values *= products
        if self.upper_slots is None:
            return values, asymmetry
        out = np.zeros(self.upper_size)
        out[self.upper_slots] = values
        return out, asymmetry

    def upper_matrix(self, upper: np.ndarray) -> sp.csr_matrix:
        """The full symmetric matrix of an upper-storage array (the dense fallbacks)."""
        triangle = sp.csr_matrix((upper, self.upper_ja - 1, self.upper_ia - 1),
                                 shape=(self.size, self.size))
        return sp.csr_matrix(triangle + sp.triu(triangle, k=1).T)


# Patterns: a few structurally symmetric "master" patterns, and every variant seen (a CSR
# pattern keyed by size, nnz and CRCs of its index arrays) mapped to the master containing it.
# Why variants: SciPy's sparse sums drop exact zeros, so K - sigma M, K + contact or a tangent
# whose zero entries come and go gives patterns differing by a few entries -- 62 distinct ones
# in a refinement-1 microvalve run, which would defeat a cache keyed on the exact pattern (96
# analyses for 281 LDL^T factorizations).  A master absorbs a variant of its size that adds
# entries (their union, if the union is within _UNION_SLACK of the larger of the two), so the
# path's analyses converge to one per symmetry class; two classes whose tangents happen to
# have the same size keep a master each (their union is another, denser matrix).
_MASTERS: list[_Pattern] = []
_MAX_MASTERS = 8
_VARIANTS: OrderedDict = OrderedDict()
_MAX_VARIANTS = 256
_UNION_SLACK = 0.05


def _mirror_positions(n: int, indptr: np.ndarray, indices: np.ndarray
                      ) -> tuple[np.ndarray, sp.csr_matrix]:
    """For a sorted CSR pattern: the position of the mirror (j, i) of every entry (i, j),
    valid where the pattern is structurally symmetric, and the transposed pattern (whose
    data are the positions) to check that with (:func:`same_structure`)."""
    positions = sp.csr_matrix((np.arange(indices.size, dtype=np.int64), indices, indptr),
                              shape=(n, n))
    transposed = positions.T.tocsr()  # SciPy's transpose-to-CSR leaves each row sorted
    transposed.sort_indices()
    return transposed.data, transposed


def same_structure(a: sp.csr_matrix, b: sp.csr_matrix) -> bool:
    """Whether two CSR matrices store the same entries in the same order."""
    return (a.shape == b.shape and a.nnz == b.nnz and np.array_equal(a.indptr, b.indptr)
            and np.array_equal(a.indices, b.indices))


def _closure_csr(csr: sp.csr_matrix) -> sp.csr_matrix:
    """Stand-in ones on the symmetric closure of ``csr``'s pattern, by a sparse sum of
    positive values (nothing cancels, so SciPy prunes nothing)."""
    n = csr.shape[0]
    ones = sp.csr_matrix((np.ones(csr.nnz), csr.indices, csr.indptr), shape=(n, n))
    closure = sp.csr_matrix(ones + ones.T)
    closure.sort_indices()
    return closure


def _pattern_of(csr: sp.csr_matrix) -> tuple[_Pattern, np.ndarray]:
    """The master pattern holding ``csr``'s pattern and ``csr``'s values on it."""
    with _LOCK:
        return _pattern_of_unlocked(csr)


def _pattern_of_unlocked(csr: sp.csr_matrix) -> tuple[_Pattern, np.ndarray]:
    key = (csr.shape[0], csr.nnz, zlib.crc32(memoryview(csr.indptr)),
           zlib.crc32(memoryview(csr.indices)))
    hit = _VARIANTS.get(key)
    if hit is not None:
        master, missing = hit
        _VARIANTS.move_to_end(key)
        _touch(master)
        return master, master.embed(csr, missing)
    n = csr.shape[0]
    same_size = [m for m in reversed(_MASTERS) if m.size == n]  # most recent first
    missing = same_size[0].locate(csr) if same_size else None
    if missing is not None:
        master = same_size[0]
    else:
        master, missing = _new_master(csr, same_size)
        _MASTERS.append(master)
        while len(_MASTERS) > _MAX_MASTERS:
            _forget(_MASTERS[0])  # a live factorization keeps its handle alive
    _VARIANTS[key] = (master, missing)
    while len(_VARIANTS) > _MAX_VARIANTS:
        _VARIANTS.popitem(last=False)
    _touch(master)
    return master, master.embed(csr, missing)


def _new_master(csr: sp.csr_matrix, same_size: list[_Pattern]) -> tuple[_Pattern, np.ndarray]:
    """A master pattern for ``csr`` (none of ``same_size`` holds it) and the entries of it
    that ``csr`` lacks."""
    n = csr.shape[0]
    near = [m for m in same_size
            if abs(m.indices.size - csr.nnz) <= _UNION_SLACK * m.indices.size]
    if not near:
        # a structurally symmetric pattern (every FE tangent's) is its own closure: its
        # transpose, needed for the mirror positions anyway, shows it, and the master is the
        # pattern itself with nothing missing (the closure's sparse sum and the search for
        # missing entries took 24 of the 89 ms of a new class pattern)
        mirror, transposed = _mirror_positions(n, csr.indptr, csr.indices)
        if same_structure(csr, transposed):
            return (_Pattern(n, csr.indptr, csr.indices, transpose=mirror),
                    np.empty(0, dtype=np.int64))
    closure = _closure_csr(csr)
    union = sp.csr_matrix(closure + near[0].ones()) if near else None
    if union is not None and union.nnz <= (1 + _UNION_SLACK) * max(near[0].indices.size,
                                                                   closure.nnz):
        # the union replaces the old master; its variants find the union next time
        union.sort_indices()
        closure = union
        _forget(near[0])
    # else a pattern of the same size and entry count that is another matrix (the bilayer's
    # AS and SA classes: their union has 49 % more entries, and its LDL^T 2.1M entries against
    # 1.0M, 55 ms against 20 ms, with an analysis made on one class's values re-made for the
    # other's 8 times in a run): a master of its own
    master = _Pattern(n, closure.indptr, closure.indices)
    return master, master.locate(csr)


def _forget(master: _Pattern) -> None:
    """Drop a master and the variants mapped to it."""
    if master in _MASTERS:
        _MASTERS.remove(master)
    for stale in [k for k, (m, _) in _VARIANTS.items() if m is master]:
        del _VARIANTS[stale]


def _touch(master: _Pattern) -> None:
    """Most recently used last (the eviction order)."""
    if not _MASTERS or _MASTERS[-1] is not master:
        if master in _MASTERS:
            _MASTERS.remove(master)
        _MASTERS.append(master)


def clear_cache() -> None:
    """Forget every cached pattern and symbolic analysis (tests; memory between studies).
    Live factorizations keep working: each holds its own handle."""
    _MASTERS.clear()
    _VARIANTS.clear()


def _symmetric_scaling(data: np.ndarray, pattern: _Pattern) -> np.ndarray:
    """Ruiz's symmetric equilibration: ``d`` with every row max of ``D A D`` near 1.

    A symmetric scaling keeps the matrix symmetric and its inertia (Sylvester), unlike the
    row-then-column scaling of the LU route.  ``_RUIZ_SWEEPS`` sweeps (see there).
    """
    magnitude = np.abs(data)
    scale = np.ones(pattern.size)
    starts = pattern.indptr[:-1]
    row_max = np.maximum.reduceat(magnitude, starts)
    for sweep in range(_RUIZ_SWEEPS):
        if sweep:
            row_max = np.maximum.reduceat(
                magnitude * np.repeat(scale, np.diff(pattern.indptr))
                * scale[pattern.indices], starts)
        if np.any(row_max == 0):
            raise LinearSolverError("matrix is singular: it has an empty (all-zero) row")
        scale /= np.sqrt(row_max)
    return scale


# ---------------------------------------------------------------------------------------------
# PARDISO through ctypes

_mkl_pardiso = None


def _pardiso_function():
    """MKL's ``pardiso`` entry point (argument types as in MKL's C interface)."""
    global _mkl_pardiso
    if _mkl_pardiso is None:
        function = _mkl_library.pardiso
        int_p = ctypes.POINTER(ctypes.c_int32)
        function.argtypes = [ctypes.POINTER(ctypes.c_int64), int_p, int_p, int_p, int_p, int_p,
                             ctypes.c_void_p, int_p, int_p, int_p, int_p, int_p, int_p,
                             ctypes.c_void_p, ctypes.c_void_p, int_p]
        function.restype = None
        _mkl_pardiso = function
    return _mkl_pardiso


_INT_P = ctypes.POINTER(ctypes.c_int32)
_DOUBLE_P = ctypes.POINTER(ctypes.c_double)


def _call(function, pt, maxfct: int, mnum: int, mtype: int, phase: int, n: int, data, ia, ja,
          perm, iparm, rhs=None) -> tuple[int, np.ndarray | None]:
    """One PARDISO call; returns (error code, solution or None)."""
    with _LOCK:
        return _call_unlocked(function, pt, maxfct, mnum, mtype, phase, n, data, ia, ja, perm,
                              iparm, rhs)


def _call_unlocked(function, pt, maxfct, mnum, mtype, phase, n, data, ia, ja, perm, iparm,
                   rhs) -> tuple[int, np.ndarray | None]:
    nrhs = 1 if rhs is None or rhs.ndim == 1 else rhs.shape[1]
    b = np.zeros(1) if rhs is None else rhs
    x = np.zeros(1) if rhs is None else np.zeros_like(rhs)
    error = ctypes.c_int32(0)
    null_data = np.zeros(1)
    function(pt.ctypes.data_as(ctypes.POINTER(ctypes.c_int64)),
             ctypes.byref(ctypes.c_int32(maxfct)), ctypes.byref(ctypes.c_int32(mnum)),
             ctypes.byref(ctypes.c_int32(mtype)), ctypes.byref(ctypes.c_int32(phase)),
             ctypes.byref(ctypes.c_int32(n)),
             (null_data if data is None else data).ctypes.data_as(_DOUBLE_P),
             ia.ctypes.data_as(_INT_P), ja.ctypes.data_as(_INT_P), perm.ctypes.data_as(_INT_P),
             ctypes.byref(ctypes.c_int32(nrhs)), iparm.ctypes.data_as(_INT_P),
             ctypes.byref(ctypes.c_int32(0)), b.ctypes.data_as(_DOUBLE_P),
             x.ctypes.data_as(_DOUBLE_P), ctypes.byref(error))
    return error.value, (None if rhs is None else x)


def _release_handle(function, pt, maxfct, mtype, n, ia, ja, perm, iparm) -> None:
    """Phase -1: every factor and the symbolic data of one handle (at its garbage collection).
    Phase 0 alone (the factors) leaked ~50 MB of ordering and symbolic data per handle on an
    18k-unknown plate; here phase 0 frees a factor slot for reuse and -1 ends the handle."""
    try:
        _call(function, pt, maxfct, 1, mtype, -1, n, None, ia, ja, perm, iparm)
    except Exception:  # pragma: no cover - best effort at interpreter shutdown
        pass


class _Pardiso:
    """One PARDISO handle: one matrix type, one sparsity pattern, ``maxfct`` factor slots.

    Phase 11 (analysis) once, then phase 22 (numeric factorization) into a free slot for each
    matrix with that pattern; phase 33 solves with a slot's factor; phase 0 empties a slot when
    its :class:`Factorization` is garbage collected; phase -1 frees the handle when the last
    factorization and the pattern cache have let it go.
    """

    def __init__(self, mtype: int, n: int, ia: np.ndarray, ja: np.ndarray, maxfct: int) -> None:
        self.function = _pardiso_function()
        self.mtype, self.n, self.ia, self.ja, self.maxfct = mtype, n, ia, ja, maxfct
        self.pt = np.zeros(64, dtype=np.int64)
        self.perm = np.zeros(n, dtype=np.int32)
        self.iparm = np.zeros(64, dtype=np.int32)
        # 1-based iparm(k) = self.iparm[k - 1]
        settings = {1: 1,      # these settings, not the defaults
                    2: 2,      # METIS nested dissection ordering
                    8: 0,      # iterative refinement only where pivots were perturbed
                    10: 13 if mtype == 11 else 8,  # pivot perturbation 1e-13 / 1e-8
                    11: 1,     # scaling ...
                    13: 1,     # ... and weighted matching (see the module docstring)
                    21: 1,     # Bunch-Kaufman 1x1 and 2x2 pivots (symmetric indefinite)
                    24: 0, 25: 0, 27: 0, 35: 0}
        for index, value in settings.items():
            self.iparm[index - 1] = value
        self.free_slots = list(range(maxfct, 0, -1))
        self.kept: int | None = None  # the free slot whose factor memory is kept (release)
        self.analysed_with_values = False
        # pivots the first factorization after this handle's analysis perturbed: intrinsic to
        # the matrix family (quadratic tetrahedra with bubbles: ~1e-4 of the pivots, fixed
        # by iterative refinement), so a later factorization perturbing no more keeps the
        # analysis.  Re-analysing on every such factorization cost 3x the numeric phase each
        # (105k-unknown tangent: analysis 4.8 s, numeric factorization 1.65 s)
        self.intrinsic_perturbed: int | None = None
        weakref.finalize(self, _release_handle, self.function, self.pt, maxfct, mtype, n, ia,
                         ja, self.perm, self.iparm)

    def analyse(self, data: np.ndarray) -> None:
        error, _ = _call(self.function, self.pt, self.maxfct, 1, self.mtype, 11, self.n, data,
                         self.ia, self.ja, self.perm, self.iparm)
        if error != 0:
            raise LinearSolverError(f"PARDISO analysis failed (error {error})")
        STATS["analyses"] += 1

    def factor(self, data: np.ndarray) -> tuple[int, tuple[int, int, int]]:
        """Numeric factorization into a free slot: (slot, (positive, negative, perturbed))."""
        with _LOCK:
            slot = self.free_slots.pop()
            if slot == self.kept:
                self.kept = None  # in use again: its memory is reused by phase 22
            error, _ = _call(self.function, self.pt, self.maxfct, slot, self.mtype, 22, self.n,
                             data, self.ia, self.ja, self.perm, self.iparm)
            if error != 0:
                self.release(slot)
                raise LinearSolverError(f"PARDISO factorization failed (error {error})")
            counts = (int(self.iparm[21]), int(self.iparm[22]), int(self.iparm[13]))
        return slot, counts

    def solve(self, slot: int, data: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        b = np.asfortranarray(rhs, dtype=np.float64)
        error, x = _call(self.function, self.pt, self.maxfct, slot, self.mtype, 33, self.n, data,
                         self.ia, self.ja, self.perm, self.iparm, b)
        if error != 0:
            raise LinearSolverError(f"PARDISO solve failed (error {error})")
        return np.ascontiguousarray(x).reshape(rhs.shape)

    def release(self, slot: int) -> None:
        """The slot becomes free again, its factor memory kept for the next factorization
        (the free list is last in, first out), and the slot kept before freed (phase 0).

        Why keep one: a Newton solve lets its previous factorization go once the next is
        made, so factorizations alternate between two slots; freeing a slot's L and U at
        once made MKL allocate and the kernel zero them again for the next one.  Six
        factorizations and solves of the 105k-unknown tetrahedral tangent, three runs each:
        wall median 13.7 s freeing every slot, 12.6 s keeping one; system time 3.7-7.0 s
        against 2.8-3.0 s; 820k page faults against 580k.  At most one factor's memory per
        handle is kept free this way."""
        with _LOCK:
            if self.kept is not None and self.kept != slot:
                self._empty(self.kept)
            self.kept = slot
            self.free_slots.append(slot)

    def _empty(self, slot: int) -> None:
        """Phase 0 for one free slot: its L and U are freed."""
        try:
            _call(self.function, self.pt, self.maxfct, slot, self.mtype, 0, self.n, None,
                  self.ia, self.ja, self.perm, self.iparm)
        except Exception:  # pragma: no cover - best effort at interpreter shutdown
            pass


_MAX_FACTORS = 6  # live factorizations of one pattern sharing one analysis


def _pardiso_ldlt(pattern: _Pattern, upper: np.ndarray
                  ) -> tuple[_Pardiso, int, tuple[int, int, int]]:
    """LDL^T of the symmetric matrix whose PARDISO upper storage is ``upper``, reusing the
    pattern's analysis; a perturbed pivot under a reused analysis earns a fresh one."""
    with _LOCK:
        return _pardiso_ldlt_unlocked(pattern, upper)


def _pardiso_ldlt_unlocked(pattern: _Pattern, upper: np.ndarray
                           ) -> tuple[_Pardiso, int, tuple[int, int, int]]:
    handle = pattern.handle
    reused = handle is not None and bool(handle.free_slots)
    if not reused:
        handle = _fresh_ldlt_handle(pattern, upper)
    else:
        STATS["analysis_reuses"] += 1
    slot, counts = handle.factor(upper)
    if handle.intrinsic_perturbed is None:
        handle.intrinsic_perturbed = counts[2]
    elif counts[2] > handle.intrinsic_perturbed:
        # more perturbed pivots than this analysis gave on the values it was made with: the
        # matching may be stale (values of another kind), so a fresh analysis judges
        logger.debug("PARDISO perturbed %d pivots with a reused analysis (%d with its own"
                     " values): analysing anew", counts[2], handle.intrinsic_perturbed)
        handle.release(slot)
        handle = _fresh_ldlt_handle(pattern, upper)
        slot, counts = handle.factor(upper)
        handle.intrinsic_perturbed = counts[2]
    return handle, slot, counts


def _fresh_ldlt_handle(pattern: _Pattern, upper: np.ndarray) -> _Pardiso:
    """A new LDL^T handle analysed with these values, cached on the pattern."""
    handle = _Pardiso(-2, pattern.size, pattern.upper_ia, pattern.upper_ja, _MAX_FACTORS)
    handle.analyse(upper)
    pattern.handle = handle
    return handle


def _lu_pardiso(scaled: sp.csr_matrix) -> Callable[[np.ndarray], np.ndarray]:
    """PARDISO LU (mtype 11, own handle) of an equilibrated unsymmetric matrix; a perturbed
    pivot hands the verdict (and the solves) to SuperLU."""
    n = scaled.shape[0]
    ia = (scaled.indptr + 1).astype(np.int32)
    ja = (scaled.indices + 1).astype(np.int32)
    data = scaled.data
    handle = _Pardiso(11, n, ia, ja, 1)
    handle.analyse(data)
    slot, (_, _, perturbed) = handle.factor(data)
    if perturbed > 0:
        logger.debug("PARDISO perturbed %d pivots; re-checking with SuperLU", perturbed)
        handle.release(slot)
        return _factorize_scipy(scaled)
    return lambda rhs: handle.solve(slot, data, rhs)


# ---------------------------------------------------------------------------------------------
# SciPy


def _factorize_scipy(scaled: sp.csr_matrix) -> Callable[[np.ndarray], np.ndarray]:
    """SuperLU of the equilibrated matrix; singular (to working precision) raises."""
    import scipy.sparse.linalg as spla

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


def _dense_inertia(scaled: sp.spmatrix) -> tuple[int, int, int]:
    """Counts of a dense LDL^T (Bunch-Kaufman, :func:`scipy.linalg.ldl`): the eigenvalues of
    the 1x1/2x2 blocks of D by sign (a zero as positive), and how many of them are at
    round-off (|d| <= 1e-13 max|d|): PARDISO's convention, where a perturbed pivot is
    counted with the sign it was given."""
    import scipy.linalg as la

    _, block_diagonal, _ = la.ldl(scaled.toarray())
    # D is block diagonal with 1x1 and 2x2 blocks: their eigenvalues in closed form (an
    # eigvalsh of the dense D cost seconds at 2k unknowns)
    d, e = np.diag(block_diagonal).copy(), np.diag(block_diagonal, -1)
    starts = np.flatnonzero(e != 0)
    paired = np.zeros(d.size, dtype=bool)
    paired[starts] = paired[starts + 1] = True
    a, b, c = d[starts], d[starts + 1], e[starts]
    middle, radius = 0.5 * (a + b), np.hypot(0.5 * (a - b), c)
    values = np.concatenate([d[~paired], middle + radius, middle - radius])
    tiny = 1e-13 * np.abs(values).max() if values.size else 0.0
    return (int(np.sum(values >= 0)), int(np.sum(values < 0)),
            int(np.sum(np.abs(values) <= tiny)))


# ---------------------------------------------------------------------------------------------
# The factorization object


class Factorization:
    """``solve(rhs) -> x`` for one factorized matrix, plus what the factorization knows.

    ``backend``: ``"pardiso"`` or ``"scipy"``.  ``symmetric``: the matrix took the LDL^T route.
    ``ldlt_inertia``: (positive, negative, perturbed) read off the factorization itself
    (PARDISO's LDL^T), or ``None`` where the factorization is not an LDL^T (SuperLU, or an
    unsymmetric matrix) -- free to read, so Newton can report the path's inertia at no cost.
    ``inertia``: the same where known, else a dense LDL^T of the matrix (symmetric, at most
    ``DENSE_INERTIA_LIMIT`` unknowns; computed once, when first asked), else ``None``.
    """

    def __init__(self, scaled_solve, row_scale: np.ndarray, col_scale: np.ndarray,
                 backend: str, symmetric: bool = False,
                 counts: tuple[int, int, int] | None = None, scaled_matrix=None) -> None:
        # scaled_matrix: (pattern, upper storage of D A D), kept for a dense inertia on demand
        self._scaled_solve = scaled_solve
        self._row_scale, self._col_scale = row_scale, col_scale
        self.backend = backend
        self.symmetric = symmetric
        self.ldlt_inertia = counts
        self._inertia = counts
        self._scaled_matrix = scaled_matrix if counts is None and symmetric else None

    @property
    def size(self) -> int:
        return self._row_scale.size

    @property
    def inertia(self) -> tuple[int, int, int] | None:
        if self._inertia is None and self._scaled_matrix is not None:
            pattern, upper = self._scaled_matrix
            if pattern.size <= DENSE_INERTIA_LIMIT:
                self._inertia = _dense_inertia(pattern.upper_matrix(upper))
                STATS["inertias"] += 1
            self._scaled_matrix = None
        return self._inertia

    def __call__(self, rhs: np.ndarray) -> np.ndarray:
        start = time.perf_counter()
        rhs = np.asarray(rhs, dtype=np.float64)
        row_scale, col_scale = self._row_scale, self._col_scale
        if rhs.shape[0] != row_scale.size:
            raise ValueError(f"rhs has {rhs.shape[0]} rows, matrix has {row_scale.size}")
        if rhs.ndim == 1:
            x = col_scale * self._scaled_solve(row_scale * rhs)
        else:
            x = col_scale[:, None] * self._scaled_solve(row_scale[:, None] * rhs)
        if not np.all(np.isfinite(x)):
            raise LinearSolverError("linear solve produced non-finite values (singular matrix?)")
        STATS["solves"] += 1
        STATS["solve_seconds"] += time.perf_counter() - start
        return x


def _symmetric_parts(csr: sp.csr_matrix) -> tuple[_Pattern, np.ndarray, np.ndarray] | None:
    """(pattern, scale d, PARDISO upper storage of D A D) if ``csr`` is symmetric (pattern and
    values, after the scaling, to ``_SYMMETRY_TOLERANCE``), else None.

    One symmetric scaling sweep ``d = 1/sqrt(row max)`` (entries of D A D at most 1) makes
    the symmetry test scale invariant; PARDISO's own matching-based scaling does the rest
    (more Ruiz sweeps cost 65 ms each on a 27k-unknown tangent, 4.4M entries, for nothing
    measurable).  The test and the scaled values are computed on the upper entries only:
    at 27k unknowns this costs ~0.05 s beside a 0.4 s numeric factorization.
    """
    if csr.shape[0] == 0:
        return None
    pattern, data = _pattern_of(csr)
    if pattern.empty_row:
        return None
    scale = _symmetric_scaling(data, pattern)
    upper, asymmetry = pattern.scaled_upper(data, scale)
    if asymmetry > _SYMMETRY_TOLERANCE:
        return None
    return pattern, scale, upper


# relative residual a solve with perturbed pivots must reach.  Not less strict: next to the
# knee of an imperfect path (the tetrahedral valve at 65.28 degC) the tangent is nearly
# singular and refinement stagnates at 2e-10; accepting that (1e-8 was tried) let Newton run
# on there for 16-25 iterations where refusing it fails the step at its first iterate (3 s)
# and the step is cut: --until critical took longer with the acceptance (measured twice)
_REFINED_RESIDUAL = 1e-10
_REFINEMENT_STEPS = 5
# below this size a perturbed LDL^T hands over to SuperLU (exact solves, cheap there)
CHECKED_SOLVE_MIN_SIZE = 10_000
# above this size a checked solve that fails raises instead of calling SuperLU (memory)
SUPERLU_FALLBACK_MAX_SIZE = 50_000


def refine_solution(apply: Callable[[np.ndarray], np.ndarray],
                    approximate: Callable[[np.ndarray], np.ndarray], rhs: np.ndarray,
                    target: float = _REFINED_RESIDUAL, steps: int = _REFINEMENT_STEPS
                    ) -> tuple[np.ndarray, float]:
    """Iterative refinement x <- x + P^-1 (b - A x) of ``approximate`` (P^-1, a perturbed
    factorization) on ``apply`` (x -> A x): (x, ||b - A x|| / ||b||) once the relative
    residual reaches ``target``, or where it stops falling by half per step (stagnation: the
    attainable accuracy), or after ``steps`` corrections.

    Why plain refinement and not GMRES preconditioned by P: a perturbed pivot is a low-rank
    error, so ||I - A P^-1|| is small (3e-4 measured) and each step gains that factor; and
    SciPy's GMRES tests the *preconditioned* residual, which for a nearly singular A is
    ||P^-1 b|| times larger than the true one: it stopped at a true residual of 5e-8 whatever
    its iteration count, where two refinement steps reach 2e-10."""
    size = max(float(np.linalg.norm(rhs)), 1e-300)
    x = approximate(rhs)
    residual = rhs - apply(x)
    relative = float(np.linalg.norm(residual)) / size
    for _ in range(steps):
        if relative <= target:
            break
        candidate = x + approximate(residual)
        candidate_residual = rhs - apply(candidate)
        candidate_relative = float(np.linalg.norm(candidate_residual)) / size
        if not candidate_relative < relative:
            break
        stagnant = candidate_relative > 0.5 * relative
        x, residual, relative = candidate, candidate_residual, candidate_relative
        if stagnant:
            break
    return x, relative


def _checked_solve(csr: sp.csr_matrix, scale: np.ndarray, handle: _Pardiso, slot: int,
                   upper: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    """Solves of D A D with PARDISO's (perturbed, iteratively refined) LDL^T whose residual is
    checked: :func:`refine_solution` must reach ``_REFINED_RESIDUAL``; past that the solve
    (and every later one) goes to SuperLU of the equilibrated A (z = D y solves
    A z = D^-1 b), which raises if A is singular."""
    scaled_matrix = sp.diags(scale) @ csr @ sp.diags(scale)
    fallback: list[Callable[[np.ndarray], np.ndarray]] = []

    def superlu() -> Callable[[np.ndarray], np.ndarray]:
        if csr.shape[0] > SUPERLU_FALLBACK_MAX_SIZE:
            # SuperLU's fill on a 3D tangent of 105k unknowns passed 18 GB: a solve that
            # refinement does not restore is a failure the caller handles (Newton
            # cuts its step back), not a reason to exhaust the machine
            raise LinearSolverError(
                f"PARDISO perturbed pivots and its refined solution misses the residual check;"
                f" {csr.shape[0]} unknowns is too many for the SuperLU fallback"
                f" (at most {SUPERLU_FALLBACK_MAX_SIZE}): the matrix is nearly singular")
        equilibrated, row, col = _equilibrate(csr)
        lu = _factorize_scipy(equilibrated)

        def solve_scaled(b: np.ndarray) -> np.ndarray:
            if b.ndim == 1:
                return col * lu(row * (b / scale)) / scale
            return col[:, None] * lu(row[:, None] * (b / scale[:, None])) / scale[:, None]
        return solve_scaled

    def solve(rhs: np.ndarray) -> np.ndarray:
        if not fallback:
            return refined(rhs)
        return fallback[0](rhs)

    def refined(rhs: np.ndarray) -> np.ndarray:
        if rhs.ndim > 1:
            return np.column_stack([refined(rhs[:, j]) for j in range(rhs.shape[1])])
        if not fallback:
            x, relative = refine_solution(lambda v: scaled_matrix @ v,
                                          lambda b: handle.solve(slot, upper, b), rhs)
            if relative <= _REFINED_RESIDUAL:
                return x
            logger.debug("PARDISO's refined solution has residual %.1e: SuperLU takes over",
                         relative)
            fallback.append(superlu())
        return fallback[0](rhs)

    # probe now with a right-hand side that has a component along every pivot: a singular
    # matrix is refused by factorize (SuperLU's verdict), not at its first solve
    refined(np.random.default_rng(0).standard_normal(csr.shape[0]))
    weakref.finalize(solve, handle.release, slot)
    return solve


def _factorize_symmetric(csr: sp.csr_matrix | Callable[[], sp.csr_matrix | None],
                         pattern: _Pattern, scale: np.ndarray, upper: np.ndarray,
                         name: str) -> Factorization:
    """PARDISO's LDL^T of D A D, or (scipy, or PARDISO perturbed a pivot) SuperLU of the
    row/column-equilibrated A exactly as on the LU route, with the inertia from D A D.
    ``csr``: A, or (the PARDISO route) ``() -> A | None`` (None: the caller let A go; a
    fallback then rebuilds it from the upper copy: :func:`factorize`)."""
    if name == "pardiso":
        handle, slot, counts = _pardiso_ldlt(pattern, upper)
        if callable(csr):
            held = csr()  # the caller's A if it still holds it, else A from the upper copy
            csr = held if held is not None or not counts[2] else _from_upper(pattern, scale,
                                                                             upper)
        if counts[2] == 0:
            def scaled_solve(rhs, handle=handle, slot=slot, upper=upper):
                return handle.solve(slot, upper, rhs)

            weakref.finalize(scaled_solve, handle.release, slot)
            return Factorization(scaled_solve, scale, scale, "pardiso", True, counts)
        # perturbed pivots.  A small system goes to SuperLU, whose solves are exact to
        # round-off (a resumed run then repeats the uninterrupted one to 1e-15: the wrinkling
        # wavelength moves by 1e-6 under 1e-10-accurate solves).  A large one keeps PARDISO,
        # which refines each solution iteratively (one perturbed pivot on the CCR tetrahedra's
        # tangents: residual 4e-10, where SuperLU took 8x longer and twice the memory); every
        # solution is checked (refined on the factorization, then SuperLU).
        if csr.shape[0] >= CHECKED_SOLVE_MIN_SIZE:
            logger.debug("PARDISO LDL^T perturbed %d pivots; solutions checked", counts[2])
            return Factorization(_checked_solve(csr, scale, handle, slot, upper), scale,
                                 scale, "pardiso", True, counts)
        logger.debug("PARDISO LDL^T perturbed %d pivots; re-checking with SuperLU", counts[2])
        handle.release(slot)
    else:
        counts = None
    scaled, row_scale, col_scale = _equilibrate(csr)
    lazy = None if counts is not None else (pattern, upper)
    return Factorization(_factorize_scipy(scaled), row_scale, col_scale, name, True, counts,
                         lazy)


def _held(matrix, csr: sp.csr_matrix) -> Callable[[], sp.csr_matrix | None]:
    """``() -> csr`` while the caller still holds ``matrix``, else None (a weak reference:
    what the caller let go is freed before the numeric factorization); an input that takes
    no weak reference (a nested list) is held."""
    try:
        source = weakref.ref(matrix)
    except TypeError:
        return lambda: csr
    return lambda: None if source() is None else _as_square_csr(source())


def _from_upper(pattern: _Pattern, scale: np.ndarray, upper: np.ndarray) -> sp.csr_matrix:
    """A from PARDISO's upper storage of D A D (the symmetric matrix of its upper triangle)."""
    inverse = sp.diags(1.0 / scale)
    return sp.csr_matrix(inverse @ pattern.upper_matrix(upper) @ inverse)


def factorize(matrix, backend: str | None = None, symmetric: bool | None = None
              ) -> Factorization:
    """Factorize a square sparse (or dense) matrix and return ``solve(rhs) -> x``.

    ``rhs`` may be a vector or a 2D array of right-hand sides (columns). The matrix is copied, so
    later changes to the caller's matrix do not affect the factorization.  A symmetric matrix
    is factorized as LDL^T (PARDISO, reusing the analysis of its pattern) or by SuperLU; the
    returned :class:`Factorization` carries its inertia (see there).  ``symmetric=False``
    forces the general LU route (benchmarks and tests compare the two); ``None`` decides by
    the matrix.

    Raises :class:`LinearSolverError` if the matrix is singular (to working precision) or the
    factorization fails.
    """
    start = time.perf_counter()
    csr = _as_square_csr(matrix)
    size = csr.shape[0]
    if size and np.any(np.diff(csr.indptr) == 0):
        raise LinearSolverError("matrix is singular: it has an empty (all-zero) row")
    parts = _symmetric_parts(csr) if symmetric is not False else None
    name = solver_name(backend, size, symmetric=parts is not None)
    if (backend is None and not os.environ.get(ENV_VARIABLE) and not _PARDISO_AVAILABLE
            and size >= PARDISO_MIN_SIZE_UNSYMMETRIC):
        _warn_fallback_once()
    if parts is not None:
        if name == "pardiso":
            # the caller's matrix is let go before the numeric factorization where nothing
            # else holds it (Newton's ``factorize(problem.tangent(...))``): PARDISO reads
            # only the scaled upper copy, and a fallback after perturbed pivots rebuilds A
            # from it.  A Newton iteration at 205k unknowns then peaks without its
            # tangent's values (290 MB) beside the factor
            csr = _held(matrix, csr)
            del matrix
        solve = _factorize_symmetric(csr, *parts, name)
    else:
        scaled, row_scale, col_scale = _equilibrate(csr)
        scaled_solve = _lu_pardiso(scaled) if name == "pardiso" else _factorize_scipy(scaled)
        solve = Factorization(scaled_solve, row_scale, col_scale, name)
    STATS["factorizations"] += 1
    STATS["factor_seconds"] += time.perf_counter() - start
    return solve


def inertia(matrix) -> tuple[int, int, int] | None:
    """(positive, negative, perturbed) eigenvalue counts of a symmetric matrix (Sylvester's law
    of inertia on an LDL^T factorization), or ``None`` where no symmetric-indefinite
    factorization is available (no PARDISO and more than ``DENSE_INERTIA_LIMIT`` unknowns).

    Why: shift-invert Lanczos returns the eigenvalues *nearest* its shift, so a mode whose
    eigenvalue jumps far below zero between two path steps (a film wrinkling at the element
    scale: -5e14 beside +6e9 measured on a bilayer strip) can go unseen; the number of negative
    pivots cannot.  The matrix is scaled symmetrically first (D A D has A's inertia).
    ``positive + negative`` is the size; ``perturbed`` of those pivots were at round-off
    (PARDISO perturbed them; their signs, so the counts, are uncertain by that many).
    PARDISO: the same LDL^T as :func:`factorize` (mtype -2, weighted matching and scaling, the
    pattern's analysis reused, so a stability watch that counts at every step pays the numeric
    factorization only); iparm(14) the pivots it had to perturb (the count is then uncertain:
    the matrix is singular or nearly so).  Fallback: dense ``scipy.linalg.ldl``.

    Only the upper triangle (and diagonal) is read: a matrix symmetric to round-off is counted
    as the symmetric matrix of its upper triangle.
    """
    csr = _as_square_csr(matrix)
    size = csr.shape[0]
    if size == 0:
        return (0, 0, 0)
    if np.any(np.diff(csr.indptr) == 0):
        raise LinearSolverError("matrix has an empty row: inertia undefined (singular)")
    pattern, data = _pattern_of(csr)
    scale = _symmetric_scaling(data, pattern)
    upper, _ = pattern.scaled_upper(data, scale, check=False)  # the upper triangle is counted
    STATS["inertias"] += 1
    if _PARDISO_AVAILABLE:
        handle, slot, counts = _pardiso_ldlt(pattern, upper)
        handle.release(slot)
        return counts
    if size > DENSE_INERTIA_LIMIT:
        return None
    return _dense_inertia(pattern.upper_matrix(upper))


def solve(matrix, rhs: np.ndarray, backend: str | None = None) -> np.ndarray:
    """One-shot convenience: ``factorize(matrix, backend)(rhs)``."""
    return factorize(matrix, backend)(rhs)


# pypardiso's own solver, which the tests compare the direct PARDISO calls with
def _new_pardiso_solver():
    """A fresh pypardiso PyPardisoSolver (mtype 11): an independent reference for tests."""
    import pypardiso

    return pypardiso.PyPardisoSolver(mtype=11)


def _free(solver) -> None:
    """Release a PyPardisoSolver's memory (phase -1)."""
    try:
        solver.free_memory(everything=True)
    except Exception:  # pragma: no cover - best effort at interpreter shutdown
        pass
