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
    convert,
    quantity_kind,
)

SCENE_TITLES = {
    "cuboid": "a free LCE cube heated uniformly: stretches vs temperature (paper Fig. 1)",
    "microvalve": "a clamped LCE beam buckling in a channel (paper Figs. 2-3)",
    "wrinkling": "a stiff film wrinkling on an LCE substrate (paper Fig. 5)",
    "bilayer": "an LCE plate with a stiff film curling into a saddle or cylinder (paper Fig. 6)",
    "mesh": "your own device from a gmsh/meshio mesh: materials, films, conditions, walls",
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
        magnitude = clean_float(convert(value, kind.si_unit, kind.display_unit))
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
    if scene == "mesh":
        return mesh_case_template()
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
        lines.extend(_entry_lines(name, info, value))
    return "\n".join(lines).rstrip() + "\n"


def _entry_lines(name: str, info: FieldInfo, value: Any, skip: tuple[str, ...] = ()) -> list[str]:
    """A top-level key: a section with one annotated line per key, or one annotated value."""
    lines = []
    if isinstance(value, BaseModel):
        lines.append(_line("", name, "", info.description or ""))
        for key, sub_info in type(value).model_fields.items():
            if key in skip:
                continue
            kind = quantity_kind(sub_info.metadata)
            comment = (sub_info.description or "") + _annotation_notes(sub_info)
            lines.append(_line("  ", key, _render(getattr(value, key), kind), comment))
    else:
        comment = (info.description or "") + _annotation_notes(info)
        lines.append(_line("", name, _render(value, None), comment))
    lines.append("")
    return lines


# The example mesh the mesh template points at: the microvalve's beam of
# cases/mesh_microvalve.geo (tests/data/meshes/valve.geo is a coarse copy): x in [0, 3.9] mm,
# y in [0, 0.3] mm, z in [0, 0.63] mm; volume beam, surfaces clamp_left/right (x = 0, L),
# side_minus/plus (y = 0, b), bottom, top. The walls are the microvalve's channel (gap 0.35 mm).
def _mesh_template_regions() -> list[str]:
    return [
        _line("", "geometry", "", "the mesh file"),
        _line("  ", "mesh", "valve.msh", "your mesh, relative to this file"),
        "  # a gmsh .msh (lce's example: gmsh -3 cases/mesh_microvalve.geo -o valve.msh), any",
        "  # meshio format (.vtu, .xdmf, .med, ...) or the gmsh .geo itself (meshed on reading)",
        _line("  ", "unit", "mm", "length unit of the mesh coordinates "
              "[one of: m | cm | mm | um | nm]"),
        "",
        "# Regions are the mesh's named physical groups (gmsh: Physical Volume(\"beam\") = {1};):",
        "# volume regions (the top dimension) take materials, boundary surfaces (one dimension",
        "# lower) take films, conditions and walls. A mesh without groups has the volume 'all'",
        "# and the surface 'boundary'. `lce check` lists your mesh's regions when a name is wrong.",
        _line("", "materials", "", "volume region -> material; every volume region needs one"),
        "  beam: {type: lce, E: 60 kPa, nu: 0.5, director: [0, 0, 1]}",
        "  # type lce: E, nu, director, alpha, beta, T_NI, convention (missing: the lce section's)",
        "  # type neo_hookean (thermally passive; E, nu required):",
        "  #   {type: neo_hookean, E: 3.25 GPa, nu: 0.32}",
        "  # director: [nx, ny, nz]; {cell_data: n} (per element, from the mesh file);",
        "  #   {pattern: twisted_nematic, axis: z, from: 0, to: 0.1 mm, start: [1, 0, 0],",
        "  #    twist: 90}",
        "  #   {pattern: splay_bend, axis: z, from: 0, to: 0.1 mm, planar: [1, 0, 0]}",
        "  #   {pattern: azimuthal, center: [0, 0, 0], axis: [0, 0, 1]} or {pattern: radial, ...}",
        "",
        _line("", "films", "{}", "boundary surface -> membrane film, e.g."),
        "  # films: {top: {thickness: 986 nm, E: 3.25 GPa, nu: 0.32}}",
        "",
        _line("", "boundaries", "", "boundary surface -> condition"),
        _line("  ", "clamp_left", "clamp", "every displacement component zero"),
        _line("  ", "clamp_right", "clamp", "the other end of the beam"),
        "  # {symmetry: x|y|z}: u along it zero on a mirror plane (the analysis uses the mirror)",
        "  # {roller: x|y|z}: u along it zero; {displacement: [0, null, 0.1 mm]}: prescribed",
        "  # (null = free), ramped with the heating; {pressure: 2 kPa}: follower, ramped likewise",
        "",
        _line("", "walls", "", "rigid planes, penalty contact: the microvalve's channel"),
        "  - {point: [0, -0.35 mm, 0], normal: [0, 1, 0], penalty: auto, surface: side_minus}",
        "  - {point: [0, 0.65 mm, 0], normal: [0, -1, 0], penalty: auto, surface: side_plus}",
        "  # normal: toward the body; penalty: auto or N/m^3; surface: the boundary surface that",
        "  # may touch (default: the whole boundary); walls: [] for none",
        "",
    ]


def mesh_case_template() -> str:
    """The annotated case of scene mesh: the regions part written out (it depends on the
    mesh), the rest generated from the schema like every scene's. It fits the example beam
    (_mesh_template_regions); a test checks it against valve.msh."""
    from lce_cli.config.schema import MeshCase

    fields = MeshCase.model_fields
    lines = [
        f"# lce case: mesh - {SCENE_TITLES['mesh']}",
        f"# Written by `lce init mesh` (lce {__version__}) for the microvalve's beam as a mesh",
        "# (cases/mesh_microvalve.geo); replace the mesh and the region names with yours.",
        "# Plain numbers are SI (m, Pa, N/m^3); strings may carry a unit: '3.9 mm',",
        "# '60kPa', '400 nm'. Temperatures: plain numbers are °C, or strings like '325.65 K'.",
        "# Check: `lce check mesh.yaml`.",
        "",
        _line("", "scene", "mesh", SCENE_FIELD_DESCRIPTION),
        _line("", "model", "3d", (fields["model"].description or "")
              + _annotation_notes(fields["model"])),
        "",
        *_mesh_template_regions(),
    ]
    temperature = fields["temperature"].default_factory()
    lines.extend(_entry_lines("lce", fields["lce"], fields["lce"].default_factory()))
    lines.extend(_entry_lines("temperature", fields["temperature"], temperature,
                              skip=("field",))[:-1])
    lines.append(_line("  ", "field", "uniform", "where the heating acts: uniform (w = 1), "
                       "{linear: z, points: [0, 0.2 mm], rise: [1.0, 0.5]} (w linear in z, "
                       "clipped to [0, 1]) or {point_data: T} (°C per node in the mesh file, "
                       "the field at final); T = reference + w (T_ramp - reference)"))
    lines.append("")
    for name in ("mesh", "analysis", "output"):
        lines.extend(_entry_lines(name, fields[name], fields[name].default_factory()))
    return "\n".join(lines).rstrip() + "\n"
