"""results.xdmf: valid XDMF3 whose every HDF reference exists; meshio reads it back."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import h5py
import meshio
import numpy as np
import pytest

from lce_cli.results import ResultsWriter, export_vtu, read_results, write_xdmf


def quad_mesh(nx: int = 3, ny: int = 2) -> tuple[np.ndarray, np.ndarray]:
    points = np.array([[x, y] for y in range(ny + 1) for x in range(nx + 1)], dtype=float)
    cells = [
        [i + (nx + 1) * j, i + 1 + (nx + 1) * j, i + 1 + (nx + 1) * (j + 1),
         i + (nx + 1) * (j + 1)]
        for j in range(ny)
        for i in range(nx)
    ]
    return points, np.array(cells, dtype=np.int64)


def hex_mesh() -> tuple[np.ndarray, np.ndarray]:
    points = np.array([[x, y, z] for z in (0.0, 1.0) for y in (0.0, 1.0) for x in (0.0, 1.0)])
    return points, np.array([[0, 1, 3, 2, 4, 5, 7, 6]])


def check_references(xdmf, h5_file):
    """Every DataItem points at an existing dataset of the stated shape."""
    root = ET.parse(xdmf).getroot()
    assert root.tag == "Xdmf" and root.get("Version") == "3.0"
    items = root.iter("DataItem")
    count = 0
    with h5py.File(h5_file, "r") as h5:
        for item in items:
            assert item.get("Format") == "HDF"
            filename, h5path = item.text.strip().split(":")
            assert filename == "results.h5"
            assert h5path in h5, h5path
            dims = tuple(int(d) for d in item.get("Dimensions").split())
            assert h5[h5path].shape == dims
            count += 1
    return root, count


def write_2d_run(out, temperatures):
    points, cells = quad_mesh()
    with ResultsWriter(out, {"scene": "plate"}, points, cells, "quad") as writer:
        for step, temperature in enumerate(temperatures):
            writer.write_step(
                step,
                {"temperature": temperature},
                point_fields={
                    "displacement": np.full((len(points), 2), step * 1e-3),
                    "pressure": np.full(len(points), step * 1.0),
                    "F": np.tile(np.eye(2), (len(points), 1, 1)),
                },
                cell_fields={"contact": np.arange(len(cells)) % 2 == 0},
            )
        writer.write_mode(1, {"mode": np.ones((len(points), 2))}, {"eigenvalue": 0.1})
    return points, cells


def test_xdmf_2d_time_series(tmp_path):
    points, cells = write_2d_run(tmp_path, [30.0, 40.0, 50.0])
    xdmf = write_xdmf(tmp_path)
    assert xdmf == tmp_path / "results.xdmf"
    root, count = check_references(xdmf, tmp_path / "results.h5")
    assert count == 2 + 3 * 4
    grids = root.findall("Domain/Grid[@GridType='Collection']/Grid")
    assert [g.find("Time").get("Value") for g in grids] == ["30.0", "40.0", "50.0"]
    attributes = {a.get("Name"): a for a in grids[0].findall("Attribute")}
    assert attributes["displacement"].get("AttributeType") == "Vector"
    assert attributes["displacement"].find("DataItem").get("Dimensions") == f"{len(points)} 3"
    assert attributes["F"].get("AttributeType") == "Tensor"
    assert attributes["pressure"].get("AttributeType") == "Scalar"
    assert attributes["contact"].get("Center") == "Cell"
    check_references(tmp_path / "modes.xdmf", tmp_path / "results.h5")

    # the padded copies do not show up as fields of their own
    assert set(read_results(tmp_path).step_fields(0)) == {"displacement", "pressure", "F",
                                                           "contact"}
    write_xdmf(tmp_path)  # idempotent
    check_references(xdmf, tmp_path / "results.h5")

    with meshio.xdmf.TimeSeriesReader(xdmf) as reader:
        read_points, read_cells = reader.read_points_cells()
        np.testing.assert_array_equal(read_points, points)
        np.testing.assert_array_equal(read_cells[0].data, cells)
        assert read_cells[0].type == "quad"
        time, point_data, cell_data = reader.read_data(2)
        assert time == 50.0
        np.testing.assert_allclose(point_data["displacement"][:, :2], 2e-3)
        np.testing.assert_allclose(point_data["displacement"][:, 2], 0.0)
        np.testing.assert_allclose(point_data["F"][:, 8], 0.0)
        assert len(cell_data["contact"][0]) == len(cells)


@pytest.mark.parametrize(
    "temperatures, expected",
    [([30.0, 30.0, 30.0], [0.0, 1.0, 2.0]), ([50.0, 40.0, 30.0], [50.0, 40.0, 30.0])],
)
def test_xdmf_time_falls_back_to_step(tmp_path, temperatures, expected):
    write_2d_run(tmp_path, temperatures)
    root = ET.parse(write_xdmf(tmp_path)).getroot()
    times = [float(t.get("Value")) for t in root.iter("Time")]
    assert times == expected


def test_xdmf_3d_without_temperature_and_vtu(tmp_path):
    points, cells = hex_mesh()
    with ResultsWriter(tmp_path, {"scene": "cube"}, points, cells, "hexahedron") as writer:
        for step in (0, 3):
            writer.write_step(step, {"load_parameter": step / 3},
                              point_fields={"displacement": points * step},
                              cell_fields={"stress": np.ones((1, 3, 3)),
                                           "voigt": np.ones((1, 6))})
    xdmf = write_xdmf(tmp_path)
    root, _ = check_references(xdmf, tmp_path / "results.h5")
    assert [float(t.get("Value")) for t in root.iter("Time")] == [0.0, 3.0]
    assert root.find("Domain/Grid/Topology").get("TopologyType") == "Hexahedron"
    assert root.find("Domain/Grid/Geometry").get("GeometryType") == "XYZ"
    assert not (tmp_path / "modes.xdmf").exists()
    types = {a.get("Name"): a.get("AttributeType") for a in root.iter("Attribute")}
    assert types == {"displacement": "Vector", "stress": "Tensor", "voigt": "Matrix"}

    vtu = export_vtu(tmp_path, 3)
    mesh = meshio.read(vtu)
    np.testing.assert_allclose(mesh.point_data["displacement"], points * 3)
    assert mesh.cells[0].type == "hexahedron"
    np.testing.assert_allclose(mesh.cell_data["stress"][0], np.ones((1, 9)))
