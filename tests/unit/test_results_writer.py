"""ResultsWriter / read_results: round trip, NaN padding, an interrupted run stays readable."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap

import h5py
import numpy as np
import pytest

from lce_cli.results import ResultsWriter, read_results


def hex_mesh(nx: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """nx unit hexahedra in a row (VTK node order)."""
    points = np.array([[x, y, z] for z in (0.0, 1.0) for y in (0.0, 1.0) for x in range(nx + 1)])

    def node(i: int, j: int, k: int) -> int:
        return i + (nx + 1) * (j + 2 * k)

    cells = [
        [node(i, 0, 0), node(i + 1, 0, 0), node(i + 1, 1, 0), node(i, 1, 0),
         node(i, 0, 1), node(i + 1, 0, 1), node(i + 1, 1, 1), node(i, 1, 1)]
        for i in range(nx)
    ]
    return points, np.array(cells, dtype=np.int64)


CASE = {"scene": "cuboid", "lce": {"alpha": 0.26, "beta": np.float64(0.5)}, "nan": float("nan")}


def test_round_trip(tmp_path):
    points, cells = hex_mesh()
    out = tmp_path / "out"
    with ResultsWriter(out, CASE, points, cells, "hexahedron") as writer:
        for step in range(3):
            u = np.full((len(points), 3), float(step))
            strain = np.full(len(cells), 0.1 * step)
            writer.write_step(
                step,
                {"temperature": 25.0 + step, "load_parameter": np.float64(step / 2)},
                point_fields={"displacement": u},
                cell_fields={"strain": strain},
            )
        writer.write_mode(0, {"mode": np.ones((len(points), 3))}, {"eigenvalue": -1.5})
        writer.write_array("contact_pressure/x", np.linspace(0, 1, 5), {"unit": "m"})
        writer.write_array("tables/contact_pressure/p", np.arange(5.0))
    assert writer.closed

    results = read_results(out)
    assert results.scene == "cuboid"
    assert results.case["lce"] == {"alpha": 0.26, "beta": 0.5}
    assert results.case["nan"] is None
    np.testing.assert_array_equal(results.points, points)
    np.testing.assert_array_equal(results.cells, cells)
    assert results.cell_type == "hexahedron"
    assert results.steps == [0, 1, 2]
    np.testing.assert_allclose(results.path["temperature"], [25.0, 26.0, 27.0])
    np.testing.assert_allclose(results.path["load_parameter"], [0.0, 0.5, 1.0])
    fields = results.step_fields(2)
    assert set(fields) == {"displacement", "strain"}
    np.testing.assert_allclose(fields["displacement"], 2.0)
    assert results.step_field_kinds(2) == {"displacement": "point", "strain": "cell"}
    assert results.step_values(1) == {"temperature": 26.0, "load_parameter": 0.5}
    assert set(results.modes) == {0}
    assert results.mode_attrs[0]["eigenvalue"] == -1.5
    np.testing.assert_allclose(results.tables["contact_pressure/x"], np.linspace(0, 1, 5))
    assert results.table_attrs["contact_pressure/x"]["unit"] == "m"
    np.testing.assert_allclose(results.tables["contact_pressure/p"], np.arange(5.0))
    assert results.summary is None

    with h5py.File(out / "results.h5", "r") as h5:  # the documented layout itself
        assert json.loads(h5.attrs["case"])["scene"] == "cuboid"
        assert h5["steps/1"].attrs["temperature"] == 26.0
        assert h5["steps/1/strain"].attrs["kind"] == "cell"


def test_late_names_are_nan_padded(tmp_path):
    points, cells = hex_mesh(1)
    with ResultsWriter(tmp_path, {"scene": "x"}, points, cells, "hexahedron") as writer:
        writer.write_step(0, {"temperature": 20.0})
        writer.write_step(5, {"temperature": 21.0, "deflection": 1e-4})
        writer.write_step(7, {"deflection": 2e-4})
    results = read_results(tmp_path)
    assert results.steps == [0, 5, 7]
    np.testing.assert_array_equal(results.step_index, [0, 5, 7])
    np.testing.assert_array_equal(results.path["temperature"], [20.0, 21.0, np.nan])
    np.testing.assert_array_equal(results.path["deflection"], [np.nan, 1e-4, 2e-4])


def test_rejects_bad_input(tmp_path):
    points, cells = hex_mesh(1)
    with ResultsWriter(tmp_path, {}, points, cells, "hexahedron") as writer:
        with pytest.raises(ValueError, match="expected 8 rows"):
            writer.write_step(0, {}, point_fields={"u": np.zeros((3, 3))})
        writer.write_step(1, {"t": 1.0})
        with pytest.raises(ValueError, match="already written"):
            writer.write_step(1, {"t": 1.0})
        with pytest.raises(ValueError, match="invalid"):
            writer.write_step(2, {"a/b": 1.0})
        with pytest.raises(ValueError, match="invalid table"):
            writer.write_array("../x", np.zeros(2))
    with pytest.raises(ValueError, match="refer to points"):
        ResultsWriter(tmp_path / "b", {}, points, cells + 100, "hexahedron")
    assert read_results(tmp_path).scene == "unknown"


KILLED_RUN = textwrap.dedent(
    """
    import os, signal, sys
    import numpy as np
    from lce_cli.results import ResultsWriter

    out, how = sys.argv[1], sys.argv[2]
    points = np.array([[0., 0.], [1., 0.], [1., 1.], [0., 1.]])
    cells = np.array([[0, 1, 2, 3]])
    writer = ResultsWriter(out, {"scene": "cuboid"}, points, cells, "quad")
    for step in range(4):
        writer.write_step(step, {"temperature": 25.0 + step},
                          point_fields={"displacement": np.full((4, 2), step * 1.0)})
    print("written", flush=True)
    if how == "sigkill":
        os.kill(os.getpid(), signal.SIGKILL)
    os._exit(3)
    """
)


@pytest.mark.parametrize("how", ["sigkill", "exit"])
def test_interrupted_run_is_readable(tmp_path, how):
    """A run killed without close() keeps every step written (and flushed) so far."""
    out = tmp_path / "out"
    completed = subprocess.run(
        [sys.executable, "-c", KILLED_RUN, str(out), how], capture_output=True, text=True,
        timeout=120,
    )
    assert "written" in completed.stdout, completed.stderr
    expected = -signal.SIGKILL if how == "sigkill" else 3
    assert completed.returncode == expected
    results = read_results(out)
    assert results.steps == [0, 1, 2, 3]
    np.testing.assert_allclose(results.path["temperature"], [25.0, 26.0, 27.0, 28.0])
    np.testing.assert_allclose(results.step_fields(3)["displacement"], 3.0)


def test_reader_drops_incomplete_step(tmp_path):
    """A step whose fields were written but whose path entry was not is left out."""
    points, cells = hex_mesh(1)
    with ResultsWriter(tmp_path, {}, points, cells, "hexahedron") as writer:
        writer.write_step(0, {"temperature": 20.0})
        writer.write_step(1, {"temperature": 21.0})
    with h5py.File(tmp_path / "results.h5", "r+") as h5:  # as if killed mid-append
        h5["step_index"].resize((1,))
    results = read_results(tmp_path)
    assert results.steps == [0]
    np.testing.assert_array_equal(results.path["temperature"], [20.0])
    assert os.path.exists(tmp_path / "results.h5")
