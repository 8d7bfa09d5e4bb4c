"""lce_cli.sweep: the sweep definition, the tables and the plots, without running any point."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from lce_cli.config import CaseError
from lce_cli.sweep import (
    SweepError,
    define_points,
    param_field,
    param_units,
    point_folder,
    run_sweep,
    split_values,
    write_tables,
)

CUBOID = Path(__file__).resolve().parents[2] / "cases" / "cuboid.yaml"


@pytest.mark.parametrize(
    ("text", "values"),
    [
        ("100nm,200nm, 300 nm", ["100nm", "200nm", "300 nm"]),
        ("20", ["20"]),
        ("[1,0,0],[0,0,1]", ["[1,0,0]", "[0,0,1]"]),
        ("'a,b',c", ["'a,b'", "c"]),
        ("60,,70", ["60", "", "70"]),
    ],
)
def test_split_values(text, values):
    assert split_values(text) == values


def test_point_folder_is_readable_and_filesystem_safe():
    assert point_folder(0, {"film.thickness": "100nm"}) == "point_000_film.thickness=100nm"
    name = point_folder(12, {"lce.director": "[1, 0, 0]", "lce.E": "60 kPa"}, width=4)
    assert name == "point_0012_lce.director=1,0,0_lce.E=60kPa"
    assert not set(name) & set('/\\:*?"<>| []')


def test_param_field_knows_the_schema_of_the_scene():
    assert param_field("cuboid", "temperature.final").annotation is float
    assert param_units("wrinkling", "film.thickness") == ("m", "nm")
    assert param_units("cuboid", "temperature.final") == ("degC", "degC")
    assert param_units("cuboid", "lce.convention") == (None, None)


@pytest.mark.parametrize(
    ("key", "fragments"),
    [
        ("temperature.fnal", ["unknown key for scene 'cuboid'", "did you mean 'final'",
                              "reference, final, steps"]),
        ("lce.Young", ["unknown key", "in lce"]),
        ("film.thickness", ["film is not used by scene 'cuboid'", "wrinkling, bilayer"]),
        ("substrate.ratio", ["substrate is not used by scene 'cuboid'"]),
        ("lce", ["is a section, not a value", "lce.E"]),
        ("lce.E.value", ["lce.E is a value, not a section"]),
        ("scene", ["cannot be swept"]),
        ("lce..E", ["not a key path"]),
    ],
)
def test_unknown_or_unusable_keys_fail_before_anything_runs(key, fragments):
    with pytest.raises(SweepError) as caught:
        param_field("cuboid", key)
    assert caught.value.key == key
    for fragment in fragments:
        assert fragment in str(caught.value)


def test_wrinkling_keys_of_the_issue_exist():
    param_field("wrinkling", "film.thickness")
    param_field("wrinkling", "substrate.ratio")


def test_define_points_makes_the_cartesian_product_in_order():
    scene, points = define_points(
        str(CUBOID), [("temperature.final", ["60", "70"]),
                      ("lce.convention", ["multiplicative", "additive"])],
        ["temperature.steps=2"],
    )
    assert scene == "cuboid"
    assert [point.values for point in points] == [
        {"temperature.final": "60", "lce.convention": "multiplicative"},
        {"temperature.final": "60", "lce.convention": "additive"},
        {"temperature.final": "70", "lce.convention": "multiplicative"},
        {"temperature.final": "70", "lce.convention": "additive"},
    ]
    assert points[3].folder == "point_003_temperature.final=70_lce.convention=additive"
    assert points[3].overrides == ["temperature.steps=2", "temperature.final=70",
                                   "lce.convention=additive"]
    assert points[0].resolved == {"temperature.final": 60.0, "lce.convention": "multiplicative"}
    assert all(point.invalid is None for point in points)


def test_a_bad_value_is_a_failed_point_not_a_sweep_error():
    _, points = define_points(str(CUBOID), [("temperature.final", ["30", "60", "hot"])])
    assert points[1].invalid is None
    assert "temperature.final" in points[0].invalid
    assert "equals temperature.reference" in points[0].invalid
    assert str(CUBOID) in points[0].invalid  # the message names the file as given
    assert "is not a quantity" in points[2].invalid or "not a number" in points[2].invalid


def test_quantities_with_units_resolve_to_si():
    case = {"scene": "wrinkling"}
    _, points = define_points(case, [("film.thickness", ["100nm", "0.4 um"])])
    assert [point.resolved["film.thickness"] for point in points] == [1e-07, 4e-07]


def test_a_base_case_invalid_only_because_of_the_swept_key_is_accepted(tmp_path):
    case = tmp_path / "c.yaml"
    case.write_text("scene: cuboid\ntemperature: {reference: 30, final: 30}\n")
    _, points = define_points(str(case), [("temperature.final", ["60"])])
    assert points[0].invalid is None


def test_a_base_case_invalid_for_another_reason_is_a_case_error(tmp_path):
    case = tmp_path / "c.yaml"
    case.write_text("scene: cuboid\nlce: {E: -1 kPa}\n")
    with pytest.raises(CaseError, match="lce.E"):
        define_points(str(case), [("temperature.final", ["60"])])
    with pytest.raises(CaseError, match="case file not found"):
        define_points(str(tmp_path / "missing.yaml"), [("temperature.final", ["60"])])
    with pytest.raises(CaseError, match="unknown key"):
        define_points(str(CUBOID), [("temperature.final", ["60"])], ["lce.EE=1"])


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ([], "nothing to sweep"),
        ([("temperature.final", [])], "non-empty"),
        ([("temperature.final", ["60", ""])], "non-empty"),
        ([("temperature.final", ["60", "60"])], "'60' is given more than once"),
        ([("temperature.final", ["60"]), ("temperature.final", ["70"])], "more than once"),
    ],
)
def test_malformed_sweeps(params, message):
    with pytest.raises(SweepError, match=message):
        define_points(str(CUBOID), params)


def test_run_sweep_checks_its_options_before_running(tmp_path):
    params = [("temperature.final", ["60"])]
    with pytest.raises(SweepError, match="executor 'threads'"):
        run_sweep(CUBOID, params, tmp_path, executor="threads")
    with pytest.raises(SweepError, match="only used with --executor dask"):
        run_sweep(CUBOID, params, tmp_path, scheduler="tcp://localhost:1")
    with pytest.raises(SweepError, match="workers"):
        run_sweep(CUBOID, params, tmp_path, workers=0)
    with pytest.raises(SweepError, match="needs --scheduler|needs the optional dask extra"):
        run_sweep(CUBOID, params, tmp_path, executor="dask")
    assert not any(tmp_path.iterdir())


def _definition():
    return {"case": "c.yaml", "scene": "cuboid",
            "params": [{"name": "temperature.final", "values": ["60", "70"], "unit": "degC",
                        "display_unit": "degC"},
                       {"name": "lce.convention", "values": ["multiplicative", "additive"],
                        "unit": None, "display_unit": None}],
            "overrides": [], "executor": "process", "workers": 1, "total": 4}


def _record(index, final, convention, status="ok", **quantities):
    return {"index": index, "folder": f"point_{index:03d}",
            "values": {"temperature.final": final, "lce.convention": convention},
            "resolved": {"temperature.final": float(final), "lce.convention": convention},
            "status": status, "error": None if status == "ok" else "diverged, badly",
            "wall_time": 1.5 if status == "ok" else None,
            "quantities": quantities, "units": {name: "1" for name in quantities}}


def test_tables_have_params_status_error_wall_time_then_the_union_of_quantities(tmp_path):
    records = [_record(2, "70", "multiplicative", a=3.0, b=float("nan")),
               _record(0, "60", "multiplicative", a=1.0),
               _record(1, "60", "additive", "failed")]
    write_tables(tmp_path, _definition(), records)
    with (tmp_path / "sweep.csv").open() as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == ["temperature.final", "lce.convention", "status", "error", "wall_time",
                       "a", "b"]
    assert rows[1] == ["60", "multiplicative", "ok", "", "1.5", "1.0", ""]
    assert rows[2] == ["60", "additive", "failed", "diverged, badly", "", "", ""]
    assert rows[3] == ["70", "multiplicative", "ok", "", "1.5", "3.0", ""]
    document = json.loads((tmp_path / "sweep.json").read_text())
    assert document["params"][0]["values"] == ["60", "70"]
    assert (document["completed"], document["ok"], document["failed"]) == (3, 2, 1)
    assert document["quantities"] == ["a", "b"]
    assert [point["index"] for point in document["points"]] == [0, 1, 2]
    assert document["points"][2]["quantities"]["b"] is None  # strict JSON: NaN -> null
    assert not list(tmp_path.glob(".*.tmp"))


def test_plot_sweep_draws_one_png_per_quantity(tmp_path):
    from lce_cli.post.sweep import plot_sweep

    records = [_record(0, "60", "multiplicative", stretch_z=0.93, max_stress=1.0),
               _record(1, "60", "additive", stretch_z=0.90, max_stress=2.0),
               _record(2, "70", "multiplicative", stretch_z=0.89, max_stress=3.0),
               _record(3, "70", "additive", "failed")]
    write_tables(tmp_path, _definition(), records)
    files = plot_sweep(tmp_path, ["stretch_z", "max_stress"])
    assert files == [tmp_path / "sweep_stretch_z.png", tmp_path / "sweep_max_stress.png"]
    assert all(path.stat().st_size > 1000 for path in files)
    with pytest.raises(ValueError, match="nope: not a quantity.*available: stretch_z"):
        plot_sweep(tmp_path, ["nope"])


def test_plot_sweep_with_a_categorical_first_parameter(tmp_path):
    from lce_cli.post.sweep import plot_sweep

    definition = _definition()
    definition["params"].reverse()
    records = [_record(0, "60", "multiplicative", q=1.0), _record(1, "70", "multiplicative", q=2.0),
               _record(2, "60", "additive", q=3.0)]
    write_tables(tmp_path, definition, records)
    assert plot_sweep(tmp_path, ["q"]) == [tmp_path / "sweep_q.png"]


def test_point_folder_keeps_a_value_sign():
    assert point_folder(0, {"lce.E": "-5kPa"}) == "point_000_lce.E=-5kPa"
    assert point_folder(1, {"temperature.final": "-.5"}) == "point_001_temperature.final=-.5"
    assert point_folder(2, {"lce.E": "5kPa"}) == "point_002_lce.E=5kPa"
    assert point_folder(3, {"lce.director": "[-1,0,0]"}) == "point_003_lce.director=-1,0,0"
    assert point_folder(4, {"lce.director": "[0, -1, 0]"}) == "point_004_lce.director=0,-1,0"
