"""Stability along an equilibrium path: eigenpairs, critical points, linearised buckling.

Eigenproblem
------------
Stability of an equilibrium is decided by the tangent K = dR/du in the metric M
(``problem.mass()``):
``K v = mu M v``; the state is stable while the smallest mu is positive and a critical point
(bifurcation or limit point) is where it crosses zero.

Saddle-point tangents (displacement u + pressure multipliers p):

    K = [[A, B^T], [B, 0]],   M = [[M_u, 0], [0, 0]].

The pencil (K, M) has ``n_p`` pairs of infinite eigenvalues (the multiplier block, where M
vanishes) and ``n_u - n_p`` finite ones, which are exactly the eigenvalues of the displacement
tangent restricted to the constraint kernel ``ker B`` (the admissible, e.g. isochoric,
perturbations): with Z a basis of ker B, ``Z^T A Z y = mu Z^T M_u Z y``. That is the right
stability criterion for a constrained system — A itself can be indefinite while the constrained
system is stable. Shift-invert handles this without forming Z: ``(K - sigma M)^{-1} M`` maps the
infinite eigenvalues to 0 and the finite ones to ``1/(mu - sigma)``, and K - sigma M is regular.

Symmetry trap
-------------
A *perfect* symmetric structure stays on its symmetric (fundamental) path through a bifurcation,
so a path-following solver never "sees" buckling there except through the eigenvalue crossing —
and round-off or a non-symmetric mesh can make it drift into the mode at an arbitrary later load.
Problems whose perfect path is symmetric should therefore be solved on the symmetric subspace (or
with symmetry boundary conditions) for the fundamental path, use :func:`locate_critical` /
:func:`linear_buckling` for the critical load and mode, and then either add the mode as an
imperfection or switch branch along it. :func:`drift_check` measures the projection of a state
onto a mode so callers can detect an unintended drift into it.
"""

from __future__ import annotations

import hashlib
import logging
import math
import zlib
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from . import linear
from .errors import LinearSolverError, SolverError
from .newton import newton

logger = logging.getLogger(__name__)

# below this size, dense LAPACK is both faster and more robust than ARPACK
_DENSE_LIMIT = 60
# ARPACK's Krylov dimension (ncv) for one eigenpair started from a nearby state's mode
# (:func:`lowest_eigenpairs`, ``krylov``).  Measured on the tetrahedral valve's tangent at
# 65.21 degC (105k unknowns) started from the reference state's mode: ncv 20 (SciPy's
# default) 21 solves, 12.1 s; ncv 8: 9 solves, 6.2 s; ncv 6: 7 solves, 4.3 s; the eigenvalue
# the same to 6e-11
WARM_KRYLOV = 6


def _mass_norm(vector: np.ndarray, mass) -> float:
    value = float(vector @ (mass @ vector))
    return math.sqrt(value) if value > 0 else float(np.linalg.norm(vector))


def _normalize_modes(vectors: np.ndarray, mass) -> np.ndarray:
    """M-normalize (v^T M v = 1) and fix the sign (largest component positive)."""
    vectors = np.array(vectors, dtype=float)
    for column in range(vectors.shape[1]):
        vector = vectors[:, column]
        vector /= _mass_norm(vector, mass)
        if vector[np.argmax(np.abs(vector))] < 0:
            vector *= -1.0
    return vectors


def _default_shift(stiffness: sp.spmatrix, mass: sp.spmatrix) -> float:
    """Zero: shift-invert then finds the eigenvalues nearest zero, which are the ones that
    decide stability.  (A shift scaled by the stiffness-to-mass ratio of the dofs sits far
    below the soft modes when a stiff film shares the model with a soft substrate, and ARPACK
    then returned wrong values: measured on the wrinkling cell, 7.4e15 for 2.64e15.)  If some
    eigenvalues are negative, :func:`lowest_eigenpairs` lowers the shift below them and
    repeats; if K itself is singular the factorization fails and the shift is nudged down.
    """
    if not np.any(np.abs(mass.diagonal()) > 0):
        raise SolverError("mass matrix is zero: no stability metric")
    return 0.0


def _dense_pencil(stiffness, mass, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Finite eigenpairs of a small symmetric pencil with semidefinite M (dense LAPACK).

    Definite M: symmetric ``eigh``. Singular M (multipliers): QZ (``eig``) of the full pencil,
    whose directions where M vanishes give infinite eigenvalues, discarded; the finite ones are
    the kernel-restricted eigenvalues of the module docstring.
    """
    k_dense = stiffness.toarray() if sp.issparse(stiffness) else np.asarray(stiffness, float)
    m_dense = mass.toarray() if sp.issparse(mass) else np.asarray(mass, float)
    m_values = la.eigvalsh(m_dense)
    if m_values.min() > 1e-12 * max(m_values.max(), 1e-300):
        values, vectors = la.eigh(k_dense, m_dense)
        return values[:count], vectors[:, :count]
    values, vectors = la.eig(k_dense, m_dense)
    finite = np.isfinite(values) & (np.abs(values) < 1e200)
    values, vectors = values[finite].real, vectors[:, finite].real
    order = np.argsort(values)[:count]
    return values[order], vectors[:, order]


# (id of M, K's size, nnz and index checksums) -> positions of M's entries in K's pattern
_MASS_POSITIONS: OrderedDict = OrderedDict()


def shifted_pencil(stiffness: sp.csr_matrix, mass: sp.csr_matrix, sigma: float
                   ) -> sp.csr_matrix:
    """K - sigma M on K's own pattern where M's entries all lie in it (else SciPy's
    difference).  Why: SciPy's difference drops the entries that come out zero, K's explicit
    zeros among them, so the shifted matrix's pattern changed with the values and each class
    of the 3D valve earned a second symbolic analysis (16 analyses for 8 patterns)."""
    if sigma == 0.0:
        return stiffness
    key = (id(mass), stiffness.shape[0], stiffness.nnz, mass.nnz,
           zlib.crc32(memoryview(np.ascontiguousarray(stiffness.indices))),
           zlib.crc32(memoryview(np.ascontiguousarray(stiffness.indptr))))
    positions = _MASS_POSITIONS.get(key)
    if positions is None:
        n = stiffness.shape[0]
        stiffness.sort_indices()
        k_keys = (np.repeat(np.arange(n, dtype=np.int64), np.diff(stiffness.indptr)) * n
                  + stiffness.indices)
        m = mass.tocoo()
        m_keys = m.row.astype(np.int64) * n + m.col
        positions = np.searchsorted(k_keys, m_keys)
        inside = positions < k_keys.size
        if not (np.all(inside) and np.array_equal(k_keys[positions], m_keys)):
            return stiffness - sigma * mass
        positions = (positions, m.data.copy(), mass)  # mass kept: its id stays its own
        _MASS_POSITIONS[key] = positions
        while len(_MASS_POSITIONS) > 8:  # a model's parity classes: one mass each
            _MASS_POSITIONS.popitem(last=False)
    index, values, _ = positions
    data = stiffness.data.copy()
    data[index] -= sigma * values  # one entry each: M's pattern has no duplicates
    return sp.csr_matrix((data, stiffness.indices, stiffness.indptr), shape=stiffness.shape)


def start_vector(size: int, start: np.ndarray | None = None) -> np.ndarray:
    """ARPACK's starting vector: the uniform vector, or ``start`` (the mode of a nearby state,
    e.g. the previous point of a path) with a 1 % uniform part, so no eigenvector is
    missing from the Krylov space even where ``start`` is orthogonal to it (a mode that
    changed shape)."""
    uniform = np.ones(size) / math.sqrt(size)
    if start is None:
        return uniform
    start = np.asarray(start, dtype=float).ravel()
    norm = float(np.linalg.norm(start)) if start.size == size else 0.0
    if not (np.isfinite(norm) and norm > 0):
        return uniform
    vector = start / norm + 1e-2 * uniform
    return vector / np.linalg.norm(vector)


def lowest_eigenpairs(stiffness, mass, count: int = 1, shift: float | None = None,
                      tolerance: float = 1e-10, start: np.ndarray | None = None,
                      krylov: int | None = None, factorization=None
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Smallest eigenvalues mu of ``K v = mu M v`` (M semidefinite, zero on multipliers).

    Shift-invert Lanczos (``scipy.sparse.linalg.eigsh`` with ``sigma=shift`` and ``OPinv`` from
    :func:`linear.factorize` of ``K - shift M``): eigenvalues nearest the shift converge first,
    so the shift must lie *below* the spectrum of interest. If any eigenvalue comes out below
    the shift (the shift was not low enough), the shift is lowered below it and the solve is
    repeated, so the returned values are the lowest ones. ``shift=None`` starts from a small
    negative multiple of the stiffness/mass scale; along a path pass the previous eigenvalue
    minus a margin (see :class:`StabilityMonitor`).

    Limitation: the values returned are the ones nearest the shift; an eigenvalue far below it
    (a mode that dives to -1e14 while the soft spectrum sits at +1e9) need not be among them.
    Where that matters count the negative directions with :func:`linear.inertia` (Sylvester),
    as the bilayer scene does at every step.

    For a saddle-point K the values are those of the displacement tangent restricted to the
    constraint kernel (module docstring). Returns ``(values ascending, vectors (n, count))``,
    vectors M-normalized. Small problems (n <= 60) are solved densely.  If ARPACK does not
    converge (a cluster of eigenvalues near the shift: e.g. a film in tension, whose soft
    spectrum is nearly degenerate), :func:`_unconverged_fallback` moves the shift and widens
    the Krylov space, then solves densely up to ``_DENSE_FALLBACK_LIMIT`` unknowns, and only
    then raises a :class:`SolverError` (never ARPACK's own exception).

    ``start``: a guess of the lowest mode (:func:`start_vector`); ``krylov``: ARPACK's ``ncv``
    (default: ``WARM_KRYLOV`` with a start, else SciPy's, 20 for one pair).  Each Lanczos
    vector is one solve with the factorization, and ARPACK builds all ``ncv`` before its
    first convergence test: from the previous path point's mode a short space converges in
    that first pass.

    ``factorization``: the caller's own :func:`linear.factorize` of ``K - shift M`` (``shift``
    then required), used for the first attempt: a stability watch that factorizes K for its
    inertia anyway (Sylvester's count) pays one factorization per class and step, not two.
    """
    if factorization is not None and shift is None:
        raise ValueError("lowest_eigenpairs: a factorization needs the shift it was made at")
    stiffness = sp.csr_matrix(stiffness, dtype=float)
    mass = sp.csr_matrix(mass, dtype=float)
    size = stiffness.shape[0]
    if size <= _DENSE_LIMIT or count >= size - 1:
        values, vectors = _dense_pencil(stiffness, mass, count)
        return values, _normalize_modes(vectors, mass)
    sigma = _default_shift(stiffness, mass) if shift is None else float(shift)
    if krylov is None and start is not None:
        krylov = WARM_KRYLOV
    krylov_space = {} if krylov is None else {"ncv": min(size - 1, max(krylov, 2 * count + 1))}
    for attempt in range(8):
        try:
            solve = factorization if attempt == 0 and factorization is not None else \
                linear.factorize(shifted_pencil(stiffness, mass, sigma))
        except LinearSolverError:
            # the shift hit an eigenvalue: nudge it down (relative to the matrix scale at 0)
            scale = abs(stiffness.diagonal()).max() / max(abs(mass.diagonal()).max(), 1e-300)
            sigma -= 1e-8 * max(abs(sigma), scale)
            continue
        operator = spla.LinearOperator((size, size), matvec=solve, dtype=float)
        try:
            values, vectors = spla.eigsh(stiffness, k=count, M=mass, sigma=sigma, which="LM",
                                         OPinv=operator, tol=tolerance,
                                         v0=start_vector(size, start), **krylov_space)
        except spla.ArpackNoConvergence:
            return _unconverged_fallback(stiffness, mass, count, sigma, tolerance)
        order = np.argsort(values)
        values, vectors = values[order], vectors[:, order]
        if values[0] >= sigma:
            # purification (Ericsson & Ruhe): one application of (K - sigma M)^{-1} M removes
            # spurious components along the (infinite-eigenvalue) multiplier directions
            purified = solve(mass @ vectors) * (values - sigma)
            return values, _normalize_modes(purified, mass)
        sigma = values[0] - max(abs(values[0] - sigma), abs(values[0]), 1e-12)
    raise SolverError("lowest_eigenpairs: could not place the shift below the spectrum")


# a dense generalized eigen-solve of this size takes seconds, not minutes: the last resort
# before giving up on an eigenproblem ARPACK could not converge
_DENSE_FALLBACK_LIMIT = 2500


def _unconverged_fallback(stiffness, mass, count: int, sigma: float, tolerance: float
                          ) -> tuple[np.ndarray, np.ndarray]:
    """What :func:`lowest_eigenpairs` does when shift-invert Lanczos does not converge at
    ``sigma`` (ARPACK's ``ArpackNoConvergence``: a cluster of nearly equal eigenvalues near the
    shift, or a shift that sits on an eigenvalue).  In order: (1) a shift moved below sigma by
    a tenth of the stiffness-to-mass scale with a wider Krylov space (more vectors, more
    iterations), which separates a cluster; (2) the dense pencil for problems up to
    ``_DENSE_FALLBACK_LIMIT`` unknowns; (3) a :class:`SolverError` that names the problem and,
    from Sylvester's inertia (:func:`linear.inertia` of K - sigma M), how many eigenvalues lie
    below the shift, so a caller that only needs the sign has it in the message."""
    size = stiffness.shape[0]
    diag_m = np.abs(mass.diagonal())
    active = diag_m > 0
    scale = float(np.median(np.abs(stiffness.diagonal()[active]) / diag_m[active])) \
        if np.any(active) else 1.0
    shifted = sigma - 0.1 * max(abs(sigma), scale)
    try:
        solve = linear.factorize(stiffness - shifted * mass)
        operator = spla.LinearOperator((size, size), matvec=solve, dtype=float)
        values, vectors = spla.eigsh(stiffness, k=count, M=mass, sigma=shifted, which="LM",
                                     OPinv=operator, tol=tolerance,
                                     ncv=min(size - 1, max(4 * count + 20, 40)),
                                     maxiter=20 * size, v0=np.ones(size) / math.sqrt(size))
        order = np.argsort(values)
        values, vectors = values[order], vectors[:, order]
        if values[0] >= shifted:
            logger.info("lowest_eigenpairs: converged after moving the shift to %.3e", shifted)
            purified = solve(mass @ vectors) * (values - shifted)
            return values, _normalize_modes(purified, mass)
    except (spla.ArpackNoConvergence, LinearSolverError):
        pass
    if size <= _DENSE_FALLBACK_LIMIT:
        logger.info("lowest_eigenpairs: ARPACK did not converge; dense pencil (%d unknowns)",
                    size)
        values, vectors = _dense_pencil(stiffness, mass, count)
        return values, _normalize_modes(vectors, mass)
    below = None
    try:
        counts = linear.inertia(stiffness - sigma * mass)
        below = None if counts is None else counts[1]
    except LinearSolverError:
        pass
    raise SolverError(
        f"lowest_eigenpairs: shift-invert Lanczos did not converge on {size} unknowns (shifts "
        f"{sigma:.3e} and {shifted:.3e}); too large for the dense fallback"
        + ("" if below is None else f"; inertia of K - shift M: {below} negative pivots "
           "(multipliers included)"))


@dataclass
class CriticalPoint:
    """A refined critical point on the path: where the lowest eigenvalue crosses zero."""

    load_parameter: float
    state: np.ndarray
    mode: np.ndarray
    eigenvalue: float
    solves: int  # Newton solves (each to convergence)
    eigensolves: int
    bracket: tuple[float, float] = (math.nan, math.nan)
    history: list[tuple[float, float]] = field(default_factory=list)  # (load, mu) evaluated


def count_below(stiffness, mass, shift: float, reference_negatives: int) -> int | None:
    """How many eigenvalues of K v = mu M v lie below ``shift``: the negative pivots of
    K - shift M beyond ``reference_negatives`` (those of the multipliers, which M does not
    touch), by Sylvester's law of inertia.  None where no LDL^T is available."""
    counts = linear.inertia(sp.csr_matrix(stiffness - shift * mass))
    return None if counts is None else counts[1] - reference_negatives


def lowest_by_slicing(stiffness, mass, reference_negatives: int, *, start: float | None = None,
                      max_slices: int = 60) -> tuple[np.ndarray, np.ndarray] | None:
    """The lowest eigenpair of K v = mu M v when it may lie far below the soft spectrum.

    Spectrum slicing: inertia counts of K - sigma M (:func:`count_below`) walk sigma down by
    decades until no eigenvalue is below it, then bisect (on log |sigma|) to within a factor
    1.5 under the lowest eigenvalue, where shift-invert Lanczos converges at once.  Shift-invert
    at 0 alone returns the values nearest 0 and can miss such a mode (a film wrinkling at the
    element scale: -5e14 beside +6e9).  Returns ``None`` without an LDL^T backend or if no
    eigenvalue is negative.
    """
    stiffness, mass = sp.csr_matrix(stiffness, dtype=float), sp.csr_matrix(mass, dtype=float)
    if count_below(stiffness, mass, 0.0, reference_negatives) in (None, 0):
        return None
    if start is None:  # a typical stiffness-to-mass ratio of the dofs
        diag_m = mass.diagonal()
        active = diag_m > 0
        start = -float(np.median(np.abs(stiffness.diagonal()[active]) / diag_m[active])) or -1.0
    low, high = float(min(start, -1e-300)), 0.0
    for _ in range(max_slices):  # down by decades until nothing is below
        if count_below(stiffness, mass, low, reference_negatives) == 0:
            break
        high, low = low, 10.0 * low
    for _ in range(max_slices):  # bisect in log|sigma| between "none below" and "some below"
        if high < 0 and low / high <= 1.5:
            break
        middle = -math.sqrt(low * high) if high < 0 else 0.5 * low
        if count_below(stiffness, mass, middle, reference_negatives) == 0:
            low = middle
        else:
            high = middle
    return lowest_eigenpairs(stiffness, mass, 1, shift=low)


def stability_tangent(problem, state, load_parameter):
    """The tangent whose spectrum decides stability: ``problem.stability_tangent`` if the
    problem defines one (e.g. the antisymmetric block of a structure whose fundamental path is
    solved on its symmetric subspace), else the tangent itself."""
    own = getattr(problem, "stability_tangent", None)
    return own(state, load_parameter) if own is not None else problem.tangent(state,
                                                                               load_parameter)


def stability_mass(problem):
    """The metric of the stability eigenproblem (``problem.stability_mass`` if defined)."""
    own = getattr(problem, "stability_mass", None)
    return own() if own is not None else problem.mass()


def _stability_at(problem, state, load_parameter, mass, count, shift):
    values, vectors = lowest_eigenpairs(stability_tangent(problem, state, load_parameter), mass,
                                        count, shift)
    return float(values[0]), vectors[:, 0]


def locate_critical(problem, path_points: Sequence[tuple[float, np.ndarray]], *,
                    load_tolerance: float = 1e-8, max_evaluations: int = 60,
                    newton_options: dict | None = None, mass=None,
                    shift: float | None = None,
                    eigenvalues: tuple[float, float] | None = None) -> CriticalPoint:
    """Refine the load where the lowest eigenvalue mu(s) changes sign between two path points.

    ``path_points = [(s_a, state_a), (s_b, state_b)]`` are converged states with mu of opposite
    signs (``eigenvalues`` can pass the known mu_a, mu_b to save two eigensolves). Illinois
    steps on mu(s) (:func:`lce_cli.solver.roots.locate_crossing`, the package's one
    sign-change routine): each evaluation is a Newton solve at s from the linear interpolation
    of the bracketing states, then one eigensolve. It keeps a bracket, so it cannot leave the
    interval, and converges superlinearly (mu is smooth in s). Stops when the bracket is
    narrower than ``load_tolerance`` (or mu vanishes); returns the evaluated point with the
    smallest |mu|.

    Assumes the load parameter is monotone on the path segment (true on a fundamental path
    before a bifurcation; near a limit point use the arclength path's points and a finer step).
    """
    from .roots import locate_crossing

    if len(path_points) != 2:
        raise ValueError("path_points must be two (load_parameter, state) pairs")
    mass = stability_mass(problem) if mass is None else mass
    options = dict(newton_options or {})
    (load_a, state_a), (load_b, state_b) = path_points
    load_a, load_b = float(load_a), float(load_b)
    state_a, state_b = np.asarray(state_a, float), np.asarray(state_b, float)
    counts = {"solves": 0, "eigensolves": 0}
    history: list[tuple[float, float]] = []

    def eigen(state, load):
        counts["eigensolves"] += 1
        return _stability_at(problem, state, load, mass, 1, shift)

    if eigenvalues is None:
        mu_a, mode_a = eigen(state_a, load_a)
        mu_b, mode_b = eigen(state_b, load_b)
    else:
        (mu_a, mu_b), mode_a, mode_b = map(float, eigenvalues), None, None
    if mu_a * mu_b > 0:
        raise SolverError(f"locate_critical: no sign change of the lowest eigenvalue between "
                          f"s={load_a:g} (mu={mu_a:.3e}) and s={load_b:g} (mu={mu_b:.3e})")
    history += [(load_a, mu_a), (load_b, mu_b)]

    def evaluate(load, _start):
        fraction = (load - load_a) / (load_b - load_a)
        state = newton(problem, state_a + fraction * (state_b - state_a), load, **options).state
        counts["solves"] += 1
        mu, mode = eigen(state, load)
        history.append((load, mu))
        return mu, (state, mode)

    load, mu, (state, mode) = locate_crossing(
        evaluate, (load_a, mu_a, (state_a, mode_a)), (load_b, mu_b, (state_b, mode_b)),
        load_tolerance, max_evaluations)
    if mode is None:
        mu, mode = eigen(state, load)
    loads = [h[0] for h in history]
    return CriticalPoint(load_parameter=load, state=state, mode=mode, eigenvalue=mu,
                         solves=counts["solves"], eigensolves=counts["eigensolves"],
                         bracket=(min(loads), max(loads)), history=history)


class StabilityMonitor:
    """Callback helper: the lowest eigenvalue at each converged step, and the first crossing.

    Use inside a path callback, ``monitor(step, load_parameter, state, info)``, and optionally
    ``stop=monitor.stop`` to end the path at the first sign change. After a crossing,
    ``monitor.bracket`` holds the two ``(load_parameter, state)`` points for
    :func:`locate_critical` and ``monitor.bracket_eigenvalues`` their eigenvalues. The shift for
    each eigensolve is extrapolated from the previous eigenvalues, minus a margin, so it stays
    below the lowest eigenvalue as it decreases through zero.
    """

    def __init__(self, problem, *, count: int = 1, mass=None, shift: float | None = None) -> None:
        self.problem = problem
        self.count = count
        self.mass = stability_mass(problem) if mass is None else mass
        self.initial_shift = shift
        self.loads: list[float] = []
        self.eigenvalues: list[float] = []
        self.modes: list[np.ndarray] = []
        self.bracket: list[tuple[float, np.ndarray]] | None = None
        self.bracket_eigenvalues: tuple[float, float] | None = None
        self._previous_state: np.ndarray | None = None

    def _shift(self) -> float | None:
        if not self.eigenvalues:
            return self.initial_shift
        last = self.eigenvalues[-1]
        predicted = last
        if len(self.eigenvalues) >= 2:
            predicted = min(last, 2 * last - self.eigenvalues[-2])
        return predicted - max(abs(last), abs(predicted - last), 1e-12)

    def __call__(self, step: int, load_parameter: float, state: np.ndarray,
                 info: dict | None = None) -> float:
        values, vectors = lowest_eigenpairs(
            stability_tangent(self.problem, state, load_parameter), self.mass, self.count,
            self._shift())
        mu = float(values[0])
        if self.eigenvalues and self.bracket is None and self.eigenvalues[-1] * mu <= 0:
            self.bracket = [(self.loads[-1], self._previous_state), (float(load_parameter),
                                                                      state.copy())]
            self.bracket_eigenvalues = (self.eigenvalues[-1], mu)
        self.loads.append(float(load_parameter))
        self.eigenvalues.append(mu)
        self.modes.append(vectors[:, 0])
        self._previous_state = state.copy()
        if info is not None:
            info["lowest_eigenvalue"] = mu
        return mu

    @property
    def crossed(self) -> bool:
        return self.bracket is not None

    def stop(self, load_parameter: float, state: np.ndarray) -> bool:
        """For ``stop=``: True once the lowest eigenvalue has changed sign."""
        return self.crossed


def monitor(problem, **options) -> StabilityMonitor:
    """Shorthand for :class:`StabilityMonitor` (``count``, ``mass``, ``shift``)."""
    return StabilityMonitor(problem, **options)


@dataclass
class LinearBuckling:
    """Linearised buckling about a state: critical load ``load_parameter = s0 + multiplier``."""

    load_parameter: float
    multiplier: float  # smallest positive mu
    mode: np.ndarray
    multipliers: np.ndarray  # all positive mu found, ascending
    modes: np.ndarray
    step: float  # the finite-difference step eps used for K_sigma
    # v^T K_sigma v / v^T M v for the caller's ``start`` v (nan without one): where v is the
    # lowest mode of (K0, M), the slope d mu / ds of that eigenvalue at s0 (first-order
    # perturbation of the pencil K0 + ds K_sigma), a free by-product of K_sigma
    start_slope: float = math.nan


def geometric_stiffness(problem, state: np.ndarray, load_parameter: float,
                        step: float | None = None, scheme: str = "central"):
    """K_sigma = dK/ds along the linear prestress increment du1 = -K0^{-1} dR/ds.

    ``K(s0 + mu) ~ K0 + mu K_sigma`` on the linearised path ``u0 + mu du1``. Finite difference
    of the assembled tangent, so any problem works:

    * ``central``: (K(u0 + eps du1, s0 + eps) - K(u0 - eps du1, s0 - eps)) / (2 eps); truncation
      O(eps^2), round-off O(macheps/eps): balanced at eps ~ macheps^(1/3) ~ 6e-6 (times the load
      scale max(1, |s0|)), i.e. ~1e-10 relative error. Default.
    * ``forward``: (K(u0 + eps du1, s0 + eps) - K0) / eps with eps ~ sqrt(macheps) ~ 1.5e-8 x
      scale: ~1e-8 relative error, one assembly fewer.

    The prestress increment comes from the problem's own tangent; K0 and K_sigma are the
    stability tangent's (:func:`stability_tangent`), which may be a block of it.
    Both are exact for tangents linear in the prestress (classical buckling); the load scale
    makes eps a *relative* perturbation of s (temperature in °C, a load factor ~1, ...).
    Returns ``(K0, K_sigma, du1, eps)``; :func:`_geometric_stiffness` also the factorization
    of K0 where K0 is the problem's own tangent (its linearised buckling reuses it).
    """
    return _geometric_stiffness(problem, state, load_parameter, step, scheme)[:4]


def prestress_increment(problem, state: np.ndarray, load_parameter: float):
    """(du1 = -K0^{-1} dR/ds with the problem's own tangent K0, K0, its factorization)."""
    load_derivative = np.asarray(problem.load_derivative(state, load_parameter), dtype=float)
    tangent = sp.csr_matrix(problem.tangent(state, load_parameter), dtype=float)
    factorization = linear.factorize(tangent)
    return factorization(-load_derivative), tangent, factorization


def _geometric_stiffness(problem, state: np.ndarray, load_parameter: float,
                         step: float | None, scheme: str, prestress: np.ndarray | None = None,
                         tangent0=None):
    """:func:`geometric_stiffness` and the factorization of K0, or None where the stability
    tangent differs from the problem's (a block, a symmetric part) or ``prestress`` (du1,
    known already) was given.  ``tangent0``: the stability tangent at (state, s) if the
    caller has it (not assembled again)."""
    if prestress is None:
        prestress, tangent, factorization = prestress_increment(problem, state, load_parameter)
    else:
        tangent = factorization = None
    if tangent0 is None:
        tangent0 = stability_tangent(problem, state, load_parameter)
    tangent0 = sp.csr_matrix(tangent0, dtype=float)
    same = tangent is not None and tangent0.shape == tangent.shape and (
        tangent0 - tangent).count_nonzero() == 0
    scale = max(1.0, abs(load_parameter))
    eps64 = np.finfo(float).eps
    if scheme == "central":
        eps = step if step is not None else eps64 ** (1.0 / 3.0) * scale
        plus = stability_tangent(problem, state + eps * prestress, load_parameter + eps)
        minus = stability_tangent(problem, state - eps * prestress, load_parameter - eps)
        k_sigma = _difference(plus, minus, 2.0 * eps)
    elif scheme == "forward":
        eps = step if step is not None else math.sqrt(eps64) * scale
        plus = stability_tangent(problem, state + eps * prestress, load_parameter + eps)
        k_sigma = _difference(plus, tangent0, eps)
    else:
        raise ValueError("scheme must be 'central' or 'forward'")
    return tangent0, sp.csr_matrix(k_sigma), prestress, eps, factorization if same else None


def _difference(a, b, divisor: float) -> sp.csr_matrix:
    """(a - b) / divisor.  Two tangents of one problem share their CSR structure (assembled
    on its fixed pattern): then the difference of their data arrays (SciPy's sparse
    subtraction merges the patterns row by row: 10 ms a class on the 3D valve)."""
    a, b = sp.csr_matrix(a, dtype=float), sp.csr_matrix(b, dtype=float)
    if linear.same_structure(a, b):
        return sp.csr_matrix(((a.data - b.data) / divisor, a.indices, a.indptr),
                             shape=a.shape)
    return (a - b) / divisor


def _positive_real(inverse_values: np.ndarray) -> np.ndarray:
    """The real, positive 1/mu among Arnoldi's values (complex pairs and round-off dropped)."""
    return (np.abs(inverse_values.imag) <= 1e-8 * np.abs(inverse_values)) \
        & (inverse_values.real > 1e-14 * np.abs(inverse_values).max(initial=0.0))


# Arnoldi's Krylov dimension in :func:`linear_buckling` when started from a guess of the mode
# (the lowest mode of (K0, M)).  The 3D valve's nine predictions took 309 operator
# applications with 20 (SciPy's default), 279 with 12, 297 with 8, 382 with 6.
LINEAR_BUCKLING_WARM_KRYLOV = 12


def linear_buckling(problem, state: np.ndarray, load_parameter: float, count: int = 1, *,
                    step: float | None = None, scheme: str = "central",
                    mass=None, prestress: np.ndarray | None = None, factorization=None,
                    start: np.ndarray | None = None, tangent=None) -> LinearBuckling:
    """Linearised buckling about ``(state, load_parameter)`` (ABAQUS *BUCKLE analogue).

    Solves ``(K0 + mu K_sigma) v = 0`` for the smallest positive mu (:func:`geometric_stiffness`
    gives K_sigma). Neither K0 (saddle point with multipliers) nor K_sigma (indefinite) need be
    definite, so the symmetric-definite ARPACK modes do not apply; instead the equivalent
    *standard* problem

        K0^{-1} (-K_sigma) v = (1/mu) v

    (the form ``K_sigma v = (-1/mu) K0 v``) is solved by non-symmetric ARPACK with the factorized
    K0: the largest |1/mu| are the smallest |mu|; positive real ones are kept. Multiplier and
    prestress-free directions give 1/mu = 0 and never appear. Modes are M-normalized.
    ``prestress``: du1 (:func:`prestress_increment`) where the caller knows it: the class
    views of one path share the path's tangent, so their du1 is one solve
    (:func:`views_buckling`).  ``factorization``: the caller's :func:`linear.factorize` of K0
    (the stability tangent at ``state``, passed as ``tangent`` so it is not assembled
    again), e.g. the one its lowest eigenvalue at shift 0 was computed with; ``start``: a
    guess of the mode for Arnoldi's first vector
    (:func:`start_vector`; the lowest mode of (K0, M) lies close to the buckling mode).
    Returns :class:`LinearBuckling`; raises :class:`SolverError` if no positive mu is found.
    """
    mass = stability_mass(problem) if mass is None else mass
    tangent0, k_sigma, _, eps, solve = _geometric_stiffness(problem, state, load_parameter,
                                                             step, scheme, prestress, tangent)
    size = tangent0.shape[0]
    if factorization is not None:
        solve = factorization
    elif solve is None:
        solve = linear.factorize(tangent0)
    wanted = min(size - 2, max(2 * count + 4, 8))
    if size <= _DENSE_LIMIT or wanted < count:
        operator = solve(-k_sigma.toarray())
        inverse_values, vectors = la.eig(operator)
        keep = _positive_real(inverse_values)
    else:
        operator = spla.LinearOperator((size, size), matvec=lambda v: solve(-(k_sigma @ v)),
                                       dtype=float)
        # The largest |1/mu| first: if they hold ``count`` positive ones, those are the
        # largest positive 1/mu (any larger would be among them), so a small request is exact
        # whenever it finds enough; else the wider one.  On the 3D valve's eight classes the
        # request of one takes 21-81 operator applications (309 in all) where a request of
        # two took 21-162 (523), and the wider one 125-208 (the same multipliers to 1e-13).
        krylov = 20 if start is None else LINEAR_BUCKLING_WARM_KRYLOV
        for request in (min(size - 2, count), wanted):
            inverse_values, vectors = spla.eigs(
                operator, k=request, which="LM", tol=1e-10,
                ncv=min(size - 1, max(krylov, 2 * request + 1)),
                v0=start_vector(size, start))
            keep = _positive_real(inverse_values)
            if np.count_nonzero(keep) >= count:
                break
    if not np.any(keep):
        raise SolverError("linear_buckling: no positive buckling multiplier (the prestress does "
                          "not destabilize, or the load must be reversed)")
    multipliers = 1.0 / inverse_values.real[keep]
    modes = vectors[:, keep].real
    order = np.argsort(multipliers)[:count]
    multipliers, modes = multipliers[order], _normalize_modes(modes[:, order], mass)
    slope = math.nan
    if start is not None and np.size(start) == size:
        weight = float(start @ (mass @ start))
        if weight > 0:
            slope = float(start @ (k_sigma @ start)) / weight
    return LinearBuckling(load_parameter=float(load_parameter + multipliers[0]),
                          multiplier=float(multipliers[0]), mode=modes[:, 0],
                          multipliers=multipliers, modes=modes, step=eps, start_slope=slope)


def views_buckling() -> Callable:
    """``predict(view, state, s) -> LinearBuckling`` for the class views of one path: each
    view's tangent and load derivative are the path's, so the prestress increment du1 is
    solved once per (state, s) and shared (on the 3D valve: one tangent, one factorization
    and two residuals instead of eight of each)."""
    memo: dict[tuple, np.ndarray] = {}

    def owner(method) -> int:  # the problem a (bound) method belongs to
        return id(getattr(method, "__self__", method))

    def predict(view, state: np.ndarray, load_parameter: float, **shared) -> LinearBuckling:
        state = np.asarray(state, dtype=float)
        key = (owner(view.tangent), owner(view.load_derivative), float(load_parameter),
               state.shape,
               hashlib.blake2b(np.ascontiguousarray(state).data, digest_size=16).digest())
        if key not in memo:
            memo.clear()
            memo[key] = prestress_increment(view, state, load_parameter)[0]
        return linear_buckling(view, state, load_parameter, prestress=memo[key], **shared)

    return predict


def drift_check(state: np.ndarray, mode: np.ndarray, mass=None, *,
                relative: bool = False) -> float:
    """Amplitude of ``state`` along ``mode``: ``(mode^T M state) / (mode^T M mode)``.

    With ``relative=True`` the amplitude times ||mode||_M divided by ||state||_M (0 = no drift,
    1 = the state is the mode). On a symmetric fundamental path the projection onto an
    antisymmetric buckling mode should stay at round-off; growth means the solution drifted into
    the mode (see the module docstring). ``mass=None`` uses the Euclidean inner product.
    """
    state = np.asarray(state, float)
    mode = np.asarray(mode, float)
    weighted_mode = mode if mass is None else mass @ mode
    mode_norm2 = float(mode @ weighted_mode)
    if mode_norm2 <= 0:
        raise ValueError("mode has zero norm in the given metric")
    amplitude = float(weighted_mode @ state) / mode_norm2
    if not relative:
        return amplitude
    weighted_state = state if mass is None else mass @ state
    state_norm = math.sqrt(max(float(state @ weighted_state), 0.0))
    return 0.0 if state_norm == 0 else abs(amplitude) * math.sqrt(mode_norm2) / state_norm
