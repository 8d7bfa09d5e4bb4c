"""The unit table that spares case files pint's import agrees with pint, entry by entry.

Expected values come from pint itself (the route the table replaces), so a wrong factor,
offset or dimension in the table fails here."""

from __future__ import annotations

import math

import pytest
from pydantic_core import PydanticCustomError

from lce_cli.config import units
from lce_cli.config.units import (
    COMMON_UNITS,
    HIGH_PRESSURE,
    LENGTH,
    PRESSURE,
    STIFFNESS_PER_VOLUME,
    TEMPERATURE,
    TEMPERATURE_DIFFERENCE,
    THIN_LENGTH,
    clean_float,
    convert,
    parse_quantity,
    registry,
)

KINDS = [LENGTH, THIN_LENGTH, PRESSURE, HIGH_PRESSURE, STIFFNESS_PER_VOLUME, TEMPERATURE,
         TEMPERATURE_DIFFERENCE]


def by_pint(number: float, unit: str, kind) -> float | None:
    """pint's reading of ``number unit`` in the kind's SI unit (None: other dimension)."""
    ureg = registry()
    quantity = ureg.Quantity(number, unit)
    if quantity.dimensionality != ureg.Unit(kind.si_unit).dimensionality:
        return None
    return clean_float(float(quantity.to(kind.si_unit).magnitude))


@pytest.mark.parametrize("unit", sorted(COMMON_UNITS))
@pytest.mark.parametrize("kind", KINDS, ids=lambda k: f"{k.name}:{k.si_unit}")
@pytest.mark.parametrize("number", [52.4, 1e-3, 0.0, -12.5])
def test_table_matches_pint(unit, kind, number):
    if unit == "delta_degC" and kind is TEMPERATURE:
        # pint cannot turn a difference into a temperature: a clear refusal, not its error
        with pytest.raises(PydanticCustomError, match="temperature difference, not a"):
            parse_quantity(f"{number} {unit}", kind)
        return
    if kind is TEMPERATURE_DIFFERENCE and unit in ("degC", "°C", "celsius"):
        pint_unit = "delta_degC"  # the parser reads offset units as differences here
    else:
        pint_unit = unit
    expected = by_pint(number, pint_unit, kind)
    if expected is None:
        with pytest.raises(PydanticCustomError, match="has units of"):
            parse_quantity(f"{number} {unit}", kind)
        return
    got = parse_quantity(f"{number} {unit}", kind)
    assert math.isclose(got, expected, rel_tol=1e-12, abs_tol=1e-12), (got, expected)


def test_wrong_dimension_message_names_both(monkeypatch):
    with pytest.raises(PydanticCustomError) as error:
        parse_quantity("60 kPa", LENGTH)
    assert "has units of pressure, expected a length" in str(error.value)


def test_units_outside_the_table_still_go_to_pint():
    assert math.isclose(parse_quantity("0.39 cm", LENGTH), 3.9e-3)
    assert math.isclose(parse_quantity("1 inch", LENGTH), 0.0254)
    assert math.isclose(parse_quantity("60 kN/m^2", PRESSURE), 6e4)
    assert math.isclose(parse_quantity("300 K", TEMPERATURE), 26.85)
    assert math.isclose(parse_quantity("77 degF", TEMPERATURE), 25.0)


def test_convert_matches_pint():
    ureg = registry()
    for unit, to in [("m", "mm"), ("Pa", "kPa"), ("Pa", "GPa"), ("m", "nm"), ("N/m^3", "N/m^3"),
                     ("m", "inch")]:
        expected = float(ureg.Quantity(1.0, unit).to(to).magnitude)
        assert math.isclose(convert(1.0, unit, to), expected, rel_tol=1e-12)


def test_the_old_name_ureg_still_works():
    from lce_cli.config import ureg

    assert ureg is units.ureg is registry()
    assert ureg.Quantity(1, "mm").to("m").magnitude == pytest.approx(1e-3)
