"""The simplex elements of the mixed assembler and the per-point eigen-stretch.

* the consistent tangent against central finite differences of the assembled residual, with
  a spatially varying director (splay-bend) and temperature weight (a G per quadrature point),
  on a tetrahedral, a hexahedral and a triangular mesh, and its symmetry;
* the nodal CCR triangle: Lagrangian at its nodes and spanning skfem's hierarchical P2 + bubble;
* coordinates of the quadrature points, vertex interpolation, the mass on simplices.
"""

import numpy as np
import pytest
from skfem import CellBasis, ElementTriP2B, MeshHex, MeshQuad, MeshTet, MeshTri

from lce_cli.forms.mixed import ElementTriCCRNodal, MixedAssembler
from lce_cli.material import fields
from lce_cli.material.thermo import ThermalLoad
from lce_cli.model import Constraints, FEProblem, Region


def _distorted(mesh, amplitude, seed=0):
    rng = np.random.default_rng(seed)
    p = mesh.p + amplitude * rng.uniform(-1, 1, size=mesh.p.shape)
    return type(mesh)(p, mesh.t)


def _field_problem(mesh, kinematics, convention="multiplicative"):
    """An LCE half with a splay-bend director through the thickness and a heated face, and a
    compressible passive half; clamped at x = 0 (the tangent's check needs no equilibrium)."""
    assembler = MixedAssembler(mesh, kinematics)
    base = ThermalLoad(0.26, 0.5, 80.5, 52.4, 80.5, (1.0, 0.0, 0.0), convention)
    ne = mesh.nelements
    lce = np.flatnonzero(np.arange(ne) % 3 != 0)
    film = np.flatnonzero(np.arange(ne) % 3 == 0)
    points = assembler.point_coordinates(lce)
    thickness_axis = "z" if assembler.dim == 3 else "y"
    # in 2D the thickness is y and the director turns in the x-y plane (the plane laws' case)
    directors = fields.splay_bend(points, thickness_axis, 0.0, 1.0, [1.0, 0.0, 0.0])
    weight = fields.linear_weight(points, thickness_axis, (0.0, 1.0), (0.3, 1.0))
    load = fields.FieldLoad(base, directors, weight)
    regions = [Region("lce", lce, 1.0, 0.0, True, load=load),
               Region("film", film, 2.0, 1 / 6.0, False)]  # comparable: LCE entries count
    dim = assembler.dim
    fixed = np.flatnonzero(np.isclose(assembler.basis.doflocs[0], mesh.p[0].min()))
    fixed = (dim * fixed[:, None] + np.arange(dim)).ravel()
    return FEProblem(assembler, regions, base, Constraints(assembler.n_u, fixed))


def _tangent_error(problem, amplitude, load_parameter=0.6, step=1e-6, seed=3):
    rng = np.random.default_rng(seed)
    state = amplitude * rng.standard_normal(problem.size)
    K = problem.tangent(state, load_parameter).toarray()
    K_fd = np.empty_like(K)
    for j in range(problem.size):
        e = np.zeros(problem.size)
        e[j] = step
        K_fd[:, j] = (problem.residual(state + e, load_parameter)
                      - problem.residual(state - e, load_parameter)) / (2 * step)
    scale = np.abs(K).max()
    return np.abs(K - K_fd).max() / scale, np.abs(K - K.T).max() / scale


MESHES = {
    "tet": lambda: _distorted(MeshTet.init_tensor(np.linspace(0, 1, 3), np.linspace(0, 1, 2),
                                                  np.linspace(0, 1, 2)), 0.05),
    "hex": lambda: _distorted(MeshHex.init_tensor(np.linspace(0, 1, 3), np.linspace(0, 1, 2),
                                                  np.linspace(0, 1, 3)), 0.05),
    "tri": lambda: _distorted(MeshTri.init_tensor(np.linspace(0, 1, 4), np.linspace(0, 1, 3)),
                              0.04),
}


@pytest.mark.parametrize("cell,kinematics,convention", [
    ("tet", "3d", "multiplicative"),
    ("tet", "3d", "additive"),
    ("hex", "3d", "multiplicative"),
    ("tri", "generalized_plane_strain", "multiplicative"),
    ("tri", "plane_stress", "additive"),
])
def test_tangent_with_a_director_and_temperature_field_matches_finite_differences(
        cell, kinematics, convention):
    problem = _field_problem(MESHES[cell](), kinematics, convention)
    assert problem.fields(0.6).eigen_stretch.ndim == 4  # the per-point path is exercised
    # a state of ~1 % strain with the bubbles' steep gradients (no inverted point)
    amplitude = 0.003 if cell in ("tet", "tri") else 0.02
    error, asymmetry = _tangent_error(problem, amplitude)
    # central differences are O(step^2) ~ 1e-12 relative; round-off ~ 1e-16 / step
    assert error < 1e-6, f"tangent error {error:.2e}"
    assert asymmetry < 1e-12, f"tangent asymmetry {asymmetry:.2e}"


def test_residual_is_gradient_of_energy_on_tets_with_a_field():
    problem = _field_problem(MESHES["tet"](), "3d")
    rng = np.random.default_rng(4)
    state = 0.003 * rng.standard_normal(problem.size)
    R = problem.residual(state, 0.4)
    step = 1e-6
    for j in rng.choice(problem.size, 8, replace=False):
        e = np.zeros(problem.size)
        e[j] = step
        dE = (problem.energy(state + e, 0.4) - problem.energy(state - e, 0.4)) / (2 * step)
        assert np.isclose(dE, R[j], atol=1e-8 * np.abs(R).max())


def test_nodal_ccr_triangle_is_lagrangian_and_spans_p2_plus_bubble():
    element = ElementTriCCRNodal()
    X = element.doflocs.T
    values = np.array([element.lbasis(X, i)[0] for i in range(7)])
    assert np.abs(values - np.eye(7)).max() < 1e-15
    # the same space as skfem's hierarchical P2 + bubble: its functions are combinations of ours
    # (nodal interpolation at our nodes reproduces them at random points)
    hierarchical = ElementTriP2B()
    Y = np.random.default_rng(5).dirichlet(np.ones(3), size=9)[:, :2].T
    ours = np.array([element.lbasis(Y, i)[0] for i in range(7)])
    for i in range(7):
        at_nodes = hierarchical.lbasis(X, i)[0]
        assert np.abs(at_nodes @ ours - hierarchical.lbasis(Y, i)[0]).max() < 1e-14
    # gradients against central differences of the values
    h = 1e-6
    for i in range(7):
        grad = element.lbasis(Y, i)[1]
        for d in range(2):
            e = np.zeros((2, 1))
            e[d] = h
            fd = (element.lbasis(Y + e, i)[0] - element.lbasis(Y - e, i)[0]) / (2 * h)
            assert np.abs(grad[d] - fd).max() < 1e-8


@pytest.mark.parametrize("mesh", [MeshTet.init_tensor(*(np.linspace(0, 1, 3),) * 3),
                                  MeshTri.init_tensor(np.linspace(0, 1, 3), np.linspace(0, 1, 4))])
def test_ccr_basis_is_nodal_at_its_doflocs(mesh):
    """Coordinate-picked dofs are right: interpolating a quadratic from its values at the
    doflocs reproduces it at the quadrature points (every dof is a nodal value)."""
    assembler = MixedAssembler(mesh, "3d" if mesh.dim() == 3 else "plane_strain")
    assert assembler.n_local_nodes == (15 if mesh.dim() == 3 else 7)
    x = assembler.basis.doflocs
    assert np.all(np.isfinite(x))

    def quadratic(y):
        return 1.0 + y[0] - 2 * y[1] + y[0] ** 2 - 3 * y[0] * y[1] + y[-1] ** 2

    values = np.asarray(assembler.basis.interpolate(quadratic(x)))
    exact = quadratic(np.asarray(assembler.basis.global_coordinates()))
    assert np.abs(values - exact).max() < 1e-13
    assert np.array_equal(assembler.basis.nodal_dofs[0], np.arange(mesh.nvertices))


def test_point_coordinates_and_vertex_interpolation():
    tet = MixedAssembler(MeshTet.init_tensor(*(np.linspace(0, 2, 3),) * 3), "3d")
    elements = np.array([3, 7, 11])
    points = tet.point_coordinates(elements)
    assert points.shape == (3, 3, tet.dx.shape[1])
    assert np.array_equal(points, np.asarray(tet.basis.global_coordinates())[:, elements])
    p = tet.mesh.p
    linear = 2.0 + p[0] - 3.0 * p[1] + 0.5 * p[2]
    at_points = tet.interpolate_vertex_values(linear, elements)
    assert np.abs(at_points - (2.0 + points[0] - 3.0 * points[1] + 0.5 * points[2])).max() < 1e-13
    quad = MixedAssembler(MeshQuad.init_tensor(np.linspace(0, 1, 3), np.linspace(0, 1, 2)),
                          "plane_strain")
    flat = quad.point_coordinates()
    assert flat.shape == (3, 2, 9) and np.all(flat[2] == 0.0)


def test_mass_on_tets_is_exact_and_positive_definite():
    mesh = _distorted(MeshTet.init_tensor(np.linspace(0, 1, 3), np.linspace(0, 1, 2),
                                          np.linspace(0, 1, 2)), 0.03)
    assembler = MixedAssembler(mesh, "3d")
    problem = FEProblem(assembler, [Region("lce", np.arange(mesh.nelements), 1.0)],
                        ThermalLoad(0.26, 0.5, 80.5, 52.4, 80.5, (0, 0, 1)),
                        Constraints(assembler.n_u))
    M = problem.mass().toarray()[: assembler.n_u, : assembler.n_u]
    ones = np.zeros(assembler.n_u)
    ones[0::3] = 1.0
    volume = float(assembler.dx.sum())
    assert np.isclose(ones @ M @ ones, volume, rtol=1e-13)  # int 1 dV
    x = np.zeros(assembler.n_u)
    x[0::3] = assembler.basis.doflocs[0]
    exact = CellBasis(mesh, assembler.basis.elem, intorder=9)
    xq = np.asarray(exact.global_coordinates())[0]
    assert np.isclose(x @ M @ x, float(np.sum(xq**2 * exact.dx)), rtol=1e-12)  # int x^2 dV
    assert np.linalg.eigvalsh(M).min() > 0


def test_element_choices():
    tet = MeshTet.init_tensor(*(np.linspace(0, 1, 2),) * 3)
    assert MixedAssembler(tet, "3d", element="p2").n_local_nodes == 10
    assert MixedAssembler(tet, "3d", order=1, displacement_only=True).n_local_nodes == 4
    with pytest.raises(ValueError, match="element"):
        MixedAssembler(tet, "3d", element="q2")
    with pytest.raises(ValueError, match="tetrahedral"):
        MixedAssembler(MeshHex.init_tensor(*(np.linspace(0, 1, 2),) * 3), "3d", element="ccr")
    with pytest.raises(ValueError, match="does not fit"):
        MixedAssembler(tet, "plane_strain")
