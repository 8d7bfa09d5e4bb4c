"""Follower pressure (lce_cli.forms.pressure): resultant, Nanson's formula, consistent tangent.

Expected values from independent routes:
* at the reference state the resultant on a flat face is -p A N (the face's area and outward
  normal from the mesh coordinates), exactly (the facet rule integrates the Q2 shape functions);
* under an affine displacement u = (F - I) X (represented exactly by Q2/P2) the area vector is
  Nanson's J F^-T N A, computed here with numpy's det and inverse;
* the tangent against central differences of the residual (relative 1e-6: the differences'
  truncation error at step 1e-7 of the element size).
"""

import numpy as np
import pytest
import scipy.sparse as sp
from skfem import (
    CellBasis,
    ElementHex2,
    ElementQuad2,
    ElementTetP2,
    MeshHex,
    MeshQuad,
    MeshTet,
)

from lce_cli.forms.pressure import FollowerPressure, tangent_frame

SIZES = (2e-3, 1e-3, 0.5e-3)


def _mesh(kind):
    x, y, z = (np.linspace(0.0, s, 3) for s in SIZES)
    if kind == "hex":
        return MeshHex.init_tensor(x, y, z), ElementHex2()
    if kind == "tet":
        return MeshTet.init_tensor(x, y, z), ElementTetP2()
    return MeshQuad.init_tensor(x, y), ElementQuad2()


def _face(mesh, axis, at_end=True):
    """Boundary facets on x_axis = max (or min) and the face's outward normal and area."""
    coordinate = SIZES[axis] if at_end else 0.0
    facets = mesh.facets_satisfying(lambda p: np.abs(p[axis] - coordinate) < 1e-12,
                                    boundaries_only=True)
    dim = mesh.dim()
    normal = np.zeros(dim)
    normal[axis] = 1.0 if at_end else -1.0
    area = np.prod([SIZES[d] for d in range(dim) if d != axis])
    return facets, normal, area


def _matrix(term, u):
    rows, cols, values = term.tangent(u, 1.0)
    return sp.coo_matrix((values, (rows, cols)), shape=(term.n_u,) * 2).toarray()


@pytest.mark.parametrize("kind", ["hex", "tet", "quad"])
@pytest.mark.parametrize("axis", [0, 1])
def test_resultant_on_a_flat_face_is_p_times_area(kind, axis):
    mesh, element = _mesh(kind)
    basis = CellBasis(mesh, element)
    facets, normal, area = _face(mesh, axis, at_end=axis == 0)
    term = FollowerPressure(basis, facets, 2.0e3)
    u = np.zeros(term.n_u)
    np.testing.assert_allclose(term.force(u, 0.5), -0.5 * 2.0e3 * area * normal,
                               rtol=1e-12, atol=1e-12 * 2e3 * area)
    # the residual's nodal forces sum to minus the resultant (R = f_int - f_ext)
    residual = term.residual(u, 0.5).reshape(-1, mesh.dim())
    np.testing.assert_allclose(residual.sum(axis=0), -term.force(u, 0.5), rtol=1e-12,
                               atol=1e-12 * 2e3 * area)
    assert term.deformed_area(u) == pytest.approx(area, rel=1e-12)


@pytest.mark.parametrize("kind", ["hex", "tet", "quad"])
def test_affine_deformation_follows_nanson(kind):
    mesh, element = _mesh(kind)
    basis = CellBasis(mesh, element)
    dim = mesh.dim()
    F = np.eye(dim) + np.array([[0.10, 0.05, -0.02], [-0.03, -0.08, 0.04],
                                [0.06, 0.02, 0.12]])[:dim, :dim]
    X = basis.doflocs
    u = ((F - np.eye(dim)) @ X).T.ravel()
    for axis in range(dim):
        facets, normal, area = _face(mesh, axis)
        term = FollowerPressure(basis, facets, 1.0)
        # in 2D per unit reference thickness (the out-of-plane stretch is 1)
        nanson = np.linalg.det(F) * np.linalg.inv(F).T @ normal * area
        np.testing.assert_allclose(term.force(u, 1.0), -nanson, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("kind", ["hex", "tet", "quad"])
def test_tangent_against_finite_differences(kind):
    mesh, element = _mesh(kind)
    basis = CellBasis(mesh, element)
    facets = mesh.boundary_facets()  # every face, every normal
    term = FollowerPressure(basis, facets, 3.0e3)
    rng = np.random.default_rng(4)
    u = 0.05 * SIZES[2] * rng.standard_normal(term.n_u)
    K = _matrix(term, u)
    step = 1e-7 * SIZES[2]
    for column in rng.choice(term.n_u, 12, replace=False):
        e = np.zeros(term.n_u)
        e[column] = step
        difference = (term.residual(u + e, 1.0) - term.residual(u - e, 1.0)) / (2 * step)
        np.testing.assert_allclose(K[:, column], difference, rtol=1e-6,
                                   atol=1e-6 * np.abs(K).max())


def test_tangent_is_unsymmetric_on_an_open_face():
    """A face whose edge is free: the load has no potential, the matrix is unsymmetric (the
    reason the scene's solver takes the LU route)."""
    mesh, element = _mesh("hex")
    basis = CellBasis(mesh, element)
    facets, _, _ = _face(mesh, 0)
    term = FollowerPressure(basis, facets, 1.0e3)
    K = _matrix(term, np.zeros(term.n_u))
    assert np.abs(K - K.T).max() > 1e-3 * np.abs(K).max()


def test_zero_pressure_has_no_tangent():
    mesh, element = _mesh("hex")
    term = FollowerPressure(CellBasis(mesh, element), _face(mesh, 0)[0], 1.0e3)
    assert term.tangent(np.zeros(term.n_u), 0.0) is None


def test_tangent_frame_is_right_handed_and_orthonormal():
    rng = np.random.default_rng(1)
    N = rng.standard_normal((3, 50))
    N /= np.linalg.norm(N, axis=0)
    N[:, 0] = [0.0, 0.0, 1.0]
    t1, t2 = tangent_frame(N)
    np.testing.assert_allclose(np.cross(t1, t2, axis=0), N, atol=1e-14)
    np.testing.assert_allclose(np.sum(t1 * N, axis=0), 0.0, atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(t1, axis=0), 1.0, atol=1e-14)
