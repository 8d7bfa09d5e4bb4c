"""Checks across keys of a validated case, and the warnings a valid but suspicious case gets.

Why here and not in the scenes: each of these is a mistake in the input that the solver would
turn into a traceback, a division by zero or a run that silently does nothing (both
temperatures above T_NI, an additive eigen-stretch that passes through zero, more steps than
the step limit allows). The user should hear about it from ``lce check`` in milliseconds,
naming the key, not after building a mesh.

Warnings are for inputs that are legal but probably not what was meant (303.15 read as °C);
they are returned as text and printed by the CLI as ``lce: warning: ...``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from pydantic_core import PydanticCustomError

# A bare temperature number at or above this is far above any LCE's T_NI (~80 °C) and close
# to room temperature in kelvin (273-373 K): most likely kelvin written without a unit.
KELVIN_LOOKING_CELSIUS = 200.0


def _fail(message: str, key: str) -> PydanticCustomError:
    return PydanticCustomError("lce_value", "{message}", {"message": message, "key": key})


def _order_stretch(temperature: float, alpha: float, beta: float, T_NI: float) -> float:
    from lce_cli.material.thermo import order_stretch

    return float(order_stretch(temperature, alpha, beta, T_NI))


def additive_vanishing_temperature(alpha: float, beta: float, T_NI: float, reference: float,
                                   final: float) -> float | None:
    """Where the additive along-director stretch 1 + r(T) - r(T_ref) reaches zero on the way
    from ``reference`` to ``final`` (°C), or None if it stays positive.

    r(T) falls monotonically on heating (to 1 at T_NI), so the stretch is smallest at the
    hottest temperature of the programme; it vanishes where r(T) = r(T_ref) - 1, i.e. at
    T = T_NI (1 - ((r_ref - 2)/beta)^(1/alpha)) by eq. 1 inverted.
    """
    hottest = max(reference, final)
    r_ref = _order_stretch(reference, alpha, beta, T_NI)
    if 1.0 + _order_stretch(hottest, alpha, beta, T_NI) - r_ref > 0.0:
        return None
    reduced = max((r_ref - 2.0) / beta, 0.0) ** (1.0 / alpha)
    return T_NI * (1.0 - reduced)


def _kelvin_hint(*celsius: float) -> str:
    if any(value >= KELVIN_LOOKING_CELSIUS for value in celsius):
        return " (plain numbers are °C; for kelvin write e.g. '303.15 K')"
    return ""


def check_case(case: Any) -> None:
    """Raise a key-naming error for the first cross-key inconsistency of ``case``."""
    lce, temperature = case.lce, case.temperature
    if not lce.T_NI > 0.0:
        raise _fail(f"{lce.T_NI!r} °C: eq. 1, r = 1 + beta (1 - T/T_NI)^alpha, is fitted in °C "
                    "and divides by T_NI; give T_NI > 0 °C (the paper's is 80.5)", "lce.T_NI")
    if temperature.reference >= lce.T_NI and temperature.final >= lce.T_NI:
        raise _fail(f"{temperature.final!r} °C and temperature.reference "
                    f"({temperature.reference!r} °C) are both at or above lce.T_NI "
                    f"({lce.T_NI!r} °C), where eq. 1 is flat (r = 1): nothing would happen; "
                    f"start below T_NI{_kelvin_hint(temperature.reference, temperature.final)}",
                    "temperature.final")
    if temperature.steps > case.analysis.max_steps:
        raise _fail(f"{temperature.steps} steps exceed analysis.max_steps "
                    f"({case.analysis.max_steps}): the run would stop short of "
                    "temperature.final; lower temperature.steps or raise analysis.max_steps",
                    "temperature.steps")
    if lce.convention == "additive":
        vanishing = additive_vanishing_temperature(lce.alpha, lce.beta, lce.T_NI,
                                                   temperature.reference, temperature.final)
        if vanishing is not None:
            raise _fail(
                f"'additive': the stretch along the director, 1 + r(T) - r(T_ref), reaches zero "
                f"at {vanishing:.4g} °C, before temperature.final ({temperature.final:.4g} °C), "
                f"with beta = {lce.beta:g}; use convention: multiplicative (always positive), a "
                "smaller lce.beta or a lower temperature.final", "lce.convention")
    for name, material in (getattr(case, "materials", None) or {}).items():
        _check_material_curve(name, material, lce, temperature)
    film = getattr(case, "film", None)
    substrate = getattr(case, "substrate", None)
    if case.scene == "wrinkling" and substrate is not None and not substrate.ratio > 1.0:
        raise _fail(f"{substrate.ratio!r}: H/h <= 1 makes the film at least as thick as its "
                    "substrate; wrinkling is a thin stiff film on a thicker substrate: give "
                    "H/h > 1 (the paper's is 100)", "substrate.ratio")
    if case.scene == "bilayer" and film is not None:
        thickness = case.geometry.thickness
        if not film.thickness < thickness:
            raise _fail(f"{film.thickness!r} m is not thinner than the LCE plate "
                        f"(geometry.thickness {thickness!r} m); the film is a thin layer on the "
                        "plate", "film.thickness")


def _check_material_curve(name: str, material: Any, lce: Any, temperature: Any) -> None:
    """Scene mesh: an lce material with its own eq. 1 curve gets the checks of the lce
    section's (T_NI > 0, an additive stretch that stays positive)."""
    if material.type != "lce":
        return

    def own(key: str) -> Any:
        value = getattr(material, key)
        return getattr(lce, key) if value is None else value

    T_NI = own("T_NI")
    if not T_NI > 0.0:
        raise _fail(f"{T_NI!r} °C: eq. 1 divides by T_NI; give T_NI > 0 °C",
                    f"materials.{name}.T_NI")
    if own("convention") == "additive":
        vanishing = additive_vanishing_temperature(own("alpha"), own("beta"), T_NI,
                                                   temperature.reference, temperature.final)
        if vanishing is not None:
            raise _fail(
                f"'additive': the stretch along the director, 1 + r(T) - r(T_ref), reaches zero "
                f"at {vanishing:.4g} °C, before temperature.final ({temperature.final:.4g} °C); "
                "use convention: multiplicative, a smaller beta or a lower temperature.final",
                f"materials.{name}.convention")


def _bare_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(
        value)


def case_warnings(raw: Mapping[str, Any], case: Any) -> list[str]:
    """Legal but suspicious input: kelvin-looking °C numbers, T_NI below the reference."""
    warnings = []
    sections = {"temperature": ("reference", "final"), "lce": ("T_NI",)}
    for section, keys in sections.items():
        given = raw.get(section)
        if not isinstance(given, Mapping):
            continue
        for key in keys:
            value = given.get(key)
            if _bare_number(value) and value >= KELVIN_LOOKING_CELSIUS:
                warnings.append(
                    f"{section}.{key}: {value!r} is read as °C (plain numbers are °C); if you "
                    f"meant kelvin write '{value} K' (= {value - 273.15:.4g} °C)")
    temperature, lce = case.temperature, case.lce
    if lce.T_NI < temperature.reference:
        warnings.append(
            f"lce.T_NI: {lce.T_NI:.4g} °C is below temperature.reference "
            f"({temperature.reference:.4g} °C): the LCE starts isotropic (r = 1) and only "
            "cooling below T_NI changes it")
    elif temperature.final > lce.T_NI:
        warnings.append(
            f"temperature.final: {temperature.final:.4g} °C is above lce.T_NI "
            f"({lce.T_NI:.4g} °C): eq. 1 gives r = 1 there, nothing changes past T_NI, and the "
            f"path ends at {lce.T_NI:.4g} °C (T_final in the summary)")
    return warnings
