"""Physical quantities in case files: numbers are SI, strings carry their unit.

Case files are written in the paper's units ("3.9 mm", "60 kPa", "400 nm", "52.4 degC"); the
numerical core sees only SI floats (metres, pascals) and temperatures in °C, because the paper's
thermoelastic fit r(T) is written in °C. The conversion happens once, here, in pydantic
``BeforeValidator`` functions, so that a wrong unit is reported with the key it was given for.

The units case files use (metre and pascal with their usual prefixes, degC and K, N/m^3) are
read from a table (:data:`COMMON_UNITS`); any other unit goes to pint.  Why: importing pint
and building its ``UnitRegistry`` takes 0.6 s, more than half of a plane-stress run's
start-up, for units no built-in case uses; the table's entries are tested against pint.
The registry (``ureg``) is built on first use and shared: pint quantities from different
registries cannot be combined.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import lru_cache
from typing import Annotated, Any

from pydantic import BeforeValidator
from pydantic_core import PydanticCustomError


@lru_cache(maxsize=1)
def registry() -> Any:
    """The one pint ``UnitRegistry`` (built on first use)."""
    import pint

    return pint.UnitRegistry()


def __getattr__(name: str) -> Any:
    if name == "ureg":  # the module's old public name, kept working
        return registry()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


# A number, then (with or without a space) the unit. Splitting ourselves rather than letting pint
# parse "52.4 degC" as 52.4 * degC avoids pint's ambiguous-offset-unit error for temperatures.
_QUANTITY_PATTERN = re.compile(
    r"^\s*(?P<number>[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(?P<unit>.*?)\s*$"
)

# Offset temperature units read as differences when a temperature *difference* is expected.
_DELTA_TEMPERATURE_UNITS = {
    "degc": "delta_degC",
    "°c": "delta_degC",
    "celsius": "delta_degC",
    "degree_celsius": "delta_degC",
    "degf": "delta_degF",
    "°f": "delta_degF",
    "fahrenheit": "delta_degF",
    "degree_fahrenheit": "delta_degF",
}

ABSOLUTE_ZERO_CELSIUS = -273.15


@dataclass(frozen=True)
class QuantityKind:
    """What a field measures: its name in messages, its SI unit and the unit shown in templates."""

    name: str
    si_unit: str
    display_unit: str
    example: str

    @property
    def dimensionality(self) -> Any:
        return registry().Unit(self.si_unit).dimensionality


LENGTH = QuantityKind("length", "m", "mm", "1 mm")
THIN_LENGTH = QuantityKind("length", "m", "nm", "400 nm")
PRESSURE = QuantityKind("pressure", "Pa", "kPa", "60 kPa")
HIGH_PRESSURE = QuantityKind("pressure", "Pa", "GPa", "3.25 GPa")
STIFFNESS_PER_VOLUME = QuantityKind("stiffness per volume", "N/m^3", "N/m^3", "1e12 N/m^3")
TEMPERATURE = QuantityKind("temperature", "degC", "degC", "52.4 degC")
TEMPERATURE_DIFFERENCE = QuantityKind("temperature difference", "K", "K", "0.01 K")

_NAMED_DIMENSIONS = {
    "length": "m",
    "pressure": "Pa",
    "temperature": "K",
    "force": "N",
    "area": "m^2",
    "volume": "m^3",
    "mass": "kg",
    "time": "s",
    "stiffness per volume": "N/m^3",
    "force per length": "N/m",
}


# unit text -> (dimension name as in _NAMED_DIMENSIONS, factor to SI, offset): SI value =
# number * factor + offset (temperatures in K).  Exact spellings, as pint reads them.
_PREFIXED = {"": 1.0, "k": 1e3, "M": 1e6, "G": 1e9, "c": 1e-2, "m": 1e-3, "u": 1e-6,
             "µ": 1e-6, "μ": 1e-6, "n": 1e-9}
COMMON_UNITS: dict[str, tuple[str, float, float]] = {
    **{f"{prefix}m": ("length", factor, 0.0) for prefix, factor in _PREFIXED.items()
       if prefix not in ("k", "M", "G")},
    **{f"{prefix}Pa": ("pressure", factor, 0.0) for prefix, factor in _PREFIXED.items()
       if prefix in ("", "k", "M", "G")},
    "K": ("temperature", 1.0, 0.0),
    "kelvin": ("temperature", 1.0, 0.0),
    "degC": ("temperature", 1.0, 273.15),
    "°C": ("temperature", 1.0, 273.15),
    "celsius": ("temperature", 1.0, 273.15),
    "delta_degC": ("temperature", 1.0, 0.0),
    "N/m^3": ("stiffness per volume", 1.0, 0.0),
    "N/m**3": ("stiffness per volume", 1.0, 0.0),
}
# a kind's SI unit as (dimension name, offset of the SI value: degC is K - 273.15)
_SI_OF_KIND = {"m": ("length", 0.0), "Pa": ("pressure", 0.0), "degC": ("temperature", 273.15),
               "K": ("temperature", 0.0), "N/m^3": ("stiffness per volume", 0.0)}


def _from_table(number: float, unit_text: str, kind: QuantityKind) -> float | str | None:
    """``number unit_text`` in ``kind.si_unit`` by the table: the value, the dimension name
    found if it is another kind's, or None where the table does not know the unit (or the
    kind's unit)."""
    entry, target = COMMON_UNITS.get(unit_text), _SI_OF_KIND.get(kind.si_unit)
    if entry is None or target is None or (unit_text == "delta_degC"
                                           and kind is not TEMPERATURE_DIFFERENCE):
        return None
    dimension, factor, offset = entry
    if dimension != target[0]:
        return dimension
    return number * factor + (offset - target[1])


def convert(value: float, unit: str, to: str) -> float:
    """``value`` in ``unit`` expressed in ``to`` (by the table where it knows both as units
    of one dimension without offset, else by pint)."""
    source, target = COMMON_UNITS.get(unit), COMMON_UNITS.get(to)
    if source and target and source[0] == target[0] and source[2] == target[2] == 0.0:
        return value * source[1] / target[1]
    return float(registry().Quantity(value, unit).to(to).magnitude)


def describe_dimension(dimensionality: Any) -> str:
    """A plain-words name for a pint dimensionality ("length", "pressure", ...)."""
    if not dimensionality:
        return "no unit (a plain number)"
    for name, unit in _NAMED_DIMENSIONS.items():
        if registry().Unit(unit).dimensionality == dimensionality:
            return name
    return str(dimensionality)


def _article(name: str) -> str:
    return "an" if name[:1].lower() in "aeiou" else "a"


def _fail(message: str) -> PydanticCustomError:
    return PydanticCustomError("lce_value", "{message}", {"message": message})


def clean_float(value: float) -> float:
    """Round away unit-conversion noise (400 nm -> 4e-07, not 4.0000000000000003e-07)."""
    if value == 0 or not math.isfinite(value):
        return value
    return float(f"{value:.12g}")


def looks_like_quantity(text: str) -> bool:
    """Whether ``text`` starts like a number with an optional unit ("60kPa", "-1 mm")."""
    return _QUANTITY_PATTERN.match(text) is not None


def parse_quantity(value: Any, kind: QuantityKind) -> float:
    """``value`` (SI number or string with a unit) as a float in ``kind.si_unit``.

    Raises ``PydanticCustomError`` (so pydantic attaches the key path) for a value that is not a
    quantity or has the wrong dimension.
    """
    expected = f"expected {_article(kind.name)} {kind.name} (e.g. '{kind.example}')"
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise _fail(f"{value!r} is not a quantity; {expected}")
    if isinstance(value, (int, float)):
        number = float(value)
        if not math.isfinite(number):
            raise _fail(f"{value!r} is not a finite number (YAML reads .nan, .inf and numbers "
                        f"beyond 1.8e308 such as 1e400 as NaN or infinity); {expected}")
        return number
    match = _QUANTITY_PATTERN.match(value)
    if match is None:
        raise _fail(f"{value!r} is not a number with a unit; {expected}")
    number = float(match["number"])
    if not math.isfinite(number):
        raise _fail(f"{value!r}: {match['number']} is beyond the largest number (1.8e308); "
                    f"{expected}")
    unit_text = match["unit"]
    if not unit_text:
        return number
    if kind is TEMPERATURE_DIFFERENCE:
        unit_text = _DELTA_TEMPERATURE_UNITS.get(unit_text.lower(), unit_text)
    known = _from_table(number, unit_text, kind)
    if isinstance(known, str):
        raise _fail(f"{value!r} has units of {known}, {expected}")
    if known is not None:
        if not math.isfinite(known):
            raise _fail(f"{value!r} is beyond the largest number (1.8e308) in "
                        f"{kind.si_unit}; {expected}")
        return clean_float(known)
    try:
        quantity = registry().Quantity(number, unit_text)
    except Exception:  # pint raises several unrelated types for unknown or malformed units
        raise _fail(f"{value!r}: unknown unit {unit_text!r}; {expected}") from None
    if quantity.dimensionality != kind.dimensionality:
        found = describe_dimension(quantity.dimensionality)
        raise _fail(f"{value!r} has units of {found}, {expected}")
    from pint.errors import DimensionalityError  # pint is loaded: the registry made quantity

    try:
        converted = float(quantity.to(kind.si_unit).magnitude)
    except DimensionalityError:  # same dimension, yet no conversion: delta_degC -> degC
        raise _fail(f"{value!r} is a temperature difference, not a temperature; {expected}"
                    ) from None
    if not math.isfinite(converted):
        raise _fail(f"{value!r} is beyond the largest number (1.8e308) in "
                    f"{kind.si_unit}; {expected}")
    return clean_float(converted)


def parse_positive_quantity(value: Any, kind: QuantityKind) -> float:
    """Like ``parse_quantity``, for sizes and moduli, where zero or negative is meaningless."""
    number = parse_quantity(value, kind)
    if not number > 0:
        raise _fail(f"{value!r} is not allowed; a {kind.name} here must be > 0")
    return number


# Below a nanometre (a few bond lengths; an LCE's network mesh is several nm) continuum
# elasticity means nothing, and the mesh coordinates fall to the size of absolute tolerances.
SMALLEST_LENGTH = 1e-9


def parse_length(value: Any, kind: QuantityKind) -> float:
    """A positive length of at least 1 nm."""
    number = parse_positive_quantity(value, kind)
    if number < SMALLEST_LENGTH:
        raise _fail(f"{value!r} is below 1 nm, where a continuum model does not apply; "
                    f"give e.g. '{kind.example}'")
    return number


def _quantity_validator(kind: QuantityKind, *, positive: bool) -> BeforeValidator:
    if kind in (LENGTH, THIN_LENGTH) and positive:
        return BeforeValidator(lambda value: parse_length(value, kind))
    if positive:
        return BeforeValidator(lambda value: parse_positive_quantity(value, kind))
    return BeforeValidator(lambda value: parse_quantity(value, kind))


def _temperature_validator(value: Any) -> float:
    celsius = parse_quantity(value, TEMPERATURE)
    if celsius < ABSOLUTE_ZERO_CELSIUS:
        raise _fail(f"{value!r} is below absolute zero (numbers are °C; write '300 K' for kelvin)")
    return celsius


# Annotated float types: the metadata after the validator lets case_template show the unit.
Length = Annotated[float, _quantity_validator(LENGTH, positive=True), LENGTH]
ThinLength = Annotated[float, _quantity_validator(THIN_LENGTH, positive=True), THIN_LENGTH]
Pressure = Annotated[float, _quantity_validator(PRESSURE, positive=True), PRESSURE]
HighPressure = Annotated[float, _quantity_validator(HIGH_PRESSURE, positive=True), HIGH_PRESSURE]
StiffnessPerVolume = Annotated[
    float, _quantity_validator(STIFFNESS_PER_VOLUME, positive=True), STIFFNESS_PER_VOLUME
]
Temperature = Annotated[float, BeforeValidator(_temperature_validator), TEMPERATURE]
# A signed length: a coordinate (a point, a pattern's ``from``); zero is a value, not a mistake.
Coordinate = Annotated[float, _quantity_validator(LENGTH, positive=False), LENGTH]
TemperatureDifference = Annotated[
    float,
    _quantity_validator(TEMPERATURE_DIFFERENCE, positive=True),
    TEMPERATURE_DIFFERENCE,
]


def quantity_kind(metadata: list[Any]) -> QuantityKind | None:
    """The ``QuantityKind`` recorded in a field's metadata, if it is a physical quantity."""
    for item in metadata:
        if isinstance(item, QuantityKind):
            return item
    return None
