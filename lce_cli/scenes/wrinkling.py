"""Wrinkling (paper Fig. 5): a stiff thin film on an LCE substrate heated until it wrinkles.

Model (2D, the x-y plane; x along the director, y through the thickness):

* substrate 0 <= y <= H = ratio x h, incompressible neo-Hookean LCE (mixed Q2/P1disc) with the
  eigen-stretch of eq. 1, on a rigid base; film H <= y <= H + h, compressible neo-Hookean
  (finite bulk modulus, no eigen-stretch, ``Region(thermal=False)``), bonded.
* The substrate's contraction along x is imposed kinematically: the cell is periodic in x and
  every x displacement is split as u_x = (lambda_x(s) - 1) X + v_x with v periodic, v = 0 on the
  base.  lambda_x(s) is the *free* (sigma_xx = sigma_yy = 0) in-plane stretch of the substrate
  with the eigen-stretch, solved from the material law (``free_in_plane_stretch``): with F33 = 1
  (``plane_strain``, the paper's 2D model) it is rho^(3/4), rho = r(T)/r(T_ref); with
  ``generalized_plane_strain`` (F33 = G33) it is G_xx = rho.  The film strain is
  eps = 1 - lambda_x.  (A free bilayer would curl instead: the film's membrane stiffness is
  ~100x the substrate's.)  Under generalised plane strain the film, which has no eigen-stretch,
  keeps F33 = 1: the out-of-plane mismatch between film and substrate is outside a 2D model.
* v_x = 0 on the line x = 0 selects the modes symmetric about it (u_y ~ cos kx, crest at x = 0);
  the antisymmetric partners have the same eigenvalues, so nothing is lost, the eigenvalues are
  simple and the amplitude is read at nodes.

Critical strain of one cell (width W): the fundamental state is homogeneous in x (flat film,
uniformly compressed; the substrate stays stress free), so it is solved on the x-invariant
subspace (v_x = 0, u_y tied along each row of nodes): Newton cannot drift into the mode there
(the symmetry trap of a perfect periodic cell).  The stability problem is the periodic cell's
tangent at that state (``FlatPath.stability_tangent``).  Linearised buckling about the flat state
at s0 gives s0 + mu; repeated once about the flat state at that load it is converged (the
fundamental state is exactly known on the subspace, so this is the nonlinear critical point, see
``critical_strain_of_cell``).

Wavelength selection: a cell of width W admits the wavelengths W/n; with one wavelength per cell
the critical strain eps_c(W) is minimised over W by bounded Brent on log W, bracketed by
+-35 % around the finite-depth analytic wavelength.  A cell of ``geometry.cell_wavelengths``
wavelengths then shows the same critical strain and wavelength (its lowest mode is read by
Fourier analysis of the surface deflection): no other wavelength is lower (domain independence).

Post-buckling: the critical mode scaled to A0 = imperfection x h (the paper's A0/h = 2.5e-3) is a
geometric imperfection of the mesh; the heating path goes to just below the critical load, the
first step beyond starts from the mode scaled to eq. 3's amplitude (branch switching: a load step
across the sharp bifurcation of a nearly perfect cell otherwise lands on the unstable flat
branch), then load control to the final temperature.  The amplitude is half the peak-to-peak
height of the film surface; eq. 3 is evaluated at the film strain the model produces with the
model's eps_c.
"""

from __future__ import annotations

import math
import time
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq
from skfem import MeshQuad

from lce_cli.analysis.checks import Checks
from lce_cli.analysis.symmetry import SymmetryPlane, kept_planes
from lce_cli.config.errors import CaseError
from lce_cli.forms.mixed import MixedAssembler
from lce_cli.meshing import (
    wrinkling_divisions,
)
from lce_cli.model import Constraints, FEProblem, Region
from lce_cli.scenes.base import (
    Scene,
    SceneResult,
    SubspacePath,
    checkpointed_load_control,
    inverse_bulk_modulus,
    newton_options,
    output_mesh,
    record_and_checkpoint,
    shear_modulus,
    thermal_load,
)
from lce_cli.solver.errors import SolverError
from lce_cli.theory import wrinkling_theory as theory

# ----------------------------------------------------------------------------- mesh
# refinement 1 (chosen on the convergence study in bench/bench_wrinkling.py)
divisions = wrinkling_divisions  # the cell's element counts (lce_cli.meshing)


def graded_depth(H: float, first: float, elements: int) -> np.ndarray:
    """Nodes on [0, H] with the top element of height ``first`` and sizes growing
    geometrically toward the base (y = 0); uniform if that is already coarse enough."""
    if elements * first >= H:
        return np.linspace(0.0, H, elements + 1)
    growth = brentq(lambda q: first * (q**elements - 1.0) / (q - 1.0) - H, 1.0 + 1e-12, 10.0)
    sizes = first * growth ** np.arange(elements)  # from the top down
    tops = H - np.concatenate([[0.0], np.cumsum(sizes)])
    tops[-1] = 0.0
    return tops[::-1]


def cell_mesh(width: float, wavelengths: int, h: float, H: float, counts: dict) -> MeshQuad:
    x = np.linspace(0.0, width, int(counts["x"]) * wavelengths + 1)
    y = np.concatenate([graded_depth(H, counts["first"] * h, int(counts["substrate"])),
                        H + np.linspace(0.0, h, int(counts["film"]) + 1)[1:]])
    return MeshQuad.init_tensor(x, y)


# ----------------------------------------------------------------------------- problems
class Geometry:
    """What every cell of one case shares: film, substrate, load and the stretch lambda_x(s)."""

    def __init__(self, case, load=None, ratio: float | None = None):
        self.case = case
        self.load = load or thermal_load(case)
        self.h = case.film.thickness
        self.ratio = case.substrate.ratio if ratio is None else ratio
        self.H = self.ratio * self.h
        self.kinematics = case.model
        self.mu_s = shear_modulus(case.lce.E, 0.5)
        self.stretch_x = lru_cache(maxsize=4096)(self._stretch_x)

    def _stretch_x(self, load_parameter: float) -> float:
        G = self.load.eigen_stretch_at(load_parameter)
        return theory.free_in_plane_stretch(G, self.kinematics, self.mu_s)[0]

    def film_strain(self, load_parameter: float) -> float:
        return theory.film_strain_from_stretch(self.stretch_x(float(load_parameter)))

    def load_parameter_at_strain(self, strain: float) -> float:
        """s where the film strain reaches ``strain`` (nan if beyond the final temperature)."""
        f = lambda s: self.film_strain(s) - strain  # noqa: E731
        if f(1.0) < 0:
            return math.nan
        return brentq(f, 0.0, 1.0, xtol=1e-14)


def _regions(case, mesh, H):
    centres = mesh.p[1, mesh.t].mean(axis=0)
    film = np.flatnonzero(centres > H)
    substrate = np.flatnonzero(centres <= H)
    return [Region("substrate", substrate, shear_modulus(case.lce.E, 0.5), 0.0, thermal=True),
            Region("film", film, shear_modulus(case.film.E, case.film.nu),
                   inverse_bulk_modulus(case.film.E, case.film.nu), thermal=False)]


def _rows(y: np.ndarray, scale: float) -> np.ndarray:
    return np.round(y / scale * 1e7).astype(np.int64)


class Cell:
    """The periodic cell (``periodic``) and its x-invariant subspace (``flat``) on one mesh.

    ``reference_mesh`` (perfect) supplies the node matching of the ties, so the same
    constraints serve an imperfect mesh with the same topology."""

    def __init__(self, geometry: Geometry, width: float, wavelengths: int, counts: dict,
                 mesh=None, flat: bool = True):
        self.geometry, self.width, self.wavelengths = geometry, width, wavelengths
        case = geometry.case
        self.reference_mesh = cell_mesh(width, wavelengths, geometry.h, geometry.H, counts)
        self.mesh = mesh if mesh is not None else self.reference_mesh
        kinematics = geometry.kinematics
        self.assembler = MixedAssembler(self.mesh, kinematics)
        reference_locs = MixedAssembler(self.reference_mesh, kinematics).basis.doflocs \
            if mesh is not None else self.assembler.basis.doflocs
        X, Y = reference_locs
        n_u = self.assembler.n_u
        tol = 1e-9 * width
        left, right = np.flatnonzero(X < tol), np.flatnonzero(X > width - tol)
        bottom, top = np.flatnonzero(Y < 1e-9 * geometry.H), np.flatnonzero(
            Y > geometry.H + geometry.h * (1 - 1e-9))
        rows = _rows(Y, geometry.h)
        left_of_row = dict(zip(rows[left], left, strict=False))
        right_master = np.array([left_of_row[r] for r in rows[right]])
        self.top = top[np.argsort(X[top])]
        self.top_x = X[self.top]
        x_positions = self.assembler.basis.doflocs[0]

        def offset(load_parameter: float) -> np.ndarray:
            full = np.zeros(n_u)
            full[0::2] = (geometry.stretch_x(float(load_parameter)) - 1.0) * x_positions
            return full

        self.offset = offset
        regions = _regions(case, self.mesh, geometry.H)
        fixed = np.concatenate([2 * bottom, 2 * bottom + 1, 2 * left])
        slaves = np.concatenate([2 * right, 2 * right + 1])
        masters = np.concatenate([2 * right_master, 2 * right_master + 1])
        self.periodic = FEProblem(self.assembler, regions, geometry.load,
                                  Constraints(n_u, np.unique(fixed), slaves, masters, offset))
        self.flat = None
        self.path = None
        if flat:
            self._build_column(counts, rows, X, left)
            self.path = FlatPath(self)

    def _build_column(self, counts, rows, X, left) -> None:
        """The x-invariant fundamental state is solved on a one-element-wide periodic column
        with the cell's rows of nodes and elements (a narrow column admits no wrinkle, so it is
        regular and its solution is the flat state); it maps row by row onto the cell.  (Tying
        u_y along rows of the cell itself leaves the x-moments of the P1-disc pressures without
        an equation: singular.)"""
        geometry = self.geometry
        dx = self.width / (int(counts["x"]) * self.wavelengths)
        y_nodes = np.unique(self.reference_mesh.p[1])
        column = MeshQuad.init_tensor(np.array([0.0, dx]), y_nodes)
        assembler = MixedAssembler(column, geometry.kinematics)
        cx, cy = assembler.basis.doflocs
        tol = 1e-9 * dx
        c_left, c_right = np.flatnonzero(cx < tol), np.flatnonzero(cx > dx - tol)
        c_bottom = np.flatnonzero(cy < 1e-9 * geometry.H)
        c_rows = _rows(cy, geometry.h)
        c_left_of_row = dict(zip(c_rows[c_left], c_left, strict=False))
        c_mid_of_row = {r: i for r, i, x in zip(c_rows, range(cx.size), cx, strict=False)
                        if tol < x < dx - tol}
        master = np.array([c_left_of_row[r] for r in c_rows[c_right]])
        n_u = assembler.n_u
        positions = cx

        def offset(load_parameter: float) -> np.ndarray:
            full = np.zeros(n_u)
            full[0::2] = (geometry.stretch_x(float(load_parameter)) - 1.0) * positions
            return full

        fixed = np.unique(np.concatenate([2 * c_bottom, 2 * c_bottom + 1, 2 * c_left]))
        slaves = np.concatenate([2 * c_right, 2 * c_right + 1])
        masters = np.concatenate([2 * master, 2 * master + 1])
        self.flat = FEProblem(assembler, _regions(geometry.case, column, geometry.H),
                              geometry.load, Constraints(n_u, fixed, slaves, masters, offset))
        # cell node -> column node of its row (vertex line or mid line), cell element -> row
        cell_x_fraction = np.round(X / dx * 2).astype(int) % 2  # 1 on the mid lines
        self._node_map = np.array([
            c_mid_of_row[r] if odd else c_left_of_row[r]
            for r, odd in zip(rows, cell_x_fraction, strict=False)])
        cell_centres = self.reference_mesh.p[1, self.reference_mesh.t].mean(axis=0)
        column_centres = column.p[1, column.t].mean(axis=0)
        order = np.argsort(column_centres)
        self._element_map = order[np.clip(np.searchsorted(column_centres[order], cell_centres),
                                          0, column.nelements - 1)]
        assert np.allclose(column_centres[self._element_map], cell_centres,
                           atol=1e-6 * geometry.h)

    def cell_full_state(self, column_state: np.ndarray, load_parameter: float) -> np.ndarray:
        """The cell's full dof vector of the column's (x-invariant) state."""
        column_full = self.flat.full_state(column_state, load_parameter)
        n_u_col = self.flat.assembler.n_u
        fluctuation = (column_full[:n_u_col] - self.flat.constraints.prescribed(load_parameter))
        fluctuation = fluctuation.reshape(-1, 2)[self._node_map].ravel()
        u = fluctuation + self.periodic.constraints.prescribed(load_parameter)
        per = self.assembler.pressure_per_element
        p = column_full[n_u_col:].reshape(-1, per)[self._element_map].ravel()
        return np.concatenate([u, p])

    # ----------------------------------------------------------- measurements
    def surface_deflection(self, full: np.ndarray) -> np.ndarray:
        """Current height of the film surface nodes (ordered by X), mean removed."""
        y = self.mesh_doflocs()[1][self.top] + full[2 * self.top + 1]
        return y - y.mean()

    def mesh_doflocs(self):
        return self.assembler.basis.doflocs

    def amplitude(self, full: np.ndarray) -> float:
        y = self.surface_deflection(full)
        return 0.5 * float(y.max() - y.min())

    def dominant_wavelength(self, full_u: np.ndarray) -> float:
        """W / m of the strongest Fourier harmonic m of the surface u_y (uniform nodes)."""
        w = full_u[2 * self.top + 1][:-1]  # periodic: drop the repeated end node
        spectrum = np.abs(np.fft.rfft(w - w.mean()))
        m = int(np.argmax(spectrum[1:]) + 1)
        return self.width / m

    def expand(self, problem: FEProblem, vector: np.ndarray) -> np.ndarray:
        """Full displacement vector of a free-unknown vector (no offset: a mode / increment)."""
        full = np.zeros(problem.assembler.n_u)
        mapped = np.flatnonzero(problem.mapping[: problem.assembler.n_u] >= 0)
        full[mapped] = vector[problem.mapping[mapped]]
        return full

    def reduce_displacement(self, problem: FEProblem, full_u: np.ndarray) -> np.ndarray:
        """Free unknowns of a full displacement (masters take their own value; zero pressure)."""
        state = np.zeros(problem.size)
        mapping = problem.mapping[: problem.assembler.n_u]
        mapped = np.flatnonzero(mapping >= 0)
        state[mapping[mapped]] = full_u[mapped]
        return state


def FlatPath(cell: Cell) -> SubspacePath:
    """Fundamental path on the x-invariant column; stability on the periodic cell."""
    return SubspacePath(cell.flat, cell.periodic, cell.cell_full_state)


# ----------------------------------------------------------------------------- stability
DENSE_BUCKLING_LIMIT = 2500  # unknowns: a dense nonsymmetric eigen-solve takes seconds here
class NoWrinkling(SolverError):
    """The prestress of the flat state does not destabilise the cell (the film is not in
    compression): no positive buckling multiplier exists, so there is no critical load."""


def buckling_multiplier(path, state: np.ndarray, load_parameter: float,
                        count: int = 2) -> tuple[float, np.ndarray]:
    """Smallest positive mu of (K0 + mu K_sigma) v = 0 about a state (what
    :func:`lce_cli.solver.stability.linear_buckling` solves, with K_sigma from its
    ``geometric_stiffness``), by ARPACK on K0^-1 (-K_sigma) asking only for the ``count``
    eigenvalues of largest real part (the largest positive 1/mu): for a cell of a few
    thousand unknowns this is ~4x cheaper than linear_buckling's eight of largest modulus,
    whose Ritz-vector extraction dominated the wavenumber search.

    A film in tension has no positive 1/mu: the eigenvalues of largest real part then cluster
    at 0 and ARPACK does not converge (the traceback of ``lce.director=[0, 1, 0]``).  That
    case, and any other non-convergence, falls back to the eight of largest modulus (as
    linear_buckling), then to the dense operator on small cells; :class:`NoWrinkling` if no
    positive multiplier exists, a :class:`SolverError` if nothing converges."""
    import scipy.linalg as la
    import scipy.sparse.linalg as spla

    from lce_cli.solver import linear
    from lce_cli.solver.stability import geometric_stiffness

    tangent0, k_sigma, _, _ = geometric_stiffness(path, state, load_parameter)
    solve = linear.factorize(tangent0)
    size = tangent0.shape[0]
    operator = spla.LinearOperator((size, size), matvec=lambda v: solve(-(k_sigma @ v)),
                                   dtype=float)
    start = np.ones(size) / math.sqrt(size)
    attempts = [dict(k=count, which="LR"), dict(k=min(size - 2, 8), which="LM")]
    values = vectors = None
    for options in attempts:
        try:
            values, vectors = spla.eigs(operator, tol=1e-12, v0=start, **options)
            break
        except spla.ArpackNoConvergence:
            continue
    if values is None:
        if size > DENSE_BUCKLING_LIMIT:
            raise SolverError(f"buckling_multiplier: ARPACK did not converge on the {size}-"
                              "unknown cell (largest real part and largest modulus tried)")
        values, vectors = la.eig(solve(-k_sigma.toarray()))
    positive = (values.real > 1e-14 * np.abs(values).max(initial=0.0)) \
        & (np.abs(values.imag) <= 1e-8 * np.abs(values))
    if not np.any(positive):
        raise NoWrinkling("buckling_multiplier: the prestress does not destabilise the cell")
    best = int(np.argmax(np.where(positive, values.real, -np.inf)))
    mode = vectors[:, best].real
    return float(1.0 / values[best].real), mode / np.linalg.norm(mode)


def critical_strain_of_cell(cell: Cell, iterations: int = 2, backoff: float = 0.95) -> dict:
    """Critical load of a perfect cell by linearised buckling about the flat state: first about
    the reference (s0 = 0), then about the flat state at ``backoff`` x the prediction (below the
    critical point, where the tangent is regular and the multiplier small and positive), and so
    on (``iterations`` in all).  The flat state is exact on the column, so the iteration
    converges to the nonlinear critical point; ``history`` holds the predictions (the change of
    the last one measures the nonlinearity).  Returns s_critical, strain_critical, the mode
    (free unknowns of the periodic cell), the flat state at the last linearisation and the
    history."""
    from lce_cli.solver.newton import newton

    path = cell.path
    options = newton_options(cell.geometry.case)
    s0, state = 0.0, path.initial_state()
    history = []
    for iteration in range(iterations):
        if iteration:
            # never beyond the final temperature: a cell that does not buckle in the range
            # (its prediction s > 1) is linearised at T_final, where eq. 1 still holds
            s0 = min(backoff * history[-1], 1.0)
            state = newton(path, state, s0, **options).state
        multiplier, mode = buckling_multiplier(path, state, s0)
        history.append(s0 + multiplier)
    s_critical = history[-1]
    return {"s_critical": s_critical, "strain_critical": cell.geometry.film_strain(s_critical),
            "mode": mode, "flat_state": state, "linearised_at": s0,
            "history": history, "dofs": cell.periodic.size}


def _parabola(points):
    """Vertex (x, f) of the parabola through three (x, f) points (None if not convex)."""
    (x0, f0), (x1, f1), (x2, f2) = points
    d01, d12 = (f1 - f0) / (x1 - x0), (f2 - f1) / (x2 - x1)
    curvature = (d12 - d01) / (x2 - x0)
    if curvature <= 0:
        return None
    slope = d01 - curvature * (x0 + x1)  # f = c + slope x + curvature x^2
    x = -slope / (2 * curvature)
    return x, f1 + slope * (x - x1) + curvature * (x * x - x1 * x1)


def search_wavelength(geometry: Geometry, counts: dict, *, guess: float | None = None,
                      spacing: float = 0.08, xatol: float = 2e-3, max_evaluations: int = 12,
                      iterations: int = 2) -> dict:
    """Minimise the critical strain eps_c(W) of a one-wavelength cell over its width W.

    Successive parabolic interpolation in log W: three cells at guess x e^(-spacing, 0,
    +spacing) (guess: the finite-depth no-slip route), the vertex of their parabola, then the
    parabola through the best point and its two neighbours, until the vertex moves less than
    ``xatol`` (in log W).  eps_c is smooth and nearly quadratic in log W near its minimum
    (eps/eps_c = 1 + x^2 + x^3/3 + ... for the half space), so this takes 4-5 evaluations
    where bounded Brent took 8; a vertex outside the points shifts the bracket instead (no
    extrapolation beyond 2 spacings).  Returns the width, the minimum critical strain (from
    an evaluated cell, never an interpolated value) and every evaluation."""
    case = geometry.case
    if guess is None:
        guess = theory.finite_depth_critical_strain(geometry.h, geometry.H, case.film.E,
                                                    case.film.nu, case.lce.E)[1]
    started = time.perf_counter()
    evaluated: dict[float, tuple[float, float]] = {}

    def eps(x: float) -> float:
        if x not in evaluated:
            result = critical_strain_of_cell(Cell(geometry, guess * math.exp(x), 1, counts),
                                             iterations)
            evaluated[x] = (result["strain_critical"], result["s_critical"])
        return evaluated[x][0]

    for x in (-spacing, 0.0, spacing):
        eps(x)
    previous = math.inf
    while len(evaluated) < max_evaluations:
        xs = sorted(evaluated)
        best = min(xs, key=lambda x: evaluated[x][0])
        i = xs.index(best)
        if i == 0 or i == len(xs) - 1:  # minimum at an end: step outward
            eps(best + (-spacing if i == 0 else spacing) * 2)
            continue
        vertex = _parabola([(x, evaluated[x][0]) for x in xs[i - 1:i + 2]])
        if vertex is None:
            raise RuntimeError("wavelength search: eps_c(W) is not convex near its minimum")
        x_new = min(max(vertex[0], xs[i - 1]), xs[i + 1])
        converged = abs(x_new - previous) < xatol or min(abs(x_new - x) for x in xs) < xatol
        previous = x_new
        eps(x_new)
        if converged:
            break
    else:
        raise RuntimeError(f"wavelength search did not converge in {max_evaluations} cells")
    best = min(evaluated, key=lambda x: evaluated[x][0])
    rows = sorted((guess * math.exp(x), *evaluated[x]) for x in evaluated)
    return {"wavelength": guess * math.exp(best), "strain_critical": evaluated[best][0],
            "s_critical": evaluated[best][1], "evaluations": rows,
            "seconds": time.perf_counter() - started, "guess": guess}


# ----------------------------------------------------------------------------- the scene
PAPER = {"wavelength": 40e-6}


# v_x = 0 on the line x = 0: the wrinkles symmetric about it (crest at x = 0); their sine
# partners have the same eigenvalues only while x -> -x is a symmetry of the substrate
CREST_PLANE = SymmetryPlane("crest", axis=0, position=0.0, mode="sine_wrinkle")


def check_director(case) -> None:
    """Refuse a director the cell cannot model, naming lce.director and what is allowed.

    The cell needs the director along x, y or z: the substrate's free state must then be a
    pure stretch (diagonal eigen-stretch), which the x-tie of the cell imposes exactly, and
    x -> -x must map the director to +-n (the crest plane, ``CREST_PLANE``).  A tilted
    director gives the free state a shear (F_xy or an out-of-plane shear) that the tie does
    not carry, so the substrate would be prestressed and the film strain wrong, and (tilted in
    x-y) breaks the crest symmetry: never computed silently."""
    n = np.asarray(case.lce.director, dtype=float)
    n = n / np.linalg.norm(n)
    if int(np.sum(np.abs(n) > 1e-9)) == 1:
        return
    _, notes = kept_planes([CREST_PLANE], n)
    raise CaseError(
        f"{[float(round(v, 6)) for v in n]}: the wrinkling cell needs the director along an "
        "axis: [1, 0, 0] (along the cell: the film is compressed and wrinkles), [0, 1, 0] "
        "(through the thickness) or [0, 0, 1] (out of plane; both put the film in tension: "
        "no wrinkling); a tilted director shears the substrate's free state, which the "
        "cell's periodic tie does not carry" + (f" ({notes[0]})" if notes else ""),
        key="lce.director")


def build(case) -> Scene:
    check_director(case)
    geometry = Geometry(case)
    counts = divisions(case)
    width = theory.finite_depth_critical_strain(geometry.h, geometry.H, case.film.E,
                                                case.film.nu, case.lce.E)[1]
    n = case.geometry.cell_wavelengths
    cell = Cell(geometry, n * width, n, counts, flat=False)
    points, cells, cell_type = output_mesh(cell.mesh)
    return Scene("wrinkling", cell.periodic, geometry.load, points, cells, cell_type,
                 info={"geometry": geometry, "counts": counts, "problems": [cell.periodic],
                       "mesh": {"film_elements": int(counts["film"]),
                                "substrate_elements": int(counts["substrate"]),
                                "elements_per_wavelength": int(counts["x"])}})


def analytic_values(case, geometry: Geometry) -> dict:
    """Half-space and finite-depth values, and the paper's printed forms, for this case."""
    E_f, nu_f, E_s, h = case.film.E, case.film.nu, case.lce.E, geometry.h
    eps_inf = theory.critical_strain_half_space(E_f, nu_f, E_s)
    values = {
        "strain_critical_half_space": eps_inf,
        "wavelength_half_space": theory.wavelength_half_space(h, E_f, nu_f, E_s),
        "strain_critical_paper_eq2": theory.paper_eq2_critical_strain(E_f, E_s),
        "wavelength_paper_eq4": theory.paper_eq4_wavelength(h, E_f, nu_f, E_s),
    }
    for interface in theory.ROUTES:
        eps, lam = theory.finite_depth_critical_strain(h, geometry.H, E_f, nu_f, E_s, interface)
        values[f"strain_critical_{interface}"] = eps
        values[f"wavelength_{interface}"] = lam
    return values


RATIO_COLUMNS = ("ratio", "strain_critical", "wavelength", "strain_critical_no_slip",
                 "strain_critical_shear_free", "strain_critical_bonded",
                 "strain_critical_half_space")


def ratio_row(case, geometry: Geometry, search: dict | None = None,
              counts: dict | None = None) -> list[float]:
    """One row of the H/h study: FE critical strain and wavelength (wavelength search) and
    the analytic routes at the same H/h (``RATIO_COLUMNS``)."""
    if search is None:
        search = search_wavelength(geometry, counts or divisions(case))
    analytic = analytic_values(case, geometry)
    return [geometry.ratio, search["strain_critical"], search["wavelength"],
            analytic["strain_critical_no_slip"], analytic["strain_critical_shear_free"],
            analytic["strain_critical_bonded"], analytic["strain_critical_half_space"]]


CRITICAL_STAGE = "critical point"  # checkpoint stages (``--resume``)
HEATING_STAGE = "heating"


def _follow(case, cell: Cell, problem: FEProblem, s_critical: float, strain_critical: float,
            mode_u: np.ndarray, callback, recorder) -> None:
    """Heating path on the imperfect cell with branch switching at the critical load.

    Three segments, every converged point recorded (``callback``) and checkpointed as
    ``HEATING_STAGE`` with the segment it belongs to (``phase``): load control to just below
    the critical load (``below``), the branch switch (``switch``), load control to the final
    temperature (``above``; ``full`` without a critical load in range).  With ``--resume`` the
    path continues from the checkpoint: the rest of its segment from the checkpoint's state,
    load parameter and step size, then the segments after it."""
    from lce_cli.solver.newton import newton

    geometry = cell.geometry
    options = newton_options(case)
    step = 1.0 / case.temperature.steps
    common = dict(min_step=case.analysis.min_step, max_step=step, newton_options=options,
                  keep_states=False)
    point = recorder.resume_point(HEATING_STAGE)
    phase = point["data"].get("phase") if point is not None else None

    def segment(name, state, s0, s1, initial, offset, recorded):
        return checkpointed_load_control(
            problem, state, s0, s1, recorder=recorder, stage=HEATING_STAGE, record=callback,
            initial_step=initial, step_offset=offset, recorded=recorded,
            data={"phase": name}, **common)

    if point is not None:
        state, s0, offset = point["state"], point["load_parameter"], point["step"]
    if not (0.0 < s_critical < 1.0):
        if point is None:
            segment("full", problem.initial_state(), 0.0, 1.0, step, 0, False)
        elif s0 < 1.0:
            segment("full", state, s0, 1.0, point["step_size"], offset, True)
        return
    s_below = s_critical * (1.0 - 1e-3)
    s_next = min(s_critical + 0.5 * step, 1.0)
    if point is None or phase == "below":
        if point is None:
            below = segment("below", problem.initial_state(), 0.0, s_below,
                            min(step, s_below), 0, False)
            state, offset = below.final_state, below.steps
        elif s0 < s_below:
            below = segment("below", state, s0, s_below, point["step_size"], offset, True)
            state, offset = below.final_state, offset + below.steps
        # the branch switch: the first step beyond starts from the mode at eq. 3's amplitude
        full = problem.full_state(state, s_below)
        current = cell.amplitude(full)
        target = theory.amplitude_eq3(geometry.h, geometry.film_strain(s_next), strain_critical)
        mode_reduced = cell.reduce_displacement(problem, mode_u)
        predictor = state + max(target - current, 0.0) * mode_reduced
        solved = newton(problem, predictor, s_next, **options)
        offset += 1
        record_and_checkpoint(recorder, callback, HEATING_STAGE, offset, s_next, solved.state,
                              step, {"phase": "switch"}, {"iterations": solved.iterations})
        state, s0, phase, point = solved.state, s_next, "switch", {"step_size": step}
    if s0 < 1.0:
        segment("above", state, s0, 1.0, point["step_size"], offset, True)


def _write_array(recorder, name: str, data, attrs: dict) -> None:
    """Result tables through the recorder (``recorder.write_array`` where the pipeline has
    it, else its writer)."""
    (getattr(recorder, "write_array", None) or recorder.writer.write_array)(name, data, attrs)


def _write_mode(recorder, index: int, fields: dict, attrs: dict) -> None:
    (getattr(recorder, "write_mode", None) or recorder.writer.write_mode)(index, fields, attrs)


COMPRESSION_FLOOR = 1e-10  # film strains below this are round-off of the free-stretch root


def largest_film_compression(geometry: Geometry, samples: int = 21) -> float:
    """The largest film strain (compression positive) over the heating range: the flat state
    is homogeneous and known exactly, so whether the film is ever compressed is decided before
    any eigen-solve.  A film that is never compressed cannot wrinkle (its prestress stiffens
    the cell): the answer is "no wrinkling", not a buckling search that cannot converge."""
    return max(geometry.film_strain(s) for s in np.linspace(0.0, 1.0, samples))


def unstable_directions(problem: FEProblem, state: np.ndarray, s: float) -> int | None:
    """Negative eigenvalues of the cell's tangent at a state beyond those of the stress-free
    start (the pressure multipliers'), by Sylvester's inertia (None without an LDL^T)."""
    from lce_cli.solver.linear import inertia

    start = inertia(problem.tangent(problem.initial_state(), 0.0))
    now = inertia(problem.tangent(state, s))
    return None if start is None or now is None else now[1] - start[1]


def _critical_point(scene, case, recorder, geometry, counts, timing) -> dict:
    """Wavelength search, the H/h study and the analysis cell's critical point and mode."""
    started = time.perf_counter()
    search = search_wavelength(geometry, counts)
    timing["wavelength_search"] = time.perf_counter() - started
    started = time.perf_counter()
    study = [ratio_row(case, geometry, search)]
    for ratio in case.substrate.ratio_study:
        if ratio != geometry.ratio:
            study.append(ratio_row(case, Geometry(case, geometry.load, ratio), counts=counts))
    study.sort()
    _write_array(recorder, "ratio_study", np.array(study), {"columns": " ".join(RATIO_COLUMNS)})
    _write_array(recorder, "wavenumber_search", np.array(search["evaluations"]),
                 {"columns": "width strain_critical load_parameter"})
    timing["ratio_study"] = time.perf_counter() - started
    # the analysis cell: cell_wavelengths wavelengths (domain independence)
    n = case.geometry.cell_wavelengths
    started = time.perf_counter()
    cell = Cell(geometry, n * search["wavelength"], n, counts)
    critical = critical_strain_of_cell(cell)
    timing["analysis_cell_buckling"] = time.perf_counter() - started
    mode_u = cell.expand(cell.periodic, critical["mode"])
    crest = mode_u[2 * cell.top + 1]
    mode_u /= crest[np.argmax(np.abs(crest))]  # crest of the surface deflection = +1
    s_critical = critical["s_critical"]
    T_onset = geometry.load.temperature_at(s_critical) if s_critical <= 1 else math.nan
    vertex_mode = mode_u.reshape(-1, 2)[cell.assembler.basis.nodal_dofs[0]]
    wavelength_cell = cell.dominant_wavelength(mode_u)
    _write_mode(recorder, 0, {"displacement": vertex_mode}, {
        "strain_critical": critical["strain_critical"], "load_parameter": s_critical,
        "T_onset": T_onset, "wavelength": wavelength_cell,
        "normalisation": "surface crest u_y = 1"})
    scene.info["problems"] += [cell.periodic, cell.flat]
    return {"search": search, "cell": cell, "critical": critical, "mode_u": mode_u,
            "vertex_mode": vertex_mode, "wavelength_cell": wavelength_cell,
            "s_critical": s_critical, "T_onset": T_onset}


def _critical_data(found: dict, timing: dict) -> dict:
    """What a resumed run needs of the finished critical-point stage (JSON; the mode is the
    checkpoint's state): the wavelength search, the analysis cell's critical point and the
    stage's timing."""
    search = {key: found["search"][key] for key in ("wavelength", "strain_critical",
                                                    "s_critical", "evaluations", "seconds",
                                                    "guess")}
    critical = {key: found["critical"][key] for key in ("s_critical", "strain_critical",
                                                        "linearised_at", "history", "dofs")}
    stages = ("wavelength_search", "ratio_study", "analysis_cell_buckling")
    return {"done": True, "search": search, "critical": critical,
            "timing": {key: timing[key] for key in stages if key in timing}}


def _critical_point_resumed(scene, geometry, counts, wavelengths, point, timing) -> dict:
    """``_critical_point``'s result from its checkpoint (its tables and mode are already in
    results.h5): the analysis cell rebuilt at the found wavelength, the mode the stored one."""
    data = point["data"]
    search, critical = dict(data["search"]), dict(data["critical"])
    timing.update(data["timing"])
    cell = Cell(geometry, wavelengths * search["wavelength"], wavelengths, counts, flat=False)
    mode_u = np.asarray(point["state"], dtype=float)
    s_critical = critical["s_critical"]
    scene.info["problems"].append(cell.periodic)
    return {"search": search, "cell": cell, "critical": critical, "mode_u": mode_u,
            "vertex_mode": mode_u.reshape(-1, 2)[cell.assembler.basis.nodal_dofs[0]],
            "wavelength_cell": cell.dominant_wavelength(mode_u), "s_critical": s_critical,
            "T_onset": geometry.load.temperature_at(s_critical) if s_critical <= 1
            else math.nan}


def analyse(scene: Scene, case, recorder) -> SceneResult:
    """Critical strain and wavelength (if the film is ever compressed), then the heating path
    on the imperfect cell, with the run's own checks (module docstring)."""
    geometry: Geometry = scene.info["geometry"]
    counts, load, h = scene.info["counts"], geometry.load, geometry.h
    n = case.geometry.cell_wavelengths
    analytic = analytic_values(case, geometry)
    partial = getattr(recorder, "quantities", {})
    checks, timing = Checks(), {}
    compression = largest_film_compression(geometry)
    found = None
    if compression > COMPRESSION_FLOOR:
        done = recorder.resume_point(CRITICAL_STAGE)
        if done is None:
            found = _critical_point(scene, case, recorder, geometry, counts, timing)
            recorder.checkpoint(CRITICAL_STAGE, 0, found["s_critical"], found["mode_u"], 0.0,
                                _critical_data(found, timing))
        else:
            found = _critical_point_resumed(scene, geometry, counts, n, done, timing)
        partial.update(strain_critical=found["search"]["strain_critical"],
                       wavelength=found["search"]["wavelength"], T_onset=found["T_onset"])
    s_critical = found["s_critical"] if found else math.inf
    eps_c_cell = found["critical"]["strain_critical"] if found else math.nan
    width = n * found["search"]["wavelength"] if found else n * analytic["wavelength_no_slip"]

    # --- the heating path: the imperfect cell (mode x A0) if there is a mode, else the flat one
    amplitude0 = case.analysis.imperfection * h if found else 0.0
    mesh = found["cell"].mesh if found else None
    if found:
        mesh = MeshQuad(mesh.p + amplitude0 * found["vertex_mode"].T, mesh.t)
    imperfect = Cell(geometry, width, n, counts, mesh=mesh, flat=False)
    problem = imperfect.periodic
    scene.info["problems"].append(problem)
    track: dict = {}

    def callback(step, s, state, info):
        full = problem.full_state(state, s)
        eps = geometry.film_strain(s)
        values = {"film_strain": eps, "stretch_x": geometry.stretch_x(float(s)),
                  "amplitude": imperfect.amplitude(full),
                  "amplitude_eq3": theory.amplitude_eq3(h, eps, eps_c_cell) if found
                  else math.nan}
        recorder.record(step, s, state, values, info, problem=problem)
        track["last"] = (s, state, full)

    started = time.perf_counter()
    mode_u = found["mode_u"] if found else None
    resumed = recorder.resume_point(HEATING_STAGE)
    if resumed is not None:  # the last state before the interruption (a finished path's end)
        s, state = resumed["load_parameter"], resumed["state"]
        track["last"] = (s, state, problem.full_state(state, s))
    _follow(case, imperfect, problem, s_critical, eps_c_cell, mode_u, callback, recorder)
    timing["post_buckling"] = time.perf_counter() - started
    s_last, state_last, full_last = track["last"]
    eps_last = geometry.film_strain(s_last)
    amplitude_final = imperfect.amplitude(full_last)
    T_final = load.temperature_at(1.0)
    quantities = {
        "strain_critical": found["search"]["strain_critical"] if found else math.nan,
        "wavelength": found["search"]["wavelength"] if found else math.nan,
        "T_onset": found["T_onset"] if found else math.nan,
        "strain_critical_cell": eps_c_cell,
        "wavelength_cell": found["wavelength_cell"] if found else math.nan,
        "film_strain_final": eps_last,
        "amplitude_final": amplitude_final,
        "amplitude_eq3_final": theory.amplitude_eq3(h, eps_last, eps_c_cell) if found
        else math.nan,
    }
    _self_checks(checks, quantities, problem, state_last, s_last, s_critical, compression,
                 T_final, n, h)
    s_ref = geometry.load_parameter_at_strain(analytic["strain_critical_half_space"])
    reference = {
        "strain_critical": analytic["strain_critical_half_space"],
        "strain_critical_cell": analytic["strain_critical_half_space"],
        "wavelength": analytic["wavelength_half_space"],
        "wavelength_cell": analytic["wavelength_half_space"],
        "T_onset": load.temperature_at(s_ref) if math.isfinite(s_ref) else math.nan,
        "amplitude_final": quantities["amplitude_eq3_final"],
    }
    units = {"strain_critical": "1", "wavelength": "m", "T_onset": "degC",
             "strain_critical_cell": "1", "wavelength_cell": "m", "film_strain_final": "1",
             "amplitude_final": "m", "amplitude_eq3_final": "m"}
    extra = {"analytic": analytic, "paper": PAPER, "stage_seconds": timing,
             "substrate_ratio": geometry.ratio, "kinematics": case.model,
             "imperfection_amplitude": amplitude0, "divisions": counts,
             "film_compression_max": compression, **checks.summary_extra()}
    if found:
        search = found["search"]
        extra.update(wavenumber_search={"evaluations": len(search["evaluations"]),
                                        "seconds": search["seconds"], "guess": search["guess"]},
                     critical_history=found["critical"]["history"],
                     cell_dofs=found["critical"]["dofs"])
    return SceneResult(quantities, units, reference, extra)


AMPLITUDE_TOLERANCE = 0.05  # post-buckled amplitude vs eq. 3 above 1.2 eps_c (measured < 1 %)
WIDE_CELL_TOLERANCE = 0.01  # wide cell vs one-wavelength cells: eps_c and wavelength


def _self_checks(checks: Checks, q: dict, problem, state, s_last, s_critical, compression,
                 T_final, wavelengths, h) -> None:
    """What the run asserts about its own answer: no wrinkling means a stable flat state at
    T_final (inertia); a wrinkled film has eq. 3's amplitude; a wide cell agrees with the
    one-wavelength search."""
    if not s_critical <= 1.0:
        if compression <= COMPRESSION_FLOOR:
            eps = q["film_strain_final"]
            state_word = "in tension" if eps < -COMPRESSION_FLOOR else "unstrained"
            checks.note(f"no wrinkling up to T_final = {T_final:.6g} degC: the film is never "
                        f"compressed; it is {state_word} along the cell (film strain "
                        f"{eps:.4g} at T_final)")
        else:
            checks.note(f"no wrinkling up to T_final = {T_final:.6g} degC: the film strain "
                        f"reaches {compression:.4g}, below the critical strain "
                        f"{q['strain_critical']:.4g} (T_onset null)")
        count = unstable_directions(problem, state, s_last)
        if count is not None:
            checks.add("flat_state_stable_at_T_final", count == 0, float(count), 0.0,
                       "unstable directions of the cell's tangent at the last state (inertia)")
        return
    eps, eps_c = q["film_strain_final"], q["strain_critical_cell"]
    if eps >= 1.2 * eps_c:
        error = abs(q["amplitude_final"] / q["amplitude_eq3_final"] - 1.0)
        checks.at_most("amplitude_vs_eq3", error, AMPLITUDE_TOLERANCE,
                       "final wrinkle amplitude against eq. 3 with the model's eps_c")
    else:
        checks.note(f"final film strain {eps:.4g} below 1.2 eps_c: the amplitude is not "
                    "compared with eq. 3 (imperfection-dominated)")
    if wavelengths > 1:
        checks.at_most("wide_cell_strain", abs(q["strain_critical_cell"]
                                               / q["strain_critical"] - 1.0),
                       WIDE_CELL_TOLERANCE, "wide cell's critical strain vs the search's")
        checks.at_most("wide_cell_wavelength", abs(q["wavelength_cell"] / q["wavelength"] - 1.0),
                       WIDE_CELL_TOLERANCE, "wide cell's dominant wavelength vs the search's")
