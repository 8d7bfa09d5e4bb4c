"""Verification of the simplex elements (issue 11): CCR/P1disc on tetrahedra and triangles.

* Patch test: a free block on an unstructured mesh (gmsh, and a tensor mesh with its interior
  nodes moved by up to 20 % of h) under a homogeneous eigen-stretch G, the rigid modes removed
  by a statically determinate 3-2-1 support carrying the affine field's own values, must
  deform with F = G at every point and stay stress-free (CCR contains every affine field).
* Rates: the incompressible plane-strain cantilever of the foundation tests (Timoshenko's
  exact solution, tests/verification/test_patch_and_locking.py), on triangles and, as a slab
  with rollers on its faces z = const (plane strain in 3D), on tetrahedra: optimal L2 rate 3.
* Inf-sup (Chapelle & Bathe): beta_h^2 = the smallest eigenvalue of B A^-1 B^T p = beta^2 M_p p
  (A the H1 seminorm of the free displacements, M_p the pressure mass, B = int psi div v) on
  refined meshes: bounded for CCR/P1disc, zero modes or decay like h for plain P2/P1disc.
* No spurious buckling: an incompressible LCE block on tets clamped at both ends and heated
  (17 % compressive eigen-strain, far below its Euler strain) stays stable: the lowest
  eigenvalue of the stability pencil positive all along and near the Q2 hex value, and the
  saddle-point tangent's inertia exactly (n_u, n_p) negative pivots = multipliers.
"""

from __future__ import annotations

import gmsh
import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from skfem import FacetBasis, LinearForm, MeshHex, MeshTet, MeshTri, asm
from test_patch_and_locking import _TimoshenkoCantilever

from lce_cli.forms.mixed import MixedAssembler
from lce_cli.material.thermo import ThermalLoad
from lce_cli.model import Constraints, FEProblem, NodalForce, Region, cauchy_at_points
from lce_cli.solver import linear
from lce_cli.solver.continuation import load_control
from lce_cli.solver.newton import newton
from lce_cli.solver.stability import lowest_eigenpairs


def gmsh_box(size: tuple[float, ...], h: float, seed: int = 0):
    """An unstructured MeshTet (3 sizes) or MeshTri (2 sizes) of the box [0, size] by gmsh."""
    dim = len(size)
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("box")
        if dim == 3:
            gmsh.model.occ.addBox(0, 0, 0, *size)
        else:
            gmsh.model.occ.addRectangle(0, 0, 0, *size)
        gmsh.model.occ.synchronize()
        gmsh.option.setNumber("Mesh.MeshSizeMin", h)
        gmsh.option.setNumber("Mesh.MeshSizeMax", h)
        gmsh.option.setNumber("Mesh.RandomSeed", seed)
        gmsh.model.mesh.generate(dim)
        tags, coords, _ = gmsh.model.mesh.getNodes()
        _, cells = gmsh.model.mesh.getElementsByType(4 if dim == 3 else 2)
    finally:
        gmsh.finalize()
    index = np.zeros(int(tags.max()) + 1, dtype=np.int64)
    index[tags.astype(np.int64)] = np.arange(tags.size)
    t = index[cells.astype(np.int64)].reshape(-1, dim + 1).T
    used = np.unique(t)
    renumber = np.full(tags.size, -1, dtype=np.int64)
    renumber[used] = np.arange(used.size)
    p = coords.reshape(-1, 3).T[:dim, used]
    return (MeshTet if dim == 3 else MeshTri)(p, renumber[t])


def perturbed(mesh, fraction: float, h: float, seed: int = 1):
    """The mesh with its interior vertices moved by up to ``fraction`` h in each direction."""
    rng = np.random.default_rng(seed)
    p = mesh.p.copy()
    lo, hi = p.min(axis=1, keepdims=True), p.max(axis=1, keepdims=True)
    interior = np.all((p > lo + 1e-12) & (p < hi - 1e-12), axis=0)
    p[:, interior] += fraction * h * rng.uniform(-1, 1, size=(p.shape[0], interior.sum()))
    return type(mesh)(p, mesh.t)


# ---------------------------------------------------------------------------------- patch test
PATCH_CASES = [
    ("gmsh", "3d", (0.3, -0.5, 0.8), "multiplicative"),
    ("gmsh", "3d", (0.3, -0.5, 0.8), "additive"),
    ("perturbed", "3d", (0.6, 0.0, 0.8), "multiplicative"),
    ("gmsh", "plane_stress", (1.0, 1.0, 0.0), "multiplicative"),
    ("perturbed", "generalized_plane_strain", (0.6, 0.8, 0.0), "additive"),
]


def _patch_mesh(kind: str, dim: int):
    if kind == "gmsh":
        return gmsh_box((1.0, 0.6, 0.4) if dim == 3 else (1.0, 0.6), 0.2 if dim == 3 else 0.15)
    if dim == 3:
        mesh = MeshTet.init_tensor(np.linspace(0, 1, 5), np.linspace(0, 0.6, 4),
                                   np.linspace(0, 0.4, 3))
    else:
        mesh = MeshTri.init_tensor(np.linspace(0, 1, 6), np.linspace(0, 0.6, 4))
    return perturbed(mesh, 0.2, 0.2)


@pytest.mark.parametrize("kind,kinematics,director,convention", PATCH_CASES)
def test_patch_free_block_with_homogeneous_eigen_stretch(kind, kinematics, director, convention):
    dim = 3 if kinematics == "3d" else 2
    mesh = _patch_mesh(kind, dim)
    assembler = MixedAssembler(mesh, kinematics)
    load = ThermalLoad(0.26, 0.5, 80.5, 30.0, 80.0, director, convention)
    x = assembler.basis.doflocs
    extent = x.max(axis=1)

    def node_at(point):
        distance = np.linalg.norm(x - np.asarray(point, dtype=float)[:, None], axis=0)
        assert distance.min() < 1e-12, "the support points are vertices of the mesh"
        return int(np.argmin(distance))

    # 3-2-1: all components at A, all but x at B (on the x axis), z at C (3D): statically
    # determinate, it removes exactly the rigid modes and transmits no force
    A, B = node_at(np.zeros(dim)), node_at(np.eye(dim)[0] * extent[0])
    fixed = [dim * A + np.arange(dim), dim * B + np.arange(1, dim)]
    if dim == 3:
        fixed.append([3 * node_at([0.0, extent[1], 0.0]) + 2])
    fixed = np.concatenate(fixed)

    def affine(s):
        G = load.eigen_stretch_at(s)
        return ((G[:dim, :dim] - np.eye(dim)) @ x).T.ravel()

    def prescribed(s):
        out = np.zeros(assembler.n_u)
        out[fixed] = affine(s)[fixed]
        return out

    shear_modulus = 1.0
    problem = FEProblem(assembler, [Region("lce", np.arange(mesh.nelements), shear_modulus)],
                        load, Constraints(assembler.n_u, fixed, offset=prescribed))
    state = problem.initial_state()
    for s in (0.5, 1.0):
        state = newton(problem, state, s, rtol=1e-12, atol=1e-15).state
    full = problem.full_state(state, 1.0)
    G = load.eigen_stretch_at(1.0)
    F = assembler.deformation_gradient(assembler.split(full)[0])
    assert np.abs(F - G[:dim, :dim, None, None]).max() < 1e-10, "F = G is not reproduced"
    assert np.abs(full[: assembler.n_u] - affine(1.0)).max() < 1e-10
    sigma = cauchy_at_points(problem, full, 1.0)
    assert np.abs(sigma).max() <= 1e-9 * 3.0 * shear_modulus, "the block must be stress-free"
    resp = assembler.point_response(full, problem.fields(1.0))
    if kinematics == "plane_stress":
        assert np.abs(resp.thickness_stretch - G[2, 2]).max() < 1e-10
    else:
        assert np.abs(resp.elastic_jacobian - 1.0).max() < 1e-10


# ------------------------------------------------------------------------------ cantilever rate
def cantilever_error(cell: str, k: int, element: str = "ccr", nu: float = 0.5,
                     length: float = 5.0, depth: float = 1.0, width: float = 0.5,
                     E: float = 3.0, P: float = 1e-7) -> tuple[float, float]:
    """(relative L2 displacement error, relative tip-deflection error) of the incompressible
    cantilever on 5k x k triangles' squares, or 5k x k x k tetrahedra's cubes (a slab of
    ``width`` with u_z = 0 on its faces z = const: the plane-strain solution is exact in 3D)."""
    y_grid = np.linspace(-depth / 2, depth / 2, k + 1)
    if cell == "tet":
        mesh = MeshTet.init_tensor(np.linspace(0, length, 5 * k + 1), y_grid,
                                   np.linspace(0, width, k + 1))
        kinematics = "3d"
    else:
        mesh = MeshTri.init_tensor(np.linspace(0, length, 5 * k + 1), y_grid)
        kinematics = "plane_strain"
    exact = _TimoshenkoCantilever(E, nu, length, depth, P)
    assembler = MixedAssembler(mesh, kinematics, element=element)
    dim = assembler.dim
    mu = E / (2 * (1 + nu))
    inv_bulk = 0.0 if nu == 0.5 else 3 * (1 - 2 * nu) / E
    load = ThermalLoad(0.26, 0.0, 80.5, 30.0, 40.0, (1.0, 0.0, 0.0))  # beta = 0: no eigen-stretch
    x = assembler.basis.doflocs
    exact_nodal = np.zeros((assembler.n_nodes, dim))
    exact_nodal[:, 0], exact_nodal[:, 1] = exact.displacement(x[0], x[1])
    exact_nodal = exact_nodal.ravel()
    clamp = np.flatnonzero(np.isclose(x[0], 0.0))
    fixed = [(dim * clamp[:, None] + np.arange(dim)).ravel()]
    if dim == 3:
        fixed.append(3 * np.flatnonzero(np.isclose(x[2], 0.0) | np.isclose(x[2], width)) + 2)
    fixed = np.unique(np.concatenate(fixed))

    def prescribed(s):
        out = np.zeros(assembler.n_u)
        out[fixed] = s * exact_nodal[fixed]
        return out

    end = FacetBasis(mesh, assembler.basis.elem,
                     facets=mesh.facets_satisfying(lambda p: np.isclose(p[0], length)))
    force = np.zeros(assembler.n_u)
    force[1::dim] = asm(LinearForm(lambda v, w: v * exact.end_shear(w.x[1])), end)
    problem = FEProblem(assembler, [Region("solid", np.arange(mesh.nelements), mu, inv_bulk)],
                        load, Constraints(assembler.n_u, fixed, offset=prescribed),
                        extra_terms=[NodalForce(force)])
    result = newton(problem, problem.initial_state(), 1.0, rtol=1e-8, atol=1e-30)
    full = problem.full_state(result.state, 1.0)
    basis = assembler.basis
    points = np.asarray(basis.global_coordinates())
    ex, ey = exact.displacement(points[0], points[1])
    uh = [np.asarray(basis.interpolate(full[i : assembler.n_u : dim])) for i in range(dim)]
    squared = (uh[0] - ex) ** 2 + (uh[1] - ey) ** 2 + (uh[2] ** 2 if dim == 3 else 0.0)
    error = np.sqrt(np.sum(squared * basis.dx) / np.sum((ex**2 + ey**2) * basis.dx))
    tip = np.flatnonzero(np.isclose(x[0], length))
    tip_exact = exact.displacement(x[0, tip], x[1, tip])[1]
    return float(error), float(np.mean(full[dim * tip + 1]) / np.mean(tip_exact) - 1.0)


def _rate(levels, errors) -> float:
    return float(-np.polyfit(np.log(levels), np.log(errors), 1)[0])


def test_incompressible_cantilever_on_triangles_converges_at_the_optimal_rate():
    levels = [1, 2, 4]
    results = [cantilever_error("tri", k) for k in levels]
    errors = [error for error, _ in results]
    rate = _rate(levels, errors)
    # measured: L2 4.2e-3, 2.6e-4, 2.4e-5 (rate 3.7, pre-asymptotic); tip 4.6e-3 ... 2.0e-5
    assert rate > 2.7, f"observed L2 rate {rate:.2f}, errors {errors}"
    assert errors[0] < 0.01, "the coarsest mesh must already be accurate: no locking"
    assert abs(results[-1][1]) < 1e-4


def test_incompressible_cantilever_on_tets_converges_at_the_optimal_rate():
    levels = [1, 2]
    results = [cantilever_error("tet", k) for k in levels]
    errors = [error for error, _ in results]
    rate = _rate(levels, errors)
    # measured: L2 1.7e-3, 1.2e-4 (rate 3.8); tip 1.9e-3, 8.0e-5
    assert rate > 2.7, f"observed L2 rate {rate:.2f}, errors {errors}"
    assert errors[0] < 0.01, "the coarsest mesh must already be accurate: no locking"
    assert abs(results[-1][1]) < 5e-4


@pytest.mark.slow
def test_incompressible_cantilever_on_tets_rate_over_four_meshes():
    levels = [1, 2, 3, 4]
    errors = [cantilever_error("tet", k)[0] for k in levels]
    # measured: 1.69e-3, 1.21e-4, 3.44e-5, 1.47e-5; local rates 3.8, 3.1, 3.0
    local = -np.diff(np.log(errors)) / np.diff(np.log(levels))
    assert local[-1] > 2.7, f"local rates {local}, errors {errors}"


# ----------------------------------------------------------------------------------- inf-sup
def inf_sup(mesh, element: str, clamp: str = "all") -> tuple[np.ndarray, int]:
    """(beta ascending, n_p) of the discrete inf-sup problem B A^-1 B^T p = beta^2 M_p p with
    A the vector H1 seminorm on the free displacements (``clamp``: "all" the boundary, so the
    constant pressure is one zero mode, or "x0" the face x = 0 only), B = int psi div v and
    M_p the P1-disc pressure mass."""
    assembler = MixedAssembler(mesh, "3d" if mesh.dim() == 3 else "plane_strain",
                               element=element)
    dim, na, ne = assembler.dim, assembler.n_local_nodes, assembler.n_elements
    npp = assembler.pressure_per_element
    grad, dx, psi = assembler.grad, assembler.dx, assembler.pressure_basis
    nodes = assembler.node_dofs.T  # (e, a)
    laplace = np.einsum("aJeq,bJeq,eq->eab", grad, grad, dx)
    rows = np.broadcast_to(nodes[:, :, None], (ne, na, na))
    cols = np.broadcast_to(nodes[:, None, :], (ne, na, na))
    scalar = sp.csr_matrix((laplace.ravel(), (rows.ravel(), cols.ravel())),
                           shape=(assembler.n_nodes,) * 2)
    A = sp.kron(scalar, sp.eye(dim)).tocsr()
    divergence = np.einsum("meq,aieq,eq->emai", psi, grad, dx)  # int psi_m d(phi_a)/dx_i
    shape = divergence.shape
    p_rows = np.broadcast_to((npp * np.arange(ne))[:, None, None, None]
                             + np.arange(npp)[None, :, None, None], shape)
    u_cols = np.broadcast_to(dim * nodes[:, None, :, None] + np.arange(dim), shape)
    B = sp.csr_matrix((divergence.ravel(), (p_rows.ravel(), u_cols.ravel())),
                      shape=(assembler.n_p, assembler.n_u))
    x = assembler.basis.doflocs
    if clamp == "all":
        clamped = np.unique(assembler.basis.get_dofs().all())
    else:
        clamped = np.flatnonzero(np.isclose(x[0], 0.0))
    free = np.setdiff1d(np.arange(assembler.n_u), (dim * clamped[:, None] + np.arange(dim)))
    B_free = B[:, free]
    schur = B_free @ spla.splu(A[free][:, free].tocsc()).solve(B_free.T.toarray())
    pressure_mass = sla.block_diag(*np.einsum("meq,neq,eq->emn", psi, psi, dx))
    values = sla.eigh(0.5 * (schur + schur.T), pressure_mass, eigvals_only=True)
    return np.sqrt(np.clip(values, 0.0, None)), assembler.n_p


def _zero_modes_and_beta(beta: np.ndarray) -> tuple[int, float]:
    zero = beta < 1e-6 * beta.max()
    return int(zero.sum()), float(beta[~zero].min())


def test_inf_sup_on_tets_ccr_bounded_p2_not():
    """Clamped face x = 0 (no hydrostatic mode): measured CCR beta 0.469, 0.370, 0.349, no zero
    mode; P2/P1disc 2, 32, 126 zero modes and beta 0.232, 0.137, 0.096 beside them."""
    ccr, p2 = [], []
    for n in (1, 2, 3):
        mesh = MeshTet.init_tensor(*(np.linspace(0, 1, n + 1),) * 3)
        ccr.append(_zero_modes_and_beta(inf_sup(mesh, "ccr", "x0")[0]))
        p2.append(_zero_modes_and_beta(inf_sup(mesh, "p2", "x0")[0]))
    assert all(zero == 0 for zero, _ in ccr), ccr
    assert min(beta for _, beta in ccr) > 0.3, ccr
    assert ccr[-1][1] > 0.85 * ccr[1][1], f"CCR beta must level off: {ccr}"
    assert all(zero > 0 for zero, _ in p2), f"P2/P1disc has spurious pressure modes: {p2}"
    assert p2[-1][0] > p2[0][0] and p2[-1][1] < 0.5 * p2[0][1], p2


def test_inf_sup_on_triangles_ccr_bounded_p2_decays():
    """All of the boundary clamped (one hydrostatic zero mode), 2n x 2n squares: measured CCR
    beta 0.387, 0.387, 0.387; P2/P1disc 0.131, 0.078, 0.040 (~ h) and 6 zero modes."""
    ccr, p2 = [], []
    for n in (1, 2, 4):
        mesh = MeshTri.init_tensor(*(np.linspace(0, 1, 2 * n + 1),) * 2)
        ccr.append(_zero_modes_and_beta(inf_sup(mesh, "ccr")[0]))
        p2.append(_zero_modes_and_beta(inf_sup(mesh, "p2")[0]))
    assert all(zero == 1 for zero, _ in ccr), ccr  # the constant pressure only
    assert min(beta for _, beta in ccr) > 0.35 and ccr[-1][1] > 0.95 * ccr[0][1], ccr
    assert all(zero > 1 for zero, _ in p2), p2
    assert p2[-1][1] < 0.4 * p2[0][1], f"P2/P1disc beta must decay like h: {p2}"


def test_inf_sup_on_unstructured_tets():
    """All clamped, interior vertices moved by 20 % of h: measured CCR 0.234, 0.287, 0.294;
    P2/P1disc 21, 111, 273 zero modes and beta 0.41, 0.11, 0.019 beside them."""
    for n in (2, 3):
        mesh = perturbed(MeshTet.init_tensor(*(np.linspace(0, 1, n + 1),) * 3), 0.2, 1.0 / n)
        zero, beta = _zero_modes_and_beta(inf_sup(mesh, "ccr")[0])
        assert zero == 1 and beta > 0.25, (n, zero, beta)
        zero, _ = _zero_modes_and_beta(inf_sup(mesh, "p2")[0])
        assert zero > 1


# ------------------------------------------------------------------------ no spurious buckling
def _heated_block(cell: str, n: int, element: str | None = None) -> FEProblem:
    """2 x 1 x 1 incompressible LCE block (director z) on 2n x n x n cubes, all displacements
    clamped at x = 0 and x = 2: heating 52.4 -> 80.5 degC expands it 17.5 % across the
    director, i.e. a compressive eigen-strain along x far below the clamped-clamped Euler
    strain pi^2 t^2 / (3 L^2) = 0.82 and Biot's surface instability (stretch 0.54)."""
    grid = (np.linspace(0, 2, 2 * n + 1), np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1))
    mesh = (MeshTet if cell == "tet" else MeshHex).init_tensor(*grid)
    assembler = MixedAssembler(mesh, "3d", element=element)
    load = ThermalLoad(0.26, 0.5, 80.5, 52.4, 80.5, (0.0, 0.0, 1.0))
    x = assembler.basis.doflocs
    nodes = np.flatnonzero(np.isclose(x[0], 0.0) | np.isclose(x[0], 2.0))
    fixed = (3 * nodes[:, None] + np.arange(3)).ravel()
    return FEProblem(assembler, [Region("lce", np.arange(mesh.nelements), 1.0)], load,
                     Constraints(assembler.n_u, fixed))


def _lowest_along_heating(problem: FEProblem) -> list[tuple[float, float, tuple]]:
    path = load_control(problem, problem.initial_state(), 0.0, 1.0, initial_step=0.25,
                        min_step=1e-3)
    mass = problem.mass()
    out = []
    for s, state in zip(path.load_parameters, path.states, strict=True):
        tangent = problem.tangent(state, s)
        out.append((s, float(lowest_eigenpairs(tangent, mass, 1)[0][0]),
                    linear.inertia(tangent)))
    return out


def test_no_spurious_buckling_of_a_compressed_block_on_tets():
    tet = _lowest_along_heating(_heated_block("tet", 2))
    hex_ = _lowest_along_heating(_heated_block("hex", 2))
    n_p = _heated_block("tet", 2).assembler.n_p
    values = [value for _, value, _ in tet]
    assert tet[-1][0] == 1.0
    assert min(values) > 0.0, f"a compressed stable block must not buckle: {tet}"
    assert np.all(np.diff(values) < 0), "compression softens it steadily"
    for _, _, inertia in tet:
        if inertia is not None:  # exactly the n_p multiplier directions are negative
            assert inertia[1] == n_p and inertia[2] == 0, (inertia, n_p)
    # measured at s = 1: tets 0.951 (n = 2), 0.875 (n = 3); Q2 hexes 0.868, 0.837, 0.821 (n = 4):
    # both converge from above to the same value, the tets within 16 % on this coarse mesh
    assert abs(values[-1] / hex_[-1][1] - 1.0) < 0.16, (values[-1], hex_[-1][1])
    assert values[0] == pytest.approx(hex_[0][1], rel=0.05)


def test_plain_p2_tangent_of_the_block_is_singular():
    """The P2/P1disc pressure modes make the saddle-point tangent singular at the undeformed
    state (measured: 72 zero eigenvalues of 909): the stability analysis is meaningless."""
    problem = _heated_block("tet", 2, element="p2")
    K = problem.tangent(problem.initial_state(), 0.0).toarray()
    eigenvalues = np.linalg.eigvalsh(K)
    assert np.sum(np.abs(eigenvalues) < 1e-10 * np.abs(eigenvalues).max()) > 0
