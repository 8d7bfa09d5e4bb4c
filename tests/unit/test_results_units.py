"""results.h5: every dataset carries a `units` attribute."""

from __future__ import annotations

import h5py
import numpy as np

from lce_cli.results import ResultsWriter
from lce_cli.results.writer import UNKNOWN_UNIT, path_unit

POINTS = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
CELLS = np.array([[0, 1, 2, 3]])


def all_units(path):
    found = {}
    with h5py.File(path) as f:
        f.visititems(lambda name, obj: found.__setitem__(name, obj.attrs.get("units"))
                     if isinstance(obj, h5py.Dataset) else None)
    return found


def test_every_dataset_has_units(tmp_path):
    with ResultsWriter(tmp_path, {"scene": "toy"}, POINTS, CELLS, "quad") as writer:
        writer.write_step(0, {"temperature": 30.0, "load_parameter": 0.0,
                              "midspan_deflection": 0.0, "curvature_parallel_70": 1.0,
                              "unstable_directions_AA": 0, "lowest_eigenvalue_SS": 2.0,
                              "contact_force": 0.0, "my_quantity": 1.0},
                          {"displacement": np.zeros((4, 2))},
                          {"pressure": np.zeros(1), "von_mises": np.zeros(1),
                           "stress": np.zeros((1, 6))})
        writer.write_mode(0, {"displacement": np.ones((4, 2))}, {"T_critical": 65.0})
        writer.write_array("contact_pressure/step_0_plus", np.zeros((3, 3)),
                           {"columns": "X Y [Z] pressure"})
        writer.write_array("free_path/temperature", np.zeros(3))
        writer.write_array("study", np.zeros((2, 2)), {"columns": "ratio T_onset"})
        assert all_units(writer.path)["path/my_quantity"] == UNKNOWN_UNIT
        writer.set_units({"my_quantity": "Pa"})  # the scene's summary units map
        writer.write_step(1, {"temperature": 31.0, "late_name": 1.0})
        writer.set_units({"late_name": "m"})
    units = all_units(tmp_path / "results.h5")
    assert units["path/temperature"] == "degC"
    assert units["path/load_parameter"] == "1"
    assert units["path/midspan_deflection"] == "m"
    assert units["path/curvature_parallel_70"] == "1/m"
    assert units["path/unstable_directions_AA"] == "1"
    assert units["path/lowest_eigenvalue_SS"] == "Pa/m^2"
    assert units["path/contact_force"] == "N/m"  # a 2D mesh: force per unit thickness
    assert units["path/my_quantity"] == "Pa"
    assert units["path/late_name"] == "m"
    assert units["steps/0/displacement"] == "m"
    assert units["steps/0/pressure"] == units["steps/0/von_mises"] == "Pa"
    assert units["steps/0/stress"] == "Pa"
    assert units["mesh/points"] == "m"
    assert units["modes/0/displacement"] == "1"
    assert units["tables/contact_pressure/step_0_plus"] == "m m Pa"  # no Z column in 2D
    assert units["tables/free_path/temperature"] == "degC"
    assert units["tables/study"] == "1 degC"
    assert UNKNOWN_UNIT not in units.values()


def test_path_unit_patterns():
    assert path_unit("contact_force") == "N"
    assert path_unit("shape_code_80") == "1"
    assert path_unit("curvature_perpendicular_finite_strain") == "1/m"
    assert path_unit("T_critical") == "degC"
    assert path_unit("mu_SS") == "Pa/m^2"
    assert path_unit("eigenvalue_ratio_AS") == "1"
    assert path_unit("something_new") == UNKNOWN_UNIT
