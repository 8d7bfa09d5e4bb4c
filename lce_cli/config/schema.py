"""The case schema: one pydantic model per section of a case file.

Every model forbids unknown keys, because a misspelt key silently falling back to its default is
the worst kind of configuration error in a simulation. Field descriptions are the documentation
users see: ``case_template`` prints them next to every key.

Scene-specific parts (geometry, allowed kinematic models, film, substrate, clamp) live in one
``Case`` subclass per scene; ``CASE_CLASSES`` maps a scene name to it. Scene defaults that differ
from the field defaults below (e.g. the wrinkling modulus) are in ``defaults.py`` and are merged
under the user's values before validation.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from lce_cli.config.units import (
    LENGTH,
    PRESSURE,
    STIFFNESS_PER_VOLUME,
    TEMPERATURE,
    Coordinate,
    HighPressure,
    Length,
    Pressure,
    Temperature,
    TemperatureDifference,
    ThinLength,
    looks_like_quantity,
    parse_positive_quantity,
    parse_quantity,
)

SceneName = Literal["cuboid", "microvalve", "wrinkling", "bilayer", "mesh"]
ModelName = Literal["3d", "plane_strain", "plane_stress", "generalized_plane_strain"]
OutputField = Literal["displacement", "pressure", "stress"]


def _fail(message: str, key: str | None = None) -> PydanticCustomError:
    """An error whose message pydantic keeps verbatim; ``key`` names a sub-key of the location."""
    context: dict[str, Any] = {"message": message}
    if key is not None:
        context["key"] = key
    return PydanticCustomError("lce_value", "{message}", context)


def _poisson_ratio(*, include_half: bool) -> AfterValidator:
    """Poisson's ratio bounds: -1 < nu <= 0.5 for the (incompressible) LCE, < 0.5 for films."""
    upper = "<=" if include_half else "<"

    def check(nu: float) -> float:
        if not (-1.0 < nu < 0.5 or (include_half and nu == 0.5)):
            raise _fail(f"{nu!r} is outside the allowed range -1 < nu {upper} 0.5")
        return nu

    return AfterValidator(check)


def _director(value: Any) -> list[float]:
    """Three numbers, not all zero; stored normalised so the eigen-stretch sees a unit vector."""
    if (
        not isinstance(value, (list, tuple))
        or len(value) != 3
        or not all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in value)
    ):
        raise _fail(f"{value!r} is not a direction; give three numbers, e.g. [0, 0, 1]")
    try:
        components = [float(c) for c in value]
    except OverflowError:  # an integer too large for a float
        raise _fail(
            f"{value!r} has a component too large for a number; give e.g. [0, 0, 1]"
        ) from None
    if not all(math.isfinite(c) for c in components):
        raise _fail(f"{value!r} has a component that is not a finite number (NaN or infinity); "
                    "give three finite numbers, e.g. [0, 0, 1]")
    scale = max(abs(c) for c in components)
    if scale == 0.0:
        raise _fail(f"{value!r} has zero length; give a nonzero direction, e.g. [0, 0, 1]")
    # scale first: [1e-200, 0, 0] and [1e200, 0, 0] are directions too (their squares are not)
    scaled = [c / scale for c in components]
    length = math.sqrt(sum(c * c for c in scaled))
    return [c / length for c in scaled]


def _penalty(value: Any) -> str | float:
    """``auto`` (sized from modulus and element size by the contact code) or a stiffness > 0."""
    if value == "auto":
        return "auto"
    if isinstance(value, str) and not looks_like_quantity(value):
        raise _fail(
            f"{value!r} is not allowed; choose 'auto' or a stiffness per volume "
            f"(e.g. '{STIFFNESS_PER_VOLUME.example}')"
        )
    return parse_positive_quantity(value, STIFFNESS_PER_VOLUME)


class Section(BaseModel):
    """Base for every section: unknown keys are errors, assignments are re-validated."""

    # allow_inf_nan=False: .nan, .inf or 1e400 in a float field is a mistake, never a value
    # defer_build: a model's validator is built when first used, not at import: a run uses
    # one scene's case of the five (import of this module 60-89 ms -> 38-40 ms)
    model_config = ConfigDict(extra="forbid", validate_assignment=True, allow_inf_nan=False,
                              defer_build=True)


class LCE(Section):
    """The nematic liquid crystal elastomer: paper eq. 1 fit, elasticity and director."""

    alpha: float = Field(0.26, gt=0, description="exponent α of r(T) = 1 + β(1 − T/T_NI)^α (> 0)")
    beta: float = Field(0.5, gt=0, description="amplitude β of r(T) (> 0)")
    T_NI: Temperature = Field(
        80.5, description="nematic–isotropic transition temperature; r = 1 above it"
    )
    E: Pressure = Field(60e3, description="Young's modulus (small-strain, > 0)")
    nu: Annotated[float, _poisson_ratio(include_half=True)] = Field(
        0.5, description="Poisson's ratio, -1 < nu <= 0.5 (0.5 = incompressible, mixed u-p)"
    )
    director: Annotated[list[float], BeforeValidator(_director)] = Field(
        default_factory=lambda: [0.0, 0.0, 1.0],
        description="nematic director n (three numbers, normalised on reading)",
    )
    convention: Literal["multiplicative", "additive"] = Field(
        "multiplicative",
        description="eigen-stretch: multiplicative F = Fe·G, or additive (the paper's UEXPAN)",
    )


class TemperatureProgram(Section):
    """Heating from the stress-free reference temperature (where the mesh is drawn) to final."""

    reference: Temperature = Field(52.4, description="stress-free reference temperature")
    final: Temperature = Field(
        80.5, description="final temperature (must differ from reference; may exceed T_NI)"
    )
    steps: int = Field(20, ge=1, description="number of load steps (initial step count, >= 1)")

    @model_validator(mode="after")
    def _final_differs_from_reference(self) -> TemperatureProgram:
        if self.final == self.reference:
            raise _fail(
                f"{self.final!r} °C equals temperature.reference ({self.reference!r} °C), so "
                "nothing would happen; give a final temperature different from the reference",
                key="final",
            )
        return self


class CuboidGeometry(Section):
    """A free cube (modelled with symmetry planes)."""

    size: Length = Field(1e-3, description="edge length of the cube (> 0)")


class MicrovalveGeometry(Section):
    """The clamped LCE beam of the microvalve (paper Figs. 2–3)."""

    length: Length = Field(3.9e-3, description="beam length between the clamps (> 0)")
    width: Length = Field(0.3e-3, description="beam width, across the channel (> 0)")
    height: Length = Field(0.63e-3, description="beam height, along the director (> 0)")


class WrinklingGeometry(Section):
    """The periodic film-on-substrate cell (paper Fig. 5); sizes follow from the film."""

    cell_wavelengths: int = Field(
        1, ge=1, le=10_000,
        description="number of wrinkle wavelengths in the periodic cell (1 to 10000)"
    )


class BilayerGeometry(Section):
    """The LCE plate carrying a stiff film (paper Fig. 6)."""

    length: Length = Field(1e-3, description="plate length (> 0)")
    width: Length = Field(1e-3, description="plate width (> 0)")
    thickness: Length = Field(0.36e-3, description="LCE thickness (> 0)")
    aspect_ratio: float | None = Field(
        None, gt=0,
        description="length / width (length along the director); if given, width = length /"
        " aspect_ratio and the width key is ignored (sweeps over size at a fixed shape)",
    )


class Film(Section):
    """The stiff, compressible film (polystyrene in the paper)."""

    thickness: ThinLength = Field(description="film thickness h (> 0)")
    E: HighPressure = Field(
        3.25e9, description="film Young's modulus (3.25 GPa; the paper's 32.5 GPa is a misprint)"
    )
    nu: Annotated[float, _poisson_ratio(include_half=False)] = Field(
        0.32, description="film Poisson's ratio, -1 < nu < 0.5"
    )


class Substrate(Section):
    """The LCE substrate under the wrinkling film."""

    ratio: float = Field(100.0, gt=0, description="substrate thickness over film thickness, H/h")
    ratio_study: list[Annotated[float, Field(gt=0)]] = Field(
        default_factory=list,
        description="extra H/h values whose critical strain is computed too (paper Fig. 5a;"
        " about 3 s each), e.g. [20, 40, 60, 80]",
    )


class Contact(Section):
    """Rigid planar channel walls, enforced by a penalty on the gap."""

    enabled: bool = Field(False, description="whether the walls are present")
    gap: Length = Field(0.35e-3, description="clearance between the beam and each wall (> 0)")
    penalty: Annotated[Literal["auto"] | float, BeforeValidator(_penalty), STIFFNESS_PER_VOLUME] = (
        Field(
            "auto",
            description="penalty stiffness: auto (from modulus and element size) or N/m^3 (> 0)",
        )
    )
    walls: Literal["both", "one"] = Field("both", description="walls on both sides or one side")


def _no_walls(enabled: bool) -> bool:
    if enabled:
        raise _fail("this scene has no walls to press against (only the microvalve has contact"
                    "); remove the contact section")
    return enabled


class NoContact(Section):
    """The contact section of a scene without walls: only ``enabled: false`` is allowed, so a
    contact section copied from a microvalve case is refused instead of silently ignored."""

    enabled: Annotated[bool, AfterValidator(_no_walls)] = Field(
        False, description="always false: this scene has no walls"
    )


class Mesh(Section):
    """Discretisation."""

    refinement: int = Field(1, ge=1, le=10_000,
                            description="mesh refinement level (1 to 10000)")
    element: Literal["quadratic"] = Field(
        "quadratic",
        description="element: quadratic = Q2 displacement / P1-discontinuous pressure",
    )
    grading: float = Field(
        1.0, ge=1, description="geometric grading ratio toward the clamps (>= 1; 1 = uniform)"
    )


class Analysis(Section):
    """Equilibrium path, stability monitoring and post-buckling."""

    method: Literal["load_control", "arclength"] = Field(
        "load_control", description="continuation: load control or pseudo-arclength"
    )
    max_newton_iterations: int = Field(25, ge=1, description="Newton iterations per step (>= 1)")
    reuse_tangent: bool = Field(
        True, description="keep a factorization while Newton contracts 10x per iteration"
    )
    rtol: float = Field(1e-9, gt=0, description="relative residual tolerance (> 0)")
    atol: float = Field(1e-12, gt=0, description="absolute residual tolerance (> 0)")
    max_steps: int = Field(500, ge=1, description="largest number of continuation steps (>= 1)")
    min_step: float = Field(
        1e-6, gt=0, le=1, description="smallest step, as a fraction of the load range (0 < x <= 1)"
    )
    stability: bool = Field(True, description="monitor the lowest eigenvalue of the tangent")
    linear_solver: Literal["auto", "pardiso", "scipy"] = Field(
        "auto", description="sparse direct solver: auto (by size), pardiso (MKL; SuperLU with "
        "a warning where MKL is missing) or scipy (SuperLU); $LCE_LINEAR_SOLVER overrides"
    )
    stop_after: Literal["none", "critical"] = Field(
        "none", description="none: the whole analysis; critical: stop once T_critical (all "
        "symmetry classes) and its error estimate are known (lce run --until critical)"
    )
    class_screening: Literal["coarse", "none"] = Field(
        "coarse", description="microvalve: coarse (the symmetry classes the coarser "
        "error-estimate mesh shows far from critical are not searched on the fine mesh; "
        "checked afterwards) or none (every class searched on the fine mesh)"
    )
    imperfection: float = Field(
        2.5e-3, ge=0, description="imperfection amplitude A0 / scene thickness (0 = perfect)"
    )
    branch: Literal[1, -1] = Field(1, description="post-buckling branch: +1 or -1")
    critical_tolerance: TemperatureDifference = Field(
        0.01, description="accuracy of the critical temperature (> 0)"
    )


class Output(Section):
    """What to write besides the path quantities."""

    fields: list[OutputField] = Field(
        default_factory=lambda: ["displacement", "pressure", "stress"],
        description="nodal fields to store: any of displacement, pressure, stress",
    )
    plots: bool = Field(True, description="draw the scene's PNG plots after the run")
    xdmf: bool = Field(True, description="write results.xdmf for ParaView")


class Case(Section):
    """A validated case: SI floats (m, Pa, N/m^3), temperatures in °C.

    Use ``load_case`` to build one; it picks the scene's subclass and merges the scene defaults.
    """

    scene: SceneName = Field(description="which problem to set up")
    lce: LCE = Field(default_factory=LCE, description="the liquid crystal elastomer")
    temperature: TemperatureProgram = Field(
        default_factory=TemperatureProgram, description="the heating programme"
    )
    model: ModelName = Field("3d", description="kinematic model")
    geometry: Section = Field(description="dimensions of the scene")
    film: Film | None = Field(None, description="the stiff film (wrinkling, bilayer)")
    substrate: Substrate | None = Field(None, description="the substrate (wrinkling)")
    contact: Contact = Field(default_factory=Contact, description="rigid channel walls")
    clamp: Literal["full", "free_height"] | None = Field(
        None, description="beam-end clamp (microvalve)"
    )
    mesh: Mesh = Field(default_factory=Mesh, description="discretisation")
    analysis: Analysis = Field(default_factory=Analysis, description="solution procedure")
    output: Output = Field(default_factory=Output, description="what to write")

    # keys every case has but this scene does not use: left out of "allowed keys" messages
    hidden_keys: ClassVar[tuple[str, ...]] = ()

    _source: Path | None = PrivateAttr(None)
    _warnings: list[str] = PrivateAttr(default_factory=list)

    @property
    def source(self) -> Path | None:
        """The YAML file the case was read from (None for a dict)."""
        return self._source

    def resolved(self) -> dict[str, Any]:
        """The resolved case as plain JSON/YAML-safe data (what results.h5 stores)."""
        return self.model_dump(mode="json")

    @property
    def warnings(self) -> list[str]:
        """Legal but suspicious input found by ``load_case`` (printed as ``lce: warning``)."""
        return list(self._warnings)

    @model_validator(mode="after")
    def _consistent_across_keys(self) -> Case:
        from lce_cli.config.consistency import check_case

        check_case(self)
        return self


class CuboidCase(Case):
    scene: Literal["cuboid"] = Field("cuboid", description="which problem to set up")
    model: Literal["3d", "plane_strain", "plane_stress"] = Field(
        "3d", description="kinematic model"
    )
    geometry: CuboidGeometry = Field(
        default_factory=CuboidGeometry, description="dimensions of the scene"
    )
    contact: NoContact = Field(  # type: ignore[assignment]
        default_factory=NoContact, description="no walls in this scene"
    )


class MicrovalveCase(Case):
    scene: Literal["microvalve"] = Field("microvalve", description="which problem to set up")
    model: Literal["3d", "plane_stress", "generalized_plane_strain"] = Field(
        "3d",
        description="kinematic model: 3d half model, or the length–width plane in plane_stress "
        "or generalized_plane_strain (height stretch = eigen-stretch: no elastic strain along it)",
    )
    geometry: MicrovalveGeometry = Field(
        default_factory=MicrovalveGeometry, description="dimensions of the beam"
    )
    clamp: Literal["full", "free_height"] = Field(
        "full", description="beam-end clamp: full, or free_height (ends may move along the height)"
    )


class WrinklingCase(Case):
    scene: Literal["wrinkling"] = Field("wrinkling", description="which problem to set up")
    model: Literal["plane_strain", "generalized_plane_strain"] = Field(
        "plane_strain", description="kinematic model"
    )
    geometry: WrinklingGeometry = Field(
        default_factory=WrinklingGeometry, description="the periodic cell"
    )
    film: Film = Field(description="the stiff film")
    substrate: Substrate = Field(default_factory=Substrate, description="the LCE substrate")
    contact: NoContact = Field(  # type: ignore[assignment]
        default_factory=NoContact, description="no walls in this scene"
    )


def _film_bending(value: Any) -> str | float:
    """``auto`` (the regularisation sized from the mesh and the film's membrane force) or a
    multiple >= 0 of the film's plate modulus D_f (the key's former, still valid meaning)."""
    if value == "auto":
        return "auto"
    number = None
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        number = float(value)
    elif isinstance(value, str):
        try:
            number = float(value)
        except ValueError:
            number = None
    if number is None or not math.isfinite(number) or number < 0:
        raise _fail(f"{value!r} is not allowed; choose 'auto' (sized from the mesh) or a"
                    " multiple >= 0 of the film's plate modulus D_f (e.g. 100; 0: none)")
    return number


class BilayerFilm(Film):
    """The bilayer's film: a membrane on the plate's top face, or resolved by elements."""

    model: Literal["membrane", "resolved"] = Field(
        "membrane",
        description="membrane: Saint-Venant-Kirchhoff membrane on the top face (the default;"
        " its bending stiffness is negligible); resolved: a layer of Q2 hex elements"
        " (compressible neo-Hookean), for verification",
    )
    layers: int = Field(1, ge=1, le=10_000,
                        description="elements through a resolved film (1 to 10000)")
    bending: Annotated[float | str, BeforeValidator(_film_bending)] = Field(
        "auto",
        description="membrane model: the film's regularising bending stiffness (second"
        " differences of the top-surface lattice, lce_cli.forms.membrane.GridBending), which"
        " keeps the compressed film from wrinkling at the element scale.  auto (default): sized"
        " from the mesh and the film's membrane force, D = 3.108 N_f (a/pi)^2 (a the in-plane"
        " element size, N_f the laminate film's largest compressive membrane force at T_NI),"
        " i.e. a two-element wrinkle buckles at 3.1 N_f whatever the film thickness; at least"
        " the film's own D_f.  It equals 100 x D_f for the shipped 986 nm film on 0.125 mm"
        " elements.  A number: that multiple of the film's plate modulus D_f = E_f h^3 /"
        " (12 (1 - nu^2)) (the former meaning; 0: none, the bare membrane).  Every run reports"
        " the regularisation's effect on the natural curvature (warning above 1 %)",
    )


class BilayerMesh(Mesh):
    """Discretisation of the quarter plate."""

    element_size: Length = Field(
        0.125e-3, description="in-plane element size of the quarter plate at refinement 1 (> 0)"
    )
    thickness_elements: int = Field(2, ge=1, le=10_000,
                                    description="Q2 elements through the LCE (1 to 10000)")
    min_elements: int = Field(4, ge=1, le=10_000,
                              description="fewest elements along a quarter side (1 to 10000)")


class BilayerStudy(Section):
    """What the bilayer analysis reports besides the heating path."""

    report_temperatures: list[float] = Field(
        default_factory=lambda: [70.0, 80.0],
        description="temperatures (degC) the path lands on exactly; curvatures and shape are"
        " reported at each (e.g. curvature_parallel_70)",
    )
    competing_shape: bool = Field(
        False,
        description="also start from a cylinder curved across the director at the final"
        " temperature and follow where it goes (pseudo-transient relaxation)",
    )
    eigenvalues: int = Field(2, ge=1, description="lowest tangent eigenvalues tracked per step")
    symmetry_classes: list[Literal["SS", "AS", "SA", "AA"]] = Field(
        default_factory=lambda: ["SS", "AS", "SA", "AA"],
        description="symmetry classes of the quarter model whose stability is tracked: parity"
        " of the displacement about x = 0 then y = 0 (S symmetric, A antisymmetric; the path"
        " itself is SS); SS alone saves ~40 % of a plate's time but is blind to twist and"
        " tilted-axis modes",
        min_length=1,
    )


class BilayerCase(Case):
    scene: Literal["bilayer"] = Field("bilayer", description="which problem to set up")
    model: Literal["3d"] = Field("3d", description="kinematic model")
    geometry: BilayerGeometry = Field(
        default_factory=BilayerGeometry, description="dimensions of the plate"
    )
    film: BilayerFilm = Field(description="the stiff film on top of the LCE")
    mesh: BilayerMesh = Field(default_factory=BilayerMesh, description="discretisation")
    study: BilayerStudy = Field(default_factory=BilayerStudy, description="what is reported")
    contact: NoContact = Field(  # type: ignore[assignment]
        default_factory=NoContact, description="no walls in this scene"
    )


# ---------------------------------------------------------------- scene mesh (issue 11)
# The user's own device from a mesh file. Every section that names regions (materials, films,
# boundaries, walls) is normalised here to one model per kind, so the scene reads attributes,
# never the several spellings a case file allows; whether the regions exist in the mesh is
# checked after validation (lce_cli.config.mesh_checks), where the mesh file is read.

AXES = ("x", "y", "z")
UNITS_OF_LENGTH = {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6, "nm": 1e-9}


def _axis_index(value: Any, key: str | None = None) -> int:
    """x | y | z (or 0 | 1 | 2, the normalised form) as an index."""
    if isinstance(value, str) and value.strip().lower() in AXES:
        return AXES.index(value.strip().lower())
    if isinstance(value, int) and not isinstance(value, bool) and 0 <= value <= 2:
        return value
    raise _fail(f"{_show(value)} is not an axis;{_suggest(value, AXES)} choose x, y or z",
                key=key)


def _show(value: Any) -> str:
    from lce_cli.config.loader import show

    return show(value)


def _suggest(word: Any, choices: Any) -> str:
    from lce_cli.config.loader import suggest

    return suggest(word, choices)


def _coordinate(value: Any, key: str | None = None) -> float:
    """A signed length (a coordinate): SI number or a string with a unit."""
    try:
        return parse_quantity(value, LENGTH)
    except PydanticCustomError as error:
        raise _fail(str(error), key=key) from None


def _point(value: Any, key: str | None = None) -> list[float]:
    """Two or three coordinates (lengths, units allowed) as [x, y, z]; z = 0 if two."""
    if not isinstance(value, (list, tuple)) or len(value) not in (2, 3):
        raise _fail(f"{_show(value)} is not a point; give [x, y, z] (lengths, e.g. "
                    "[0, 0.65 mm, 0])", key=key)
    point = []
    for index, component in enumerate(value):
        try:
            point.append(parse_quantity(component, LENGTH))
        except PydanticCustomError as error:
            raise _fail(f"component {index + 1}: {error}", key=key) from None
    return point + [0.0] * (3 - len(point))


def _unit_vector(value: Any, key: str | None = None) -> list[float]:
    """Two or three numbers, normalised; z = 0 if two (a direction in the x-y plane)."""
    if isinstance(value, (list, tuple)) and len(value) == 2:
        value = [*value, 0]
    try:
        return _director(value)
    except PydanticCustomError as error:
        raise _fail(str(error), key=key) from None


def _perpendicular(vector: list[float], axis: int, key: str) -> list[float]:
    if abs(vector[axis]) > 1e-9:
        raise _fail(f"{_show(vector)} is not perpendicular to the axis {AXES[axis]}; the "
                    f"director turns in the plane normal to it (give a vector with "
                    f"{AXES[axis]} = 0)", key=key)
    vector = [0.0 if i == axis else c for i, c in enumerate(vector)]
    length = math.sqrt(sum(c * c for c in vector))
    return [c / length for c in vector]


class _Pattern(Section):
    """A director pattern: ``from``/``to`` are aliases (``from`` is a Python keyword); dumps use
    the case file's spelling so a resolved case reads back."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True, allow_inf_nan=False,
                              validate_by_name=True, validate_by_alias=True,
                              serialize_by_alias=True)


class ConstantDirector(_Pattern):
    """n constant: the same unit vector everywhere."""

    pattern: Literal["constant"] = "constant"
    vector: Annotated[list[float], BeforeValidator(_director)] = Field(
        description="the director (normalised on reading)")


class TwistedNematicDirector(_Pattern):
    """In the plane normal to ``axis``, n turns from ``start`` at coordinate ``from`` by
    ``twist`` degrees (right-handed about +axis), linearly in the coordinate, to ``to``."""

    pattern: Literal["twisted_nematic"] = "twisted_nematic"
    axis: Annotated[int, BeforeValidator(_axis_index)] = Field(
        description="the thickness axis (x | y | z, stored as 0 | 1 | 2)")
    start: Annotated[list[float], BeforeValidator(_director)] = Field(
        description="n at `from` (unit, perpendicular to the axis)")
    from_: Coordinate = Field(alias="from", description="coordinate where n = start (m)")
    to: Coordinate = Field(description="coordinate where the twist is complete (m)")
    twist: float = Field(description="rotation from `from` to `to`, degrees about +axis")

    @model_validator(mode="after")
    def _geometry(self) -> TwistedNematicDirector:
        object.__setattr__(self, "start", _perpendicular(self.start, self.axis, "start"))
        if self.to == self.from_:
            raise _fail(f"{self.to!r} equals `from`; the twist needs a thickness: give "
                        "to != from", key="to")
        return self


class SplayBendDirector(_Pattern):
    """n = cos(theta) planar + sin(theta) e_axis, theta = 90 deg (c - from)/(to - from): planar
    at ``from``, along the axis at ``to`` (c the coordinate along the axis)."""

    pattern: Literal["splay_bend"] = "splay_bend"
    axis: Annotated[int, BeforeValidator(_axis_index)] = Field(
        description="the thickness axis (x | y | z, stored as 0 | 1 | 2)")
    planar: Annotated[list[float], BeforeValidator(_director)] = Field(
        description="n at `from` (unit, perpendicular to the axis)")
    from_: Coordinate = Field(alias="from", description="coordinate where n = planar (m)")
    to: Coordinate = Field(description="coordinate where n = the axis (m)")

    @model_validator(mode="after")
    def _geometry(self) -> SplayBendDirector:
        object.__setattr__(self, "planar", _perpendicular(self.planar, self.axis, "planar"))
        if self.to == self.from_:
            raise _fail(f"{self.to!r} equals `from`; the splay-bend needs a thickness: give "
                        "to != from", key="to")
        return self


class AzimuthalDirector(_Pattern):
    """n = axis x (X - center), normalised: circles about the axis (n = axis on it)."""

    pattern: Literal["azimuthal"] = "azimuthal"
    center: Annotated[list[float], BeforeValidator(_point)] = Field(
        default_factory=lambda: [0.0, 0.0, 0.0], description="a point of the axis (m)")
    axis: Annotated[list[float], BeforeValidator(_unit_vector)] = Field(
        default_factory=lambda: [0.0, 0.0, 1.0], description="direction of the axis (unit)")


class RadialDirector(_Pattern):
    """n = (X - center) without its component along the axis, normalised (n = axis on it)."""

    pattern: Literal["radial"] = "radial"
    center: Annotated[list[float], BeforeValidator(_point)] = Field(
        default_factory=lambda: [0.0, 0.0, 0.0], description="a point of the axis (m)")
    axis: Annotated[list[float], BeforeValidator(_unit_vector)] = Field(
        default_factory=lambda: [0.0, 0.0, 1.0], description="direction of the axis (unit)")


class CellDataDirector(_Pattern):
    """n per element, read from the mesh file's cell data (3 components, normalised by the
    scene)."""

    pattern: Literal["cell_data"] = "cell_data"
    cell_data: str = Field(description="name of the cell data in the mesh file")


DIRECTOR_PATTERNS: dict[str, type[_Pattern]] = {
    "twisted_nematic": TwistedNematicDirector,
    "splay_bend": SplayBendDirector,
    "azimuthal": AzimuthalDirector,
    "radial": RadialDirector,
    "cell_data": CellDataDirector,
    "constant": ConstantDirector,
}
DirectorSpec = (ConstantDirector | TwistedNematicDirector | SplayBendDirector | AzimuthalDirector
                | RadialDirector | CellDataDirector)
DIRECTOR_FORMS = ("[nx, ny, nz], {cell_data: name} or {pattern: twisted_nematic | splay_bend | "
                  "azimuthal | radial, ...}")


def _pattern_keys(model: type[BaseModel]) -> list[str]:
    return [info.alias or name for name, info in model.model_fields.items()]


def _first_error(error: ValidationError) -> PydanticCustomError:
    """A nested model's first error as one of ours, keyed by its dotted location."""
    first = error.errors(include_url=False)[0]
    loc = [str(part) for part in first["loc"]]
    context = first.get("ctx") or {}
    if first["type"] == "lce_value":
        if "key" in context:
            loc.append(str(context["key"]))
        return _fail(str(context["message"]), key=".".join(loc) or None)
    if first["type"] == "missing":
        return _fail("required key is missing", key=".".join(loc) or None)
    message = first["msg"][:1].lower() + first["msg"][1:]
    return _fail(f"{_show(first.get('input'))} is not valid: {message}",
                 key=".".join(loc) or None)


def _director_spec(value: Any) -> Any:
    """A director as a case file writes it -> one of the pattern models (see DIRECTOR_FORMS)."""
    if value is None or isinstance(value, _Pattern):
        return value
    if isinstance(value, (list, tuple)):
        return ConstantDirector(vector=_director(value))
    if not isinstance(value, Mapping):
        raise _fail(f"{_show(value)} is not a director; give {DIRECTOR_FORMS}")
    data = dict(value)
    if "pattern" not in data:
        if set(data) == {"cell_data"}:
            data["pattern"] = "cell_data"
        elif set(data) == {"vector"}:
            data["pattern"] = "constant"
        else:
            raise _fail(f"{_show(value)} has no pattern; give {DIRECTOR_FORMS}", key="pattern")
    pattern = data["pattern"]
    if not isinstance(pattern, str) or pattern not in DIRECTOR_PATTERNS:
        raise _fail(f"{_show(pattern)} is not a director pattern;"
                    f"{_suggest(pattern, DIRECTOR_PATTERNS)} choose one of: "
                    f"{', '.join(DIRECTOR_PATTERNS)}", key="pattern")
    model = DIRECTOR_PATTERNS[pattern]
    allowed = _pattern_keys(model)
    for key in data:
        if key not in allowed and key not in model.model_fields:
            raise _fail(f"unknown key for pattern {pattern};{_suggest(key, allowed)} allowed: "
                        f"{', '.join(allowed)}", key=str(key))
    try:
        return model.model_validate(data)
    except ValidationError as error:
        raise _first_error(error) from None


def _optional_pressure(value: Any) -> float | None:
    return None if value is None else parse_positive_quantity(value, PRESSURE)


def _optional_temperature(value: Any) -> float | None:
    if value is None:
        return None
    from lce_cli.config.units import _temperature_validator

    return _temperature_validator(value)


def _optional_poisson(nu: float | None) -> float | None:
    if nu is not None and not -1.0 < nu <= 0.5:
        raise _fail(f"{nu!r} is outside the allowed range -1 < nu <= 0.5")
    return nu


MATERIAL_TYPES = {"lce": ("E", "nu", "director", "alpha", "beta", "T_NI", "convention"),
                  "neo_hookean": ("E", "nu")}


class MeshMaterial(Section):
    """The material of one volume region. ``type: lce``: missing keys come from the ``lce``
    section (filled in on validation, so the scene reads every attribute); ``type:
    neo_hookean``: a thermally passive compressible (nu < 0.5) or incompressible (0.5)
    neo-Hookean solid, E and nu required, the LCE keys left None."""

    type: Literal["lce", "neo_hookean"] = Field(
        "lce", description="lce (eq. 1 eigen-stretch) or neo_hookean (thermally passive)")
    E: Annotated[float | None, BeforeValidator(_optional_pressure), PRESSURE] = Field(
        None, description="Young's modulus (default for lce: lce.E)")
    nu: Annotated[float | None, AfterValidator(_optional_poisson)] = Field(
        None, description="Poisson's ratio, -1 < nu <= 0.5 (default for lce: lce.nu)")
    director: Annotated[DirectorSpec | None, BeforeValidator(_director_spec)] = Field(
        None, description=f"lce only: {DIRECTOR_FORMS} (default: lce.director)")
    alpha: float | None = Field(None, gt=0, description="lce only: default lce.alpha")
    beta: float | None = Field(None, gt=0, description="lce only: default lce.beta")
    T_NI: Annotated[float | None, BeforeValidator(_optional_temperature), TEMPERATURE] = Field(
        None, description="lce only: default lce.T_NI")
    convention: Literal["multiplicative", "additive"] | None = Field(
        None, description="lce only: default lce.convention")

    @model_validator(mode="after")
    def _keys_of_the_type(self) -> MeshMaterial:
        allowed = MATERIAL_TYPES[self.type]
        for key in MATERIAL_TYPES["lce"]:
            if key not in allowed and getattr(self, key) is not None:
                raise _fail(f"not used by type {self.type} (thermally passive: no director or "
                            f"eq. 1 curve); its keys: type, {', '.join(allowed)}", key=key)
        if self.type == "neo_hookean":
            for key in ("E", "nu"):
                if getattr(self, key) is None:
                    raise _fail("required key is missing (type neo_hookean needs E and nu)",
                                key=key)
        return self

    def filled(self, lce: LCE) -> MeshMaterial:
        """An lce material with every key the ``lce`` section left to it (validated values)."""
        if self.type != "lce":
            return self
        defaults = {"E": lce.E, "nu": lce.nu, "alpha": lce.alpha, "beta": lce.beta,
                    "T_NI": lce.T_NI, "convention": lce.convention,
                    "director": ConstantDirector(vector=list(lce.director))}
        return self.model_copy(update={key: value for key, value in defaults.items()
                                       if getattr(self, key) is None})


BOUNDARY_KINDS = ("clamp", "symmetry", "roller", "displacement", "pressure")
BOUNDARY_FORMS = ("clamp, {symmetry: x|y|z}, {roller: x|y|z}, {displacement: [ux, uy, uz]} "
                  "(null = free) or {pressure: 2 kPa}")


class Boundary(Section):
    """A condition on one boundary surface, normalised:

    - ``clamp``: every displacement component zero;
    - ``symmetry`` (``axis``): u[axis] = 0 on a mirror plane (the analysis uses it as one);
    - ``roller`` (``axis``): u[axis] = 0, no mirror meaning;
    - ``displacement``: ``displacement[i]`` (m) or None (free), ramped with the load parameter;
    - ``pressure``: follower pressure ``pressure`` (Pa) on the deformed face, ramped likewise.
    """

    kind: Literal["clamp", "symmetry", "roller", "displacement", "pressure"]
    axis: int | None = Field(None, ge=0, le=2, description="symmetry, roller: 0 | 1 | 2")
    displacement: list[float | None] | None = Field(
        None, description="displacement: prescribed components (m), None = free")
    pressure: float | None = Field(None, description="pressure: Pa (positive pushes inward)")


def _boundary(value: Any) -> Any:
    """A boundary condition as a case file writes it -> ``Boundary``."""
    if isinstance(value, Boundary):
        return value
    if value == "clamp":
        return Boundary(kind="clamp")
    if isinstance(value, Mapping) and "kind" in value:  # the normalised (resolved) form
        try:
            return Boundary.model_validate(dict(value))
        except ValidationError as error:
            raise _first_error(error) from None
    refused = _fail(f"{_show(value)} is not allowed;{_suggest(value, ['clamp'])} choose "
                    f"{BOUNDARY_FORMS}")
    if not isinstance(value, Mapping) or len(value) != 1:
        raise refused
    ((kind, argument),) = value.items()
    if kind not in BOUNDARY_KINDS[1:]:
        raise _fail(f"{_show(kind)} is not a condition;{_suggest(kind, BOUNDARY_KINDS)} choose "
                    f"{BOUNDARY_FORMS}", key=str(kind))
    if kind in ("symmetry", "roller"):
        return Boundary(kind=kind, axis=_axis_index(argument, key=kind))
    if kind == "pressure":
        try:
            return Boundary(kind="pressure", pressure=parse_quantity(argument, PRESSURE))
        except PydanticCustomError as error:
            raise _fail(str(error), key="pressure") from None
    if not isinstance(argument, (list, tuple)) or len(argument) not in (2, 3):
        raise _fail(f"{_show(argument)} is not a displacement; give [ux, uy, uz] (lengths, "
                    "null = free), e.g. [0, null, 0.1 mm]", key="displacement")
    components = []
    for index, component in enumerate(argument):
        components.append(None if component is None else _coordinate(
            component, key=f"displacement[{index}]"))
    if all(component is None for component in components):
        raise _fail("every component is null (free): nothing is prescribed; remove the "
                    "condition or give a value", key="displacement")
    return Boundary(kind="displacement", displacement=components)


class Wall(Section):
    """A rigid plane through ``point`` with unit ``normal`` pointing into the free side (toward
    the body); penalty contact as the microvalve's. ``surface``: the boundary surface that may
    touch (None: the whole boundary)."""

    point: Annotated[list[float], BeforeValidator(_point)] = Field(
        description="a point of the plane [x, y, z] (m)")
    normal: Annotated[list[float], BeforeValidator(_unit_vector)] = Field(
        description="the plane's normal, toward the body (normalised)")
    penalty: Annotated[Literal["auto"] | float, BeforeValidator(_penalty), STIFFNESS_PER_VOLUME] = (
        Field("auto", description="auto (from modulus and element size) or N/m^3 (> 0)"))
    surface: str | None = Field(None, description="boundary surface that may touch (default: "
                                                  "the whole boundary)")


TEMPERATURE_FIELD_FORMS = ("uniform, {linear: x|y|z, points: [c0, c1], rise: [w0, w1]} or "
                           "{point_data: name}")


class TemperatureField(Section):
    """Where the heating acts: T(X, s) = T_ref + w(X) (T_ramp(s) - T_ref), w in [0, 1].

    - ``uniform``: w = 1;
    - ``linear``: w linear in coordinate ``axis``, ``rise[0]`` at ``points[0]``, ``rise[1]`` at
      ``points[1]`` (m), clipped to [0, 1];
    - ``point_data``: per-node temperatures (degC) in the mesh file, the field at
      temperature.final: w = (T - T_ref)/(T_final - T_ref).
    """

    kind: Literal["uniform", "linear", "point_data"] = "uniform"
    axis: int | None = Field(None, ge=0, le=2, description="linear: 0 | 1 | 2")
    points: list[float] | None = Field(None, description="linear: two coordinates (m)")
    rise: list[float] | None = Field(None, description="linear: w at the two points, in [0, 1]")
    point_data: str | None = Field(None, description="point_data: name in the mesh file")


def _temperature_field(value: Any) -> Any:
    """A temperature field as a case file writes it -> ``TemperatureField``."""
    if isinstance(value, TemperatureField):
        return value
    if value == "uniform":
        return TemperatureField()
    if isinstance(value, Mapping) and "kind" in value:
        try:
            return TemperatureField.model_validate(dict(value))
        except ValidationError as error:
            raise _first_error(error) from None
    if isinstance(value, Mapping) and set(value) == {"point_data"}:
        name = value["point_data"]
        if not isinstance(name, str) or not name:
            raise _fail(f"{_show(name)} is not a name of point data in the mesh file",
                        key="point_data")
        return TemperatureField(kind="point_data", point_data=name)
    if isinstance(value, Mapping) and "linear" in value:
        for key in value:
            if key not in ("linear", "points", "rise"):
                raise _fail(f"unknown key;{_suggest(key, ['points', 'rise'])} a linear field "
                            "takes: linear, points, rise", key=str(key))
        axis = _axis_index(value["linear"], key="linear")
        points, rise = value.get("points"), value.get("rise")
        if not isinstance(points, (list, tuple)) or len(points) != 2:
            raise _fail(f"{_show(points)}: give two coordinates [c0, c1] (lengths)",
                        key="points")
        points = [_coordinate(c, key=f"points[{i}]") for i, c in enumerate(points)]
        if points[0] == points[1]:
            raise _fail(f"{_show(points)}: the two points coincide; give c0 != c1",
                        key="points")
        if (not isinstance(rise, (list, tuple)) or len(rise) != 2
                or not all(isinstance(w, (int, float)) and not isinstance(w, bool)
                           and math.isfinite(w) and 0.0 <= w <= 1.0 for w in rise)):
            raise _fail(f"{_show(rise)}: give the heating fraction w at the two points, two "
                        "numbers in [0, 1] (1 = the full ramp)", key="rise")
        return TemperatureField(kind="linear", axis=axis, points=points,
                                rise=[float(w) for w in rise])
    raise _fail(f"{_show(value)} is not allowed;{_suggest(value, ['uniform'])} choose "
                f"{TEMPERATURE_FIELD_FORMS}")


class MeshTemperatureProgram(TemperatureProgram):
    """The heating programme and where it acts."""

    field: Annotated[TemperatureField, BeforeValidator(_temperature_field)] = Field(
        default_factory=TemperatureField,
        description=f"where the heating acts: {TEMPERATURE_FIELD_FORMS}")


class MeshGeometry(Section):
    """The mesh file and the length unit of its coordinates."""

    mesh: str = Field(description="mesh file: .msh, any meshio format, or a gmsh .geo; "
                                  "relative to the case file's folder")
    unit: Literal["m", "cm", "mm", "um", "nm"] = Field(
        "m", description="length unit of the mesh coordinates")

    @field_validator("mesh")
    @classmethod
    def _absolute(cls, value: str, info: ValidationInfo) -> str:
        """Stored absolute: a resolved case names the same file from any folder."""
        if not value.strip():
            raise _fail("empty; give the mesh file, e.g. valve.msh")
        path = Path(os.path.expanduser(value.strip()))
        if not path.is_absolute():
            base = (info.context or {}).get("case_dir") or Path.cwd()
            path = Path(base) / path
        return os.path.abspath(path)

    @property
    def mesh_path(self) -> Path:
        """The mesh file (absolute)."""
        return Path(self.mesh)

    @property
    def unit_scale(self) -> float:
        """Metres per unit of the mesh coordinates."""
        return UNITS_OF_LENGTH[self.unit]


class MeshFileMesh(Section):
    """Discretisation of the mesh read from the file."""

    refinement: int = Field(1, ge=1, le=10_000,
                            description="1 = the mesh as read; k = refined uniformly k - 1 "
                                        "times (x8 elements each in 3D, x4 in 2D)")
    element: Literal["quadratic"] = Field(
        "quadratic", description="quadratic displacement (linear meshes lifted) with an "
                                 "element-local discontinuous pressure")


def _walls_elsewhere(enabled: bool) -> bool:
    if enabled:
        raise _fail("scene mesh gives its rigid walls as a list, walls: [{point, normal, "
                    "penalty, surface}]; remove the contact section")
    return enabled


class MeshNoContact(NoContact):
    """The contact section of scene mesh: its walls are the ``walls`` list."""

    enabled: Annotated[bool, AfterValidator(_walls_elsewhere)] = Field(
        False, description="always false: walls are the walls list")


def _names_as_text(value: Any) -> Any:
    """Region names as strings: an unnamed gmsh group is its number (YAML reads 3: as int)."""
    if isinstance(value, Mapping):
        return {str(key) if isinstance(key, int) and not isinstance(key, bool) else key: item
                for key, item in value.items()}
    return value


class MeshCase(Case):
    """The user's device: a mesh file, a material per volume region, films, boundary
    conditions and walls by region name. ``materials`` of type lce are filled from the ``lce``
    section on validation."""

    hidden_keys: ClassVar[tuple[str, ...]] = ("film", "substrate", "contact", "clamp")

    scene: Literal["mesh"] = Field("mesh", description="which problem to set up")
    model: ModelName = Field(
        "3d", description="3d for tetrahedral/hexahedral meshes; plane_strain, plane_stress or "
                          "generalized_plane_strain for triangle/quadrilateral meshes (x-y)")
    geometry: MeshGeometry = Field(description="the mesh file")
    temperature: MeshTemperatureProgram = Field(  # type: ignore[assignment]
        default_factory=MeshTemperatureProgram, description="the heating programme")
    materials: Annotated[dict[str, MeshMaterial], BeforeValidator(_names_as_text)] = Field(
        default_factory=dict, description="volume region -> material")
    films: Annotated[dict[str, Film], BeforeValidator(_names_as_text)] = Field(
        default_factory=dict, description="boundary surface -> thin film (membrane)")
    boundaries: Annotated[dict[str, Annotated[Boundary, BeforeValidator(_boundary)]],
                          BeforeValidator(_names_as_text)] = Field(
        default_factory=dict, description=f"boundary surface -> {BOUNDARY_FORMS}")
    walls: list[Wall] = Field(default_factory=list, description="rigid planes (penalty contact)")
    mesh: MeshFileMesh = Field(  # type: ignore[assignment]
        default_factory=MeshFileMesh, description="discretisation")
    contact: MeshNoContact = Field(  # type: ignore[assignment]
        default_factory=MeshNoContact, description="walls are the walls list")

    @model_validator(mode="after")
    def _materials_filled_from_the_lce_section(self) -> MeshCase:
        for name, material in list(self.materials.items()):
            self.materials[name] = material.filled(self.lce)  # a dict item: no re-validation
        return self


CASE_CLASSES: dict[str, type[Case]] = {
    "cuboid": CuboidCase,
    "microvalve": MicrovalveCase,
    "wrinkling": WrinklingCase,
    "bilayer": BilayerCase,
    "mesh": MeshCase,
}
SCENES: tuple[str, ...] = tuple(CASE_CLASSES)
