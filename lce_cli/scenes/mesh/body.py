"""The device on one mesh (the user's, its refinement, or its mirror images) and its problems.

A :class:`MeshBody` turns the spec into finite-element data: one :class:`lce_cli.model.Region`
per volume (an LCE region carries its eigen-stretch load, a neo-Hookean one is passive), the
constraints of the boundaries (clamp, roller, prescribed displacement ramped with s, and the
symmetry planes' parity conditions), follower pressures, membrane films and penalty walls.
Problems on one body differ only in their constraints (a parity class) and in whether the walls
are in, so a state of one is a state of all (``tangent_at_full``), as the analysis stage needs.

Rigid motions: a body with no supporting condition gets a 3-2-1 support (statically
determinate); rigid motions that a class's conditions still leave free (a symmetric body held
only by its symmetry planes, an antisymmetric class of it) are removed by as many point
supports, chosen so that they carry no load (:func:`geometry.determinate_supports`).  Each
is reported in the run's notes.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from lce_cli.analysis.symmetry import ParityClass, SymmetryPlane, parity_classes
from lce_cli.forms.mixed import MixedAssembler
from lce_cli.material.thermo import ThermalLoad, eigen_stretch, order_stretch
from lce_cli.model import Constraints, FEProblem, Region
from lce_cli.scenes.base import inverse_bulk_modulus, shear_modulus
from lce_cli.scenes.mesh import geometry
from lce_cli.scenes.mesh.spec import MaterialSpec, MeshRegions, MeshSceneSpec, WallSpec

AXES = "xyz"
NO_SYMMETRY_LABEL = "first_mode"  # the one class of a model without symmetry planes


@dataclasses.dataclass(frozen=True)
class CurveOnRamp:
    """The eigen-stretch of a material whose eq. 1 curve differs from the case's ``lce:`` curve,
    at the ramp's temperature: the load parameter s is the ramp's (linear in the ramp's r), so
    every region sees the same temperature T_ramp(s) and follows its own r(T)."""

    ramp: ThermalLoad
    alpha: float
    beta: float
    T_NI: float
    convention: str
    director: tuple[float, float, float]

    def temperature_at(self, load_parameter: float) -> float:
        return self.ramp.temperature_at(load_parameter)

    def eigen_stretch_at(self, load_parameter: float) -> np.ndarray:
        r_ref = float(order_stretch(self.ramp.T_reference, self.alpha, self.beta, self.T_NI))
        temperature = self.temperature_at(load_parameter)
        r = float(order_stretch(temperature, self.alpha, self.beta, self.T_NI))
        return eigen_stretch(r, r_ref, self.director, self.convention)


def region_load(material: MaterialSpec, ramp: ThermalLoad, spec: MeshSceneSpec,
                regions: MeshRegions, assembler: MixedAssembler, elements: np.ndarray):
    """The eigen-stretch load of an LCE region: a ThermalLoad (the ramp's curve, constant
    director, uniform temperature), a :class:`CurveOnRamp` (own curve), or a field load at the
    quadrature points (director pattern or cell data, non-uniform temperature)."""
    alpha = material.alpha if material.alpha is not None else ramp.alpha
    beta = material.beta if material.beta is not None else ramp.beta
    T_NI = material.T_NI if material.T_NI is not None else ramp.T_NI
    convention = material.convention or ramp.convention
    director = material.constant_director
    if director is not None and spec.temperature_field.uniform:
        n = tuple(float(c) for c in director)
        if (alpha, beta, T_NI, convention) == (ramp.alpha, ramp.beta, ramp.T_NI,
                                              ramp.convention):
            return dataclasses.replace(ramp, director=n)
        return CurveOnRamp(ramp, alpha, beta, T_NI, convention, n)
    return field_load(material, ramp, spec, regions, assembler, elements,
                      (alpha, beta, T_NI, convention))


def _fields_module():
    from lce_cli.config import CaseError

    try:
        from lce_cli.material import fields
    except ImportError:
        raise CaseError("director patterns, cell-data directors and non-uniform temperature"
                        " fields need lce_cli.material.fields, which this build does not"
                        " have yet", key="materials") from None
    return fields


def _unit_axis(axis) -> np.ndarray:
    if isinstance(axis, (int, np.integer)) and not isinstance(axis, bool):
        vector = np.zeros(3)
        vector[int(axis)] = 1.0
        return vector
    return np.asarray(axis, dtype=float) if not isinstance(axis, str) else axis


def director_at(director, points: np.ndarray, cell_values: np.ndarray | None = None
                ) -> np.ndarray:
    """Unit directors (3, ...) of a material's director at reference points (3, ...): a
    constant vector, a pattern of :mod:`lce_cli.material.fields` (the case file's keys), or
    ``cell_values`` (per element, (ne, 3), broadcast over the points (3, ne, nq))."""
    fields = _fields_module()
    if not isinstance(director, dict):
        return fields.constant_director(points, np.asarray(director, dtype=float))
    pattern = director.get("pattern")
    if pattern == "cell_data" or "cell_data" in director and pattern is None:
        values = np.asarray(cell_values, dtype=float).T  # (3, ne)
        values = values / np.linalg.norm(values, axis=0)
        return np.broadcast_to(values.reshape(values.shape + (1,) * (points.ndim - 2)),
                               points.shape).copy()
    start = director.get("from", director.get("from_"))
    if pattern == "twisted_nematic":
        return fields.twisted_nematic(points, _unit_axis(director["axis"]), start,
                                      director["to"], director["start"], director["twist"])
    if pattern == "splay_bend":
        return fields.splay_bend(points, _unit_axis(director["axis"]), start, director["to"],
                                 director["planar"])
    if pattern in ("azimuthal", "radial"):
        function = fields.azimuthal if pattern == "azimuthal" else fields.radial
        return function(points, director.get("center", (0.0, 0.0, 0.0)),
                        _unit_axis(director.get("axis", (0.0, 0.0, 1.0))))
    if pattern == "constant":
        return fields.constant_director(points, np.asarray(director["vector"], dtype=float))
    raise ValueError(f"unknown director pattern {pattern!r}")


def temperature_weight(spec: MeshSceneSpec, regions: MeshRegions, assembler: MixedAssembler,
                       elements: np.ndarray, ramp: ThermalLoad) -> np.ndarray | None:
    """w (ne, nq) at the quadrature points of ``elements`` (None: uniform)."""
    field = spec.temperature_field
    if field.uniform:
        return None
    fields = _fields_module()
    if field.kind == "linear":
        return fields.linear_weight(assembler.point_coordinates(elements),
                                    _unit_axis(field.axis), field.points, field.rise)
    from lce_cli.config import CaseError

    temperatures = assembler.interpolate_vertex_values(
        np.asarray(regions.point_data[field.name], dtype=float).ravel(), elements)
    try:
        return fields.point_data_weight(temperatures, ramp.T_reference, ramp.T_final)
    except ValueError as error:
        raise CaseError(str(error), key="temperature.field.point_data") from None


@dataclasses.dataclass
class PointFieldLoad:
    """A region's eigen-stretch at its quadrature points with its own eq. 1 curve at the
    local temperature T_ref + w (T_ramp(s) - T_ref): the ramp sets s and the temperature,
    the region's curve the order stretch (``fields.FieldLoad`` covers the ramp's own
    curve exactly)."""

    ramp: ThermalLoad
    curve: tuple[float, float, float, str]  # alpha, beta, T_NI, convention
    directors: np.ndarray  # (3, ne, nq)
    weight: np.ndarray | None  # (ne, nq)

    def temperature_at(self, load_parameter: float) -> float:
        return self.ramp.temperature_at(load_parameter)

    def eigen_stretch_at(self, load_parameter: float) -> np.ndarray:
        from lce_cli.material.fields import eigen_stretch_field

        alpha, beta, T_NI, convention = self.curve
        T_ref = self.ramp.T_reference
        rise = self.temperature_at(load_parameter) - T_ref
        local = T_ref + (rise if self.weight is None else self.weight * rise)
        r = order_stretch(local, alpha, beta, T_NI)
        r_ref = float(order_stretch(T_ref, alpha, beta, T_NI))
        return eigen_stretch_field(r, r_ref, self.directors, convention)


def field_load(material, ramp, spec, regions, assembler, elements, curve):
    """A spatially varying eigen-stretch at the region's quadrature points: the director
    pattern (or the mesh's cell data) and the temperature weight evaluated there."""
    fields = _fields_module()
    points = assembler.point_coordinates(elements)
    cell_values = None
    if isinstance(material.director, dict) and "cell_data" in material.director:
        from lce_cli.config import CaseError

        name = material.director["cell_data"]
        if name not in regions.cell_data:
            raise CaseError(f"{name!r} is not cell data of the mesh; it has:"
                            f" {', '.join(sorted(regions.cell_data)) or '(none)'}",
                            key=f"materials.{material.region}.director.cell_data")
        cell_values = np.asarray(regions.cell_data[name], dtype=float)[elements]
        if cell_values.ndim != 2 or cell_values.shape[1] != 3 or np.any(
                np.linalg.norm(cell_values, axis=1) == 0):
            raise CaseError(f"cell data {name!r} must be a non-zero 3-vector per element",
                            key=f"materials.{material.region}.director.cell_data")
    directors = director_at(material.director, points, cell_values)
    weight = temperature_weight(spec, regions, assembler, elements, ramp)
    if curve == (ramp.alpha, ramp.beta, ramp.T_NI, ramp.convention):
        return fields.FieldLoad(ramp, directors, weight)
    return PointFieldLoad(ramp, curve, directors, weight)


class MeshProblem(FEProblem):
    """An FEProblem whose stability tangent is chosen for an unsymmetric tangent (a follower
    pressure).  ``stability='symmetric'``: the symmetric part (what the symmetric-pencil
    Lanczos, the LDL^T inertia of the class watch and the branch switch's eigenvalue need;
    exact for a conservative pressure); ``'full'``: the tangent itself (the critical stage's
    divergence criterion, a real eigenvalue of K v = mu M v through zero, found by the
    unsymmetric shift-invert Arnoldi of :func:`lowest_real_eigenpair`).  ``stability_only``:
    a class problem that only ever serves stability views, whose ``tangent_at_full`` is then
    the stability tangent."""

    def __init__(self, *args, unsymmetric: bool = False, stability_only: bool = False,
                 stability: str = "symmetric", **kwargs):
        super().__init__(*args, **kwargs)
        self.unsymmetric, self.stability_only = unsymmetric, stability_only
        self.stability = stability

    def _stability_matrix(self, matrix):
        if self.unsymmetric and self.stability == "symmetric":
            return (0.5 * (matrix + matrix.T)).tocsr()
        return matrix

    def tangent_at_full(self, full: np.ndarray, load_parameter: float, keep: bool = True):
        matrix = super().tangent_at_full(full, load_parameter, keep=keep)
        return self._stability_matrix(matrix) if self.stability_only else matrix

    def stability_tangent(self, state: np.ndarray, load_parameter: float):
        return self._stability_matrix(self.tangent(state, load_parameter))


def lowest_real_eigenpair(stiffness, mass, shift: float | None,
                          start: np.ndarray | None = None) -> tuple[float, np.ndarray]:
    """The smallest real eigenvalue of an unsymmetric pencil K v = mu M v (M semidefinite)
    near and above ``shift``, by shift-invert Arnoldi (the few eigenvalues nearest the shift;
    complex pairs, a flutter-type spectrum, are skipped: the static criterion is a real
    eigenvalue through zero).  The shift is lowered below any real eigenvalue found under
    it, as :func:`lce_cli.solver.stability.lowest_eigenpairs` does; ``start``: a guess of
    the mode (:func:`lce_cli.solver.stability.start_vector`)."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    from lce_cli.solver import linear
    from lce_cli.solver.errors import SolverError
    from lce_cli.solver.stability import start_vector

    K, M = sp.csr_matrix(stiffness), sp.csr_matrix(mass)
    size = K.shape[0]
    sigma = 0.0 if shift is None else float(shift)
    if size <= 60:
        import scipy.linalg as la

        values, vectors = la.eig(K.toarray(), M.toarray())
        keep = np.isfinite(values) & (np.abs(values.imag) <= 1e-9 * np.abs(values.real) + 1e-300)
        order = np.argsort(values.real[keep])
        return float(values.real[keep][order[0]]), vectors[:, keep][:, order[0]].real
    for _attempt in range(8):
        solve = linear.factorize(K - sigma * M, symmetric=False)
        operator = spla.LinearOperator((size, size), matvec=solve, dtype=float)
        values, vectors = spla.eigs(K, k=min(6, size - 2), M=M, sigma=sigma, OPinv=operator,
                                    which="LM", v0=start_vector(size, start), tol=1e-10)
        real = np.abs(values.imag) <= 1e-8 * np.maximum(np.abs(values.real), 1e-300)
        if not np.any(real):
            sigma -= max(abs(sigma), float(np.abs(values).min()))
            continue
        candidates = np.flatnonzero(real)
        best = candidates[np.argmin(values.real[candidates])]
        value = float(values.real[best])
        if value >= sigma:
            vector = vectors[:, best].real
            return value, vector / max(np.sqrt(abs(vector @ (M @ vector))), 1e-300)
        sigma = value - max(abs(value - sigma), abs(value), 1e-12)
    raise SolverError("lowest_real_eigenpair: could not place the shift below the real"
                      " spectrum")


class MeshBody:
    """The body on one mesh: regions, constraints per parity class, terms, walls.

    ``planes``: the symmetry planes kept as mirror planes, each with the surface region it
    lies on (``plane_surfaces``); ``rollers``: symmetry boundaries dropped as mirror planes
    (the director or a field breaks them), held as rollers u_axis = 0.  ``images``: the planes
    this mesh has been mirrored across, with the side the user's body lay on (prescribed
    displacements and walls are mirrored onto the image half).
    """

    def __init__(self, spec: MeshSceneSpec, ramp: ThermalLoad, regions: MeshRegions,
                 planes: list[SymmetryPlane], plane_surfaces: dict[str, str],
                 rollers: tuple[str, ...] = (), images: tuple[tuple[SymmetryPlane, float], ...]
                 = (), walls: list[WallSpec] | None = None):
        self.spec, self.ramp, self.regions = spec, ramp, regions
        self.planes, self.plane_surfaces = list(planes), dict(plane_surfaces)
        self.rollers, self.images = tuple(rollers), tuple(images)
        self.mesh = regions.mesh
        self.assembler = MixedAssembler(self.mesh, spec.kinematics)
        self.basis, self.dim = self.assembler.basis, self.assembler.dim
        self.scale = geometry.length_scale(self.mesh)
        self.tolerance = 1e-9 * self.scale
        self.notes: list[str] = []
        self.fe_regions = self._regions()
        self.wall_specs = list(spec.walls if walls is None else walls)
        self._base_fixed, self._offset_values = self._boundary_constraints()
        self.pressures = self._pressures()
        self.films = self._films()
        self._supports: dict[str, np.ndarray] = {}

    # ------------------------------------------------------------------ materials
    def _regions(self) -> list[Region]:
        out = []
        for name, elements in self.regions.volumes.items():
            material = self.spec.materials[name]
            elements = np.asarray(elements, dtype=np.int64)
            mu = shear_modulus(material.E, material.nu)
            inv_bulk = inverse_bulk_modulus(material.E, material.nu)
            if material.kind == "lce":
                load = region_load(material, self.ramp, self.spec, self.regions,
                                   self.assembler, elements)
                out.append(Region(name, elements, mu, inv_bulk, thermal=True, load=load))
            else:
                out.append(Region(name, elements, mu, inv_bulk, thermal=False))
        return out

    @property
    def smallest_lce_modulus(self) -> float:
        """The smallest E of the LCE materials (of all materials if none is an LCE): the
        automatic wall penalty's modulus."""
        lce = [m.E for m in self.spec.materials.values() if m.kind == "lce"]
        return float(min(lce or [m.E for m in self.spec.materials.values()]))

    # ------------------------------------------------------------------ constraints
    def nodes_of(self, surface: str) -> np.ndarray:
        return geometry.surface_nodes(self.basis, self.regions.surfaces.get(surface, []))

    def _image_side(self, nodes: np.ndarray) -> list[np.ndarray]:
        """Per mirrored plane, which of the nodes lie on the image half."""
        x = self.basis.doflocs
        return [side * (x[plane.axis, nodes] - plane.position) < -self.tolerance
                for plane, side in self.images]

    def _boundary_constraints(self) -> tuple[np.ndarray, dict[int, float]]:
        """Fixed dofs of clamps, rollers and prescribed displacements, and the prescribed
        values at s = 1 (mirrored onto the image halves)."""
        dim, fixed, values = self.dim, [], {}
        surfaces = self.regions.surfaces
        for boundary in self.spec.boundaries:
            if boundary.region not in surfaces:
                continue  # the plane's own surface of a mirrored body (now inside it)
            nodes = self.nodes_of(boundary.region)
            if boundary.kind == "clamp":
                fixed.append((dim * nodes[:, None] + np.arange(dim)).ravel())
            elif boundary.kind == "roller" or (boundary.kind == "symmetry"
                                               and boundary.region in self.rollers):
                fixed.append(dim * nodes + boundary.axis)
            elif boundary.kind == "displacement":
                components = [(c, v) for c, v in enumerate(boundary.values[:dim])
                              if v is not None]
                images = self._image_side(nodes)
                for c, v in components:
                    value = np.full(nodes.size, float(v))
                    for (plane, _), beyond in zip(self.images, images, strict=True):
                        if plane.axis == c:
                            value[beyond] *= -1.0
                    dofs = dim * nodes + c
                    fixed.append(dofs)
                    values.update(zip(dofs.tolist(), value.tolist(), strict=True))
        fixed = np.unique(np.concatenate(fixed)) if fixed else np.zeros(0, dtype=np.int64)
        if not self.spec.supported:
            vertex_nodes = np.unique(self.basis.nodal_dofs[0]) if hasattr(
                self.basis, "nodal_dofs") else np.arange(self.mesh.p.shape[1])
            support, text = geometry.three_two_one(self.basis.doflocs, vertex_nodes, dim)
            fixed = np.unique(np.concatenate([fixed, support]))
            self.notes.append("no boundary holds the body: its rigid motions are removed by a"
                              f" statically determinate 3-2-1 support: {text}")
        return fixed, values

    def _plane_dofs(self, parity_class: ParityClass) -> np.ndarray:
        dim, parts = self.dim, []
        for plane, parity in zip(parity_class.planes, parity_class.parities, strict=True):
            nodes = self.nodes_of(self.plane_surfaces[plane.name])
            components = [plane.axis] if parity > 0 else [c for c in range(dim)
                                                            if c != plane.axis]
            parts.append((dim * nodes[:, None] + np.asarray(components)[None, :]).ravel())
        return np.concatenate(parts) if parts else np.zeros(0, dtype=np.int64)

    def classes(self) -> list[ParityClass]:
        if not self.planes:
            return [ParityClass((), (), NO_SYMMETRY_LABEL)]
        return parity_classes(self.planes)

    def constraints(self, parity_class: ParityClass | None = None) -> Constraints:
        parity_class = parity_class or self.classes()[0]
        fixed = np.unique(np.concatenate([self._base_fixed, self._plane_dofs(parity_class)]))
        label = parity_class.label
        if label not in self._supports:
            supports = geometry.determinate_supports(self.basis.doflocs, self.dim, fixed)
            self._supports[label] = supports
            if supports.size:
                x = self.basis.doflocs
                where = "; ".join(f"{np.round(x[:, d // self.dim], 12).tolist()}"
                                  f" u_{AXES[d % self.dim]}" for d in supports)
                self.notes.append(
                    f"class {label}: the boundaries leave {supports.size} rigid motion(s) free;"
                    f" removed by statically determinate point supports: {where}")
        fixed = np.unique(np.concatenate([fixed, self._supports[label]]))
        offset = None
        if self._offset_values:
            dofs = np.fromiter(self._offset_values, dtype=np.int64)
            target = np.fromiter(self._offset_values.values(), dtype=float)
            size = self.assembler.n_u

            def offset(load_parameter, dofs=dofs, target=target, size=size):
                vector = np.zeros(size)
                vector[dofs] = load_parameter * target
                return vector
        return Constraints(self.assembler.n_u, fixed, offset=offset)

    # ------------------------------------------------------------------ terms
    def _pressures(self) -> list:
        from lce_cli.forms.pressure import FollowerPressure

        terms = []
        for boundary in self.spec.boundaries_of("pressure"):
            facets = self.regions.surfaces.get(boundary.region)
            if facets is None or len(facets) == 0:
                continue
            term = FollowerPressure(self.basis, facets, boundary.pressure)
            term.region = boundary.region
            terms.append(term)
        return terms

    def _films(self) -> list:
        from lce_cli.forms.membrane import MembraneFilm

        films = []
        for film in self.spec.films:
            facets = self.regions.surfaces.get(film.region)
            if facets is None or len(facets) == 0:
                continue
            term = MembraneFilm(self.basis, facets, film.thickness, film.E, film.nu,
                                normal_axis=None)
            term.region = film.region
            films.append(term)
        return films

    def walls(self) -> list:
        """Penalty walls on their surfaces (every boundary facet when none is named), with
        the automatic penalty from the smallest LCE modulus and the facets' size."""
        from lce_cli.contact.walls import PenaltyWall, resolve_penalty

        walls = []
        for index, wall in enumerate(self.wall_specs):
            facets = (self.regions.surfaces.get(wall.surface) if wall.surface is not None
                      else self.mesh.boundary_facets())
            if facets is None or len(facets) == 0:
                continue
            normal = np.asarray(wall.normal, dtype=float)[: self.dim]
            normal = normal / np.linalg.norm(normal)
            offset = float(normal @ np.asarray(wall.point, dtype=float)[: self.dim])
            term = PenaltyWall(self.basis, facets, normal, offset, penalty=1.0)
            term.penalty = resolve_penalty(wall.penalty, self.smallest_lce_modulus,
                                           term.element_size)
            term.index = index
            walls.append(term)
        return walls

    @property
    def unsymmetric(self) -> bool:
        return bool(self.pressures)

    def problem(self, parity_class: ParityClass | None = None, walls: list | None = None,
                stability_only: bool = False, stability: str = "symmetric") -> MeshProblem:
        """The problem of a class (default: the fully symmetric one) with the films and
        pressures, and ``walls`` (PenaltyWall objects shared between the problems);
        ``stability``: see :class:`MeshProblem`."""
        terms = [*self.films, *self.pressures, *(walls or [])]
        return MeshProblem(self.assembler, self.fe_regions, self.ramp,
                           self.constraints(parity_class), extra_terms=terms,
                           unsymmetric=self.unsymmetric, stability_only=stability_only,
                           stability=stability)

    # ------------------------------------------------------------------ derived models
    def mirrored(self, plane: SymmetryPlane) -> MeshBody:
        """The body and its mirror image across ``plane`` (which stops being a plane of the
        model); walls get their mirror images, unless one is already there."""
        surface = self.plane_surfaces[plane.name]
        side = geometry.side_of(self.mesh, plane)
        regions = geometry.mirror_regions(self.regions, plane, self.tolerance, (surface,))
        walls = list(self.wall_specs)
        for wall in self.wall_specs:
            image = mirrored_wall(wall, plane)
            if not any(_same_wall(image, other, self.scale) for other in walls):
                walls.append(image)
        planes = [p for p in self.planes if p.name != plane.name]
        return MeshBody(self.spec, self.ramp, regions, planes,
                        {k: v for k, v in self.plane_surfaces.items() if k != plane.name},
                        self.rollers, (*self.images, (plane, side)), walls)

    def refined(self) -> MeshBody:
        """The same body on the uniformly refined mesh."""
        return self.on(geometry.refine_regions(self.regions))

    def on(self, regions: MeshRegions) -> MeshBody:
        """The same body on another mesh of it (the file read at another refinement)."""
        return MeshBody(self.spec, self.ramp, regions, self.planes, self.plane_surfaces,
                        self.rollers, self.images, self.wall_specs)

    def imperfect(self, vertex_displacement: np.ndarray) -> MeshBody:
        """The body on the mesh moved by a vertex displacement (n_vertices, dim)."""
        mesh = type(self.mesh)(self.mesh.p + vertex_displacement.T, self.mesh.t)
        regions = dataclasses.replace(self.regions, mesh=mesh)
        return MeshBody(self.spec, self.ramp, regions, self.planes, self.plane_surfaces,
                        self.rollers, self.images, self.wall_specs)

    def vertex_field(self, nodal: np.ndarray) -> np.ndarray:
        """A nodal field (n_nodes, dim) at the mesh vertices (for moving the mesh)."""
        return nodal[self.basis.nodal_dofs[0]]

    @property
    def size_estimate(self) -> int:
        return int(self.assembler.size)


def mirrored_wall(wall: WallSpec, plane: SymmetryPlane) -> WallSpec:
    point = np.array(wall.point, dtype=float)
    normal = np.array(wall.normal, dtype=float)
    if plane.axis < point.size:
        point[plane.axis] = 2.0 * plane.position - point[plane.axis]
    if plane.axis < normal.size:
        normal[plane.axis] *= -1.0
    return dataclasses.replace(wall, point=tuple(point), normal=tuple(normal))


def _same_wall(a: WallSpec, b: WallSpec, scale: float) -> bool:
    na = np.asarray(a.normal, float) / np.linalg.norm(a.normal)
    nb = np.asarray(b.normal, float) / np.linalg.norm(b.normal)
    if not np.allclose(na, nb, atol=1e-9) or a.surface != b.surface:
        return False
    return math.isclose(float(na @ np.asarray(a.point, float)),
                        float(nb @ np.asarray(b.point, float)), abs_tol=1e-9 * scale)
