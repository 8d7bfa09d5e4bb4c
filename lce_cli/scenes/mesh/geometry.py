"""Mesh operations of the mesh scene: regions carried through mirroring and refinement, nodes of
surfaces, flat-plane checks and the point supports that remove rigid motions.

Why here and not in scikit-fem: ``Mesh.refined()`` drops named boundaries, and a mirrored
model (the other side of a symmetry plane, needed once the buckling mode is antisymmetric about
it) is no scikit-fem operation at all; both must carry every region, cell field and point field
of the device, so that the refined or mirrored model is the same device.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la

from lce_cli.analysis.symmetry import SymmetryPlane
from lce_cli.scenes.mesh.spec import MeshRegions


def extent(mesh) -> np.ndarray:
    """Bounding-box extents of a mesh (dim,)."""
    return np.ptp(mesh.p, axis=1)


def length_scale(mesh) -> float:
    """The largest bounding-box extent: the scale of the coordinate tolerances (1e-9 of it)."""
    return float(extent(mesh).max())


def facet_indices(mesh, vertex_rows: np.ndarray) -> np.ndarray:
    """Facet numbers of ``mesh`` whose vertex sets are the columns of ``vertex_rows``
    (n_facet_vertices, k); -1 where no facet has those vertices."""
    own = np.sort(mesh.facets, axis=0).T
    wanted = np.sort(np.asarray(vertex_rows), axis=0).T
    if wanted.size == 0:
        return np.zeros(0, dtype=np.int64)
    both = np.vstack([own, wanted])
    _, inverse = np.unique(both, axis=0, return_inverse=True)
    inverse = inverse.ravel()
    lookup = -np.ones(inverse.max() + 1, dtype=np.int64)
    lookup[inverse[: own.shape[0]]] = np.arange(own.shape[0])
    return lookup[inverse[own.shape[0]:]]


def surface_nodes(basis, facets: np.ndarray) -> np.ndarray:
    """Scalar node numbers (dof = dim * node + component) of the basis on the facets."""
    if len(facets) == 0:
        return np.zeros(0, dtype=np.int64)
    return np.unique(basis.get_dofs(np.asarray(facets)).all())


def plane_of(mesh, facets: np.ndarray, axis: int, tolerance: float) -> float | None:
    """The coordinate c if every vertex of the facets has x_axis = c within ``tolerance``."""
    vertices = np.unique(mesh.facets[:, facets])
    values = mesh.p[axis, vertices]
    if values.size == 0 or np.ptp(values) > tolerance:
        return None
    return float(np.mean(values))


# ----------------------------------------------------------------------------- mirroring
def _reflect_vectors(values: np.ndarray, axis: int) -> np.ndarray:
    """A field's mirror image: a 3-vector (or dim-vector) column set changes the normal
    component's sign; scalars are unchanged."""
    values = np.array(values, copy=True)
    if values.ndim == 2 and values.shape[1] in (2, 3) and axis < values.shape[1]:
        values[:, axis] *= -1.0
    return values


def mirror_regions(regions: MeshRegions, plane: SymmetryPlane, tolerance: float,
                   drop_surfaces: tuple[str, ...] = ()) -> MeshRegions:
    """The body and its mirror image across ``plane`` as one mesh (vertices on the plane
    shared).  Volumes and surfaces are the union of each region and its image; the surfaces in
    ``drop_surfaces`` (the plane's own, now inside the body) and facets that became interior
    are left out; cell and point data are copied to the image (vectors reflected)."""
    mesh = regions.mesh
    axis, position = plane.axis, plane.position
    n_vertices, n_elements = mesh.p.shape[1], mesh.t.shape[1]
    on_plane = np.abs(mesh.p[axis] - position) < tolerance
    image_of = np.empty(n_vertices, dtype=np.int64)
    image_of[on_plane] = np.flatnonzero(on_plane)
    off = np.flatnonzero(~on_plane)
    image_of[off] = n_vertices + np.arange(off.size)
    image_points = plane.reflect(mesh.p[:, off])
    points = np.hstack([mesh.p, image_points])
    cells = np.hstack([mesh.t, image_of[mesh.t]])
    mirrored = type(mesh)(points, cells)
    boundary = np.zeros(mirrored.facets.shape[1], dtype=bool)
    boundary[mirrored.boundary_facets()] = True
    volumes = {name: np.concatenate([e, np.asarray(e) + n_elements])
               for name, e in regions.volumes.items()}
    surfaces = {}
    for name, facets in regions.surfaces.items():
        if name in drop_surfaces:
            continue
        rows = mesh.facets[:, np.asarray(facets, dtype=np.int64)]
        found = np.concatenate([facet_indices(mirrored, rows),
                                facet_indices(mirrored, image_of[rows])])
        found = found[found >= 0]
        surfaces[name] = np.unique(found[boundary[found]])
    cell_data = {name: np.concatenate([v, _reflect_vectors(v, axis)])
                 for name, v in regions.cell_data.items()}
    point_data = {name: np.concatenate([v, _reflect_vectors(v, axis)[off]])
                  for name, v in regions.point_data.items()}
    return MeshRegions(mirrored, volumes, surfaces, cell_data, point_data, regions.source)


def mirror_values(source_points: np.ndarray, values: np.ndarray, target_points: np.ndarray,
                  plane: SymmetryPlane, side: float, parity: int, scale: float) -> np.ndarray:
    """A nodal field (n_s, dim) on the source model extended to the mirrored model: a target
    node on the source's side of the plane (``side`` = sign of x_axis - c there) takes its own
    value, one beyond the plane ``parity * R u`` of its image.  Nodes match to 1e-9 of scale."""
    from scipy.spatial import cKDTree

    points = np.array(target_points, dtype=float, copy=True)
    beyond = side * (points[plane.axis] - plane.position) < -1e-12 * scale
    points[:, beyond] = plane.reflect(points[:, beyond])
    tree = cKDTree(np.asarray(source_points, dtype=float).T / scale)
    distance, index = tree.query(points.T / scale)
    if np.max(distance, initial=0.0) > 1e-9:
        raise ValueError("mirror_values: the target mesh is not the source mesh mirrored"
                         f" (a node is {np.max(distance) * scale:.3g} m from its image)")
    result = np.array(values[index], dtype=float)
    result[beyond] *= parity
    if plane.axis < result.shape[1]:
        result[beyond, plane.axis] *= -1.0
    return result


def side_of(mesh, plane: SymmetryPlane) -> float:
    """+1 if the body lies on x_axis >= c, -1 if on x_axis <= c."""
    return 1.0 if np.mean(mesh.p[plane.axis]) >= plane.position else -1.0


# ----------------------------------------------------------------------------- refinement
def _children_parent(coarse, fine) -> np.ndarray:
    """The coarse element holding every fine element (its centroid located by scikit-fem's
    element finder: the children of a tetrahedron's inner octahedron are not numbered in
    blocks like the corner children)."""
    centroid = fine.p[:, fine.t].mean(axis=1)
    parent = np.asarray(coarse.element_finder()(*centroid), dtype=np.int64)
    if parent.shape != (fine.t.shape[1],) or parent.min() < 0:
        raise ValueError("refinement: an element's parent was not found")
    return parent


def _refined_point_data(coarse, fine, values: np.ndarray) -> np.ndarray:
    """Point data on the refined vertices by the refinement's own averaging (edges, faces,
    cells of the parent), verified on the coordinates: linear data is reproduced exactly."""
    values = np.asarray(values, dtype=float)
    flat = values.reshape(values.shape[0], -1)
    parts_coordinates, parts_values = [coarse.p], [flat]
    corners = coarse.t.shape[0]
    if coarse.dim() == 3:  # hexahedra: edges, faces, cells; tetrahedra: edges
        groups = [coarse.edges, coarse.facets, coarse.t] if corners == 8 else [coarse.edges]
    else:  # quadrilaterals: edges, cells; triangles: edges
        groups = [coarse.facets, coarse.t] if corners == 4 else [coarse.facets]
    for group in groups:
        parts_coordinates.append(coarse.p[:, group].mean(axis=1))
        parts_values.append(flat[group].mean(axis=0))
    coordinates = np.hstack(parts_coordinates)
    if coordinates.shape != fine.p.shape or not np.allclose(
            coordinates, fine.p, rtol=0.0, atol=1e-9 * length_scale(coarse)):
        raise ValueError("refinement: the new vertices are not the parent edge/face/cell"
                         " centres this routine expects")
    return np.vstack(parts_values).reshape((fine.p.shape[1],) + values.shape[1:])


def refine_regions(regions: MeshRegions) -> MeshRegions:
    """One uniform refinement with every region carried: elements by their parent, boundary
    facets by the parent facet whose plane holds their centre, cell data copied, point data
    averaged as the vertices are."""
    coarse = regions.mesh
    fine = coarse.refined()
    parent = _children_parent(coarse, fine)
    order = np.argsort(parent, kind="stable")
    starts = np.searchsorted(parent[order], np.arange(coarse.t.shape[1]))
    counts = np.diff(np.append(starts, parent.size))
    volumes = {}
    for name, elements in regions.volumes.items():
        elements = np.asarray(elements, dtype=np.int64)
        volumes[name] = np.sort(np.concatenate(
            [order[starts[e]: starts[e] + counts[e]] for e in elements])) if elements.size \
            else elements
    # boundary facets: the parent element's facet whose plane contains the child's centre
    child_facets = fine.boundary_facets()
    child_element = fine.f2t[0, child_facets]
    candidates = coarse.t2f[:, parent[child_element]]  # (facets per element, k)
    centre = fine.p[:, fine.facets[:, child_facets]].mean(axis=1)  # (dim, k)
    corner = coarse.p[:, coarse.facets[0, candidates]]  # (dim, m, k)
    if coarse.dim() == 3:
        edge_a = coarse.p[:, coarse.facets[1, candidates]] - corner
        edge_b = coarse.p[:, coarse.facets[2, candidates]] - corner
        normal = np.cross(edge_a, edge_b, axis=0)
    else:
        edge = coarse.p[:, coarse.facets[1, candidates]] - corner
        normal = np.array([-edge[1], edge[0]])
    distance = np.abs(np.sum(normal * (centre[:, None, :] - corner), axis=0)) / np.linalg.norm(
        normal, axis=0)
    parent_facet = candidates[np.argmin(distance, axis=0), np.arange(child_facets.size)]
    surfaces = {}
    for name, facets in regions.surfaces.items():
        member = np.zeros(coarse.facets.shape[1], dtype=bool)
        member[np.asarray(facets, dtype=np.int64)] = True
        surfaces[name] = child_facets[member[parent_facet]]
    cell_data = {name: np.asarray(v)[parent] for name, v in regions.cell_data.items()}
    point_data = {name: _refined_point_data(coarse, fine, v)
                  for name, v in regions.point_data.items()}
    return MeshRegions(fine, volumes, surfaces, cell_data, point_data, regions.source)


# ----------------------------------------------------------------------------- supports
def rigid_motions(points: np.ndarray, dim: int) -> np.ndarray:
    """Translations and rotations about the centroid (n_u, 3 or 6), node-major, coordinates
    scaled by the extent so that every column is O(1)."""
    centred = points - points.mean(axis=1, keepdims=True)
    scale = max(float(np.abs(centred).max()), 1e-300)
    X = centred / scale
    n = X.shape[1]
    columns = []
    for b in range(dim):
        u = np.zeros((n, dim))
        u[:, b] = 1.0
        columns.append(u.ravel())
    for axis in ([2] if dim == 2 else [0, 1, 2]):
        omega = np.zeros(3)
        omega[axis] = 1.0
        padded = np.zeros((n, 3))
        padded[:, :dim] = X[:dim].T
        columns.append(np.cross(omega, padded)[:, :dim].ravel())
    return np.column_stack(columns)


def free_rigid_motions(points: np.ndarray, dim: int, fixed: np.ndarray) -> np.ndarray:
    """A basis (n_u, k) of the rigid motions that every fixed dof leaves at zero."""
    modes = rigid_motions(points, dim)
    restricted = modes[np.asarray(fixed, dtype=np.int64)]
    if restricted.shape[0] == 0:
        return modes
    null = la.null_space(restricted, rcond=1e-9)
    return modes @ null


def determinate_supports(points: np.ndarray, dim: int, fixed: np.ndarray) -> np.ndarray:
    """Dofs that remove the rigid motions left by ``fixed`` and nothing more (as many dofs
    as motions, chosen by a column-pivoted QR: the motion restricted to them is regular, so
    any deformation the other constraints allow can be moved rigidly to satisfy them: the
    supports carry no load)."""
    motions = free_rigid_motions(points, dim, fixed)
    if motions.shape[1] == 0:
        return np.zeros(0, dtype=np.int64)
    _, _, pivots = la.qr(motions.T, mode="economic", pivoting=True)
    return np.sort(pivots[: motions.shape[1]]).astype(np.int64)


def three_two_one(points: np.ndarray, vertex_nodes: np.ndarray, dim: int
                  ) -> tuple[np.ndarray, str]:
    """The 3-2-1 support of a free body on its vertices: node A (the vertex nearest the
    bounding box's low corner) all components, node B (the vertex farthest from A) the
    components across AB, node C (the vertex farthest from the line AB) the one component that
    stops the rotation about AB; in 2D A both components and B the one across AB.
    Statically determinate: it removes the rigid motions and restrains no deformation."""
    X = points[:dim, vertex_nodes]
    low = X.min(axis=1, keepdims=True)
    a = int(np.argmin(np.linalg.norm(X - low, axis=0)))
    d = X - X[:, [a]]
    b = int(np.argmax(np.linalg.norm(d, axis=0)))
    ab = d[:, b] / np.linalg.norm(d[:, b])
    along = int(np.argmax(np.abs(ab)))
    across = [c for c in range(dim) if c != along]
    node_a, node_b = vertex_nodes[a], vertex_nodes[b]
    dofs = [dim * node_a + np.arange(dim), dim * node_b + np.asarray(across)]
    text = (f"A {np.round(X[:, a], 12).tolist()} (all components),"
            f" B {np.round(X[:, b], 12).tolist()} ({', '.join('xyz'[c] for c in across)})")
    if dim == 3:
        off_line = d - np.outer(ab, ab @ d)
        c = int(np.argmax(np.linalg.norm(off_line, axis=0)))
        swing = np.cross(ab, d[:, c])  # the motion of C under a rotation about AB
        component = int(np.argmax(np.abs(swing)))
        dofs.append(np.array([dim * vertex_nodes[c] + component]))
        text += f", C {np.round(X[:, c], 12).tolist()} ({'xyz'[component]})"
    return np.concatenate(dofs).astype(np.int64), text
