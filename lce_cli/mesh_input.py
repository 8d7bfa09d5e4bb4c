"""The user's own mesh: a gmsh/meshio file (or a gmsh .geo) as a skfem mesh with named regions.

Why a module of its own: scene ``mesh`` (issue 11) lets a researcher bring the device they drew,
and everything the case file says about it (materials, films, boundary conditions, walls) is by
region name. This module is the one place that turns a file into

- a linear skfem mesh (``MeshTet``, ``MeshHex``, ``MeshTri`` or ``MeshQuad``) in metres,
- ``volumes``: top-dimension physical groups -> element indices,
- ``surfaces``: (dimension - 1) physical groups on the boundary -> skfem boundary facet indices,
- the mesh file's per-element ``cell_data`` and per-node ``point_data``,

so that the scene never sees a file format, and ``lce check`` can list a mesh's regions.

Decisions (the docstrings of the functions say how):

- Second-order input (tetra10, hexahedron20/27, triangle6/7, quad8/9) is *accepted*: only the
  corner nodes are kept (curved edges become straight, mid-side point data is dropped) and
  ``MeshInput.notes`` says so. The scenes lift every linear mesh to quadratic elements anyway.
- Elements are deduplicated (MSH 2 writes an element once per physical group it is in), nodes
  no element uses are dropped, and every element gets the orientation of skfem's own meshes of
  that type (right-handed in gmsh's numbering; gmsh hexahedra are renumbered to skfem's).
- A tagged (dimension - 1) group with facets inside the mesh (an interface between volumes) is
  *kept*, in ``interfaces`` with all its facet indices, and is not a ``surfaces`` entry: the
  conditions of a case file (clamps, pressures, films, walls) act on the boundary, and the case
  check refuses an interface named there.
- Lower-dimensional groups (lines of a 3D mesh, points) are ignored.
- A mesh without top-dimension groups has one volume ``all``; without (dimension - 1) groups,
  one surface ``boundary`` (every boundary facet).
- Unnamed physical groups are named by their number (``"3"``).
"""

from __future__ import annotations

import contextlib
import io
import os
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

# meshio cell type -> (family, topological dimension, corner nodes); second-order types map to
# the family of their corners (gmsh and meshio list the corners first).
CELL_FAMILIES: dict[str, tuple[str, int, int]] = {
    "tetra": ("tetra", 3, 4),
    "tetra10": ("tetra", 3, 4),
    "hexahedron": ("hexahedron", 3, 8),
    "hexahedron20": ("hexahedron", 3, 8),
    "hexahedron27": ("hexahedron", 3, 8),
    "triangle": ("triangle", 2, 3),
    "triangle6": ("triangle", 2, 3),
    "triangle7": ("triangle", 2, 3),
    "quad": ("quad", 2, 4),
    "quad8": ("quad", 2, 4),
    "quad9": ("quad", 2, 4),
    "line": ("line", 1, 2),
    "line3": ("line", 1, 2),
}
ELEMENT_FAMILIES = ("tetra", "hexahedron", "triangle", "quad")
GEO_SUFFIXES = (".geo", ".geo_unrolled")

# gmsh hexahedron corners (000, 100, 110, 010, 001, 101, 111, 011) in skfem's MeshHex order
# (000, 001, 010, 100, 011, 101, 110, 111); skfem.io.meshio uses the same permutation.
GMSH_TO_SKFEM_HEX = np.array([0, 4, 3, 1, 7, 5, 2, 6])
# The node permutation that mirrors an element (reverses its orientation), in skfem's order.
MIRROR = {
    "tetra": np.array([0, 2, 1, 3]),
    "triangle": np.array([0, 2, 1]),
    "quad": np.array([0, 3, 2, 1]),
    "hexahedron": np.array([0, 1, 3, 2, 5, 4, 6, 7]),  # swaps the x and y reference axes
}
# The sign of skfem's Jacobian determinant for its own meshes (MeshHex/MeshQuad.init_tensor
# give -1: their reference cells are numbered mirrored); simplices: right-handed = +1.
NATIVE_ORIENTATION = {"tetra": 1.0, "triangle": 1.0, "quad": -1.0, "hexahedron": -1.0}
# cell/point data meshio or gmsh attach for their own bookkeeping, not the user's fields
INTERNAL_DATA = ("gmsh:physical", "gmsh:geometrical", "gmsh:dim_tags", "cell_tags")


class MeshReadError(ValueError):
    """A mesh file that cannot be used. The message says what is wrong with the file (the case
    configuration adds the key, ``geometry.mesh``); no traceback is needed to understand it."""


@dataclass
class MeshInput:
    """A mesh read from a file, in metres, with its named regions and data."""

    mesh: Any  # skfem MeshTet | MeshHex | MeshTri | MeshQuad (linear)
    volumes: dict[str, np.ndarray]  # region -> element indices (sorted)
    surfaces: dict[str, np.ndarray]  # region -> boundary facet indices (skfem numbering, sorted)
    cell_data: dict[str, np.ndarray]  # name -> (n_elements, k)
    point_data: dict[str, np.ndarray]  # name -> (n_vertices,) or (n_vertices, k)
    source: Path
    # tagged (dimension - 1) groups with facets inside the mesh: all their facet indices
    interfaces: dict[str, np.ndarray] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    @property
    def dimension(self) -> int:
        """2 (triangles, quadrilaterals in the x-y plane) or 3."""
        return int(self.mesh.dim())

    @property
    def element_type(self) -> str:
        """``tetra``, ``hexahedron``, ``triangle`` or ``quad``."""
        return _family_of_mesh(self.mesh)

    def unassigned_elements(self) -> np.ndarray:
        """Elements in no volume region (a mesh saved with gmsh's Mesh.SaveAll)."""
        assigned = np.zeros(self.mesh.nelements, dtype=bool)
        for elements in self.volumes.values():
            assigned[elements] = True
        return np.flatnonzero(~assigned)


@dataclass(frozen=True)
class MeshDescription:
    """What the case check needs to know about a mesh file, without building the scene."""

    dimension: int
    element_type: str | None  # None for a .geo (known only once meshed)
    volumes: list[str]
    surfaces: list[str]  # boundary surfaces
    interfaces: list[str]  # tagged facet groups inside the mesh
    cell_data: dict[str, tuple[int, ...]]  # name -> shape of one element's value
    point_data: dict[str, tuple[tuple[int, ...], float, float]]  # name -> (shape, min, max)
    elements: int | None  # None for a .geo
    vertices: int | None
    unassigned_elements: int
    overlapping_volumes: list[tuple[str, str]]


# ---------------------------------------------------------------- reading


def read_mesh(path: Path | str, unit_scale: float = 1.0, refinement: int = 1) -> MeshInput:
    """Read ``path`` as a linear skfem mesh with its regions, in metres.

    ``path``: a gmsh ``.msh`` (MSH 2.2, 4.0, 4.1), any file meshio reads (by its suffix), or a
    gmsh ``.geo`` (meshed on reading by gmsh's Python API, in the dimension of its highest
    physical group, else of its geometry; no file is left behind). ``unit_scale``: metres per
    unit of the file's coordinates (1e-3 for a mesh drawn in mm). ``refinement``: 1 = the mesh
    as read; k = uniformly refined k - 1 times, volumes, surfaces and cell data inherited by
    the children, point data interpolated linearly (multilinearly on hexahedra and quads) to the
    new vertices. Raises ``MeshReadError`` for a file that cannot be read or used.
    """
    source = Path(path)
    if not unit_scale > 0 or not np.isfinite(unit_scale):
        raise ValueError(f"unit_scale must be a positive number, got {unit_scale!r}")
    if int(refinement) != refinement or refinement < 1:
        raise ValueError(f"refinement must be an integer >= 1, got {refinement!r}")
    raw = _read_meshio(source)
    result = _from_meshio(raw, source, float(unit_scale))
    for _ in range(int(refinement) - 1):
        result = _refined(result)
    return result


def region_names(path: Path | str) -> tuple[list[str], list[str]]:
    """(volume regions, (dimension - 1) regions) of a mesh file, sorted, cheaply: a ``.geo`` is
    opened by gmsh without meshing; other files are read by meshio but no mesh is built. The
    second list holds every tagged (dimension - 1) group, interfaces included."""
    source = Path(path)
    if source.suffix.lower() in GEO_SUFFIXES:
        description = _describe_geo(source)
        return description.volumes, sorted(description.surfaces + description.interfaces)
    raw = _read_meshio(source)
    dimension = _mesh_dimension(raw)
    groups = _physical_groups(raw)
    volumes = sorted(groups.get(dimension, {})) or ["all"]
    surfaces = sorted(groups.get(dimension - 1, {})) or ["boundary"]
    return volumes, surfaces


_DESCRIPTIONS: dict[tuple[str, int, int], MeshDescription] = {}


def describe_mesh(path: Path | str) -> MeshDescription:
    """The regions, data and element type of a mesh file, for the case check.

    A ``.geo`` is not meshed (its physical groups and their adjacencies are read from the
    geometry); other files are read as ``read_mesh`` reads them. Cached by path, size and
    modification time: ``lce run`` checks the case more than once before the scene reads it.
    """
    source = Path(path)
    if not source.is_file():
        _read_meshio(source)  # raises the reason: not found, a directory
    stat = source.stat()
    key = (str(source.resolve()), stat.st_size, stat.st_mtime_ns)
    if key not in _DESCRIPTIONS:
        if source.suffix.lower() in GEO_SUFFIXES:
            _DESCRIPTIONS[key] = _describe_geo(source)
        else:
            _DESCRIPTIONS[key] = _describe(read_mesh(source))
    return _DESCRIPTIONS[key]


def _describe(found: MeshInput) -> MeshDescription:
    point_data = {}
    for name, values in found.point_data.items():
        finite = values[np.isfinite(values)] if np.issubdtype(values.dtype, np.number) else []
        low = float(np.min(finite)) if len(finite) else float("nan")
        high = float(np.max(finite)) if len(finite) else float("nan")
        point_data[name] = (tuple(values.shape[1:]), low, high)
    overlaps = []
    names = sorted(found.volumes)
    for i, first in enumerate(names):
        for second in names[i + 1:]:
            if np.intersect1d(found.volumes[first], found.volumes[second]).size:
                overlaps.append((first, second))
    return MeshDescription(
        dimension=found.dimension,
        element_type=found.element_type,
        volumes=names,
        surfaces=sorted(found.surfaces),
        interfaces=sorted(found.interfaces),
        cell_data={name: tuple(values.shape[1:]) for name, values in found.cell_data.items()},
        point_data=point_data,
        elements=int(found.mesh.nelements),
        vertices=int(found.mesh.nvertices),
        unassigned_elements=int(found.unassigned_elements().size),
        overlapping_volumes=overlaps,
    )


def _read_meshio(source: Path) -> Any:
    """The file as a ``meshio.Mesh`` (a .geo meshed by gmsh first)."""
    import meshio

    if not source.exists():
        raise MeshReadError(f"mesh file not found (looked for {source.resolve()})")
    if source.is_dir():
        raise MeshReadError(f"{source} is a directory, not a mesh file")
    if source.suffix.lower() in GEO_SUFFIXES:
        return _mesh_geo(source)
    suffix = "".join(source.suffixes[-2:]) if source.suffix.lower() in (".gz", ".bz2") \
        else source.suffix
    formats = list(meshio.extension_to_filetypes.get(suffix.lower(), []))
    if not formats:
        known = ", ".join(sorted({".geo", *meshio.extension_to_filetypes}))
        raise MeshReadError(f"{source.name}: unknown mesh format {source.suffix or '(none)'!r}; "
                            f"give a file ending in one of: {known}")
    if "gmsh" in formats:  # meshio tries ANSYS first for .msh, printing its failure
        formats.remove("gmsh")
        formats.insert(0, "gmsh")
    details = []
    for file_format in formats:
        # meshio prints a reader's ReadError and calls sys.exit(1) when the format fails
        output = io.StringIO()
        try:
            with contextlib.redirect_stdout(output), contextlib.redirect_stderr(output):
                return meshio.read(source, file_format=file_format)
        except (Exception, SystemExit) as error:  # any reader error: the file is not usable
            printed = [line.strip() for line in output.getvalue().splitlines()
                       if line.strip() and not line.startswith("Error: Couldn't read")]
            text = "" if isinstance(error, SystemExit) else str(error).strip()
            details.append((text or (printed[0] if printed else "")).splitlines()[0:1])
    detail = next((d[0] for d in details if d), "")
    what = " or ".join(formats)
    reason = f"{detail} (is the file complete?)" if detail else f"not a {what} file"
    raise MeshReadError(f"cannot read {source.name} as a {what} mesh: {reason}")


@contextlib.contextmanager
def _gmsh_session() -> Iterator[Any]:
    """gmsh initialised quietly (no config files, no SIGINT handler: the run's own interrupt
    handling stays in charge), finalised afterwards; a session someone else opened is reused
    with a model of our own, removed afterwards."""
    try:
        import gmsh
    except ImportError as error:  # pragma: no cover - gmsh is a dependency
        raise MeshReadError(f"reading a .geo needs gmsh's Python API ({error}); "
                            "pip install gmsh, or mesh it first: gmsh -3 file.geo") from None
    owner = not gmsh.isInitialized()
    if owner:
        gmsh.initialize(readConfigFiles=False, interruptible=False)
    else:
        gmsh.model.add("lce_mesh_input")
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        yield gmsh
    finally:
        if owner:
            gmsh.finalize()
        else:
            with contextlib.suppress(Exception):
                gmsh.model.remove()


def _open_geo(gmsh: Any, source: Path) -> None:
    try:
        gmsh.open(str(source))
    except Exception as error:
        raise MeshReadError(f"gmsh cannot open {source.name}: {_gmsh_reason(gmsh, error)}") \
            from None


def _gmsh_reason(gmsh: Any, error: Exception) -> str:
    text = str(error).strip()
    with contextlib.suppress(Exception):
        text = gmsh.logger.getLastError() or text
    return text.splitlines()[0] if text else type(error).__name__


def _geo_dimension(gmsh: Any) -> int:
    """The dimension to mesh: the geometry's (its highest entities; physical groups are at most
    that)."""
    groups = gmsh.model.getPhysicalGroups()
    return max(gmsh.model.getDimension(), max((dim for dim, _ in groups), default=0))


def _group_the_top_dimension(gmsh: Any, dimension: int) -> None:
    """A .geo with groups but none of the top dimension: gmsh would save no element of it
    (it saves only grouped elements once there are groups), so group them all as ``all``."""
    groups = gmsh.model.getPhysicalGroups()
    if groups and not any(dim == dimension for dim, _ in groups):
        entities = [tag for _, tag in gmsh.model.getEntities(dimension)]
        gmsh.model.addPhysicalGroup(dimension, entities, name="all")


def _mesh_geo(source: Path) -> Any:
    """Mesh a .geo with gmsh (its own options apply) and read the result as meshio does a
    .msh written by ``gmsh -N file.geo``: the same mesh, so the two routes agree (to the last
    bit: the temporary file is binary, an ASCII .msh rounds coordinates to 16 digits)."""
    import meshio

    with _gmsh_session() as gmsh:
        _open_geo(gmsh, source)
        dimension = _geo_dimension(gmsh)
        if dimension < 2:
            raise MeshReadError(f"{source.name} describes no surface or volume to mesh")
        _group_the_top_dimension(gmsh, dimension)
        try:
            if len(gmsh.model.mesh.getNodes()[0]) == 0:  # the script may have meshed already
                gmsh.model.mesh.generate(dimension)
        except Exception as error:
            raise MeshReadError(f"gmsh cannot mesh {source.name}: "
                                f"{_gmsh_reason(gmsh, error)}") from None
        with tempfile.TemporaryDirectory(prefix="lce_geo_") as folder:
            target = os.path.join(folder, "mesh.msh")
            gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
            gmsh.option.setNumber("Mesh.Binary", 1)
            gmsh.write(target)
            return meshio.read(target, file_format="gmsh")


def _describe_geo(source: Path) -> MeshDescription:
    """Regions of a .geo from its geometry: no meshing. A (dimension - 1) group is an interface
    if one of its entities bounds two entities of the top dimension."""
    if not source.exists():
        raise MeshReadError(f"mesh file not found (looked for {source.resolve()})")
    with _gmsh_session() as gmsh:
        _open_geo(gmsh, source)
        dimension = _geo_dimension(gmsh)
        if dimension < 2:
            raise MeshReadError(f"{source.name} describes no surface or volume to mesh")
        names: dict[int, list[str]] = {dimension: [], dimension - 1: []}
        interfaces = []
        for dim, tag in gmsh.model.getPhysicalGroups():
            if dim not in names:
                continue
            name = gmsh.model.getPhysicalName(dim, tag) or str(tag)
            if dim == dimension - 1:
                entities = gmsh.model.getEntitiesForPhysicalGroup(dim, tag)
                if any(len(gmsh.model.getAdjacencies(dim, int(entity))[0]) > 1
                       for entity in entities):
                    interfaces.append(name)
                    continue
            names[dim].append(name)
    return MeshDescription(
        dimension=dimension, element_type=None,
        volumes=sorted(set(names[dimension])) or ["all"],
        surfaces=sorted(set(names[dimension - 1])) or (["boundary"] if not interfaces else []),
        interfaces=sorted(set(interfaces)), cell_data={}, point_data={}, elements=None,
        vertices=None, unassigned_elements=0, overlapping_volumes=[])


# ---------------------------------------------------------------- meshio -> skfem


def _mesh_dimension(raw: Any) -> int:
    """The highest topological dimension of the file's cells (2 or 3)."""
    dimensions = [_dimension_of(block.type) for block in raw.cells]
    dimension = max(dimensions, default=0)
    if dimension < 2:
        raise MeshReadError("the file has no surface or volume elements (only lines or "
                            "points); mesh it in 2D or 3D")
    return dimension


def _physical_groups(raw: Any) -> dict[int, dict[str, list[tuple[int, np.ndarray]]]]:
    """dimension -> region name -> [(cell block, cell indices in it)].

    Named groups come from meshio's cell sets (MSH 4 keeps an element that is in two groups in
    both), gmsh:physical tags add the groups a cell set does not cover (MSH 2, unnamed groups:
    named by their number). Tag 0 is gmsh's "in no group".
    """
    groups: dict[int, dict[str, list[tuple[int, np.ndarray]]]] = {}
    field_data = raw.field_data or {}
    named_by_tag = {(int(value[1]), int(value[0])): name for name, value in field_data.items()
                    if np.size(value) >= 2}
    covered: set[tuple[int, str]] = set()
    for name, per_block in (raw.cell_sets or {}).items():
        if name.startswith("gmsh:"):
            continue
        for index, cells in enumerate(per_block):
            if cells is None or len(cells) == 0 or index >= len(raw.cells):
                continue
            dim = _dimension_of(raw.cells[index].type)
            groups.setdefault(dim, {}).setdefault(str(name), []).append(
                (index, np.asarray(cells, dtype=np.int64)))
            covered.add((dim, str(name)))
    physical = (raw.cell_data or {}).get("gmsh:physical")
    if physical is not None:
        for index, tags in enumerate(physical):
            dim = _dimension_of(raw.cells[index].type)
            tags = np.asarray(tags).reshape(-1).astype(np.int64)
            for tag in np.unique(tags):
                if tag == 0:
                    continue
                name = named_by_tag.get((dim, int(tag)), str(int(tag)))
                if (dim, name) in covered:
                    continue
                groups.setdefault(dim, {}).setdefault(name, []).append(
                    (index, np.flatnonzero(tags == tag)))
    return groups


def _from_meshio(raw: Any, source: Path, unit_scale: float) -> MeshInput:
    dimension = _mesh_dimension(raw)
    notes: list[str] = []
    top = [i for i, block in enumerate(raw.cells)
           if _dimension_of(block.type) == dimension]
    families = {CELL_FAMILIES.get(raw.cells[i].type, (raw.cells[i].type,))[0] for i in top}
    unsupported = sorted(families - set(ELEMENT_FAMILIES))
    if unsupported:
        raise MeshReadError(f"{', '.join(unsupported)} elements are not supported; mesh with "
                            "tetrahedra or hexahedra (3D), triangles or quadrilaterals (2D)")
    if len(families) > 1:
        raise MeshReadError(f"the mesh mixes {' and '.join(sorted(families))} elements; use "
                            "one element type (gmsh: Mesh.RecombineAll or none)")
    family = families.pop()
    second_order = sorted({raw.cells[i].type for i in top} - {family})
    if second_order:
        notes.append(f"second-order {', '.join(second_order)} input: only the corner nodes are "
                     "used (curved edges become straight; the scene's elements are quadratic)")
    corners = CELL_FAMILIES[family][2]
    raw_elements = np.vstack([np.asarray(raw.cells[i].data)[:, :corners] for i in top])
    offsets = dict(zip(top, np.cumsum([0] + [len(raw.cells[i].data) for i in top]),
                       strict=False))
    # one element per vertex set: MSH 2 repeats an element for each group it is in
    _, first, raw_to_element = np.unique(np.sort(raw_elements, axis=1), axis=0,
                                         return_index=True, return_inverse=True)
    order = np.argsort(first)  # keep the file's order of first appearance
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    raw_to_element = rank[raw_to_element.reshape(-1)]
    elements = raw_elements[first[order]]

    used, renumbered = np.unique(elements, return_inverse=True)
    elements = renumbered.reshape(elements.shape)
    points = np.asarray(raw.points, dtype=np.float64)[used] * unit_scale
    points = _planar(points, dimension)
    if family == "hexahedron":
        elements = elements[:, GMSH_TO_SKFEM_HEX]
    mesh = _skfem_mesh(family, points.T, elements.T)
    old_to_new = np.full(len(raw.points), -1, dtype=np.int64)
    old_to_new[used] = np.arange(used.size)

    groups = _physical_groups(raw)
    volumes = {}
    for name, parts in groups.get(dimension, {}).items():
        members = [raw_to_element[offsets[i] + cells] for i, cells in parts if i in offsets]
        if members:
            volumes[name] = np.unique(np.concatenate(members))
    if not volumes:
        volumes = {"all": np.arange(mesh.nelements)}
    surfaces, interfaces = _facet_regions(raw, groups.get(dimension - 1, {}), mesh,
                                          old_to_new)
    if not surfaces and not interfaces:
        surfaces = {"boundary": np.sort(mesh.boundary_facets())}

    cell_data = {}
    for name, per_block in (raw.cell_data or {}).items():
        if name in INTERNAL_DATA or name.startswith("gmsh:"):
            continue
        blocks = [np.asarray(per_block[i]) for i in top]
        if not all(np.issubdtype(b.dtype, np.number) for b in blocks):
            continue
        blocks = [b.reshape(len(b), -1).astype(np.float64) for b in blocks]
        if len({b.shape[1] for b in blocks}) != 1:
            continue
        cell_data[name] = np.vstack(blocks)[first[order]]
    point_data = {}
    for name, values in (raw.point_data or {}).items():
        values = np.asarray(values)
        if name in INTERNAL_DATA or not np.issubdtype(values.dtype, np.number):
            continue
        point_data[name] = values[used].astype(np.float64)
    return MeshInput(mesh, volumes, surfaces, cell_data, point_data, source, interfaces, notes)


def _dimension_of(cell_type: str) -> int:
    from meshio._mesh import topological_dimension  # listed in meshio.__all__, not exported

    return int(topological_dimension.get(cell_type, 0))


def _planar(points: np.ndarray, dimension: int) -> np.ndarray:
    """3D: x, y, z. 2D: x, y of a mesh that lies in a plane z = const (gmsh writes z = 0)."""
    if points.shape[1] < dimension:
        raise MeshReadError(f"a {dimension}D mesh needs {dimension} coordinates per node, the "
                            f"file has {points.shape[1]}")
    if dimension == 3:
        return points[:, :3]
    if points.shape[1] > 2:
        extent = float(np.ptp(points[:, :2], axis=0).max()) if len(points) else 0.0
        if float(np.ptp(points[:, 2])) > 1e-9 * max(extent, 1e-300):
            raise MeshReadError("the mesh has no volume elements and its triangles or "
                                "quadrilaterals do not lie in a plane z = const: a 3D mesh "
                                "needs tetrahedra or hexahedra (gmsh saves only the elements "
                                "of physical groups: add a Physical Volume), a 2D mesh lies in "
                                "the x-y plane")
    return points[:, :2]


def _skfem_mesh(family: str, points: np.ndarray, elements: np.ndarray) -> Any:
    """A skfem mesh whose elements all have skfem's native orientation; refuses elements of
    zero volume (a degenerate mesh would give a singular stiffness much later)."""
    from skfem import MeshHex1, MeshQuad1, MeshTet1, MeshTri1

    kind = {"tetra": MeshTet1, "hexahedron": MeshHex1, "triangle": MeshTri1,
            "quad": MeshQuad1}[family]
    extra = {"sort_t": False} if family == "triangle" else {}  # keep the orientation we set
    mesh = kind(np.ascontiguousarray(points), np.ascontiguousarray(elements, dtype=np.int64),
                validate=False, **extra)
    return _oriented(mesh)


def _family_of_mesh(mesh: Any) -> str:
    from skfem import MeshHex1, MeshQuad1, MeshTet1, MeshTri1

    for kind, name in ((MeshTet1, "tetra"), (MeshHex1, "hexahedron"), (MeshTri1, "triangle"),
                       (MeshQuad1, "quad")):
        if isinstance(mesh, kind):
            return name
    raise TypeError(f"not a linear tetra/hexahedron/triangle/quad mesh: {type(mesh).__name__}")


def _jacobians(mesh: Any) -> np.ndarray:
    """skfem's Jacobian determinant of every element at its reference centre."""
    centre = {"tetra": 0.25, "triangle": 1.0 / 3.0, "quad": 0.5, "hexahedron": 0.5}
    family = _family_of_mesh(mesh)
    point = np.full((mesh.dim(), 1), centre[family])
    with np.errstate(divide="ignore", invalid="ignore"):  # degenerate elements: refused next
        return np.asarray(mesh._mapping().detDF(point)).reshape(-1)


def _oriented(mesh: Any) -> Any:
    family = _family_of_mesh(mesh)
    det = _jacobians(mesh)
    scale = float(np.ptp(mesh.p, axis=1).max()) ** mesh.dim()
    degenerate = np.abs(det) <= 1e-12 * max(scale, 1e-300)
    if degenerate.any():
        raise MeshReadError(f"{int(degenerate.sum())} of {det.size} elements have zero volume "
                            "(coincident or collinear nodes); fix the mesh")
    flip = np.sign(det) != NATIVE_ORIENTATION[family]
    if not flip.any():
        return mesh
    t = mesh.t.copy()
    t[:, flip] = t[MIRROR[family]][:, flip]
    return replace(mesh, t=t)


def _match_rows(reference: np.ndarray, queries: np.ndarray) -> np.ndarray:
    """For each row of ``queries`` (vertex sets, sorted within rows), its row in ``reference``
    (rows unique), or -1."""
    if len(queries) == 0:
        return np.zeros(0, dtype=np.int64)
    both = np.vstack([reference, queries])
    _, inverse = np.unique(both, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    lookup = np.full(inverse.max() + 1, -1, dtype=np.int64)
    lookup[inverse[:len(reference)]] = np.arange(len(reference))
    return lookup[inverse[len(reference):]]


def _facet_regions(raw: Any, groups: dict[str, list[tuple[int, np.ndarray]]], mesh: Any,
                   old_to_new: np.ndarray) -> tuple[dict[str, np.ndarray],
                                                    dict[str, np.ndarray]]:
    """(dimension - 1) groups as skfem facet indices: boundary surfaces, and interfaces (groups
    with a facet inside the mesh). A tagged facet that is no element's face is refused."""
    reference = np.sort(mesh.facets.T, axis=1)
    boundary = mesh.f2t[1] == -1
    surfaces, interfaces = {}, {}
    for name, parts in groups.items():
        rows = []
        for index, cells in parts:
            block = raw.cells[index]
            family = CELL_FAMILIES.get(block.type)
            if family is None:
                continue
            rows.append(np.asarray(block.data)[cells][:, :family[2]])
        if not rows:
            continue
        vertices = old_to_new[np.vstack(rows)]
        facets = _match_rows(reference, np.sort(vertices, axis=1)) if (vertices >= 0).all() \
            else np.full(len(vertices), -1)
        if (facets < 0).any():
            raise MeshReadError(f"surface region '{name}': {int((facets < 0).sum())} of its "
                                f"{len(facets)} facets are not faces of any element (is it a "
                                "surface of another, unmeshed part?)")
        facets = np.unique(facets)
        if boundary[facets].all():
            surfaces[name] = facets
        else:
            interfaces[name] = facets
    return surfaces, interfaces


# ---------------------------------------------------------------- refinement


def _refined(found: MeshInput) -> MeshInput:
    """One uniform refinement by skfem, with regions and data carried over.

    skfem's ``refined()`` keeps subdomains but drops the named boundaries of tetrahedral and
    hexahedral meshes; so the parent of every child is recovered through subdomains (one per
    bit of the element index), and every new vertex is located at the centre of the coarse
    entity (vertex, edge, face, element) it was made at. A fine facet lies in a coarse facet
    exactly when all its vertices come from that facet's vertices, edges or centre.
    """
    from scipy.spatial import cKDTree

    coarse = found.mesh
    family = _family_of_mesh(coarse)
    count = coarse.nelements
    bits = max(1, int(count - 1).bit_length())
    index = np.arange(count)
    tagged = replace(coarse, _boundaries=None,
                     _subdomains={f"bit{j}": np.flatnonzero((index >> j) & 1)
                                  for j in range(bits)})
    fine = tagged.refined(1)
    parent = np.zeros(fine.nelements, dtype=np.int64)
    for j in range(bits):
        parent[fine.subdomains[f"bit{j}"]] += 1 << j
    fine = _oriented(replace(fine, _boundaries=None, _subdomains=None))

    # coarse entities whose centres become fine vertices, as padded vertex lists
    vertex_sets = [np.arange(coarse.nvertices)[:, None]]
    if coarse.dim() == 3:
        vertex_sets.append(coarse.edges.T)
    if family in ("hexahedron", "quad") or coarse.dim() == 2:
        vertex_sets.append(coarse.facets.T)
    if family in ("hexahedron", "quad"):
        vertex_sets.append(coarse.t.T)
    width = max(v.shape[1] for v in vertex_sets)
    origins = np.vstack([np.pad(v, ((0, 0), (0, width - v.shape[1])), constant_values=-1)
                         for v in vertex_sets])
    valid = origins >= 0
    centres = (np.where(valid[..., None], coarse.p.T[np.maximum(origins, 0)], 0.0).sum(axis=1)
               / valid.sum(axis=1)[:, None])
    distance, nearest = cKDTree(centres).query(fine.p.T)
    size = float(np.min(np.linalg.norm(np.diff(coarse.p[:, coarse.facets[:2]], axis=1),
                                       axis=0)))
    if not np.all(distance <= 1e-6 * size):
        raise RuntimeError("a refined vertex is at no coarse entity's centre: skfem's uniform "
                           "refinement is not what lce_cli.mesh_input expects")
    fine_origin = origins[nearest]  # (n_fine_vertices, width) coarse vertices, -1 padded

    volumes = {name: np.flatnonzero(np.isin(parent, elements))
               for name, elements in found.volumes.items()}
    tagged_facets = {**found.surfaces, **found.interfaces}
    coarse_facet = _coarse_facet_of(coarse, fine, parent, fine_origin)
    surfaces, interfaces = {}, {}
    for name, facets in tagged_facets.items():
        mask = np.zeros(coarse.facets.shape[1], dtype=bool)
        mask[facets] = True
        children = np.flatnonzero((coarse_facet >= 0) & mask[np.maximum(coarse_facet, 0)])
        (surfaces if name in found.surfaces else interfaces)[name] = children
    cell_data = {name: values[parent] for name, values in found.cell_data.items()}
    point_data = {}
    for name, values in found.point_data.items():
        gathered = np.where((fine_origin >= 0).reshape(fine_origin.shape + (1,) * (values.ndim
                                                                                   - 1)),
                            values[np.maximum(fine_origin, 0)], 0.0)
        point_data[name] = gathered.sum(axis=1) / (fine_origin >= 0).sum(axis=1).reshape(
            (-1,) + (1,) * (values.ndim - 1))
    return MeshInput(fine, volumes, surfaces, cell_data, point_data, found.source, interfaces,
                     list(found.notes))


def _coarse_facet_of(coarse: Any, fine: Any, parent: np.ndarray,
                     fine_origin: np.ndarray) -> np.ndarray:
    """For every fine facet, the coarse facet it lies in, or -1 (inside a coarse element).

    Candidates are the facets of the parent of the fine facet's first element; the test is
    topological (no tolerance): every vertex of the fine facet was made from vertices of the
    candidate only (a coarse vertex of it, the midpoint of one of its edges, its centre).
    """
    result = np.full(fine.facets.shape[1], -1, dtype=np.int64)
    candidates = coarse.t2f[:, parent[fine.f2t[0]]]  # (facets per element, n_fine_facets)
    chunk = 20_000
    for start in range(0, fine.facets.shape[1], chunk):
        stop = min(start + chunk, fine.facets.shape[1])
        origin = fine_origin[fine.facets[:, start:stop].T]  # (n, fine facet vertices, width)
        for row in range(candidates.shape[0]):
            facet = candidates[row, start:stop]
            corners = coarse.facets[:, facet].T  # (n, coarse facet vertices)
            inside = (origin[..., None] == corners[:, None, None, :]).any(axis=-1)
            inside |= origin < 0
            found = inside.all(axis=(1, 2))
            result[start:stop][found] = facet[found]
    return result
