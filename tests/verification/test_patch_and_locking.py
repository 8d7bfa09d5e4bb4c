"""Verification: the patch test, incompressibility, and a bending test for locking.

Patch test: a homogeneous eigen-stretch on a distorted mesh must be reproduced exactly (Q2
contains every affine field) and stay stress-free, with det F_e = 1 to solver tolerance.

Locking: a plane-strain cantilever under a small parabolic end shear at nu = 0.5, against
the exact elasticity solution (Timoshenko & Goodier), with the exact displacement prescribed
at the support so no corner singularity spoils the rate.  Q2/P1disc converges at the optimal
L2 rate 3 from the coarsest mesh on; a displacement-only Q1 element at nu = 0.4999 locks.
"""

import numpy as np
import pytest
from skfem import ElementQuad1, ElementQuad2, FacetBasis, LinearForm, MeshHex, MeshQuad, asm

from lce_cli.forms.mixed import MixedAssembler
from lce_cli.material.thermo import ThermalLoad
from lce_cli.model import Constraints, FEProblem, NodalForce, Region, cauchy_at_points
from lce_cli.solver.continuation import load_control
from lce_cli.solver.newton import newton


def _distort(mesh, amplitude, seed=7):
    rng = np.random.default_rng(seed)
    p = mesh.p.copy()
    lo, hi = p.min(axis=1, keepdims=True), p.max(axis=1, keepdims=True)
    interior = np.all((p > lo + 1e-12) & (p < hi - 1e-12), axis=0)
    p[:, interior] += amplitude * rng.uniform(-1, 1, size=(p.shape[0], interior.sum()))
    return type(mesh)(p, mesh.t)


@pytest.mark.parametrize("kinematics,director,convention", [
    ("3d", (0.3, -0.5, 0.8), "multiplicative"),
    ("3d", (0.0, 0.0, 1.0), "additive"),
    ("plane_stress", (1.0, 1.0, 0.0), "multiplicative"),
    ("generalized_plane_strain", (0.6, 0.8, 0.0), "additive"),
])
def test_patch_homogeneous_eigen_stretch_on_distorted_mesh(kinematics, director, convention):
    if kinematics == "3d":
        mesh = _distort(MeshHex.init_tensor(*(np.linspace(0, 1, 4),) * 3), 0.12)
    else:
        mesh = _distort(MeshQuad.init_tensor(np.linspace(0, 1, 5), np.linspace(0, 1, 4)), 0.08)
    assembler = MixedAssembler(mesh, kinematics)
    load = ThermalLoad(0.26, 0.5, 80.5, 30.0, 80.0, director, convention)
    dim = assembler.dim
    # prescribe the exact affine field (G(s) - I) X on the boundary but the face x = 1, which
    # is left traction-free (an all-Dirichlet boundary would leave the incompressible
    # pressure undetermined), and solve for everything else
    x = assembler.basis.doflocs
    boundary_nodes = np.unique(assembler.basis.get_dofs().all())
    boundary_nodes = boundary_nodes[~np.isclose(x[0, boundary_nodes], 1.0)]
    fixed = (dim * boundary_nodes[:, None] + np.arange(dim)).ravel()

    def affine(s):
        G = load.eigen_stretch_at(s)
        return ((G[:dim, :dim] - np.eye(dim)) @ x).T.ravel()

    def prescribed(s):
        out = np.zeros(assembler.n_u)
        out[fixed] = affine(s)[fixed]
        return out

    problem = FEProblem(assembler, [Region("lce", np.arange(mesh.nelements), 1.0)], load,
                        Constraints(assembler.n_u, fixed, offset=prescribed))
    path = load_control(problem, problem.initial_state(), 0.0, 1.0, initial_step=0.25,
                        min_step=1e-3, newton_options={"rtol": 1e-11, "atol": 1e-16})
    full = problem.full_state(path.final_state, 1.0)
    u = full[: assembler.n_u]
    assert np.abs(u - affine(1.0)).max() < 1e-12, "the affine eigen-stretch is not reproduced"
    sigma = cauchy_at_points(problem, full, 1.0)
    assert np.abs(sigma).max() < 1e-11, "a homogeneous eigen-stretch must be stress-free"
    resp = assembler.point_response(full, problem.fields(1.0))
    if hasattr(resp, "elastic_jacobian"):
        assert np.abs(resp.elastic_jacobian - 1).max() < 1e-10  # Newton tolerance


class _TimoshenkoCantilever:
    """Exact linear plane-strain solution of a cantilever (0 <= x <= L, |y| <= D/2) carrying a
    parabolic end shear of resultant P at x = L (Timoshenko & Goodier sec. 21, plane stress,
    turned plane strain by E -> E/(1 - nu^2), nu -> nu/(1 - nu)).  Derived here:
    sigma_xx = P (L - x) y / I, tau_xy = -P/(2I) (D^2/4 - y^2), sigma_yy = 0, integrated with
    the rigid motion fixed by u_x = 0 on y = 0 at x = 0 and u_y(0, 0) = 0."""

    def __init__(self, E, nu, length, depth, P):
        self.Ep, self.nup = E / (1 - nu**2), nu / (1 - nu)
        self.G = E / (2 * (1 + nu))
        self.L, self.D, self.P, self.I = length, depth, P, depth**3 / 12

    def displacement(self, x, y):
        P, L, D, I, Ep, nup, G = self.P, self.L, self.D, self.I, self.Ep, self.nup, self.G
        ux = P * y * (L * x - x**2 / 2) / (Ep * I) - nup * P * y**3 / (6 * Ep * I) \
            + P * y**3 / (6 * I * G)
        uy = -nup * P * (L - x) * y**2 / (2 * Ep * I) - P * (L * x**2 / 2 - x**3 / 6) / (Ep * I) \
            - P * D**2 * x / (8 * I * G)
        return ux, uy

    def end_shear(self, y):
        return -self.P / (2 * self.I) * (self.D**2 / 4 - y**2)


def _cantilever_error(nx, ny, order, displacement_only, nu, length=5.0, depth=1.0, E=3.0,
                      P=1e-7):
    """Relative L2 displacement error against the exact solution (tiny load: linear regime)."""
    mesh = MeshQuad.init_tensor(np.linspace(0, length, nx + 1),
                                np.linspace(-depth / 2, depth / 2, ny + 1))
    exact = _TimoshenkoCantilever(E, nu, length, depth, P)
    assembler = MixedAssembler(mesh, "plane_strain", order=order,
                               displacement_only=displacement_only)
    mu = E / (2 * (1 + nu))
    inv_bulk = 0.0 if nu == 0.5 else 3 * (1 - 2 * nu) / E
    load = ThermalLoad(0.26, 0.0, 80.5, 30.0, 40.0, (1.0, 0.0, 0.0))  # beta = 0: no eigen-stretch
    x = assembler.basis.doflocs
    clamp = np.flatnonzero(np.isclose(x[0], 0.0))
    fixed = (2 * clamp[:, None] + np.arange(2)).ravel()
    ux, uy = exact.displacement(x[0], x[1])
    exact_nodal = np.stack([ux, uy], axis=1).ravel()

    def prescribed(s):
        out = np.zeros(assembler.n_u)
        out[fixed] = s * exact_nodal[fixed]
        return out

    element = ElementQuad2() if order == 2 else ElementQuad1()
    right = FacetBasis(mesh, element,
                       facets=mesh.facets_satisfying(lambda p: np.isclose(p[0], length)))
    shear = asm(LinearForm(lambda v, w: v * exact.end_shear(w.x[1])), right)
    force = np.zeros(assembler.n_u)
    force[1::2] = shear
    problem = FEProblem(assembler, [Region("solid", np.arange(mesh.nelements), mu, inv_bulk)],
                        load, Constraints(assembler.n_u, fixed, offset=prescribed),
                        extra_terms=[NodalForce(force)])
    result = newton(problem, problem.initial_state(), 1.0, rtol=1e-8, atol=1e-30)
    full = problem.full_state(result.state, 1.0)
    basis = assembler.basis
    coords = np.asarray(basis.global_coordinates())
    ex, ey = exact.displacement(coords[0], coords[1])
    hx = np.asarray(basis.interpolate(full[0 : assembler.n_u : 2]))
    hy = np.asarray(basis.interpolate(full[1 : assembler.n_u : 2]))
    error = np.sqrt(np.sum(((hx - ex) ** 2 + (hy - ey) ** 2) * basis.dx))
    norm = np.sqrt(np.sum((ex**2 + ey**2) * basis.dx))
    return error / norm


def test_bending_at_nu_half_converges_at_optimal_rate_without_locking():
    levels = np.array([1, 2, 4])
    errors = np.array([_cantilever_error(5 * k, k, 2, False, 0.5) for k in levels])
    rate = -np.polyfit(np.log(levels), np.log(errors), 1)[0]
    # Q2 displacement converges at O(h^3) in L2 (+- 0.3 for the pre-asymptotic coarse mesh)
    assert rate > 2.7, f"observed L2 rate {rate:.2f}, errors {errors}"
    assert errors[0] < 0.02, "the coarsest mixed mesh must already be accurate: no locking"


def test_displacement_only_element_locks():
    mixed = _cantilever_error(10, 2, 2, False, 0.5)
    locked = [_cantilever_error(10 * k, 2 * k, 1, True, 0.4999) for k in (1, 2, 4)]
    # Q1 displacement-only at nu = 0.4999 is far off on the same and finer meshes
    assert all(value > 0.5 for value in locked), locked
    assert mixed < 0.01
