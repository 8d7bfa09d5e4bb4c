"""The penalty wall on simplex meshes: triangular facets of tetrahedra (CCR / P2) and edges of
triangles (nodal CCR), beside the hexahedra and quadrilaterals of test_contact_walls.py.

What is checked: the statistics' sampling covers each triangular facet exactly once with
every point inside it (contact area = facet area, not twice it), a uniformly pressed block
gives the exact area / force / penetration / pressure / energy, partial contacts with a
known penetrating area (a tilted wall cutting the top face obliquely) are resolved on tets
and hexes alike, the default penalty rule on triangular facets has no unseen penetration
mode, residual and tangent are consistent (frozen active set, as in test_contact_walls.py),
and ``element_size`` is the mesh spacing.
"""

import numpy as np
import pytest
from skfem import MeshHex, MeshQuad, MeshTet, MeshTri

from lce_cli.contact.walls import PenaltyWall, _sampling_rule, _triangle_sampling_rule
from lce_cli.forms.mixed import MixedAssembler

STEP = 1e-7
LX, LY, H = 1.0, 2.0, 0.5  # block [0, LX] x [0, LY] x [0, H], top face z = H of area 2


def _block(cell, element="ccr", nx=3, ny=5, nz=2):
    x, y, z = np.linspace(0, LX, nx), np.linspace(0, LY, ny), np.linspace(0, H, nz)
    if cell == "tet":
        return MixedAssembler(MeshTet.init_tensor(x, y, z), "3d", element=element).basis
    if cell == "hex":
        return MixedAssembler(MeshHex.init_tensor(x, y, z), "3d").basis
    if cell == "tri":
        return MixedAssembler(MeshTri.init_tensor(x, y), "plane_strain").basis
    return MixedAssembler(MeshQuad.init_tensor(x, y), "plane_strain").basis


def _top(dim):
    return (lambda x: np.isclose(x[2], H)) if dim == 3 else (lambda x: np.isclose(x[1], LY))


def _inside_facets(wall, points):
    """True if every point (dim, f, q) lies in (or on the boundary of) its own facet: by its
    barycentric coordinates on simplex facets, by the bounding box on the (axis-aligned)
    quadrilaterals of the hexahedral test meshes."""
    mesh = wall.facet_basis.mesh
    vertices = mesh.p[:, mesh.facets[:, wall.facets]]  # (dim, k, f)
    if vertices.shape[1] > mesh.dim():  # quadrilateral facets
        lo, hi = vertices.min(axis=1)[:, :, None], vertices.max(axis=1)[:, :, None]
        return bool(((points >= lo - 1e-12) & (points <= hi + 1e-12)).all())
    edges = vertices[:, 1:] - vertices[:, :1]  # (dim, k - 1, f)
    lam = np.empty((edges.shape[1],) + points.shape[1:])
    for f in range(points.shape[1]):
        sol, *_ = np.linalg.lstsq(edges[:, :, f], points[:, f] - vertices[:, :1, f], rcond=None)
        assert np.allclose(edges[:, :, f] @ sol + vertices[:, :1, f], points[:, f],
                           atol=1e-12), "a sample left the facet's plane"
        lam[:, f] = sol
    tol = 1e-12
    return bool((lam >= -tol).all() and (lam.sum(axis=0) <= 1 + tol).all())


# ---------------------------------------------------------------------- sampling rules
@pytest.mark.parametrize("samples", [1, 2, 5, 8])
def test_triangle_sampling_rule_is_a_midpoint_rule_inside_the_reference_triangle(samples):
    points, weights = _triangle_sampling_rule(samples)
    xi, eta = points
    assert (xi >= 0).all() and (eta >= 0).all() and (xi + eta <= 1 + 1e-15).all()
    positive = weights > 0
    assert positive.sum() == samples**2  # one centroid per sub-triangle
    assert (~positive).sum() == (samples + 1) * (samples + 2) // 2  # the closed lattice
    assert weights.sum() == pytest.approx(0.5, rel=1e-14)  # |reference triangle|
    # the centroid rule on the subdivision integrates linear functions exactly
    assert weights @ xi == pytest.approx(1.0 / 6.0, rel=1e-13)
    assert weights @ eta == pytest.approx(1.0 / 6.0, rel=1e-13)
    # the corners are sampled (the maximum penetration usually sits there)
    for corner in ([0, 0], [1, 0], [0, 1]):
        assert np.isclose(points[:, ~positive].T, corner, atol=0).all(axis=1).any()


def test_square_sampling_rule_is_unchanged():
    points, weights = _sampling_rule(2, 3)
    assert points.shape == (2, 9 + 16) and weights.sum() == pytest.approx(1.0)
    assert ((points >= 0) & (points <= 1)).all()


@pytest.mark.parametrize("cell", ["tet", "hex", "tri", "quad"])
def test_samples_and_penalty_points_lie_in_their_facets_and_measure_them(cell):
    basis = _block(cell)
    dim = basis.mesh.dim()
    wall = PenaltyWall(basis, _top(dim), -np.eye(dim)[dim - 1], -(H if dim == 3 else LY), 1.0)
    assert _inside_facets(wall, wall._sample.X)
    assert _inside_facets(wall, wall._quad.X)
    facet_measure = wall.facet_basis.dx.sum(axis=1)
    assert np.allclose(wall._sample.weights.sum(axis=1), facet_measure, rtol=1e-13)
    assert facet_measure.sum() == pytest.approx(LX * LY if dim == 3 else LX, rel=1e-13)


# ---------------------------------------------------------------------- uniform press
@pytest.mark.parametrize("cell,element", [("tet", "ccr"), ("tet", "p2"), ("tri", "ccr"),
                                          ("hex", None), ("quad", None)])
def test_uniformly_pressed_block_gives_exact_statistics(cell, element):
    """u = (0.05 x, -0.02 y, delta z / H) (3D) or (0.05 x, delta y / LY) (2D): the top face
    moves delta into the wall at z = H (y = LY) everywhere; the lateral stretch leaves the
    nominal (reference) contact area unchanged."""
    basis = _block(cell, element or "ccr")
    dim = basis.mesh.dim()
    top_level = H if dim == 3 else LY
    eps, delta = 3.0e4, 0.01
    wall = PenaltyWall(basis, _top(dim), -np.eye(dim)[dim - 1], -top_level, eps)
    X = basis.doflocs
    u = np.zeros((basis.N, dim))
    u[:, 0] = 0.05 * X[0]
    if dim == 3:
        u[:, 1] = -0.02 * X[1]
    u[:, dim - 1] = delta * X[dim - 1] / top_level
    u = u.ravel()  # dof = dim * node + component
    area = LX * LY if dim == 3 else LX
    stats = wall.statistics(u)
    assert stats["contact_measure"] == pytest.approx(area, rel=1e-12)
    assert stats["contact_area" if dim == 3 else "contact_length"] == stats["contact_measure"]
    assert stats["max_penetration"] == pytest.approx(delta, rel=1e-10)
    assert stats["max_penetration_at_penalty_points"] == pytest.approx(delta, rel=1e-10)
    assert stats["max_contact_pressure"] == pytest.approx(eps * delta, rel=1e-10)
    assert stats["contact_force"] == pytest.approx(eps * delta * area, rel=1e-10)
    assert stats["active_points"] == wall._quad.weights.size
    residual = wall.residual(u, 0.0)
    assert residual[dim - 1::dim].sum() == pytest.approx(eps * delta * area, rel=1e-10)
    assert np.abs(residual.reshape(-1, dim)[:, : dim - 1]).max() < 1e-10 * eps * delta
    assert wall.energy(u) == pytest.approx(0.5 * eps * delta**2 * area, rel=1e-10)
    points, pressure = wall.pressure_profile(u)
    assert np.allclose(points[:, dim - 1], top_level) and np.allclose(pressure, eps * delta)


# ---------------------------------------------------------------------- partial contact
def _oblique_wall(basis, a, b, c, samples=8):
    """The wall tilted so that on the undeformed top face z = H the gap is proportional to
    a x + b y - c: the penetrating part is {a x + b y < c} of the face."""
    n = np.array([a, b, -1.0]) * 0.2
    n[2] = -1.0
    n /= np.linalg.norm(n)
    offset = n @ np.array([c / a, 0.0, H])  # (c / a, 0) lies on the front
    return PenaltyWall(basis, _top(3), n, offset, 1.0, samples=samples), n


@pytest.mark.parametrize("cell", ["tet", "hex"])
def test_oblique_front_area_is_resolved_to_the_sampling(cell):
    """Front x + 0.6 y = 0.83 cuts the facets in general position: the penetrating part is
    the corner triangle of legs c and c / 0.6, area c^2 / 1.2.  The midpoint rule is wrong
    only on sub-cells the front cuts, all within a sub-cell diameter d of it: |error| <=
    2 d (L + 2 d).  Before the triangle rule, tets reported about twice the area."""
    basis = _block(cell)
    a, b, c = 1.0, 0.6, 0.83
    exact = c * c / (2 * a * b)
    front = np.hypot(c / a, c / b)
    for samples in (8, 32):
        wall, n = _oblique_wall(basis, a, b, c, samples)
        stats = wall.statistics(np.zeros(3 * basis.N))
        d = np.sqrt(2.0) * 0.5 / samples  # facets 0.5 x 0.5 (halves thereof on tets)
        assert abs(stats["contact_area"] - exact) <= 2 * d * (front + 2 * d)
        assert _inside_facets(wall, wall._sample.X)
        # deepest at the face corner (0, 0, H), a facet vertex, which the lattice samples
        assert stats["max_penetration"] == pytest.approx(-(n @ [0, 0, H] - wall.offset()),
                                                         rel=1e-12)


def test_front_along_the_sub_triangulation_is_exact_on_tets():
    """init_tensor's top-face triangles all have their hypotenuse along x - y = const, so
    the front x - y = 0.25 (a multiple of 0.5 / samples from every hypotenuse) runs along
    edges of the sub-triangles and no centroid lies on it: the sampled measure is the exact
    area of the penetrating part {x - y > 0.25}, the triangle (0.25, 0), (1, 0), (1, 0.75)."""
    basis = _block("tet")
    n = np.array([-0.2, 0.2, -1.0])
    n /= np.linalg.norm(n)
    wall = PenaltyWall(basis, _top(3), n, n @ np.array([0.25, 0.0, H]), 1.0, samples=8)
    stats = wall.statistics(np.zeros(3 * basis.N))
    assert stats["contact_area"] == pytest.approx(0.75**2 / 2, rel=1e-12)
    assert stats["max_penetration"] == pytest.approx(-n[0] * 0.75, rel=1e-12)  # at (1, 0)


def test_front_on_triangle_edges_in_2d():
    basis = _block("tri")  # top edges of length 0.5
    normal = np.array([0.2, -1.0]) / np.hypot(0.2, 1.0)
    front = 0.8  # inside the edge [0.5, 1]: g < 0 for x < 0.8 on the undeformed top
    wall = PenaltyWall(basis, _top(2), normal, normal @ np.array([front, LY]), 1.0, samples=8)
    stats = wall.statistics(np.zeros(2 * basis.N))
    assert abs(stats["contact_length"] - front) <= 0.5 / 8 / 2 + 1e-12
    assert stats["max_penetration"] == pytest.approx(normal[0] * front, rel=1e-12)


# ---------------------------------------------------------------------- penalty rule
def test_default_rule_on_tet_faces_sees_every_penetration_mode():
    """A CCR face carries 7 trace functions (6 P2 + the cubic face bubble).  The degree-4
    rule has 6 points, so on a contact zone of one facet (a first touch) some normal
    displacement of its nodes vanishes at all of them: it penetrates (sampled) with zero
    penalty energy, residual and tangent.  The default degree-6 rule (12 points) sees it."""
    basis = _block("tet")
    facet = basis.mesh.facets_satisfying(_top(3), boundaries_only=True)[:1]
    coarse = PenaltyWall(basis, facet, (0, 0, -1), -H, 1.0e3, intorder=4)
    values = coarse._quad.values[:, 0]  # (a, q) on the facet
    on_face = np.flatnonzero(np.abs(values).max(axis=1) > 1e-12)
    assert on_face.size == 7 and values.shape[1] == 6
    mode = np.linalg.svd(values[on_face].T)[2][-1]  # null vector of the 6 x 7 point values
    u = np.zeros((basis.N, 3))
    u[coarse._quad.dofs[on_face, 0], 2] = 0.01 * mode / np.abs(mode).max()
    u = u.ravel()
    if coarse.statistics(u)["max_penetration"] < coarse.statistics(-u)["max_penetration"]:
        u = -u  # the sign that pushes into the wall the most
    assert coarse.statistics(u)["max_penetration"] > 1e-3
    assert coarse.energy(u) < 1e-25 and np.abs(coarse.residual(u, 0.0)).max() < 1e-14
    assert coarse.tangent(u, 0.0) is None  # no penalty point is active
    default = PenaltyWall(basis, facet, (0, 0, -1), -H, 1.0e3)
    assert default._quad.weights.shape[1] == 12
    assert default.energy(u) > 1e-5  # ~4e-4 J
    rows, cols, vals = default.tangent(u, 0.0)
    assert vals.size > 0


# ---------------------------------------------------------------------- consistency
def _frozen_wall(cell, seed, penalty=7.0e3):
    """Tilted wall through a randomly deformed top face, placed in the widest gap of the
    sorted point gaps (see test_contact_walls.py)."""
    basis = _block(cell, nx=3, ny=3, nz=2)
    dim = basis.mesh.dim()
    rng = np.random.default_rng(seed)
    u = 0.02 * rng.standard_normal(dim * basis.N)
    normal = np.array([0.3, -1.0] if dim == 2 else [0.3, -0.2, -1.0])
    g = np.sort(PenaltyWall(basis, _top(dim), normal, 0.0, penalty).gap(u).ravel())
    lo = g.size // 4
    k = np.argmax(np.diff(g[lo: 3 * g.size // 4])) + lo
    wall = PenaltyWall(basis, _top(dim), normal, 0.5 * (g[k] + g[k + 1]), penalty)
    gap = wall.gap(u)
    assert np.abs(gap).min() > 1e4 * STEP, "active set not frozen under the difference step"
    assert (gap < 0).any() and (gap > 0).any()
    return wall, u


@pytest.mark.parametrize("cell", ["tet", "tri"])
def test_tangent_and_residual_are_consistent_on_simplices(cell):
    wall, u = _frozen_wall(cell, seed=3)
    n = u.size
    rows, cols, vals = wall.tangent(u, 0.0)
    K = np.zeros((n, n))
    np.add.at(K, (rows, cols), vals)
    touched = np.unique(wall._quad.dofs)  # only facet nodes carry penalty terms
    dofs = (wall.dim * touched[:, None] + np.arange(wall.dim)).ravel()
    for j in dofs:
        e = np.zeros(n)
        e[j] = STEP
        fd = (wall.residual(u + e, 0.0) - wall.residual(u - e, 0.0)) / (2 * STEP)
        assert np.abs(K[:, j] - fd).max() < 1e-6 * np.abs(K).max()
    assert np.abs(K).max() > 0 and np.allclose(K, K.T, atol=1e-13 * np.abs(K).max())
    assert np.abs(np.delete(K, dofs, axis=1)).max() == 0.0
    residual = wall.residual(u, 0.0)
    rng = np.random.default_rng(5)
    for _ in range(3):
        v = rng.standard_normal(n)
        v /= np.linalg.norm(v)
        h = 1e-6
        directional = (wall.energy(u + h * v) - wall.energy(u - h * v)) / (2 * h)
        assert directional == pytest.approx(residual @ v, rel=1e-7, abs=1e-12)


# ---------------------------------------------------------------------- element size
def test_element_size_is_the_mesh_spacing_on_simplices_as_on_hexes():
    """Facets of 0.5 x 0.5: h = 0.5 from the hexahedra (sqrt(area)), the tetrahedra of the
    same grid (sqrt(2 area) of their half-square triangles) and both kinds of 2D edges; so
    the automatic penalty E / h does not depend on the cell shape at a given spacing."""
    for cell in ("hex", "tet", "quad", "tri"):
        basis = _block(cell)
        dim = basis.mesh.dim()
        wall = PenaltyWall(basis, _top(dim), -np.eye(dim)[dim - 1], 0.0, 1.0)
        assert wall.element_size == pytest.approx(0.5, rel=1e-12), cell
