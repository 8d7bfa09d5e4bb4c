"""lce_cli.mesh_input: gmsh/meshio files (and .geo scripts) as skfem meshes with named regions.

The fixtures (tests/data/meshes, made by make_meshes.py from their .geo scripts) are boxes and
plates in mm, so every expected volume and area is a product of side lengths; integrals are
computed by skfem quadrature on the mesh read (exact for straight-sided elements: tolerance
1e-12 relative, round-off).
"""

from __future__ import annotations

from pathlib import Path

import gmsh
import meshio
import numpy as np
import pytest
from skfem import (
    Basis,
    ElementHex1,
    ElementQuad1,
    ElementTetP1,
    ElementTriP1,
    FacetBasis,
    MeshHex1,
    MeshQuad1,
    MeshTet1,
    MeshTri1,
)

from lce_cli.mesh_input import (
    MeshReadError,
    _jacobians,
    describe_mesh,
    read_mesh,
    region_names,
)

MESHES = Path(__file__).resolve().parents[1] / "data" / "meshes"
MM = 1e-3
ELEMENTS = {MeshTet1: ElementTetP1, MeshHex1: ElementHex1, MeshTri1: ElementTriP1,
            MeshQuad1: ElementQuad1}

# fixture -> (skfem type, volume regions, boundary surfaces -> area (mm^2 or mm), interfaces)
FIXTURES = {
    "two_layer_tet.msh": (MeshTet1, {"lower": 0.5, "upper": 0.5},
                          {"bottom": 2.0, "top": 2.0, "ends": 1.0}, {"interface": 2.0}),
    "box_hex.msh": (MeshHex1, {"beam": 1.0}, {"bottom": 2.0, "top": 2.0, "ends": 1.0}, {}),
    "plate_tri.msh": (MeshTri1, {"plate": 2.0},
                      {"left": 1.0, "right": 1.0, "bottom": 2.0, "top": 2.0}, {}),
    "plate_quad.msh": (MeshQuad1, {"plate": 2.0},
                       {"left": 1.0, "right": 1.0, "bottom": 2.0, "top": 2.0}, {}),
}


def element_of(mesh):
    return ELEMENTS[type(mesh)]()


def measure(mesh, elements=None) -> float:
    return float(Basis(mesh, element_of(mesh), elements=elements).dx.sum())


def facet_measure(mesh, facets) -> float:
    return float(FacetBasis(mesh, element_of(mesh), facets=facets).dx.sum())


def gmsh_write(geo: Path, target: Path, *, order: int = 1, version: float = 4.1,
               extra=None) -> Path:
    """Mesh ``geo`` as the gmsh app would and write ``target`` (optionally second order)."""
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(geo))
        if extra is not None:
            extra(gmsh)
        gmsh.model.mesh.generate(max(dim for dim, _ in gmsh.model.getPhysicalGroups()))
        if order > 1:
            gmsh.model.mesh.setOrder(order)
        gmsh.option.setNumber("Mesh.MshFileVersion", version)
        gmsh.write(str(target))
    finally:
        gmsh.finalize()
    return target


# ---------------------------------------------------------------- regions, volumes, areas


@pytest.mark.parametrize("name", sorted(FIXTURES))
def test_regions_volumes_and_areas_are_the_boxes(name):
    kind, volumes, surfaces, interfaces = FIXTURES[name]
    found = read_mesh(MESHES / name, unit_scale=MM)
    dimension = 3 if kind in (MeshTet1, MeshHex1) else 2
    assert isinstance(found.mesh, kind) and found.dimension == dimension
    assert set(found.volumes) == set(volumes)
    assert set(found.surfaces) == set(surfaces) and set(found.interfaces) == set(interfaces)
    total = sum(volumes.values()) * MM**dimension
    assert measure(found.mesh) == pytest.approx(total, rel=1e-12)
    for region, expected in volumes.items():
        assert measure(found.mesh, found.volumes[region]) == pytest.approx(
            expected * MM**dimension, rel=1e-12)
    boundary = set(found.mesh.boundary_facets())
    for region, expected in surfaces.items():
        assert set(found.surfaces[region]) <= boundary
        assert facet_measure(found.mesh, found.surfaces[region]) == pytest.approx(
            expected * MM ** (dimension - 1), rel=1e-12)
    for region, expected in interfaces.items():
        assert not set(found.interfaces[region]) & boundary
        assert facet_measure(found.mesh, found.interfaces[region]) == pytest.approx(
            expected * MM ** (dimension - 1), rel=1e-12)
    assert found.unassigned_elements().size == 0
    # skfem's own orientation for every element: + for simplices, - for its hex/quad numbering
    assert np.all(np.sign(_jacobians(found.mesh)) == (1 if kind in (MeshTet1, MeshTri1) else -1))


def test_hexahedra_are_in_skfem_order_unit_cube_and_facet_normals(tmp_path):
    """One gmsh hexahedron (gmsh numbering) is skfem's unit cube: volume 1, the top face's
    normal +z, the six faces' normals the axes (a wrong node order twists or folds it)."""
    points = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                       [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], dtype=float)
    path = tmp_path / "cube.vtu"
    meshio.write(path, meshio.Mesh(points, [("hexahedron", np.arange(8)[None])]))
    found = read_mesh(path)
    assert measure(found.mesh) == pytest.approx(1.0, rel=1e-14)
    basis = FacetBasis(found.mesh, ElementHex1())
    normals = basis.normals.reshape(3, -1)
    offset = basis.global_coordinates().reshape(3, -1) - 0.5
    on_face = np.abs(offset) == np.abs(offset).max(axis=0)  # the axis the face is normal to
    expected = np.where(on_face, np.sign(offset), 0.0)  # the outward axis at each point
    np.testing.assert_allclose(normals, expected, atol=1e-14)
    assert set(found.surfaces) == {"boundary"} and found.surfaces["boundary"].size == 6


def test_mirrored_input_elements_are_reoriented(tmp_path):
    """Tetrahedra with two nodes swapped and hexahedra numbered mirrored are read with the
    same volume as the original file and skfem's orientation."""
    raw = meshio.read(MESHES / "box_hex.msh")
    hexes = raw.cells_dict["hexahedron"][:, [0, 3, 2, 1, 4, 7, 6, 5]]  # mirrored numbering
    meshio.write(tmp_path / "hex.vtu", meshio.Mesh(raw.points, [("hexahedron", hexes)]))
    found = read_mesh(tmp_path / "hex.vtu", MM)
    assert measure(found.mesh) == pytest.approx(1.0 * MM**3, rel=1e-12)
    assert np.all(_jacobians(found.mesh) < 0)
    raw = meshio.read(MESHES / "two_layer_tet.msh")
    tets = raw.cells_dict["tetra"].copy()
    tets[::2] = tets[::2][:, [1, 0, 2, 3]]
    meshio.write(tmp_path / "tet.vtu", meshio.Mesh(raw.points, [("tetra", tets)]))
    found = read_mesh(tmp_path / "tet.vtu", MM)
    assert np.all(_jacobians(found.mesh) > 0)
    assert measure(found.mesh) == pytest.approx(1.0 * MM**3, rel=1e-12)


def test_unit_scale_multiplies_the_coordinates():
    in_mm = read_mesh(MESHES / "box_hex.msh", unit_scale=1.0)
    in_m = read_mesh(MESHES / "box_hex.msh", unit_scale=MM)
    np.testing.assert_allclose(in_m.mesh.p, MM * in_mm.mesh.p, rtol=1e-15)
    assert in_m.mesh.p[0].max() == pytest.approx(2e-3, rel=1e-15)


def test_a_mesh_without_groups_is_all_with_its_boundary_and_keeps_its_data():
    found = read_mesh(MESHES / "box_fields.vtu", MM)
    assert set(found.volumes) == {"all"} and found.volumes["all"].size == found.mesh.nelements
    assert set(found.surfaces) == {"boundary"}
    assert facet_measure(found.mesh, found.surfaces["boundary"]) == pytest.approx(
        2 * (2 + 1 + 0.5) * MM**2, rel=1e-12)  # 2 (xy + xz + yz) of the 2 x 1 x 0.5 box
    assert found.cell_data["director"].shape == (found.mesh.nelements, 3)
    assert found.point_data["T"].shape == (found.mesh.nvertices,)
    np.testing.assert_allclose(found.point_data["T"], 30 + 100 * found.mesh.p[2] / MM,
                               rtol=1e-12)


# ---------------------------------------------------------------- refinement


@pytest.mark.parametrize(("name", "refinement"), [
    ("two_layer_tet.msh", 2), ("box_hex.msh", 3), ("plate_tri.msh", 3), ("plate_quad.msh", 2)])
def test_refinement_keeps_regions_and_their_measures(name, refinement):
    kind, volumes, surfaces, interfaces = FIXTURES[name]
    coarse = read_mesh(MESHES / name, MM)
    fine = read_mesh(MESHES / name, MM, refinement=refinement)
    children = 2 ** (fine.dimension * (refinement - 1))
    assert fine.mesh.nelements == children * coarse.mesh.nelements
    dimension = fine.dimension
    for region, expected in volumes.items():
        assert fine.volumes[region].size == children * coarse.volumes[region].size
        assert measure(fine.mesh, fine.volumes[region]) == pytest.approx(
            expected * MM**dimension, rel=1e-12)
    boundary = set(fine.mesh.boundary_facets())
    for region, expected in {**surfaces, **interfaces}.items():
        facets = {**fine.surfaces, **fine.interfaces}[region]
        coarse_facets = {**coarse.surfaces, **coarse.interfaces}[region]
        assert facets.size == 2 ** ((dimension - 1) * (refinement - 1)) * coarse_facets.size
        assert (set(facets) <= boundary) == (region in surfaces)
        assert facet_measure(fine.mesh, facets) == pytest.approx(
            expected * MM ** (dimension - 1), rel=1e-12)
    assert np.all(np.sign(_jacobians(fine.mesh)) == (1 if kind in (MeshTet1, MeshTri1) else -1))


def test_refined_children_inherit_cell_data_and_lie_in_their_region():
    """The fixture's director is x below z = 0.25 mm, z above: every child carries its
    parent's, so the rule by the child's own centroid holds on the refined mesh too."""
    fine = read_mesh(MESHES / "box_fields.vtu", MM, refinement=2)
    centroid_z = fine.mesh.p[2, fine.mesh.t].mean(axis=0)
    expected = np.where(centroid_z[:, None] < 0.25 * MM, [1.0, 0, 0], [0, 0, 1.0])
    np.testing.assert_array_equal(fine.cell_data["director"], expected)
    layers = read_mesh(MESHES / "two_layer_tet.msh", MM, refinement=2)
    centroid_z = layers.mesh.p[2, layers.mesh.t].mean(axis=0)
    assert np.all(centroid_z[layers.volumes["lower"]] < 0.25 * MM)
    assert np.all(centroid_z[layers.volumes["upper"]] > 0.25 * MM)


def test_refined_point_data_is_interpolated_linearly():
    """A linear field (tetrahedra) and a trilinear one (hexahedra) are reproduced exactly at
    the new vertices."""
    fine = read_mesh(MESHES / "box_fields.vtu", MM, refinement=3)
    np.testing.assert_allclose(fine.point_data["T"], 30 + 100 * fine.mesh.p[2] / MM, rtol=1e-12)


def test_refined_hexahedra_interpolate_multilinearly(tmp_path):
    raw = meshio.read(MESHES / "box_hex.msh")
    x, y, z = raw.points.T

    def field(x, y, z):
        return np.stack([1 + x * y * z + 2 * x, x - y], axis=1)

    meshio.write(tmp_path / "hex.vtu", meshio.Mesh(raw.points, [
        ("hexahedron", raw.cells_dict["hexahedron"])], point_data={"f": field(x, y, z)}))
    fine = read_mesh(tmp_path / "hex.vtu", refinement=2)
    np.testing.assert_allclose(fine.point_data["f"], field(*fine.mesh.p), rtol=1e-12,
                               atol=1e-12)


# ---------------------------------------------------------------- other inputs


def test_geo_read_directly_is_the_msh_gmsh_writes(tmp_path):
    """A .geo meshed on reading gives exactly what reading gmsh's .msh of it gives."""
    geo = MESHES / "two_layer_tet.geo"
    direct = read_mesh(geo, MM)
    via_file = read_mesh(gmsh_write(geo, tmp_path / "layers.msh"), MM)
    # the same nodes: an ASCII .msh rounds them to 16 digits, the .geo route reads binary
    np.testing.assert_allclose(direct.mesh.p, via_file.mesh.p, rtol=1e-15, atol=1e-18)
    np.testing.assert_array_equal(direct.mesh.t, via_file.mesh.t)
    for regions in ("volumes", "surfaces", "interfaces"):
        first, second = getattr(direct, regions), getattr(via_file, regions)
        assert set(first) == set(second)
        for name in first:
            np.testing.assert_array_equal(first[name], second[name])
    # and the committed fixture (made the same way) has the same regions and measures
    fixture = read_mesh(MESHES / "two_layer_tet.msh", MM)
    assert set(fixture.surfaces) == set(direct.surfaces)
    assert measure(fixture.mesh) == pytest.approx(measure(direct.mesh), rel=1e-12)


def test_geo_leaves_no_files_behind(tmp_path, monkeypatch):
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", None)
    read_mesh(MESHES / "box_hex.geo")
    assert list(tmp_path.iterdir()) == []


def test_region_names_and_description_of_a_geo_without_meshing():
    assert region_names(MESHES / "two_layer_tet.geo") == (
        ["lower", "upper"], ["bottom", "ends", "interface", "top"])
    described = describe_mesh(MESHES / "two_layer_tet.geo")
    assert described.dimension == 3 and described.element_type is None
    assert described.surfaces == ["bottom", "ends", "top"]
    assert described.interfaces == ["interface"]
    assert region_names(MESHES / "plate_quad.msh") == (
        ["plate"], ["bottom", "left", "right", "top"])
    assert region_names(MESHES / "box_fields.vtu") == (["all"], ["boundary"])


def test_description_of_a_file():
    described = describe_mesh(MESHES / "box_fields.vtu")
    assert (described.dimension, described.element_type) == (3, "tetra")
    assert described.cell_data == {"director": (3,)}
    shape, low, high = described.point_data["T"]
    assert shape == () and low == pytest.approx(30) and high == pytest.approx(80)


def test_msh2_and_overlapping_groups(tmp_path):
    """MSH 2.2 writes an element once per group it is in: read once, in both groups."""

    def both(gmsh):
        gmsh.model.addPhysicalGroup(3, [1, 2], name="both")

    geo = MESHES / "two_layer_tet.geo"
    for version in (2.2, 4.1):
        found = read_mesh(gmsh_write(geo, tmp_path / f"v{version}.msh", version=version,
                                     extra=both), MM)
        single = read_mesh(MESHES / "two_layer_tet.msh", MM)
        assert found.mesh.nelements == single.mesh.nelements
        assert found.volumes["both"].size == found.mesh.nelements
        assert found.volumes["lower"].size + found.volumes["upper"].size == found.mesh.nelements
        assert describe_mesh(tmp_path / f"v{version}.msh").overlapping_volumes == [
            ("both", "lower"), ("both", "upper")]
        assert facet_measure(found.mesh, found.surfaces["ends"]) == pytest.approx(1.0 * MM**2)


@pytest.mark.parametrize(("geo", "order", "kind"), [
    ("two_layer_tet.geo", 2, "tetra10"), ("box_hex.geo", 2, "hexahedron27"),
    ("plate_tri.geo", 2, "triangle6"), ("plate_quad.geo", 2, "quad9")])
def test_second_order_input_keeps_the_corners(tmp_path, geo, order, kind):
    path = gmsh_write(MESHES / geo, tmp_path / "second.msh", order=order)
    assert kind in meshio.read(path).cells_dict
    found = read_mesh(path, MM)
    linear = read_mesh(MESHES / geo.replace(".geo", ".msh"), MM)
    assert found.mesh.nelements == linear.mesh.nelements
    assert found.mesh.nvertices == linear.mesh.nvertices  # mid-side nodes dropped
    assert measure(found.mesh) == pytest.approx(measure(linear.mesh), rel=1e-12)
    assert set(found.surfaces) == set(linear.surfaces)
    assert any(kind in note and "corner nodes" in note for note in found.notes)


# ---------------------------------------------------------------- refusals


def test_missing_unknown_and_unreadable_files(tmp_path):
    with pytest.raises(MeshReadError, match="mesh file not found"):
        read_mesh(tmp_path / "none.msh")
    (tmp_path / "bad.msh").write_text("not a mesh\n")
    with pytest.raises(MeshReadError, match="cannot read bad.msh as a gmsh"):
        read_mesh(tmp_path / "bad.msh")
    (tmp_path / "mesh.txt").write_text("1 2 3\n")
    with pytest.raises(MeshReadError, match="unknown mesh format '.txt'"):
        read_mesh(tmp_path / "mesh.txt")
    (tmp_path / "bad.geo").write_text("Point(1) = {0, 0;\n")
    with pytest.raises(MeshReadError, match="gmsh cannot open bad.geo"):
        read_mesh(tmp_path / "bad.geo")


def test_unsupported_and_mixed_elements(tmp_path):
    points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [0, 1, 1],
                       [1, 1, 1], [1, 1, 0]], dtype=float)
    meshio.write(tmp_path / "wedge.vtu", meshio.Mesh(points, [("wedge", [[0, 1, 2, 3, 4, 5]])]))
    with pytest.raises(MeshReadError, match="wedge elements are not supported"):
        read_mesh(tmp_path / "wedge.vtu")
    meshio.write(tmp_path / "mixed.vtu", meshio.Mesh(points, [
        ("tetra", [[0, 1, 2, 3]]), ("hexahedron", [[0, 1, 7, 2, 3, 4, 6, 5]])]))
    with pytest.raises(MeshReadError, match="mixes hexahedron and tetra"):
        read_mesh(tmp_path / "mixed.vtu")


def test_degenerate_and_non_planar_meshes(tmp_path):
    flat = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], dtype=float)
    meshio.write(tmp_path / "flat.vtu", meshio.Mesh(flat, [("tetra", [[0, 1, 2, 3]])]))
    with pytest.raises(MeshReadError, match="zero volume"):
        read_mesh(tmp_path / "flat.vtu")
    bent = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.5]], dtype=float)
    meshio.write(tmp_path / "bent.vtu", meshio.Mesh(bent, [("triangle", [[0, 1, 2],
                                                                         [1, 3, 2]])]))
    with pytest.raises(MeshReadError, match="do not lie in a plane z = const"):
        read_mesh(tmp_path / "bent.vtu")


def test_a_geo_with_surface_groups_only_has_the_volume_all(tmp_path):
    """gmsh saves only grouped elements: a .geo whose volumes are in no group is read with
    them grouped as 'all' (not as a surface mesh)."""
    geo = tmp_path / "box.geo"
    geo.write_text('SetFactory("OpenCASCADE");\nBox(1) = {0, 0, 0, 1, 1, 1};\n'
                   'Physical Surface("bottom") = {5};\nMesh.MeshSizeMax = 0.5;\n')
    found = read_mesh(geo)
    assert set(found.volumes) == {"all"} and set(found.surfaces) == {"bottom"}
    assert measure(found.mesh) == pytest.approx(1.0, rel=1e-12)
    assert facet_measure(found.mesh, found.surfaces["bottom"]) == pytest.approx(1.0, rel=1e-12)
    assert region_names(geo) == (["all"], ["bottom"])


def test_a_tagged_surface_that_is_no_elements_face_is_refused(tmp_path):
    def floating(gmsh):
        gmsh.model.occ.addRectangle(0, 0, 2, 1, 1, tag=100)
        gmsh.model.occ.synchronize()
        gmsh.model.addPhysicalGroup(2, [100], name="floating")

    path = gmsh_write(MESHES / "two_layer_tet.geo", tmp_path / "floating.msh", extra=floating)
    with pytest.raises(MeshReadError, match="surface region 'floating': .* not faces of any"):
        read_mesh(path)
