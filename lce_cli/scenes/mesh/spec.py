"""The mesh scene's own description of a device, independent of the case schema.

Why a separate spec: the scene works on plain data (a mesh with named regions, a material per
volume, a condition per surface, films, walls, a temperature field), so it can be built from a
case file (:func:`spec_from_case`, the one adapter that reads the schema's ``MeshCase``) or
directly from a scikit-fem mesh in Python and in the tests.  Everything is in SI units: metres,
pascals, degrees Celsius.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

AXES = "xyz"
CONDITIONS = ("clamp", "symmetry", "roller", "displacement", "pressure")
# the conditions that hold the body (a body with none of them gets a 3-2-1 support)
SUPPORTING = ("clamp", "symmetry", "roller", "displacement")


@dataclass
class MeshRegions:
    """A mesh with named regions (the shape of ``lce_cli.mesh_input.MeshInput``): ``volumes``
    region -> element indices, ``surfaces`` region -> boundary facet indices (scikit-fem's
    facet numbering), ``cell_data`` / ``point_data`` name -> array (per element / vertex)."""

    mesh: Any
    volumes: dict[str, np.ndarray]
    surfaces: dict[str, np.ndarray]
    cell_data: dict[str, np.ndarray] = field(default_factory=dict)
    point_data: dict[str, np.ndarray] = field(default_factory=dict)
    source: Path | None = None


@dataclass
class MaterialSpec:
    """One volume region's material.  ``kind`` 'lce' (the eigen-stretch of eq. 1 along
    ``director``, with its own curve where alpha/beta/T_NI/convention are given, else the
    case's ``lce:`` curve) or 'neo_hookean' (thermally passive)."""

    region: str
    kind: str
    E: float
    nu: float
    director: Any = None  # [nx, ny, nz] or a pattern dict ({pattern: ...} / {cell_data: ...})
    alpha: float | None = None
    beta: float | None = None
    T_NI: float | None = None
    convention: str | None = None

    @property
    def constant_director(self) -> np.ndarray | None:
        """The unit director if it is one vector, else None (a field)."""
        if self.director is None or isinstance(self.director, dict):
            return None
        n = np.asarray(self.director, dtype=float)
        return n / np.linalg.norm(n)


@dataclass
class BoundarySpec:
    """One surface region's condition: clamp (u = 0), symmetry (a mirror plane normal to
    ``axis``: u_axis = 0 and the parity classes), roller (u_axis = 0), displacement (the
    components of ``values`` ramped with s, None = free) or pressure (a follower pressure,
    ramped with s, positive compressing the face)."""

    region: str
    kind: str
    axis: int | None = None
    values: tuple[float | None, ...] | None = None
    pressure: float = 0.0


@dataclass
class FilmSpec:
    """A membrane film on a surface region (thickness, E, nu of the film)."""

    region: str
    thickness: float
    E: float
    nu: float


@dataclass
class WallSpec:
    """A rigid plane through ``point`` with ``normal`` pointing into the body; ``surface``
    the region that may touch it (None: every boundary facet)."""

    point: tuple[float, ...]
    normal: tuple[float, ...]
    penalty: float | str = "auto"
    surface: str | None = None


@dataclass
class TemperatureField:
    """T(X, s) = T_ref + w(X) (T_ramp(s) - T_ref).  ``kind`` uniform (w = 1), linear (w linear
    in coordinate ``axis`` from ``rise[0]`` at ``points[0]`` to ``rise[1]`` at ``points[1]``,
    clipped to [0, 1]) or point_data (per-vertex temperatures ``name`` at T_final).  ``raw``
    keeps the case's own value for the field functions."""

    kind: str = "uniform"
    axis: int | None = None
    points: tuple[float, float] | None = None
    rise: tuple[float, float] | None = None
    name: str | None = None
    raw: Any = None

    @property
    def uniform(self) -> bool:
        return self.kind == "uniform"


@dataclass
class MeshSceneSpec:
    """Everything the scene builds from (plus the case's lce/temperature/analysis sections)."""

    regions: MeshRegions
    kinematics: str = "3d"
    materials: dict[str, MaterialSpec] = field(default_factory=dict)
    boundaries: list[BoundarySpec] = field(default_factory=list)
    films: list[FilmSpec] = field(default_factory=list)
    walls: list[WallSpec] = field(default_factory=list)
    temperature_field: TemperatureField = field(default_factory=TemperatureField)
    # where the mesh came from (None: built in Python), to read it at another refinement
    mesh_file: Path | None = None
    unit_scale: float = 1.0
    refinement: int = 1

    @property
    def supported(self) -> bool:
        """Does any boundary hold the body (else the scene adds a 3-2-1 support)?"""
        return any(b.kind in SUPPORTING for b in self.boundaries)

    def boundaries_of(self, kind: str) -> list[BoundarySpec]:
        return [b for b in self.boundaries if b.kind == kind]


# ----------------------------------------------------------------------------- validation
def _error(message: str, key: str):
    from lce_cli.config import CaseError

    return CaseError(message, key=key)


def _listing(names) -> str:
    names = sorted(names)
    return ", ".join(names) if names else "(none)"


def validate(spec: MeshSceneSpec) -> None:
    """Every named region exists, every volume has a material, the conditions fit the model;
    a CaseError names the key and lists what the mesh has."""
    regions, dim = spec.regions, spec.regions.mesh.dim()
    volumes, surfaces = set(regions.volumes), set(regions.surfaces)
    for name in spec.materials:
        if name not in volumes:
            raise _error(f"{name!r} is not a volume region of the mesh; it has:"
                         f" {_listing(volumes)}", key=f"materials.{name}")
    missing = [v for v in regions.volumes if v not in spec.materials]
    if missing:
        raise _error(f"the volume region(s) {', '.join(map(repr, missing))} have no material;"
                     f" give each of {_listing(volumes)} a material", key="materials")
    for material in spec.materials.values():
        key = f"materials.{material.region}"
        if material.kind not in ("lce", "neo_hookean"):
            raise _error(f"type {material.kind!r} is not a material; allowed: lce,"
                         " neo_hookean", key=f"{key}.type")
        if not (material.E > 0 and math.isfinite(material.E)):
            raise _error(f"E = {material.E!r} must be a positive modulus", key=f"{key}.E")
        if not -1.0 < material.nu <= 0.5:
            raise _error(f"nu = {material.nu!r} must lie in -1 < nu <= 0.5", key=f"{key}.nu")
        if spec.kinematics == "plane_stress" and material.nu < 0.5:
            raise _error(f"nu = {material.nu!r}: plane_stress is for incompressible"
                         " materials; allowed: 0.5", key=f"{key}.nu")
        n = material.constant_director
        if material.kind == "lce" and n is not None and dim == 2 and 1e-12 < abs(n[2]) < 1 - 1e-12:
            raise _error(f"{list(material.director)}: a 2D model needs the director in the x-y"
                         " plane or along z", key=f"{key}.director")
    for boundary in spec.boundaries:
        key = f"boundaries.{boundary.region}"
        if boundary.region not in surfaces:
            raise _error(f"{boundary.region!r} is not a surface region of the mesh; it has:"
                         f" {_listing(surfaces)}", key=key)
        if boundary.kind not in CONDITIONS:
            raise _error(f"{boundary.kind!r} is not a condition; allowed: clamp, symmetry,"
                         " roller, displacement, pressure", key=key)
        if boundary.kind in ("symmetry", "roller") and not (
                boundary.axis is not None and 0 <= boundary.axis < dim):
            raise _error(f"axis {boundary.axis!r} is not an axis of this {dim}D model; allowed:"
                         f" {', '.join(AXES[:dim])}", key=f"{key}.{boundary.kind}")
        if boundary.kind == "displacement":
            values = boundary.values or ()
            if len(values) not in (dim, 3) or (len(values) == 3 and dim == 2
                                                and values[2] not in (None, 0.0)):
                raise _error(f"{list(values)}: give {dim} components (null = free)",
                             key=f"{key}.displacement")
        if boundary.kind == "pressure" and not math.isfinite(boundary.pressure):
            raise _error(f"{boundary.pressure!r} is not a pressure", key=f"{key}.pressure")
    for film in spec.films:
        if film.region not in surfaces:
            raise _error(f"{film.region!r} is not a surface region of the mesh; it has:"
                         f" {_listing(surfaces)}", key=f"films.{film.region}")
        if dim != 3:
            raise _error("films are membranes on surfaces of a 3D mesh; this model is 2D",
                         key=f"films.{film.region}")
        if not (film.thickness > 0 and film.E > 0 and -1.0 < film.nu < 0.5):
            raise _error(f"thickness {film.thickness!r}, E {film.E!r}, nu {film.nu!r}: need a"
                         " positive thickness and modulus and -1 < nu < 0.5",
                         key=f"films.{film.region}")
    for index, wall in enumerate(spec.walls):
        key = f"walls[{index}]"
        if wall.surface is not None and wall.surface not in surfaces:
            raise _error(f"{wall.surface!r} is not a surface region of the mesh; it has:"
                         f" {_listing(surfaces)}", key=f"{key}.surface")
        normal = np.asarray(wall.normal, dtype=float)
        if normal.size not in (dim, 3) or not np.linalg.norm(normal[:dim]) > 0 or (
                normal.size == 3 and dim == 2 and abs(normal[2]) > 0):
            raise _error(f"{list(wall.normal)}: a wall normal must be a nonzero {dim}D"
                         " direction (into the body)", key=f"{key}.normal")
    field_spec = spec.temperature_field
    if field_spec.kind == "point_data" and field_spec.name not in regions.point_data:
        raise _error(f"{field_spec.name!r} is not point data of the mesh; it has:"
                     f" {_listing(regions.point_data)}", key="temperature.field.point_data")
    if field_spec.kind == "linear" and not (field_spec.axis is not None
                                            and 0 <= field_spec.axis < dim):
        raise _error(f"axis {field_spec.axis!r} is not an axis of this {dim}D model",
                     key="temperature.field.linear")


# ----------------------------------------------------------------------------- the adapter
def _get(obj, name: str, default=None):
    """An attribute of a schema object or a key of a dict (the adapter reads both)."""
    if obj is None:
        return default
    if isinstance(obj, dict):
        return obj.get(name, default)
    return getattr(obj, name, default)


def _axis(value, key: str) -> int:
    if isinstance(value, int) and not isinstance(value, bool):
        return value
    if isinstance(value, str) and value.lower() in AXES:
        return AXES.index(value.lower())
    raise _error(f"{value!r} is not an axis; allowed: x, y, z", key=key)


def _dump(value):
    """Plain data (dicts, lists, floats) of a schema value, for patterns and fields."""
    if hasattr(value, "model_dump"):
        return value.model_dump()
    return value


def boundary_from_case(name: str, condition) -> BoundarySpec:
    """``clamp`` | {symmetry: axis} | {roller: axis} | {displacement: [..]} | {pressure: p}."""
    key = f"boundaries.{name}"
    if isinstance(condition, str):
        if condition != "clamp":
            raise _error(f"{condition!r} is not a condition; allowed: clamp, {{symmetry: axis}},"
                         " {roller: axis}, {displacement: [...]}, {pressure: p}", key=key)
        return BoundarySpec(name, "clamp")
    kind = _get(condition, "kind")
    if kind is not None:  # the schema's normalised Boundary (kind, axis, displacement, pressure)
        if kind in ("symmetry", "roller"):
            return BoundarySpec(name, kind, axis=_axis(_get(condition, "axis"),
                                                       f"{key}.{kind}"))
        if kind == "displacement":
            return BoundarySpec(name, kind, values=_displacement_values(condition))
        if kind == "pressure":
            return BoundarySpec(name, kind, pressure=float(_get(condition, "pressure")))
        return BoundarySpec(name, str(kind))
    data = _dump(condition)
    if isinstance(data, dict) and len(data) == 1:  # the case file's short forms
        ((kind, argument),) = data.items()
        if kind in ("symmetry", "roller"):
            return BoundarySpec(name, kind, axis=_axis(argument, f"{key}.{kind}"))
        if kind == "displacement":
            return BoundarySpec(name, kind, values=tuple(
                None if v is None else float(v) for v in argument))
        if kind == "pressure":
            return BoundarySpec(name, kind, pressure=float(argument))
    raise _error(f"{condition!r} is not a condition; allowed: clamp, {{symmetry: axis}},"
                 " {roller: axis}, {displacement: [...]}, {pressure: p}", key=key)


def director_from_case(director, default) -> list[float] | dict:
    """A constant director as a list, a pattern as its dict (the case file's keys, with
    ``pattern``); None: the ``lce`` section's director."""
    if director is None:
        return [float(c) for c in default]
    if _get(director, "pattern") == "constant":
        return [float(c) for c in _get(director, "vector")]
    if isinstance(director, (list, tuple)):
        return [float(c) for c in director]
    data = director.model_dump(by_alias=True) if hasattr(director, "model_dump") else dict(
        director)
    if "from_" in data:
        data["from"] = data.pop("from_")
    return data


def _displacement_values(condition) -> tuple | None:
    """The raw displacement list keeps its nulls (a dump drops None-valued keys only)."""
    raw = _get(condition, "displacement")
    return None if raw is None else tuple(None if v is None else float(v) for v in raw)


def temperature_field_from_case(value) -> TemperatureField:
    if value is None or value == "uniform":
        return TemperatureField("uniform", raw=value)
    kind = _get(value, "kind")
    if kind is not None:  # the schema's normalised TemperatureField
        if kind == "linear":
            return TemperatureField("linear", axis=_axis(_get(value, "axis"),
                                                         "temperature.field.linear"),
                                    points=tuple(float(p) for p in _get(value, "points")),
                                    rise=tuple(float(r) for r in _get(value, "rise")),
                                    raw=value)
        if kind == "point_data":
            return TemperatureField("point_data", name=str(_get(value, "point_data")),
                                    raw=value)
        return TemperatureField("uniform", raw=value)
    data = _dump(value)
    if isinstance(data, dict):
        if data.get("linear") is not None:
            points = tuple(float(p) for p in data["points"])
            rise = tuple(float(r) for r in data.get("rise", (0.0, 1.0)))
            return TemperatureField("linear", axis=_axis(data["linear"],
                                                         "temperature.field.linear"),
                                    points=points, rise=rise, raw=data)
        if data.get("point_data") is not None:
            return TemperatureField("point_data", name=str(data["point_data"]), raw=data)
        if data.get("kind") == "uniform":
            return TemperatureField("uniform", raw=data)
    raise _error(f"{value!r}: allowed: uniform, {{linear: axis, points: [...], rise: [...]}},"
                 " {point_data: name}", key="temperature.field")


def spec_from_case(case, regions: MeshRegions | None = None) -> MeshSceneSpec:
    """The scene's spec from a ``MeshCase`` (contract of issue 11: geometry.mesh_path,
    geometry.unit_scale, materials, films, boundaries, walls, temperature.field,
    mesh.refinement).  ``regions``: an already read mesh (else ``read_mesh``)."""
    geometry = case.geometry
    mesh_file = Path(geometry.mesh_path) if _get(geometry, "mesh_path") else None
    unit_scale = float(_get(geometry, "unit_scale", 1.0))
    refinement = int(case.mesh.refinement)
    if regions is None:
        from lce_cli.mesh_input import read_mesh

        regions = read_mesh(mesh_file, unit_scale=unit_scale, refinement=refinement)
    lce = case.lce
    materials = {}
    for name, material in (_get(case, "materials") or {}).items():
        kind = _get(material, "type", "lce")
        materials[name] = MaterialSpec(
            region=name, kind=kind,
            E=float(_get(material, "E") if _get(material, "E") is not None else lce.E),
            nu=float(_get(material, "nu") if _get(material, "nu") is not None else lce.nu),
            director=director_from_case(_get(material, "director"), lce.director)
            if kind == "lce" else None,
            alpha=_get(material, "alpha"), beta=_get(material, "beta"),
            T_NI=_get(material, "T_NI"), convention=_get(material, "convention"))
    boundaries = [boundary_from_case(name, condition)
                  for name, condition in (_get(case, "boundaries") or {}).items()]
    films = [FilmSpec(name, float(_get(f, "thickness")), float(_get(f, "E")),
                      float(_get(f, "nu")))
             for name, f in (_get(case, "films") or {}).items()]
    walls = [WallSpec(tuple(float(c) for c in _get(w, "point")),
                      tuple(float(c) for c in _get(w, "normal")),
                      _get(w, "penalty", "auto"), _get(w, "surface"))
             for w in (_get(case, "walls") or [])]
    spec = MeshSceneSpec(regions, case.model, materials, boundaries, films, walls,
                         temperature_field_from_case(_get(case.temperature, "field")),
                         mesh_file, unit_scale, refinement)
    validate(spec)
    return spec
