"""``lce init SCENE``: an annotated case file showing every key with its default and unit.

The template is generated from the schema (field descriptions, units, allowed values) and the
scene defaults, never written by hand, so it cannot drift from what ``load_case`` accepts; a
unit test loads every scene's template back.
"""

from __future__ import annotations

import typing
from typing import Any, Literal

from pydantic import BaseModel
from pydantic.fields import FieldInfo

from lce_cli import __version__
from lce_cli.config.errors import CaseError
from lce_cli.config.loader import load_case, show, suggest
from lce_cli.config.schema import SCENES, NoContact
from lce_cli.config.units import (
    TEMPERATURE,
    TEMPERATURE_DIFFERENCE,
    QuantityKind,
    clean_float,
    quantity_kind,
    ureg,
)

SCENE_TITLES = {
    "cuboid": "a free LCE cube heated uniformly: stretches vs temperature (paper Fig. 1)",
    "microvalve": "a clamped LCE beam buckling in a channel (paper Figs. 2-3)",
    "wrinkling": "a stiff film wrinkling on an LCE substrate (paper Fig. 5)",
    "bilayer": "an LCE plate with a stiff film curling into a saddle or cylinder (paper Fig. 6)",
}

_COMMENT_COLUMN = 34
SCENE_FIELD_DESCRIPTION = "which problem to set up"


def _number(value: float | int) -> str:
    """A number YAML reads back as a number (PyYAML needs '1.0e-09', not '1e-09')."""
    if isinstance(value, bool) or isinstance(value, int):
        return str(value).lower()
    if value.is_integer() and abs(value) < 1e15:
        return str(int(value)) if abs(value) < 1e6 else f"{value:.1e}"
    text = f"{value:.12g}"
    if "e" in text and "." not in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}.0e{exponent}"
    return text


def _render(value: Any, kind: QuantityKind | None) -> str:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        if kind is None or kind in (TEMPERATURE, TEMPERATURE_DIFFERENCE):
            return _number(value)
        magnitude = clean_float(float(ureg.Quantity(value, kind.si_unit).to(kind.display_unit).m))
        return f"{_number(magnitude)} {kind.display_unit}"
    if isinstance(value, list):
        return "[" + ", ".join(_render(item, None) for item in value) + "]"
    if isinstance(value, str):
        return value
    return show(value)


def _annotation_notes(info: FieldInfo) -> str:
    kind = quantity_kind(info.metadata)
    notes = []
    if kind is TEMPERATURE:
        notes.append("°C, or e.g. '325.65 K'")
    elif kind is TEMPERATURE_DIFFERENCE:
        notes.append("°C (= K)")
    elif kind is not None:
        notes.append(f"{kind.name}; bare number = {kind.si_unit}")
    if info.description == SCENE_FIELD_DESCRIPTION:
        notes.append(f"one of: {' | '.join(SCENES)}")
    elif typing.get_origin(info.annotation) is Literal:
        choices = " | ".join(str(choice) for choice in typing.get_args(info.annotation))
        notes.append(f"one of: {choices}")
    return f" [{'; '.join(notes)}]" if notes else ""


def _line(indent: str, key: str, value: str, comment: str) -> str:
    text = f"{indent}{key}: {value}" if value else f"{indent}{key}:"
    return f"{text.ljust(_COMMENT_COLUMN - 1)} # {comment}"


def case_template(scene: str) -> str:
    """An annotated YAML case for ``scene`` with every key, its unit and default as comments."""
    if scene not in SCENES:
        raise CaseError(
            f"{show(scene)} is not a scene;{suggest(scene, SCENES)} "
            f"choose one of: {', '.join(SCENES)}",
            key="scene",
        )
    case = load_case({"scene": scene})
    lines = [
        f"# lce case: {scene} - {SCENE_TITLES[scene]}",
        f"# Written by `lce init {scene}` (lce {__version__}); every key shows its default.",
        "# Plain numbers are SI (m, Pa, N/m^3); strings may carry a unit: '3.9 mm', '60kPa',",
        "# '400 nm'. Temperatures: plain numbers are °C, or strings like '52.4 degC', '325.65 K'.",
        f"# Delete what you keep at its default. Check: `lce check {scene}.yaml`.",
        "",
    ]
    fields = type(case).model_fields
    for name, info in fields.items():
        value = getattr(case, name)
        if value is None or isinstance(value, NoContact):
            continue  # nothing to set: the scene has no such part
        if isinstance(value, BaseModel):
            lines.append(_line("", name, "", info.description or ""))
            for key, sub_info in type(value).model_fields.items():
                kind = quantity_kind(sub_info.metadata)
                comment = (sub_info.description or "") + _annotation_notes(sub_info)
                lines.append(_line("  ", key, _render(getattr(value, key), kind), comment))
        else:
            comment = (info.description or "") + _annotation_notes(info)
            lines.append(_line("", name, _render(value, None), comment))
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"
