"""Case configuration: units, schema errors, overrides, scene defaults, templates."""

from __future__ import annotations

import math

import pytest
import yaml
from pydantic import BaseModel

from lce_cli.config import SCENES, Case, CaseError, case_template, load_case, parse_overrides
from lce_cli.config.schema import BilayerCase, MicrovalveCase, NoContact, WrinklingCase

VALVE = {"scene": "microvalve"}
# scenes with a built-in geometry (scene mesh needs a file: tests/cli/test_mesh_case_cli.py)
BUILT_IN = tuple(scene for scene in SCENES if scene != "mesh")


def case_error(source, overrides=None) -> str:
    with pytest.raises(CaseError) as info:
        load_case(source, overrides)
    return str(info.value)


# ---------------------------------------------------------------- units


@pytest.mark.parametrize(
    ("key", "text", "si"),
    [
        ("geometry.length", "3.9 mm", 3.9e-3),
        ("geometry.length", "3.9mm", 3.9e-3),
        ("geometry.width", "400 nm", 4e-7),
        ("geometry.width", "300um", 3e-4),
        ("geometry.height", 0.00063, 6.3e-4),
        ("geometry.height", "6.3e-4", 6.3e-4),
        ("lce.E", "60kPa", 6e4),
        ("lce.E", "0.24 MPa", 2.4e5),
        ("lce.E", 60000, 6e4),
        ("contact.penalty", "1e12 N/m^3", 1e12),
        ("contact.penalty", "1 MPa/mm", 1e9),
    ],
)
def test_quantities_are_converted_to_si(key, text, si):
    case = load_case(VALVE, {key: text})
    section, name = key.split(".")
    assert getattr(getattr(case, section), name) == pytest.approx(si, rel=1e-12)


def test_conversion_noise_is_rounded_away():
    assert load_case(VALVE, {"geometry.width": "400 nm"}).geometry.width == 4e-7


@pytest.mark.parametrize(
    ("text", "celsius"),
    [(52.4, 52.4), ("52.4 degC", 52.4), ("52.4degC", 52.4), ("325.65 K", 52.5), ("60", 60.0)],
)
def test_temperatures_are_celsius_and_kelvin_is_converted(text, celsius):
    case = load_case(VALVE, {"temperature.reference": text})
    assert case.temperature.reference == pytest.approx(celsius, abs=1e-12)


def test_temperature_difference_accepts_kelvin_and_degc():
    assert load_case(VALVE, ["analysis.critical_tolerance=0.02 K"]).analysis.critical_tolerance == (
        pytest.approx(0.02)
    )
    case = load_case(VALVE, ["analysis.critical_tolerance=0.05 degC"])
    assert case.analysis.critical_tolerance == pytest.approx(0.05)


def test_wrong_dimension_names_key_value_and_expected_kind():
    message = case_error({**VALVE, "lce": {"E": "3 mm"}})
    assert message == "lce.E: '3 mm' has units of length, expected a pressure (e.g. '60 kPa')"


@pytest.mark.parametrize(
    ("key", "value", "fragment"),
    [
        ("lce.E", "sixty kPa", "'sixty kPa' is not a number with a unit"),
        ("lce.E", "60 kPaa", "unknown unit 'kPaa'"),
        ("geometry.length", "3 kPa", "has units of pressure, expected a length"),
        ("temperature.final", "80 mm", "has units of length, expected a temperature"),
        ("temperature.reference", -300, "below absolute zero"),
    ],
)
def test_unparsable_or_wrong_quantities(key, value, fragment):
    message = case_error(VALVE, {key: value})
    assert message.startswith(f"{key}: ")
    assert fragment in message


# ---------------------------------------------------------------- schema errors


def test_unknown_key_suggests_the_close_one_and_lists_allowed():
    message = case_error({**VALVE, "lce": {"Ee": "60 kPa"}})
    assert message.startswith("lce.Ee: unknown key;")
    assert "did you mean 'E'?" in message
    assert "alpha, beta, T_NI, E, nu, director, convention" in message


def test_unknown_key_suggestion_ignores_case():
    assert "did you mean 'T_NI'?" in case_error({**VALVE, "lce": {"t_ni": 80}})


def test_unknown_top_level_key():
    message = case_error({**VALVE, "temprature": {}})
    assert message.startswith("temprature: unknown key; did you mean 'temperature'?")
    assert "allowed at the top level" in message


@pytest.mark.parametrize("value", ["-1 mm", 0, "0 mm", -0.001])
def test_sizes_must_be_positive(value):
    message = case_error({**VALVE, "geometry": {"length": value}})
    assert message.startswith("geometry.length: ")
    assert "must be > 0" in message


def test_zero_length_director():
    message = case_error({**VALVE, "lce": {"director": [0, 0, 0]}})
    assert message.startswith("lce.director: [0, 0, 0] has zero length")


@pytest.mark.parametrize("director", [[0, 1], "z", [1, "a", 0], [True, 0, 0]])
def test_director_needs_three_numbers(director):
    message = case_error({**VALVE, "lce": {"director": director}})
    assert message.startswith("lce.director: ")
    assert "three numbers" in message


def test_director_is_normalised():
    director = load_case(VALVE, ["lce.director=[3, 4, 0]"]).lce.director
    assert director == pytest.approx([0.6, 0.8, 0.0])
    assert math.isclose(sum(c * c for c in director), 1.0)


def test_final_temperature_must_differ_from_reference():
    message = case_error(VALVE, {"temperature.final": 52.4})
    assert message.startswith("temperature.final: 52.4 °C equals temperature.reference")


def test_final_temperature_equal_after_kelvin_conversion():
    assert case_error(VALVE, {"temperature.final": "325.55 K"}).startswith("temperature.final:")


def test_final_temperature_may_exceed_transition():
    assert load_case(VALVE, {"temperature.final": 95}).temperature.final == 95


@pytest.mark.parametrize("key", ["lce.alpha", "lce.beta"])
@pytest.mark.parametrize("value", [0, -0.26])
def test_curve_parameters_must_be_positive(key, value):
    message = case_error(VALVE, {key: value})
    assert message.startswith(f"{key}: {value} is not valid: input should be greater than 0")


@pytest.mark.parametrize("nu", [0.6, -1, -1.5])
def test_lce_poisson_ratio_range(nu):
    message = case_error(VALVE, {"lce.nu": nu})
    assert message == f"lce.nu: {float(nu)!r} is outside the allowed range -1 < nu <= 0.5"


def test_lce_poisson_ratio_accepts_half_and_film_does_not():
    assert load_case(VALVE, {"lce.nu": 0.5}).lce.nu == 0.5
    message = case_error({"scene": "wrinkling"}, {"film.nu": 0.5})
    assert message == "film.nu: 0.5 is outside the allowed range -1 < nu < 0.5"


def test_unknown_scene_lists_scenes():
    message = case_error({"scene": "microvalv"})
    assert message == (
        "scene: 'microvalv' is not a scene; did you mean 'microvalve'? "
        "choose one of: cuboid, microvalve, wrinkling, bilayer, mesh"
    )


def test_missing_scene():
    assert case_error({}).startswith("scene: required key is missing; choose one of: cuboid")


@pytest.mark.parametrize(
    ("scene", "model", "allowed"),
    [
        ("microvalve", "plane_strain", "3d, plane_stress, generalized_plane_strain"),
        ("wrinkling", "3d", "plane_strain, generalized_plane_strain"),
        ("bilayer", "plane_stress", "3d"),
        ("cuboid", "generalized_plane_strain", "3d, plane_strain, plane_stress"),
    ],
)
def test_model_must_suit_the_scene(scene, model, allowed):
    message = case_error({"scene": scene, "model": model})
    assert message.startswith(f"model: '{model}' is not available for scene '{scene}';")
    assert message.endswith(f"choose one of: {allowed}")


@pytest.mark.parametrize(
    ("key", "value", "allowed"),
    [
        ("lce.convention", "multiplictive", "multiplicative, additive"),
        ("contact.walls", "three", "both, one"),
        ("mesh.element", "linear", "quadratic"),
        ("analysis.method", "newton", "load_control, arclength"),
        ("analysis.branch", 2, "1, -1"),
        ("clamp", "pinned", "full, free_height"),
    ],
)
def test_bad_enum_values_list_the_choices(key, value, allowed):
    message = case_error(VALVE, {key: value})
    assert message.startswith(f"{key}: {value!r} is not allowed;")
    assert message.endswith(f"choose one of: {allowed}")


def test_bad_output_field_names_its_index():
    message = case_error(VALVE, {"output.fields": ["displacement", "strain"]})
    assert message == (
        "output.fields[1]: 'strain' is not allowed; choose one of: displacement, pressure, stress"
    )


def test_enum_suggestion():
    message = case_error(VALVE, {"lce.convention": "multiplictive"})
    assert "did you mean 'multiplicative'?" in message


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("temperature.steps", 0),
        ("temperature.steps", "many"),
        ("mesh.refinement", 0),
        ("mesh.grading", 0.5),
        ("analysis.rtol", 0),
        ("analysis.imperfection", -1e-3),
        ("substrate.ratio", 0),
    ],
)
def test_out_of_range_numbers_name_key_and_value(key, value):
    scene = {"scene": "wrinkling"} if key.startswith("substrate") else VALVE
    message = case_error(scene, {key: value})
    assert message.startswith(f"{key}: {value!r} is not valid: input should be")


def test_penalty_auto_or_positive_stiffness():
    assert load_case(VALVE).contact.penalty == "auto"
    assert "choose 'auto' or a stiffness per volume" in case_error(VALVE, {"contact.penalty": "a"})
    assert "must be > 0" in case_error(VALVE, {"contact.penalty": "-1 N/m^3"})
    assert "has units of pressure" in case_error(VALVE, {"contact.penalty": "1 kPa"})


def test_section_given_as_a_scalar():
    message = case_error({**VALVE, "lce": 5})
    assert message.startswith("lce: 5 is not a section; expected a mapping with keys alpha")


@pytest.mark.parametrize(
    ("scene", "section"), [("cuboid", "film"), ("bilayer", "substrate"), ("wrinkling", "clamp")]
)
def test_scene_specific_sections_are_rejected_elsewhere(scene, section):
    value = "full" if section == "clamp" else {}
    message = case_error({"scene": scene, section: value})
    assert message.startswith(f"{section}: not used by scene '{scene}'")


# ---------------------------------------------------------------- files


def test_load_from_yaml_file(tmp_path):
    path = tmp_path / "valve.yaml"
    path.write_text("scene: microvalve\nlce:\n  E: 50 kPa\n")
    case = load_case(path)
    assert isinstance(case, MicrovalveCase)
    assert case.lce.E == 5e4
    assert case.source == path
    assert load_case(str(path)).lce.E == 5e4


def test_errors_from_a_file_name_the_file(tmp_path):
    path = tmp_path / "valve.yaml"
    path.write_text("scene: microvalve\nlce:\n  E: 3 mm\n")
    assert case_error(path).startswith(f"{path}: lce.E: '3 mm' has units of length")


def test_missing_file():
    message = case_error("no/such/case.yaml")
    assert message.startswith("no/such/case.yaml: case file not found")


def test_yaml_syntax_error_gives_the_line(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("scene: microvalve\nlce:\n  E: 60 kPa\n   nu: 0.5\n")
    message = case_error(path)
    assert message.startswith(f"{path}: YAML syntax error at line 4")


def test_duplicate_yaml_keys_are_errors(tmp_path):
    path = tmp_path / "twice.yaml"
    path.write_text("scene: microvalve\nlce:\n  E: 60 kPa\n  E: 70 kPa\n")
    assert "duplicate key 'E'" in case_error(path)
    assert "line 4" in case_error(path)


@pytest.mark.parametrize(
    ("text", "fragment"),
    [("- 1\n- 2\n", "got list"), ("", "is empty"), ("microvalve\n", "got str")],
)
def test_top_level_must_be_a_mapping(tmp_path, text, fragment):
    path = tmp_path / "case.yaml"
    path.write_text(text)
    message = case_error(path)
    assert message.startswith(f"{path}: ")
    assert fragment in message


# ---------------------------------------------------------------- overrides


def test_overrides_are_yaml_parsed_and_deep_merged():
    source = {"scene": "microvalve", "lce": {"E": "50 kPa", "beta": 0.4}}
    case = load_case(
        source,
        ["lce.director=[1,0,0]", "temperature.final=70", "contact.enabled=false", "lce.E=70kPa"],
    )
    assert case.lce.director == [1.0, 0.0, 0.0]
    assert case.lce.beta == 0.4  # untouched sibling survives the merge
    assert case.lce.E == 7e4
    assert case.temperature.final == 70.0
    assert case.temperature.reference == 52.4
    assert case.contact.enabled is False
    assert source["lce"]["E"] == "50 kPa"  # the caller's dict is not modified


def test_overrides_as_nested_or_dotted_dict():
    case = load_case(VALVE, {"geometry": {"width": "0.4 mm"}, "mesh.refinement": 3})
    assert case.geometry.width == pytest.approx(4e-4)
    assert case.geometry.length == pytest.approx(3.9e-3)
    assert case.mesh.refinement == 3


def test_override_can_change_the_scene():
    case = load_case(VALVE, ["scene=bilayer"])
    assert isinstance(case, BilayerCase)
    assert case.film.thickness == pytest.approx(986e-9)


def test_parse_overrides():
    assert parse_overrides(["a.b=1", "a.c=[1, 2]", "d=x y"]) == {
        "a": {"b": 1, "c": [1, 2]},
        "d": "x y",
    }
    assert parse_overrides(None) == {}


@pytest.mark.parametrize("text", ["lce.E", "=3", "lce..E=3"])
def test_malformed_set(text):
    message = case_error(VALVE, [text])
    assert "--set" in message
    assert "key.path=value" in message or "is not a key path" in message


def test_set_into_a_value_is_an_error():
    message = case_error(VALVE, ["lce=3", "lce.E=4"])
    assert message == "--set 'lce.E=4': lce is a value (3), not a section"


def test_bad_override_value_names_the_key():
    assert case_error(VALVE, ["lce.E=3 mm"]).startswith("lce.E: '3 mm' has units of length")


# ---------------------------------------------------------------- scene defaults


def test_microvalve_defaults():
    case = load_case(VALVE)
    assert case.lce.E == 6e4
    assert case.lce.nu == 0.5
    assert case.lce.director == [0.0, 0.0, 1.0]
    assert case.lce.convention == "multiplicative"
    assert (case.temperature.reference, case.temperature.final) == (52.4, 80.5)
    assert (case.geometry.length, case.geometry.width, case.geometry.height) == pytest.approx(
        (3.9e-3, 0.3e-3, 0.63e-3)
    )
    assert case.contact.enabled is True
    assert case.contact.gap == pytest.approx(0.35e-3)
    assert case.clamp == "full"
    assert case.model == "3d"
    assert case.film is None and case.substrate is None


def test_cuboid_defaults():
    case = load_case({"scene": "cuboid"})
    assert (case.temperature.reference, case.temperature.final) == (30.0, 80.5)
    assert case.geometry.size == pytest.approx(1e-3)
    assert case.contact.enabled is False
    assert case.clamp is None


def test_wrinkling_defaults():
    case = load_case({"scene": "wrinkling"})
    assert isinstance(case, WrinklingCase)
    assert case.model == "plane_strain"
    assert case.lce.E == pytest.approx(2.4e5)
    assert case.lce.director == [1.0, 0.0, 0.0]
    assert (case.temperature.reference, case.temperature.final) == (30.0, 40.0)
    assert case.film.thickness == pytest.approx(400e-9)
    assert case.film.E == pytest.approx(3.25e9)
    assert case.film.nu == 0.32
    assert case.substrate.ratio == 100
    assert case.geometry.cell_wavelengths == 1


def test_bilayer_defaults():
    case = load_case({"scene": "bilayer"})
    assert case.lce.E == pytest.approx(2.4e5)
    assert case.lce.director == [1.0, 0.0, 0.0]
    assert (case.temperature.reference, case.temperature.final) == (30.0, 80.0)
    assert case.film.thickness == pytest.approx(986e-9)
    assert case.geometry.thickness == pytest.approx(0.36e-3)


def test_user_values_win_over_scene_defaults():
    case = load_case({"scene": "wrinkling", "film": {"thickness": "100 nm"}, "lce": {"E": 1e5}})
    assert case.film.thickness == pytest.approx(1e-7)
    assert case.film.E == pytest.approx(3.25e9)  # the rest of the film still defaulted
    assert case.lce.E == 1e5


def test_common_defaults():
    case = load_case(VALVE)
    assert case.temperature.steps == 20
    assert case.mesh.refinement == 2 and case.mesh.element == "quadratic"  # microvalve default
    assert case.mesh.grading == 4.0  # the microvalve grades toward its clamps by default
    analysis = case.analysis
    assert analysis.method == "load_control"
    assert analysis.max_newton_iterations == 25
    assert (analysis.rtol, analysis.atol) == (1e-9, 1e-12)
    assert (analysis.max_steps, analysis.min_step) == (500, 1e-6)
    assert analysis.stability is True
    assert analysis.imperfection == 2.5e-3
    assert analysis.branch == 1
    assert analysis.critical_tolerance == 0.01
    assert case.output.fields == ["displacement", "pressure", "stress"]
    assert case.output.plots is True and case.output.xdmf is True


# ---------------------------------------------------------------- resolved dict and templates


@pytest.mark.parametrize("scene", BUILT_IN)
def test_model_dump_is_si_and_loads_back(scene):
    case = load_case({"scene": scene})
    dumped = case.model_dump()
    assert isinstance(case, Case)
    assert isinstance(dumped["lce"]["E"], float)
    assert load_case(dumped).model_dump() == dumped
    resolved = case.resolved()
    assert yaml.safe_load(yaml.safe_dump(resolved)) == resolved


@pytest.mark.parametrize("scene", BUILT_IN)
def test_template_round_trips(scene):
    template = case_template(scene)
    assert (
        load_case(yaml.safe_load(template)).model_dump() == load_case({"scene": scene}).model_dump()
    )


@pytest.mark.parametrize("scene", BUILT_IN)
def test_template_shows_every_key_with_a_comment(scene):
    template = case_template(scene)
    case = load_case({"scene": scene})
    for name, value in case:
        if value is None or isinstance(value, NoContact):  # nothing the user could set
            assert f"\n{name}:" not in template
            continue
        assert f"\n{name}:" in template
        if isinstance(value, BaseModel):
            for key in type(value).model_fields:
                line = next(line for line in template.splitlines() if line.startswith(f"  {key}:"))
                assert " # " in line


def test_template_shows_units():
    template = case_template("microvalve")
    assert "E: 60 kPa" in template
    assert "length: 3.9 mm" in template
    assert "film:" not in template
    assert "thickness: 400 nm" in case_template("wrinkling")


def test_template_for_unknown_scene():
    with pytest.raises(CaseError, match="did you mean 'bilayer'"):
        case_template("bilayr")


# ---------------------------------------------------------------- issue 14: inputs that crashed


def test_exponent_floats_are_numbers_as_in_yaml_1_2(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("scene: cuboid\nlce: {director: [1e-3, 0, 1], E: 6e4}\n")
    case = load_case(path)
    assert case.lce.E == 6e4
    expected = [1e-3 / math.hypot(1e-3, 1.0), 0.0, 1.0 / math.hypot(1e-3, 1.0)]
    assert case.lce.director == pytest.approx(expected, rel=1e-15)


@pytest.mark.parametrize("value", ["1e400", ".inf", "-.inf", ".nan", "'1e400 Pa'"])
def test_non_finite_moduli_are_refused(value):
    message = case_error({"scene": "cuboid"}, [f"lce.E={value}"])
    assert message.startswith("lce.E: ") and ("finite" in message or "largest" in message)


@pytest.mark.parametrize("key", ["lce.alpha", "lce.beta", "analysis.rtol", "lce.nu"])
def test_non_finite_plain_numbers_are_refused(key):
    assert "not a finite number" in case_error({"scene": "cuboid"}, [f"{key}=.nan"])


def test_nan_director_is_not_called_zero_length():
    message = case_error({"scene": "cuboid"}, ["lce.director=[.nan, 0, 1]"])
    assert "not a finite number" in message and "zero length" not in message


def test_tiny_and_huge_directors_are_directions():
    assert load_case({"scene": "cuboid"}, ["lce.director=[1e-200, 0, 0]"]).lce.director == [
        1.0, 0.0, 0.0]
    assert load_case({"scene": "cuboid"}, ["lce.director=[0, 1e300, 1e300]"]).lce.director == (
        pytest.approx([0.0, 2**-0.5, 2**-0.5], rel=1e-15))


@pytest.mark.parametrize("scene", ["cuboid", "wrinkling", "bilayer"])
@pytest.mark.parametrize("contact", [{"enabled": True}, {"gap": "1 mm"}])
def test_contact_is_refused_where_there_are_no_walls(scene, contact):
    message = case_error({"scene": scene, "contact": contact})
    assert message.startswith("contact.") and "remove the contact section" in message


def test_contact_disabled_is_accepted_without_walls():
    assert load_case({"scene": "cuboid", "contact": {"enabled": False}}).contact.enabled is False


def test_steps_above_the_step_limit_are_refused():
    message = case_error({"scene": "cuboid"}, ["temperature.steps=5000"])
    assert message.startswith("temperature.steps: 5000") and "analysis.max_steps (500)" in message
    assert load_case({"scene": "cuboid"}, ["temperature.steps=500"]).temperature.steps == 500


def test_additive_stretch_through_zero_is_refused_naming_the_temperature():
    from lce_cli.material.thermo import order_stretch

    alpha, beta, T_NI, reference = 0.26, 5.0, 80.5, 30.0
    message = case_error({"scene": "cuboid"}, ["lce.convention=additive", f"lce.beta={beta}"])
    assert message.startswith("lce.convention: ")
    vanishing = float(message.split("reaches zero at ")[1].split(" °C")[0])
    # at the reported temperature the along-director stretch 1 + r(T) - r(T_ref) is ~0
    stretch = 1.0 + order_stretch(vanishing, alpha, beta, T_NI) - order_stretch(
        reference, alpha, beta, T_NI)
    slope = beta * alpha / T_NI * (1 - vanishing / T_NI) ** (alpha - 1)
    assert abs(stretch) <= slope * 0.01  # within the 4 digits printed
    # the same beta is fine multiplicatively, and a cooling programme is fine additively
    load_case({"scene": "cuboid"}, [f"lce.beta={beta}"])
    load_case({"scene": "cuboid"}, ["lce.convention=additive", f"lce.beta={beta}",
                                    "temperature.final=10"])


def test_additive_stretch_that_stays_positive_is_accepted():
    case = load_case({"scene": "microvalve"}, ["lce.convention=additive"])
    assert case.lce.convention == "additive"


def test_temperatures_both_above_transition_do_nothing_and_are_refused():
    message = case_error({"scene": "cuboid"}, ["temperature.reference=303.15"])
    assert message.startswith("temperature.final: ") and "kelvin" in message
    assert "nothing would happen" in case_error({"scene": "cuboid"}, ["lce.T_NI=20"])


def test_kelvin_looking_numbers_and_low_transition_warn():
    case = load_case({"scene": "cuboid"}, ["temperature.final=353.15"])
    assert any("temperature.final" in w and "'353.15 K'" in w for w in case.warnings)
    assert not load_case({"scene": "cuboid"}, ["temperature.final='353.15 K'"]).warnings
    cooling = load_case({"scene": "cuboid"}, ["lce.T_NI=20", "temperature.final=10"])
    assert any(w.startswith("lce.T_NI: ") for w in cooling.warnings)
    assert not load_case({"scene": "cuboid"}).warnings


@pytest.mark.parametrize("overrides", [["substrate.ratio=1"], ["substrate.ratio=0.5"]])
def test_wrinkling_film_thicker_than_substrate(overrides):
    assert case_error({"scene": "wrinkling"}, overrides).startswith("substrate.ratio: ")


def test_bilayer_film_thicker_than_plate():
    assert case_error({"scene": "bilayer"}, ["film.thickness=1mm"]).startswith("film.thickness: ")


def test_transition_temperature_must_be_positive_celsius():
    assert case_error({"scene": "cuboid"}, ["lce.T_NI=0"]).startswith("lce.T_NI: ")


def test_alias_bomb_is_refused(tmp_path):
    lines = ["scene: cuboid", "a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 12)]
    path = tmp_path / "bomb.yaml"
    path.write_text("\n".join(lines) + "\n")
    assert "alias" in case_error(path)


def test_deep_nesting_and_huge_integers_are_refused(tmp_path):
    deep = tmp_path / "deep.yaml"
    deep.write_text("scene: cuboid\nlce: " + "[" * 5000 + "]" * 5000 + "\n")
    assert case_error(deep).startswith(str(deep))
    huge = tmp_path / "huge.yaml"
    huge.write_text("scene: cuboid\nmesh: {refinement: " + "9" * 5000 + "}\n")
    assert case_error(huge).startswith(str(huge))


def test_non_utf8_and_binary_files(tmp_path):
    latin = tmp_path / "latin.yaml"
    latin.write_bytes("scene: cuboid\n# température\n".encode("latin-1"))
    assert "not a UTF-8 text file" in case_error(latin)
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(bytes(range(256)))
    assert case_error(binary).startswith(str(binary))


def test_unhashable_yaml_key(tmp_path):
    path = tmp_path / "key.yaml"
    path.write_text("scene: cuboid\n? [1, 2]\n: 3\n")
    assert "key" in case_error(path)


# ---------------------------------------------------------------- mesh-size estimate


def test_the_estimate_counts_the_unknowns_build_makes():
    """Unknowns from the scenes' divisions() against the problem the scene really builds."""
    from lce_cli.config.resources import estimate
    from lce_cli.scenes import get_scene

    for source in ({"scene": "cuboid"}, {"scene": "microvalve", "model": "plane_stress",
                                         "mesh": {"refinement": 1}}):
        case = load_case(source)
        scene = get_scene(case.scene).build(case)
        full = scene.problem.assembler.size  # every dof of the mesh, before constraints
        assert estimate(case).unknowns == pytest.approx(full, rel=0.35)
        assert estimate(case).unknowns >= scene.problem.size


def test_a_mesh_that_cannot_fit_is_refused_naming_estimate_and_limit(monkeypatch):
    from lce_cli.config import resources

    message = case_error({"scene": "microvalve"}, ["mesh.refinement=1000"])
    assert message.startswith("mesh.refinement: 1000: an estimated ")
    assert "GiB" in message and "this machine has" in message
    case = load_case({"scene": "microvalve"})
    needed = resources.estimate(case).memory_bytes
    monkeypatch.setenv(resources.MEMORY_LIMIT_ENV, str(needed * 0.9))
    assert case_error({"scene": "microvalve"}).startswith("mesh.refinement: 2: ")
    monkeypatch.setenv(resources.MEMORY_LIMIT_ENV, str(needed * 1.1))
    assert load_case({"scene": "microvalve"}).mesh.refinement == 2


def test_a_long_run_warns(monkeypatch):
    from lce_cli.config import resources

    monkeypatch.setenv(resources.MEMORY_LIMIT_ENV, str(1e15))
    case = load_case({"scene": "microvalve"}, ["mesh.refinement=12"])
    assert any(w.startswith("mesh.refinement: 12 gives an estimated") for w in case.warnings)
    assert not load_case({"scene": "microvalve"}).warnings


@pytest.mark.parametrize("value", ["1e-12", "0.5 nm", "1e-10 m"])
def test_lengths_below_a_nanometre_are_refused(value):
    assert "below 1 nm" in case_error({"scene": "cuboid"}, [f"geometry.size={value}"])


def test_final_above_T_NI_warns_that_the_path_ends_at_T_NI():
    from lce_cli.config import load_case

    case = load_case("cases/microvalve.yaml", ["temperature.final=90"])
    assert any("temperature.final" in w and "ends at 80.5" in w for w in case.warnings)
    assert not any("temperature.final" in w
                   for w in load_case("cases/microvalve.yaml").warnings)


def test_mesh_refinement_1_counts_the_refined_mesh_of_its_error_estimate(monkeypatch):
    """At mesh.refinement 1 the run also solves the uniformly refined mesh (its critical
    point, for T_critical_error_estimate): the estimate and the warning must count it."""
    from lce_cli.config import resources

    monkeypatch.setenv(resources.MEMORY_LIMIT_ENV, str(1e15))
    # the warning threshold below the estimate (about 4 min since the LDL^T calibration):
    # what the warning says is tested, not where the threshold lies
    monkeypatch.setattr(resources, "WARN_SECONDS", 60.0)
    case = load_case("cases/mesh_microvalve_tet.yaml", ["mesh.refinement=1"])
    found = resources.estimate(case)
    assert found.companion_unknowns == int(found.unknowns * 2**3)
    assert found.companion_unknowns <= resources.ERROR_ESTIMATE_MAX_UNKNOWNS
    n_ref, t_ref = resources.FACTOR_SECONDS_3D
    companion_seconds = (t_ref * (found.companion_unknowns / n_ref) ** 1.5
                         * resources.ERROR_ESTIMATE_FACTORIZATIONS)
    assert found.seconds > companion_seconds  # the refined mesh's search is counted
    assert any("T_critical_error_estimate solves the refined mesh" in w for w in case.warnings)
    # refinement 2 estimates from the file at refinement 1: nothing larger than the run mesh
    assert resources.estimate(load_case("cases/mesh_microvalve_tet.yaml")).companion_unknowns == 0
