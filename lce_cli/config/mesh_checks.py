"""Scene mesh: does the case fit its mesh file? Checked once the schema has validated the case.

Why after validation and not in the schema: these checks read a file (the mesh), and the
schema stays a pure function of the case's data (sweeps build models from it to look keys
up). ``load_case`` calls ``check_mesh_case`` for scene mesh, so ``lce check`` and ``lce run``
refuse a case naming a region the mesh does not have before anything is built: exit 2, the
key, and the regions the mesh has.
"""

from __future__ import annotations

from typing import Any

from lce_cli.config.errors import CaseError
from lce_cli.config.loader import show, suggest

AXES = ("x", "y", "z")
PLANE_MODELS = ("plane_strain", "plane_stress", "generalized_plane_strain")
# w = (T - T_ref)/(T_final - T_ref) may leave [0, 1] by this much (round-off in the file)
WEIGHT_TOLERANCE = 1e-9


def _listing(names: list[str]) -> str:
    return ", ".join(names) if names else "none"


def check_mesh_case(case: Any) -> None:
    """Raise ``CaseError`` (with the key) for the first way ``case`` does not fit its mesh."""
    from lce_cli.mesh_input import MeshReadError, describe_mesh

    path = case.geometry.mesh_path
    try:
        mesh = describe_mesh(path)
    except MeshReadError as error:
        raise CaseError(str(error), key="geometry.mesh") from None
    except OSError as error:
        raise CaseError(f"cannot read {path}: {error.strerror or error}",
                        key="geometry.mesh") from None
    name = path.name
    _check_model(case, mesh, name)
    _check_mesh_itself(mesh, name)
    _check_materials(case, mesh, name)
    surfaces = _SurfaceNames(mesh, name)
    for region in case.films:
        surfaces.check(region, f"films.{region}")
    for region, boundary in case.boundaries.items():
        surfaces.check(region, f"boundaries.{region}")
        _check_boundary(boundary, mesh.dimension, f"boundaries.{region}")
    for index, wall in enumerate(case.walls):
        if wall.surface is not None:
            surfaces.check(wall.surface, f"walls[{index}].surface")
        if mesh.dimension == 2 and abs(wall.normal[2]) > 1e-12:
            raise CaseError(f"{show(wall.normal)} leaves the x-y plane of the 2D mesh {name}; "
                            "give a normal [nx, ny, 0]", key=f"walls[{index}].normal")
    for region, material in case.materials.items():
        _check_director(material.director, mesh, name, f"materials.{region}.director")
    _check_temperature_field(case, mesh, name)


def _check_model(case: Any, mesh: Any, name: str) -> None:
    kind = f" ({mesh.element_type})" if mesh.element_type else ""
    if mesh.dimension == 3 and case.model != "3d":
        raise CaseError(f"'{case.model}' is a 2D model, but {name} is a 3D mesh{kind}; use "
                        "model: 3d (or a triangle/quadrilateral mesh in the x-y plane)",
                        key="model")
    if mesh.dimension == 2 and case.model == "3d":
        raise CaseError(f"'3d' needs a tetrahedral or hexahedral mesh, but {name} is a 2D "
                        f"mesh{kind}; choose one of: {', '.join(PLANE_MODELS)}", key="model")


def _check_mesh_itself(mesh: Any, name: str) -> None:
    for first, second in mesh.overlapping_volumes:
        raise CaseError(f"{name}: the volume regions '{first}' and '{second}' share elements; "
                        "each element takes one material: make the physical groups disjoint",
                        key="geometry.mesh")
    if mesh.unassigned_elements:
        raise CaseError(f"{name}: {mesh.unassigned_elements} of its {mesh.elements} elements "
                        "are in no volume region (physical group); put them in one (gmsh "
                        "saves only grouped elements unless Mesh.SaveAll = 1)",
                        key="geometry.mesh")


def _check_materials(case: Any, mesh: Any, name: str) -> None:
    volumes = mesh.volumes
    for region in case.materials:
        if region not in volumes:
            where = "a boundary surface, not a volume; " if region in (
                mesh.surfaces + mesh.interfaces) else ""
            raise CaseError(f"no volume region '{region}' in {name} ({where}"
                            f"{suggest(region, volumes).strip() or 'check the name'}); its "
                            f"volume regions: {_listing(volumes)}", key=f"materials.{region}")
    missing = [region for region in volumes if region not in case.materials]
    if missing:
        example = f"{missing[0]}: {{type: lce, E: 60 kPa, nu: 0.5, director: [0, 0, 1]}}"
        raise CaseError(f"the volume region{'s' if len(missing) > 1 else ''} "
                        f"{', '.join(repr(m) for m in missing)} of {name} "
                        f"{'have' if len(missing) > 1 else 'has'} no material; give one, e.g. "
                        f"materials: {{{example}}} (its volume regions: {_listing(volumes)})",
                        key="materials")


class _SurfaceNames:
    """Checks a surface name against the mesh's boundary surfaces (interfaces refused)."""

    def __init__(self, mesh: Any, name: str) -> None:
        self.mesh, self.name = mesh, name

    def check(self, region: str, key: str) -> None:
        mesh = self.mesh
        if region in mesh.surfaces:
            return
        listing = f"its boundary surfaces: {_listing(mesh.surfaces)}"
        if region in mesh.interfaces:
            raise CaseError(f"'{region}' of {self.name} is an interface inside the mesh "
                            f"(between volumes), not on its boundary; films, conditions and "
                            f"walls act on boundary surfaces; {listing}", key=key)
        where = " (a volume region)" if region in mesh.volumes else ""
        hint = suggest(region, mesh.surfaces)
        raise CaseError(f"no boundary surface '{region}' in {self.name}{where};{hint} "
                        f"{listing}", key=key)


def _check_boundary(boundary: Any, dimension: int, key: str) -> None:
    if boundary.axis is not None and boundary.axis >= dimension:
        raise CaseError(f"{boundary.kind} along {AXES[boundary.axis]}: a 2D mesh has x and y "
                        "only; choose x or y", key=f"{key}.{boundary.kind}")
    if boundary.kind == "displacement":
        given = boundary.displacement
        extra = given[dimension:]
        if len(given) < dimension or any(component is not None for component in extra):
            raise CaseError(f"{show(given)} has {len(given)} components; a {dimension}D mesh "
                            f"takes {dimension} ({', '.join(AXES[:dimension])}; null = free)",
                            key=f"{key}.displacement")


def _check_director(director: Any, mesh: Any, name: str, key: str) -> None:
    if director is None:
        return
    if director.pattern == "cell_data":
        field = director.cell_data
        if field not in mesh.cell_data:
            source = " (a .geo has none: write a mesh file with the data)" \
                if mesh.element_type is None else ""
            raise CaseError(f"no cell data '{field}' in {name}{source};"
                            f"{suggest(field, mesh.cell_data)} its cell data: "
                            f"{_listing(sorted(mesh.cell_data))}", key=f"{key}.cell_data")
        shape = mesh.cell_data[field]
        if shape != (3,):
            raise CaseError(f"'{field}' has {show(list(shape) or [1])} values per element; a "
                            "director needs 3 (nx, ny, nz)", key=f"{key}.cell_data")
    if director.pattern in ("twisted_nematic", "splay_bend") and director.axis >= mesh.dimension:
        raise CaseError(f"axis {AXES[director.axis]}: a 2D mesh has no {AXES[director.axis]} "
                        "coordinate; choose x or y", key=f"{key}.axis")


def _check_temperature_field(case: Any, mesh: Any, name: str) -> None:
    field = case.temperature.field
    key = "temperature.field"
    if field.kind == "linear" and field.axis >= mesh.dimension:
        raise CaseError(f"linear along {AXES[field.axis]}: a 2D mesh has no "
                        f"{AXES[field.axis]} coordinate; choose x or y", key=f"{key}.linear")
    if field.kind != "point_data":
        return
    data = field.point_data
    if data not in mesh.point_data:
        source = " (a .geo has none: write a mesh file with the data)" \
            if mesh.element_type is None else ""
        raise CaseError(f"no point data '{data}' in {name}{source};"
                        f"{suggest(data, mesh.point_data)} its point data: "
                        f"{_listing(sorted(mesh.point_data))}", key=f"{key}.point_data")
    shape, low, high = mesh.point_data[data]
    if shape not in ((), (1,)):
        raise CaseError(f"'{data}' has {show(list(shape))} values per node; a temperature is "
                        "one number", key=f"{key}.point_data")
    reference, final = case.temperature.reference, case.temperature.final
    weights = sorted(((low - reference) / (final - reference),
                      (high - reference) / (final - reference)))
    if not (weights[0] >= -WEIGHT_TOLERANCE and weights[1] <= 1 + WEIGHT_TOLERANCE):
        bounds = sorted((reference, final))
        raise CaseError(f"'{data}' ranges from {low:.6g} to {high:.6g} °C, outside "
                        f"[{bounds[0]:.6g}, {bounds[1]:.6g}] °C (temperature.reference to "
                        "temperature.final): the field at temperature.final must lie between "
                        "them (w = (T - T_ref)/(T_final - T_ref) in [0, 1])",
                        key=f"{key}.point_data")
