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
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    PrivateAttr,
    model_validator,
)
from pydantic_core import PydanticCustomError

from lce_cli.config.units import (
    STIFFNESS_PER_VOLUME,
    HighPressure,
    Length,
    Pressure,
    Temperature,
    TemperatureDifference,
    ThinLength,
    looks_like_quantity,
    parse_positive_quantity,
)

SceneName = Literal["cuboid", "microvalve", "wrinkling", "bilayer"]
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
    model_config = ConfigDict(extra="forbid", validate_assignment=True, allow_inf_nan=False)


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


CASE_CLASSES: dict[str, type[Case]] = {
    "cuboid": CuboidCase,
    "microvalve": MicrovalveCase,
    "wrinkling": WrinklingCase,
    "bilayer": BilayerCase,
}
SCENES: tuple[str, ...] = tuple(CASE_CLASSES)
