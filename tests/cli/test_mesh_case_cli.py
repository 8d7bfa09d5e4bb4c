"""Scene mesh's case: the schema's normalised models, the check against the mesh file, the
template of `lce init mesh` and what `lce check` says (issue 11).

The bad inputs (misspelt regions, missing materials or files, wrong model, bad conditions and
directors, point data out of range) are in the corpus, tests/cli/bad_inputs/mesh_*.yaml; this
file tests what the corpus cannot: values after normalisation, paths, the template.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml
from _helpers import assert_user_error
from click.testing import CliRunner

from lce_cli.cli.main import lce
from lce_cli.config import CaseError, case_template, load_case
from lce_cli.config.schema import (
    AzimuthalDirector,
    CellDataDirector,
    ConstantDirector,
    MeshCase,
    SplayBendDirector,
    TwistedNematicDirector,
)

MESHES = Path(__file__).resolve().parents[1] / "data" / "meshes"
VALVE = str(MESHES / "valve.msh")
PLATE = str(MESHES / "plate_quad.msh")
LAYERS = str(MESHES / "two_layer_tet.msh")
FIELDS = str(MESHES / "box_fields.vtu")


def valve_case(**sections):
    case = {"scene": "mesh", "geometry": {"mesh": VALVE, "unit": "mm"},
            "materials": {"beam": {"type": "lce"}}}
    case.update(sections)
    return case


def case_error(source, overrides=None) -> CaseError:
    with pytest.raises(CaseError) as info:
        load_case(source, overrides)
    return info.value


def invoke(*args: str):
    return CliRunner().invoke(lce, list(args))


# ---------------------------------------------------------------- the normalised models


def test_geometry_is_an_absolute_path_and_a_unit_scale():
    case = load_case(valve_case())
    assert isinstance(case, MeshCase)
    assert case.geometry.mesh_path == Path(VALVE) and case.geometry.mesh_path.is_absolute()
    assert case.geometry.unit_scale == 1e-3
    assert load_case(valve_case(geometry={"mesh": VALVE})).geometry.unit_scale == 1.0
    assert load_case(valve_case(geometry={"mesh": VALVE, "unit": "um"})).geometry.unit_scale \
        == pytest.approx(1e-6)


def test_a_relative_mesh_is_found_next_to_the_case_file_not_in_the_working_folder(
        tmp_path, monkeypatch):
    folder = tmp_path / "device"
    folder.mkdir()
    shutil.copy(VALVE, folder / "valve.msh")
    path = folder / "case.yaml"
    path.write_text("scene: mesh\ngeometry: {mesh: valve.msh, unit: mm}\n"
                    "materials: {beam: {type: lce}}\n")
    monkeypatch.chdir(tmp_path)
    assert load_case(path).geometry.mesh_path == folder / "valve.msh"
    # a dict has no folder: relative to the working folder
    error = case_error({"scene": "mesh", "geometry": {"mesh": "valve.msh"},
                        "materials": {"beam": {}}})
    assert error.key == "geometry.mesh" and str(tmp_path / "valve.msh") in str(error)
    monkeypatch.chdir(folder)
    assert load_case({"scene": "mesh", "geometry": {"mesh": "valve.msh"},
                      "materials": {"beam": {}}}).geometry.mesh_path == folder / "valve.msh"


def test_lce_materials_are_filled_from_the_lce_section_and_passive_ones_are_not():
    case = load_case({"scene": "mesh", "geometry": {"mesh": LAYERS, "unit": "mm"},
                      "lce": {"E": "50 kPa", "beta": 0.4, "director": [1, 1, 0]},
                      "materials": {"lower": {"type": "lce", "T_NI": "350 K"},
                                    "upper": {"type": "neo_hookean", "E": "3.25 GPa",
                                              "nu": 0.32}}})
    lower, upper = case.materials["lower"], case.materials["upper"]
    assert (lower.E, lower.nu, lower.alpha, lower.beta) == (5e4, 0.5, 0.26, 0.4)
    assert lower.T_NI == pytest.approx(350 - 273.15) and lower.convention == "multiplicative"
    assert isinstance(lower.director, ConstantDirector)
    assert lower.director.vector == pytest.approx([2**-0.5, 2**-0.5, 0.0], rel=1e-15)
    assert (upper.E, upper.nu) == (3.25e9, 0.32)
    assert upper.director is None and upper.alpha is None and upper.T_NI is None


def test_neo_hookean_needs_its_modulus_and_poisson_ratio():
    error = case_error({"scene": "mesh", "geometry": {"mesh": LAYERS},
                        "materials": {"lower": {}, "upper": {"type": "neo_hookean", "E": 1e9}}})
    assert error.key == "materials.upper.nu" and "type neo_hookean needs E and nu" in str(error)


def test_director_patterns_are_normalised():
    patterns = {
        "twisted": ({"pattern": "twisted_nematic", "axis": "z", "from": 0, "to": "0.63 mm",
                     "start": [2, 0, 0], "twist": 90}, TwistedNematicDirector),
        "splay": ({"pattern": "splay_bend", "axis": "y", "from": "-0.1 mm", "to": "0.2 mm",
                   "planar": [0, 0, 3]}, SplayBendDirector),
        "azimuthal": ({"pattern": "azimuthal", "center": ["1 mm", 0], "axis": [0, 0, 2]},
                      AzimuthalDirector),
        "cells": ({"cell_data": "director"}, CellDataDirector),
    }
    directors = {}
    for name, (given, kind) in patterns.items():
        case = load_case({"scene": "mesh", "geometry": {"mesh": FIELDS, "unit": "mm"},
                          "materials": {"all": {"director": given}}})
        directors[name] = case.materials["all"].director
        assert isinstance(directors[name], kind)
        dumped = case.resolved()
        assert load_case(dumped).model_dump() == case.model_dump()  # reads back as written
    twisted = directors["twisted"]
    assert (twisted.axis, twisted.from_, twisted.to, twisted.twist) == (2, 0.0, 6.3e-4, 90.0)
    assert twisted.start == [1.0, 0.0, 0.0]
    splay = directors["splay"]
    assert (splay.axis, splay.from_, splay.to, splay.planar) == (1, -1e-4, 2e-4, [0, 0, 1.0])
    assert directors["azimuthal"].center == [1e-3, 0.0, 0.0]
    assert directors["azimuthal"].axis == [0.0, 0.0, 1.0]
    assert directors["cells"].cell_data == "director"
    assert twisted.model_dump()["from"] == 0.0  # the case file's key, not from_


@pytest.mark.parametrize(("director", "key", "fragment"), [
    ({"pattern": "splay_bend", "axis": "z", "from": 0, "to": 0, "planar": [1, 0, 0]},
     "materials.beam.director.to", "to != from"),
    ({"pattern": "splay_bend", "axis": "z", "from": 0, "to": 1e-4, "planar": [1, 0, 1]},
     "materials.beam.director.planar", "not perpendicular to the axis z"),
    ({"pattern": "twisted_nematic", "axis": "w", "from": 0, "to": 1e-4, "start": [1, 0, 0],
      "twist": 90}, "materials.beam.director.axis", "'w' is not an axis"),
    ({"pattern": "radial", "center": [0, 0, "1 kPa"]}, "materials.beam.director.center",
     "has units of pressure"),
    ({"axis": "z"}, "materials.beam.director.pattern", "has no pattern"),
    ("up", "materials.beam.director", "is not a director; give [nx, ny, nz]"),
])
def test_bad_directors_name_their_key(director, key, fragment):
    error = case_error(valve_case(materials={"beam": {"director": director}}))
    assert error.key == key and fragment in str(error)


def test_boundaries_are_normalised():
    case = load_case(valve_case(boundaries={
        "clamp_left": "clamp", "side_minus": {"symmetry": "y"}, "bottom": {"roller": "z"},
        "clamp_right": {"displacement": [0, None, "0.1 mm"]}, "top": {"pressure": "-2 kPa"}}))
    b = case.boundaries
    assert b["clamp_left"].kind == "clamp" and b["clamp_left"].axis is None
    assert (b["side_minus"].kind, b["side_minus"].axis) == ("symmetry", 1)
    assert (b["bottom"].kind, b["bottom"].axis) == ("roller", 2)
    assert b["clamp_right"].kind == "displacement"
    assert b["clamp_right"].displacement == [0.0, None, 1e-4]
    assert (b["top"].kind, b["top"].pressure) == ("pressure", -2000.0)
    assert load_case(case.resolved()).model_dump() == case.model_dump()


@pytest.mark.parametrize(("condition", "key", "fragment"), [
    ({"roler": "z"}, "boundaries.bottom.roler", "did you mean 'roller'?"),
    ({"displacement": [None, None, None]}, "boundaries.bottom.displacement", "nothing is"),
    ({"displacement": [0, "1 kPa", 0]}, "boundaries.bottom.displacement[1]", "units of"),
    ({"pressure": "2 mm"}, "boundaries.bottom.pressure", "expected a pressure"),
    ({"clamp": True, "roller": "z"}, "boundaries.bottom", "is not allowed; choose clamp"),
])
def test_bad_boundaries_name_their_key(condition, key, fragment):
    error = case_error(valve_case(boundaries={"bottom": condition}))
    assert error.key == key and fragment in str(error)


def test_walls_and_temperature_fields_are_normalised():
    case = load_case(valve_case(
        walls=[{"point": [0, "0.65 mm", 0], "normal": [0, -2, 0], "penalty": "1e12 N/m^3",
                "surface": "side_plus"}, {"point": ["1 mm", 0], "normal": [1, 1]}],
        temperature={"reference": 52.4, "final": 80.5,
                     "field": {"linear": "z", "points": [0, "0.63 mm"], "rise": [1, 0.5]}}))
    first, second = case.walls
    assert first.point == [0.0, 6.5e-4, 0.0] and first.normal == [0.0, -1.0, 0.0]
    assert (first.penalty, first.surface) == (1e12, "side_plus")
    assert second.point == [1e-3, 0.0, 0.0] and second.penalty == "auto"
    assert second.normal == pytest.approx([2**-0.5, 2**-0.5, 0.0]) and second.surface is None
    field = case.temperature.field
    assert (field.kind, field.axis, field.points, field.rise) == ("linear", 2, [0.0, 6.3e-4],
                                                                  [1.0, 0.5])
    assert load_case(case.resolved()).model_dump() == case.model_dump()
    assert load_case(valve_case()).temperature.field.kind == "uniform"


@pytest.mark.parametrize(("field", "key", "fragment"), [
    ({"linear": "z", "points": [0, 0], "rise": [1, 0]}, "temperature.field.points", "coincide"),
    ({"linear": "z", "points": [0, 1e-4], "rise": [1, 2]}, "temperature.field.rise", "[0, 1]"),
    ({"linear": "z", "point": [0, 1e-4]}, "temperature.field.point", "did you mean 'points'?"),
])
def test_bad_temperature_fields_name_their_key(field, key, fragment):
    error = case_error(valve_case(temperature={"field": field}))
    assert error.key == key and fragment in str(error)


def test_two_dimensional_meshes_take_plane_models_and_in_plane_axes():
    case = load_case({"scene": "mesh", "model": "plane_strain",
                      "geometry": {"mesh": PLATE, "unit": "mm"},
                      "materials": {"plate": {"director": [1, 0, 0]}},
                      "boundaries": {"left": "clamp", "bottom": {"symmetry": "y"},
                                     "right": {"displacement": ["0.1 mm", None]}},
                      "walls": [{"point": [0, "1.5 mm"], "normal": [0, -1]}]})
    assert case.boundaries["right"].displacement == [1e-4, None]
    base = {"scene": "mesh", "model": "plane_stress", "geometry": {"mesh": PLATE},
            "materials": {"plate": {}}}
    for overrides, key, fragment in [
        ({"boundaries": {"left": {"symmetry": "z"}}}, "boundaries.left.symmetry",
         "a 2D mesh has x and y only"),
        ({"boundaries": {"left": {"displacement": [0, 0, 1e-4]}}},
         "boundaries.left.displacement", "a 2D mesh takes 2"),
        ({"walls": [{"point": [0, 0, 0], "normal": [0, 1, 1]}]}, "walls[0].normal",
         "leaves the x-y plane"),
        ({"temperature": {"field": {"linear": "z", "points": [0, 1], "rise": [0, 1]}}},
         "temperature.field.linear", "no z coordinate"),
        ({"model": "3d"}, "model", "needs a tetrahedral or hexahedral mesh"),
    ]:
        error = case_error({**base, **overrides})
        assert error.key == key and fragment in str(error), str(error)


def test_the_other_scenes_sections_are_refused_with_what_to_use_instead():
    assert "films: {surface:" in str(case_error(valve_case(film={"thickness": "1 um"})))
    assert "boundaries: {surface: clamp}" in str(case_error(valve_case(clamp="full")))
    message = str(case_error(valve_case(foo=1)))
    assert message.startswith("foo: unknown key; allowed at the top level: scene, lce,")
    for hidden in ("film", "substrate", "contact", "clamp"):
        assert f" {hidden}," not in message and not message.endswith(hidden)
    # and the built-in scenes keep their messages
    assert str(case_error({"scene": "microvalve", "materials": {}})).startswith(
        "materials: unknown key; allowed at the top level: scene, lce, temperature, model, "
        "geometry, film, substrate, contact, clamp, mesh, analysis, output")


def test_a_material_curve_of_its_own_is_checked_like_the_lce_section():
    error = case_error(valve_case(materials={"beam": {"convention": "additive", "beta": 5.0}},
                                  temperature={"reference": 30.0}))
    assert error.key == "materials.beam.convention" and "reaches zero" in str(error)


def test_overlapping_volumes_are_refused(tmp_path):
    import gmsh

    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(MESHES / "two_layer_tet.geo"))
        gmsh.model.addPhysicalGroup(3, [1, 2], name="both")
        gmsh.model.mesh.generate(3)
        gmsh.write(str(tmp_path / "both.msh"))
    finally:
        gmsh.finalize()
    error = case_error({"scene": "mesh", "geometry": {"mesh": str(tmp_path / "both.msh")},
                        "materials": {"lower": {}, "upper": {}, "both": {}}})
    assert error.key == "geometry.mesh" and "'both' and 'lower' share elements" in str(error)


def test_the_size_estimate_counts_the_mesh_elements(monkeypatch):
    monkeypatch.setenv("LCE_MEMORY_LIMIT", str(4 * 2**30))
    error = case_error(valve_case(mesh={"refinement": 6}))  # 32 * 8^5 hexahedra: ~30 M dofs
    assert error.key == "mesh.refinement" and "GiB" in str(error)
    assert load_case(valve_case(mesh={"refinement": 2})).mesh.refinement == 2


def test_a_geo_case_is_checked_without_meshing():
    case = load_case({"scene": "mesh", "geometry": {"mesh": str(MESHES / "two_layer_tet.geo")},
                      "materials": {"lower": {}, "upper": {}},
                      "boundaries": {"ends": "clamp"}})
    assert case.geometry.mesh_path.suffix == ".geo"
    error = case_error({"scene": "mesh", "geometry": {"mesh": str(MESHES / "two_layer_tet.geo")},
                        "materials": {"lower": {}, "upper": {}},
                        "boundaries": {"interface": "clamp"}})
    assert error.key == "boundaries.interface" and "an interface inside the mesh" in str(error)


# ---------------------------------------------------------------- lce init mesh, lce check


def test_init_mesh_is_a_valid_case_next_to_its_mesh(tmp_path):
    result = invoke("init", "mesh")
    assert result.exit_code == 0 and result.stdout.startswith("# lce case: mesh")
    assert result.stdout == case_template("mesh")
    case_file = tmp_path / "mesh.yaml"
    case_file.write_text(result.stdout)
    shutil.copy(VALVE, tmp_path / "valve.msh")
    checked = invoke("check", str(case_file))
    assert checked.exit_code == 0, checked.output
    assert checked.stdout.splitlines() == [
        f"{case_file}: ok (scene mesh, model 3d)",
        "  valve.msh: 3D, 32 hexahedron elements; volumes: beam; surfaces: bottom, clamp_left, "
        "clamp_right, side_minus, side_plus, top"]
    case = load_case(case_file)
    assert case.materials["beam"].E == 6e4 and case.materials["beam"].director.vector == [
        0.0, 0.0, 1.0]
    assert {name: b.kind for name, b in case.boundaries.items()} == {
        "clamp_left": "clamp", "clamp_right": "clamp"}
    assert [(w.point[1], w.normal[1], w.surface) for w in case.walls] == [
        (-3.5e-4, 1.0, "side_minus"), (6.5e-4, -1.0, "side_plus")]


def test_init_mesh_without_the_mesh_names_geometry_mesh(tmp_path):
    case_file = tmp_path / "mesh.yaml"
    case_file.write_text(case_template("mesh"))
    assert_user_error(invoke("check", str(case_file)), f"{case_file}: geometry.mesh: ",
                      "mesh file not found", str(tmp_path / "valve.msh"))


def test_the_mesh_template_shows_every_key_with_a_comment():
    template = case_template("mesh")
    data = yaml.safe_load(template)
    for name in MeshCase.model_fields:
        if name in MeshCase.hidden_keys:
            assert f"\n{name}:" not in template
            continue
        assert f"\n{name}:" in template, name
        assert name in data
    for line in template.splitlines():
        if line.startswith("  ") and not line.startswith(("  #", "  -")) and ": " in line:
            if not line.lstrip().startswith(("beam:",)):
                assert " # " in line, line


def test_check_lists_the_regions_of_a_geo_and_of_a_file_with_interfaces(tmp_path):
    case_file = tmp_path / "layers.yaml"
    case_file.write_text(f"scene: mesh\ngeometry: {{mesh: {MESHES / 'two_layer_tet.geo'}}}\n"
                         "materials: {lower: {}, upper: {}}\n")
    result = invoke("check", str(case_file))
    assert result.exit_code == 0, result.output
    assert result.stdout.splitlines()[1] == (
        "  two_layer_tet.geo: 3D, meshed when run; volumes: lower, upper; surfaces: bottom, "
        "ends, top; interfaces: interface")
    result = invoke("check", str(case_file), "--set", f"geometry.mesh={LAYERS}")
    assert "843 tetra elements" in result.stdout


def test_check_refuses_a_misspelt_region_with_the_meshs_regions(tmp_path):
    case_file = tmp_path / "valve.yaml"
    case_file.write_text(f"scene: mesh\ngeometry: {{mesh: {VALVE}, unit: mm}}\n"
                         "materials: {bean: {type: lce}}\n")
    assert_user_error(invoke("check", str(case_file)), f"{case_file}: materials.bean: ",
                      "no volume region 'bean' in valve.msh (did you mean 'beam'?); its "
                      "volume regions: beam")
