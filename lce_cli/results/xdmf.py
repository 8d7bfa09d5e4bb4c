"""``results.xdmf``: an XDMF3 time series over ``results.h5`` for ParaView.

Why XDMF: the heavy data stay in ``results.h5`` (the XML only points at its datasets, nothing is
copied), and ParaView, VisIt and ``meshio.xdmf.TimeSeriesReader`` all read it. Layout::

    Domain
      Grid "mesh" (Uniform)              Topology -> /mesh/cells, Geometry -> /mesh/points
      Grid "steps" (Temporal collection)
        Grid "step_<k>"                  xi:include of the mesh, Time, one Attribute per field

The time value of a step is its temperature (``path/temperature``, °C) when that is finite and
strictly monotonic over the run, else the step number (ParaView needs distinct times; a run at
constant temperature is driven by another load parameter).

ParaView shows vectors and tensors only with 3 / 9 components. A 2-component vector (2D runs),
a 2×2 or 3×3 tensor or any field of rank > 2 is therefore given a reshaped / zero-padded copy
``<field>_xyz`` next to it in ``results.h5`` (attribute ``padded_from``; the reader hides these).
That is the only change made to ``results.h5``; call :func:`write_xdmf` after the writer is
closed. Buckling modes, if any, go to ``modes.xdmf`` (one "time" per mode index).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np

from lce_cli.results.reader import PADDED_ATTR
from lce_cli.results.writer import RESULTS_FILE

XDMF_FILE = "results.xdmf"
MODES_XDMF_FILE = "modes.xdmf"
XINCLUDE = "http://www.w3.org/2001/XInclude"

# meshio cell-type names -> XDMF topology types (nodes in VTK order, as meshio uses).
TOPOLOGY_TYPES = {
    "vertex": "Polyvertex",
    "line": "Polyline",
    "line3": "Edge_3",
    "triangle": "Triangle",
    "triangle6": "Triangle_6",
    "quad": "Quadrilateral",
    "quad8": "Quadrilateral_8",
    "quad9": "Quadrilateral_9",
    "tetra": "Tetrahedron",
    "tetra10": "Tetrahedron_10",
    "pyramid": "Pyramid",
    "wedge": "Wedge",
    "hexahedron": "Hexahedron",
    "hexahedron20": "Hexahedron_20",
    "hexahedron27": "Hexahedron_27",
}


def _number_type(dtype: np.dtype) -> tuple[str, str]:
    kinds = {"f": "Float", "i": "Int", "u": "UInt"}
    if dtype.kind not in kinds:
        raise TypeError(f"no XDMF number type for dtype {dtype}")
    return kinds[dtype.kind], str(dtype.itemsize)


def _data_item(parent: ET.Element, dataset: Any) -> ET.Element:
    data_type, precision = _number_type(dataset.dtype)
    item = ET.SubElement(
        parent,
        "DataItem",
        DataType=data_type,
        Precision=precision,
        Dimensions=" ".join(str(n) for n in dataset.shape),
        Format="HDF",
    )
    item.text = f"{RESULTS_FILE}:{dataset.name}"
    return item


def paraview_array(data: np.ndarray) -> tuple[np.ndarray, str, bool]:
    """``data`` (rows first) in a shape ParaView understands, its XDMF AttributeType, and
    whether it had to be changed: 2-vectors -> 3, (2, 2) / (3, 3) tensors -> 9 components,
    booleans -> uint8, higher ranks flattened per row.
    """
    data = np.asarray(data)
    rows, shape = data.shape[0], data.shape[1:]
    if data.dtype.kind == "b":  # XDMF has no boolean type
        flags = data.astype(np.uint8)
        if flags.ndim == 1:
            return flags, "Scalar", True
        return paraview_array(flags.reshape(rows, -1))[0], "Matrix", True
    if shape in ((), (1,)):
        return data, "Scalar", False
    if shape == (3,):
        return data, "Vector", False
    # (n, 6) is deliberately not declared "Tensor6": its component order (XDMF xx xy xz yy yz
    # zz, VTK xx yy zz xy yz xz, Voigt xx yy zz yz xz xy) is not recorded, so ParaView would
    # mislabel it; it stays a 6-component "Matrix". Store (n, 3, 3) for a labelled tensor.
    if shape == (9,):
        return data, "Tensor", False
    if shape == (2,):
        padded = np.zeros((rows, 3), dtype=data.dtype)
        padded[:, :2] = data
        return padded, "Vector", True
    if shape in ((2, 2), (3, 3)):
        padded = np.zeros((rows, 3, 3), dtype=data.dtype)
        padded[:, : shape[0], : shape[1]] = data
        return padded.reshape(rows, 9), "Tensor", True
    if len(shape) == 1:
        return data, "Matrix", False
    return data.reshape(rows, -1), "Matrix", True


def _viewable(group: Any, name: str) -> tuple[Any, str]:
    """The dataset ParaView should read for field ``name`` of ``group`` and its AttributeType.

    Creates the padded / reshaped copy ``<name>_xyz`` when the field's shape needs one.
    """
    dataset = group[name]
    data, attribute_type, changed = paraview_array(dataset[()])
    if not changed:
        return dataset, attribute_type
    return _derived(group, name, data), attribute_type


def _derived(group: Any, name: str, data: np.ndarray) -> Any:
    key = f"{name}_xyz"
    existing = group.get(key)
    if existing is not None and existing.attrs.get(PADDED_ATTR) == name:
        if existing.shape == data.shape:
            existing[...] = data
            return existing
        del group[key]
    elif existing is not None:
        raise ValueError(f"{group.name}/{key} exists and is not a padded copy of {name!r}")
    copy = group.create_dataset(key, data=data)
    copy.attrs[PADDED_ATTR] = name
    copy.attrs["kind"] = group[name].attrs.get("kind", "point")
    return copy


def _mesh_grid(domain: ET.Element, h5: Any) -> None:
    cells = h5["mesh/cells"]
    cell_type = cells.attrs["cell_type"]
    cell_type = cell_type.decode() if isinstance(cell_type, bytes) else str(cell_type)
    if cell_type not in TOPOLOGY_TYPES:
        raise ValueError(
            f"cell type {cell_type!r} has no XDMF topology here; known: {sorted(TOPOLOGY_TYPES)}"
        )
    grid = ET.SubElement(domain, "Grid", Name="mesh", GridType="Uniform")
    topology = ET.SubElement(
        grid,
        "Topology",
        TopologyType=TOPOLOGY_TYPES[cell_type],
        NumberOfElements=str(cells.shape[0]),
    )
    if cell_type == "line":
        topology.set("NodesPerElement", str(cells.shape[1]))
    _data_item(topology, cells)
    points = h5["mesh/points"]
    dim = points.shape[1]
    if dim == 1:
        padded = np.zeros((points.shape[0], 2))
        padded[:, 0] = points[:, 0]
        points = _derived(h5["mesh"], "points", padded)
        dim = 2
    geometry = ET.SubElement(grid, "Geometry", GeometryType="XY" if dim == 2 else "XYZ")
    _data_item(geometry, points)


def _time_grid(collection: ET.Element, name: str, time: float, group: Any) -> None:
    grid = ET.SubElement(collection, "Grid", Name=name, GridType="Uniform")
    ET.SubElement(
        grid,
        f"{{{XINCLUDE}}}include",
        xpointer='xpointer(//Grid[@Name="mesh"]/*[self::Topology or self::Geometry])',
    )
    ET.SubElement(grid, "Time", Value=repr(float(time)))
    for field in list(group.keys()):
        dataset = group[field]
        if PADDED_ATTR in dataset.attrs:
            continue
        kind = dataset.attrs.get("kind", "point")
        kind = kind.decode() if isinstance(kind, bytes) else str(kind)
        if kind not in ("point", "cell"):
            continue
        view, attribute_type = _viewable(group, field)
        attribute = ET.SubElement(
            grid,
            "Attribute",
            Name=field,
            AttributeType=attribute_type,
            Center="Node" if kind == "point" else "Cell",
        )
        _data_item(attribute, view)


def _step_times(h5: Any, steps: list[int], step_index: np.ndarray) -> list[float]:
    """Temperatures of ``steps`` if usable as distinct, ordered times, else the step numbers."""
    if "path/temperature" in h5 and steps:
        temperature = h5["path/temperature"][()]
        position = {int(k): i for i, k in enumerate(step_index[: len(temperature)])}
        if all(k in position for k in steps):
            values = np.array([temperature[position[k]] for k in steps], dtype=float)
            differences = np.diff(values)
            if np.all(np.isfinite(values)) and (
                np.all(differences > 0) or np.all(differences < 0)
            ):
                return values.tolist()
    return [float(k) for k in steps]


def _write_xml(root: ET.Element, target: Path) -> None:
    ET.indent(root)
    text = ET.tostring(root, encoding="unicode", xml_declaration=False)
    target.write_text('<?xml version="1.0"?>\n' + text + "\n", encoding="utf-8")


def write_xdmf(out_dir: str | Path) -> Path:
    """Write ``out_dir/results.xdmf`` (and ``modes.xdmf`` if there are modes); return the path.

    Works on the file of an interrupted run (only completely written steps are listed).
    """
    import h5py

    out_dir = Path(out_dir)
    ET.register_namespace("xi", XINCLUDE)
    with h5py.File(out_dir / RESULTS_FILE, "r+") as h5:
        step_index = h5["step_index"][()] if "step_index" in h5 else np.zeros(0, np.int64)
        lengths = [len(step_index)] + [len(d) for d in h5.get("path", {}).values()]
        step_index = step_index[: min(lengths)]
        present = set(h5["steps"].keys()) if "steps" in h5 else set()
        steps = [int(k) for k in step_index if str(int(k)) in present]
        times = _step_times(h5, steps, step_index)

        root = ET.Element("Xdmf", Version="3.0")
        domain = ET.SubElement(root, "Domain")
        _mesh_grid(domain, h5)
        collection = ET.SubElement(
            domain, "Grid", Name="steps", GridType="Collection", CollectionType="Temporal"
        )
        for step, time in zip(steps, times, strict=True):
            _time_grid(collection, f"step_{step}", time, h5["steps"][str(step)])
        target = out_dir / XDMF_FILE
        _write_xml(root, target)

        modes = sorted(int(k) for k in h5.get("modes", {}).keys())
        if modes:
            root = ET.Element("Xdmf", Version="3.0")
            domain = ET.SubElement(root, "Domain")
            _mesh_grid(domain, h5)
            collection = ET.SubElement(
                domain, "Grid", Name="modes", GridType="Collection", CollectionType="Temporal"
            )
            for mode in modes:
                _time_grid(collection, f"mode_{mode}", float(mode), h5["modes"][str(mode)])
            _write_xml(root, out_dir / MODES_XDMF_FILE)
    return target


def export_vtu(out_dir: str | Path, step: int) -> Path:
    """Write step ``step`` as ``out_dir/step_<step>.vtu`` (one self-contained VTK file).

    For tools that do not read XDMF; uses meshio. Fields are shaped as in ``results.xdmf``
    (2-vectors padded to 3 components, tensors as 9 components).
    """
    import meshio

    from lce_cli.results.reader import read_results

    results = read_results(out_dir)
    fields = results.step_fields(step)
    kinds = results.step_field_kinds(step)
    shaped = {name: paraview_array(data)[0] for name, data in fields.items()}
    point_data = {name: data for name, data in shaped.items() if kinds[name] == "point"}
    cell_data = {name: [data] for name, data in shaped.items() if kinds[name] == "cell"}
    mesh = meshio.Mesh(
        results.points,
        [(results.cell_type, results.cells)],
        point_data=point_data,
        cell_data=cell_data,
    )
    target = Path(out_dir) / f"step_{int(step)}.vtu"
    meshio.write(target, mesh)
    return target
