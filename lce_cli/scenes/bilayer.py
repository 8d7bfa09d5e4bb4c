"""Bilayer (paper Fig. 6): a free LCE plate with a stiff film on top curls when heated.

Model
-----
* Plate ``geometry.length`` (x; along the director [1, 0, 0]) x ``geometry.width`` (y) x
  ``geometry.thickness`` (z), incompressible neo-Hookean LCE (mixed Q2/P1disc) with the
  eigen-stretch of eq. 1 (director x, T_ref = 30 degC).  Heating contracts it along x and
  stretches it along y; the film, which carries ~37x the plate's membrane stiffness, resists
  both, so the plate bends: convex toward the film along the director, concave across it (a
  saddle; lamination theory in :mod:`lce_cli.theory.bilayer_theory`).
* Film (``film.model``): ``membrane`` (default): a Saint-Venant-Kirchhoff membrane on the top
  face (:mod:`lce_cli.forms.membrane`): the film's bending stiffness is ~1e-4 of the plate's,
  its membrane stiffness is not; ``film.bending`` adds a regularising bending term
  (:class:`lce_cli.forms.membrane.GridBending`) that keeps the compressed film from
  wrinkling at the element scale (docs/bilayer.md, "Film bending"): ``auto`` (default) sizes
  it from the element size and the film's compressive membrane force
  (:func:`film_bending_modulus`; 100 x D_f for the shipped case), a number is that multiple
  of the film's D_f.  Every run reports what it costs the natural curvatures
  (``film_bending_effect``, check ``film_bending_regularisation``: warning above 1 %).
  ``resolved``:
  ``film.layers`` Q2 hex elements through the 986 nm, compressible neo-Hookean
  (``Region(thermal=False, inv_bulk=1/kappa)``), to verify the membrane (within 1 %).
* Director along x or y (:func:`director_axis`): ``*_parallel`` is along it,
  ``*_perpendicular`` across; a director that breaks a mid-plane symmetry (tilted, or out of
  the plane) is refused naming lce.director.
* Quarter plate (the shapes keep both mid-planes as symmetry planes): u_x = 0 on x = 0,
  u_y = 0 on y = 0, u_z = 0 at the bottom centre; this removes every rigid-body motion and
  nothing else (the plate is free).  Modes antisymmetric about a mid-plane (twist) are
  outside the quarter model.
* Load control on the smooth load parameter (linear in r), landing exactly on every
  ``study.report_temperatures``.  Stability at every converged step in each symmetry class of
  the quarter mesh (``study.symmetry_classes``: parity about x = 0 and y = 0; the path is SS,
  the others are the twist and mixed modes the quarter path cannot show): the number of
  unstable directions by the inertia of an LDL^T (rigorous; a change is bisected) and the
  lowest eigenvalue by shift-invert Lanczos (every step for SS, at the report temperatures for
  the others; a sign change is refined with ``locate_class_crossing``).  A bifurcation shows as a
  crossing, a smooth transition as none.

Curvatures (1/m) are measured on the deformed top surface (the film; in the resolved model
the film/LCE interface), positive when convex toward the film: kappa = -n . x_,aa / |x_,a|^2
on the node grid of the Q2 field (second-order differences, mirrored across the symmetry
planes, filtered (1/4, 1/2, 1/4) over neighbouring nodes to remove the vertex/mid-side
alternation of second differences on the Q2 lattice).  ``curvature_parallel``/
``curvature_perpendicular`` are the values at the plate centre, ``*_mean`` their averages over
the plate without a free-edge strip one thickness wide (where the film's end applies a
concentrated couple: a kink in the last element that sharpens under refinement and would
otherwise dominate the mean); ``*_edge`` the values at the middle of the free edges;
``*_overall`` the plate averages including that strip, from the angle the surface turns
through between the symmetry line and the free edge (:func:`turning_curvature`).
``surface_roughness``: the largest second difference (zig-zag) between neighbouring nodes of
the unfiltered curvatures in the interior over the larger mean curvature: a smooth surface
stays below ~0.5 (measured 0.35-0.4), a film wrinkling at the element scale gives 2-30 (a
warning above 1; the inertia count of the stability check is the rigorous test of an unstable
state, this one catches a path that has already jumped onto a wrinkled branch).
Curvatures differ through the thickness at finite strain (at 80 degC the LCE mid-plane is
curved 17 % more than the film, kappa/(1 - kappa d)): the film surface is the one reported
and compared with theory.

Shape rule (``shape``, ``shape_code``): ``flat`` (0) if the top surface's height range is
below 1 % of the plate thickness; ``saddle`` (1) if the mean curvatures have opposite signs
and each is at least half its natural (finite-strain, small-plate) value; otherwise
``cylinder``, curved along the director (2) or across it (3), whichever mean curvature is
larger.  The saddle/cylinder boundary is thus the size at which the minor curvature has fallen
to half its small-plate value.

Competing shape (``study.competing_shape``): at the final temperature the plate is started
from a cylinder curved across the director (the exact cylindrical mapping with the natural
transverse curvature) and relaxed by pseudo-transient continuation (Newton on K + c M with c
shrinking as the residual falls: a damped gradient flow, which runs downhill); if it stops on
an unstable equilibrium it is pushed along the negative mode and relaxed again.  Where it ends
(curvatures, shape, lowest eigenvalue, energy) is compared with the heating path's state.
"""

from __future__ import annotations

import math
import time

import numpy as np
import scipy.sparse as sp
from skfem import MeshHex

from lce_cli.analysis.checks import Checks
from lce_cli.analysis.symmetry import (
    SymmetryPlane,
    class_fixed_dofs,
    class_rigid_modes,
    kept_planes,
    parity_classes,
)
from lce_cli.config.errors import CaseError
from lce_cli.forms.membrane import GridBending, MembraneFilm, plate_bending_modulus
from lce_cli.forms.mixed import MixedAssembler
from lce_cli.meshing import bilayer_divisions, bilayer_plate_size
from lce_cli.model import Constraints, FEProblem, Region
from lce_cli.scenes.base import (
    Scene,
    SceneResult,
    SubspacePath,
    checkpointed_load_control,
    inverse_bulk_modulus,
    newton_options,
    output_mesh,
    shear_modulus,
    thermal_load,
)
from lce_cli.scenes.bilayer_stability import EigenTracker, stability_summary
from lce_cli.theory import bilayer_theory as theory
from lce_cli.theory.bilayer_theory import HALF, SHAPE_AXES, SHAPES  # noqa: F401 (re-export)

FLAT_HEIGHT = 0.01  # of the plate thickness
ROUGH = 1.0  # surface_roughness above which the film is taken as wrinkled at the mesh scale
# the quarter model's symmetry planes; a class name is the parity about x = 0, then y = 0
PLANES = (SymmetryPlane("x0", 0, 0.0, "antisymmetric_x"),
          SymmetryPlane("y0", 1, 0.0, "antisymmetric_y"))
CLASSES = {c.name: c for c in parity_classes(PLANES, {frozenset({"x0", "y0"}): "twist"})}
# the point supports that remove each rigid mode of a class (class_rigid_modes): (point, dof);
# R_y and R_x are fixed at the top centre together with T_x / T_y at the bottom centre (they
# always share a class: AS, SA), R_z by u_y at the corner (L/2, 0, 0)
RIGID_SUPPORTS = {"T_z": ("bottom", 2), "T_x": ("bottom", 0), "R_y": ("top", 0),
                  "T_y": ("bottom", 1), "R_x": ("top", 1), "R_z": ("corner", 1)}
AXIS_NAMES = "xy"
# film.bending: auto: a two-element wrinkle of the film buckles at this multiple of the
# laminate film's largest compressive membrane force N_f (at T_NI).  3.108 reproduces the
# former default 100 x D_f for the shipped 986 nm film on 0.125 mm elements, where that was
# measured to keep the film smooth to 80 degC (docs/bilayer.md, "Film bending"); N_f hardly
# depends on the film thickness (the stiff film's strain falls as 1/(E_f h)), so neither does
# the modulus, whereas 100 x D_f grows as h^3 (x 127 at 5 um: the plate's curvatures halved).
AUTO_BENDING_SAFETY = 3.108
REGULARISATION_LIMIT = 0.01  # its effect on the natural curvatures: warning above 1 %
PAPER = {"note": "Fig. 6 shows saddles at 70 and 80 degC for every aspect ratio drawn; no "
                 "curvature values are printed"}


# ----------------------------------------------------------------------------- geometry
plate_size = bilayer_plate_size  # (length along the director, width) (lce_cli.meshing)
divisions = bilayer_divisions  # the quarter plate's element counts (lce_cli.meshing)


def quarter_mesh(case) -> MeshHex:
    length, width = plate_size(case)
    t, counts = case.geometry.thickness, divisions(case)
    z = np.linspace(0.0, t, counts["z"] + 1)
    if counts["film"]:
        z = np.concatenate([z, t + np.linspace(0.0, case.film.thickness, counts["film"] + 1)[1:]])
    return MeshHex.init_tensor(np.linspace(0.0, 0.5 * length, counts["x"] + 1),
                               np.linspace(0.0, 0.5 * width, counts["y"] + 1), z)


def director_axis(case) -> int:
    """The in-plane axis (0: x, 1: y) the director lies along.  The quarter model imposes
    both mid-planes as symmetry planes and the curvatures are reported along/across the
    director, so a director the planes do not keep (tilted in the plane, or with a component
    out of it) is refused naming lce.director, never modelled with a symmetry it breaks."""
    n = np.asarray(case.lce.director, dtype=float)
    n = n / np.linalg.norm(n)
    _, notes = kept_planes(PLANES, n)
    if notes or abs(n[2]) > 1e-9:
        raise CaseError(
            f"{[float(round(v, 6)) for v in n]}: the bilayer's quarter model needs the "
            "director in the plate's plane along x or y ([1, 0, 0] or [0, 1, 0]), so that both"
            " mid-planes x = 0 and y = 0 are symmetry planes and the curvatures are along and"
            " across it" + (f" ({'; '.join(notes)})" if notes else
                            " (a director through the thickness has no in-plane axis)"),
            key="lce.director")
    return int(np.argmax(np.abs(n[:2])))


def laminate_film_force(case, load, load_parameter: float, axis: int,
                        bending_modulus: float = 0.0) -> dict:
    """The small-strain laminate of this case at one load parameter: natural curvatures
    (along, across the director) and the film's membrane forces (N/m, along, across)."""
    G = load.eigen_stretch_at(load_parameter)
    eps = [G[axis, axis] - 1.0, G[1 - axis, 1 - axis] - 1.0]
    return theory.laminate_with_film(case.geometry.thickness, case.lce.E, case.film.thickness,
                                     case.film.E, case.film.nu, *eps,
                                     bending_modulus=bending_modulus)


def film_bending_modulus(case, load, element_size: float, axis: int) -> tuple[float, dict]:
    """The film-bending term's modulus D (N m) and how it was sized (``film.bending``).

    A number: that multiple of the film's plate modulus D_f (the key's original meaning).
    ``auto``: D = AUTO_BENDING_SAFETY x N_f x (a / pi)^2 with a the in-plane element size and
    N_f the laminate film's largest compressive membrane force at T_NI (the largest eigen-
    strain eq. 1 gives; at T_final when cooling): the element-scale critical force D (pi/a)^2
    of a wrinkle two elements long is then a fixed multiple of what compresses the film,
    whatever its thickness; never below the film's own D_f."""
    film = case.film
    physical = plate_bending_modulus(film.E, film.thickness, film.nu)
    if film.bending != "auto":
        return float(film.bending) * physical, {"rule": f"{float(film.bending):g} x D_f",
                                                "D_f": physical}
    heating = case.temperature.final > case.temperature.reference
    extreme = max(1.0, load.load_parameter_at(case.lce.T_NI)) if heating else 1.0
    forces = laminate_film_force(case, load, extreme, axis)["film_force"]
    compression = max(0.0, -min(forces))
    modulus = max(physical, AUTO_BENDING_SAFETY * compression * (element_size / math.pi) ** 2)
    return modulus, {"rule": "auto", "D_f": physical, "film_force_compressive": compression,
                     "element_size": element_size, "multiple_of_D_f": modulus / physical,
                     "safety": AUTO_BENDING_SAFETY}


class Plate:
    """The quarter plate's problem, its top-surface node grid and the film term."""

    def __init__(self, case, load=None):
        self.case = case
        self.load = load or thermal_load(case)
        self.axis = director_axis(case)  # along the director: 0 (x) or 1 (y)
        self.length, self.width = plate_size(case)
        self.t = case.geometry.thickness
        self.counts = divisions(case)
        self.mesh = quarter_mesh(case)
        self.assembler = MixedAssembler(self.mesh, "3d")
        film = case.film
        centres_z = self.mesh.p[2, self.mesh.t].mean(axis=0)
        lce_elements = np.flatnonzero(centres_z < self.t)
        regions = [Region("lce", lce_elements, shear_modulus(case.lce.E, 0.5), 0.0, True)]
        self.membrane = None
        extra = []
        if film.model == "resolved":
            regions.append(Region("film", np.flatnonzero(centres_z > self.t),
                                  shear_modulus(film.E, film.nu),
                                  inverse_bulk_modulus(film.E, film.nu), thermal=False))
        else:
            tol = 1e-9 * self.t
            self.membrane = MembraneFilm(self.assembler.basis,
                                         lambda x: np.abs(x[2] - self.t) < tol,
                                         film.thickness, film.E, film.nu)
            extra.append(self.membrane)
        X = self.assembler.basis.doflocs
        # top-surface grid (z = t): Q2 nodes on a (2 nx + 1) x (2 ny + 1) lattice
        on_top = np.flatnonzero(np.abs(X[2] - self.t) < 1e-9 * self.t)
        xs, ys = np.unique(np.round(X[0, on_top], 12)), np.unique(np.round(X[1, on_top], 12))
        ix = np.searchsorted(xs, np.round(X[0, on_top], 12))
        iy = np.searchsorted(ys, np.round(X[1, on_top], 12))
        self.top_grid = np.full((xs.size, ys.size), -1, dtype=int)
        self.top_grid[ix, iy] = on_top
        if np.any(self.top_grid < 0):
            raise RuntimeError("top-surface node grid is incomplete")
        self.grid_x, self.grid_y = xs, ys
        self.bending, self.bending_sizing = None, {"rule": "none"}
        element = 2.0 * max(xs[1] - xs[0], ys[1] - ys[0])  # Q2: two node spacings
        if self.membrane is not None and getattr(film, "bending", 0.0) not in (0, 0.0):
            modulus, self.bending_sizing = film_bending_modulus(case, self.load, element,
                                                                self.axis)
            self.bending = GridBending(self.top_grid, (xs[1] - xs[0], ys[1] - ys[0]), modulus,
                                       film.nu, self.assembler.n_u)
            extra.append(self.bending)
        self.regions, self._class_problems = regions, {}
        self.problem = FEProblem(self.assembler, regions, self.load,
                                 self.class_constraints("SS"), extra)
        self.problem.total_energy = self.total_energy

    # ------------------------------------------------------------------ symmetry classes
    def class_constraints(self, name: str) -> Constraints:
        """Constraints of symmetry class ``name`` (``CLASSES``: parity of u about x = 0, then
        y = 0) from :func:`lce_cli.analysis.symmetry.class_fixed_dofs` (a symmetric field has
        the plane's normal component zero on it, an antisymmetric one the in-plane
        components), with the class's rigid-body modes (``class_rigid_modes``: SS: T_z; AS:
        T_x, R_y; SA: T_y, R_x; AA: R_z) removed by the point supports ``RIGID_SUPPORTS``."""
        if name not in CLASSES:
            raise ValueError(f"unknown symmetry class {name!r}; use one of {sorted(CLASSES)}")
        parity_class = CLASSES[name]
        X = self.assembler.basis.doflocs
        small = 1e-9 * max(self.length, self.width)
        axis_nodes = np.abs(X[0]) + np.abs(X[1]) < small
        points = {
            "bottom": np.flatnonzero(axis_nodes & (np.abs(X[2]) < small)),
            "top": np.flatnonzero(axis_nodes & (np.abs(X[2] - self.t) < small)),
            "corner": np.flatnonzero((np.abs(X[0] - 0.5 * self.length) < small)
                                     & (np.abs(X[1]) < small) & (np.abs(X[2]) < small))}
        fixed = [class_fixed_dofs(X, 3, parity_class, small)]
        for mode in class_rigid_modes(parity_class, 3):
            point, component = RIGID_SUPPORTS[mode]
            fixed.append(3 * points[point] + component)
        return Constraints(self.assembler.n_u, np.unique(np.concatenate(fixed)))

    def stability_view(self, name: str):
        """The problem whose stability hooks give class ``name``'s spectrum at a path state
        (the path itself is SS): a :class:`SubspacePath` over the class's own FEProblem (its
        constraints; the film bending mirrored with the class's parity)."""
        if name == "SS":
            return self.problem
        if name not in self._class_problems:
            extra = [self.membrane] if self.membrane is not None else []
            if self.bending is not None:
                parity = tuple(1 if letter == "S" else -1 for letter in name)
                extra.append(GridBending(self.top_grid, (self.grid_x[1] - self.grid_x[0],
                                                         self.grid_y[1] - self.grid_y[0]),
                                         self.bending.modulus, self.bending.nu,
                                         self.assembler.n_u, parity=parity))
            problem = FEProblem(self.assembler, self.regions, self.load,
                                self.class_constraints(name), extra)
            self._class_problems[name] = SubspacePath(self.problem, problem)
        return self._class_problems[name]

    # ------------------------------------------------------------------ measurements
    def top_positions(self, full: np.ndarray) -> np.ndarray:
        """Deformed positions (nx, ny, 3) of the top-surface grid."""
        X = self.assembler.basis.doflocs.T
        u = full[: self.assembler.n_u].reshape(-1, 3)
        return (X + u)[self.top_grid]

    def curvatures(self, full: np.ndarray) -> dict[str, float]:
        """Centre and mean curvatures (1/m, positive convex toward the film) and height range."""
        x = self.top_positions(full)
        raw_xx, raw_yy = surface_curvatures(x, self.grid_x[1] - self.grid_x[0],
                                            self.grid_y[1] - self.grid_y[0])
        kxx, kyy = smooth(raw_xx), smooth(raw_yy)
        # the interior: a free-edge strip one plate thickness wide is left out (the film's end
        # loads the edge by a concentrated couple: a local kink that grows as the mesh is refined)
        inside_x = self.grid_x <= max(0.5 * self.length - self.t, 0.25 * self.length) + 1e-12
        inside_y = self.grid_y <= max(0.5 * self.width - self.t, 0.25 * self.width) + 1e-12
        weights = np.outer(_trapezoid(inside_x.sum()), _trapezoid(inside_y.sum()))
        weights /= weights.sum()
        interior = np.ix_(inside_x, inside_y)
        height = float(x[..., 2].max() - x[..., 2].min())
        overall = [turning_curvature(x, spacing, axis) for axis, spacing in
                   ((0, self.grid_x[1] - self.grid_x[0]), (1, self.grid_y[1] - self.grid_y[0]))]
        # mesh-scale wrinkling of the film shows as a node-to-node zig-zag of the raw second
        # differences (docs/bilayer.md, "Film bending"); a curvature that merely varies over
        # the plate (small plates: over one thickness) has small second differences of it
        scale = max(abs(float(np.sum(weights * k[interior]))) for k in (kxx, kyy))
        jumps = [np.abs(np.diff(raw[interior], n=2, axis=axis)).max(initial=0.0)
                 for raw, axis in ((raw_xx, 0), (raw_yy, 1))]
        roughness = float(max(jumps) / scale) if scale > 0 else 0.0
        # measured along the grid axes x, y; reported along (parallel) and across
        # (perpendicular) the director, whichever axis it lies on
        by_axis = {"": (float(kxx[0, 0]), float(kyy[0, 0])),
                   "_mean": (float(np.sum(weights * kxx[interior])),
                             float(np.sum(weights * kyy[interior]))),
                   "_edge": (float(kxx[0, -1]), float(kyy[-1, 0])),
                   "_overall": (overall[0], overall[1])}
        along, across = self.axis, 1 - self.axis
        values = {"surface_roughness": roughness, "height": height}
        for suffix, pair in by_axis.items():
            values[f"curvature_parallel{suffix}"] = pair[along]
            values[f"curvature_perpendicular{suffix}"] = pair[across]
        return values

    def total_energy(self, state: np.ndarray, load_parameter: float) -> float:
        """Stored energy of the quarter plate (LCE + film), J.  The LCE part is the mixed
        functional at the state's pressures, which equals the elastic energy at equilibrium."""
        energy = self.problem.energy(state, load_parameter)
        if self.membrane is not None:
            full = self.problem.full_state(state, load_parameter)
            energy += self.membrane.energy(full)
        if self.bending is not None:
            energy += self.bending.energy(self.problem.full_state(state, load_parameter))
        return energy

    def natural(self, load_parameter: float) -> dict[str, float]:
        """Lamination-theory (small strain) and finite-strain natural curvatures of the film."""
        case = self.case
        G = self.load.eigen_stretch_at(load_parameter)
        along, across = self.axis, 1 - self.axis
        eps_par, eps_perp = G[along, along] - 1.0, G[across, across] - 1.0
        if abs(eps_par) < 1e-12:
            return {"laminate": (0.0, 0.0), "finite": (0.0, 0.0), "eigen_strain": (0.0, 0.0)}
        small = theory.natural_curvature_small_strain(
            self.t, case.lce.E, case.film.thickness, case.film.E, case.film.nu,
            eps_par, eps_perp)
        finite = theory.natural_curvature_finite_strain(
            self.t, shear_modulus(case.lce.E, 0.5), case.film.thickness, case.film.E,
            case.film.nu, G)["kappa"]  # (k_x, k_y): to along, across the director
        return {"laminate": small, "finite": (finite[along], finite[across]),
                "eigen_strain": (eps_par, eps_perp)}

    def regularisation_effect(self, load_parameter: float) -> dict:
        """What the film-bending term costs the natural curvatures at one load parameter: the
        finite-strain route (the FE's own reference) with the term's modulus D against the
        same route with the film's physical D_f, and the A-B-D laminate with D - D_f added
        (its film layer already has D_f).  ``effect``: the larger relative change of the
        two curvatures on the finite-strain route (the check's value)."""
        if self.bending is None:
            return {"effect": 0.0, "effect_laminate": 0.0, "modulus": 0.0}
        case, D = self.case, self.bending.modulus
        D_f = plate_bending_modulus(case.film.E, case.film.thickness, case.film.nu)
        G = self.load.eigen_stretch_at(load_parameter)
        along, across = self.axis, 1 - self.axis
        if abs(G[along, along] - 1.0) < 1e-12:
            return {"effect": 0.0, "effect_laminate": 0.0, "modulus": D}

        def finite(modulus):
            k = theory.FiniteStrainBilayer(self.t, shear_modulus(case.lce.E, 0.5),
                                           case.film.thickness, case.film.E, case.film.nu, G,
                                           bending_modulus=modulus).solve()["kappa"]
            return np.array([k[along], k[across]])

        with_term, physical = finite(D), finite(D_f)
        laminate = [np.array(laminate_film_force(case, self.load, load_parameter, self.axis,
                                                 modulus)["kappa"])
                    for modulus in (max(D - D_f, 0.0), 0.0)]
        return {"effect": float(np.max(np.abs(with_term / physical - 1.0))),
                "effect_laminate": float(np.max(np.abs(laminate[0] / laminate[1] - 1.0))),
                "curvatures_with_term": with_term.tolist(),
                "curvatures_physical_film": physical.tolist(), "modulus": D}


def smooth(values: np.ndarray) -> np.ndarray:
    """The (1/4, 1/2, 1/4) filter along both grid axes (mirrored at index 0, one-sided at the
    far edge).  Second differences on the Q2 node lattice alternate between vertex and
    mid-side nodes by ~2 % whatever the mesh (measured: 69.6/68.6 at h, 69.8/68.4 at h/2);
    the filtered value is mesh independent (69.1 at both)."""
    out = values.astype(float).copy()
    for axis in (0, 1):
        v = np.moveaxis(out, axis, 0)
        padded = np.concatenate([v[1:2], v, v[-1:]], axis=0)
        v = 0.25 * padded[:-2] + 0.5 * padded[1:-1] + 0.25 * padded[2:]
        out = np.moveaxis(v, 0, axis)
    return out


def _trapezoid(n: int) -> np.ndarray:
    w = np.ones(n)
    w[0] = w[-1] = 0.5
    return w


def _derivatives(x: np.ndarray, spacing: float, axis: int) -> tuple[np.ndarray, np.ndarray]:
    """First and second derivatives along ``axis`` of grid positions (nx, ny, 3), mirrored
    across the symmetry plane at index 0 (component ``axis`` changes sign), one-sided
    (second order) at the free edge."""
    x = np.moveaxis(x, axis, 0)
    mirror = x[1].copy()
    mirror[..., axis] *= -1.0
    padded = np.concatenate([mirror[None], x], axis=0)
    d1 = np.empty_like(x)
    d2 = np.empty_like(x)
    d1[:-1] = (padded[2:] - padded[:-2]) / (2 * spacing)
    d2[:-1] = (padded[2:] - 2 * padded[1:-1] + padded[:-2]) / spacing**2
    d1[-1] = (3 * x[-1] - 4 * x[-2] + x[-3]) / (2 * spacing)
    d2[-1] = (2 * x[-1] - 5 * x[-2] + 4 * x[-3] - x[-4]) / spacing**2
    return np.moveaxis(d1, 0, axis), np.moveaxis(d2, 0, axis)


def turning_curvature(x: np.ndarray, spacing: float, axis: int) -> float:
    """Plate-average curvature along ``axis`` (1/m, positive convex toward +z): on every grid
    line along ``axis`` the angle the tangent turns through from the symmetry line to the free
    edge over the arc length between them, averaged (trapezoid) across the plate.  Unlike the
    interior mean this includes the edge strip (the film's end couple bends it most) and needs
    only first derivatives, so it is what a uniform-curvature model of the whole plate sees."""
    a, _ = _derivatives(x, spacing, axis)
    b, _ = _derivatives(x, spacing, 1 - axis)
    normal = np.cross(a, b) if axis == 0 else np.cross(b, a)
    lines = np.moveaxis(x, axis, 0)
    tangents = np.moveaxis(a, axis, 0)
    normals = np.moveaxis(normal, axis, 0)
    t0 = tangents[0] / np.linalg.norm(tangents[0], axis=-1, keepdims=True)
    t1 = tangents[-1] / np.linalg.norm(tangents[-1], axis=-1, keepdims=True)
    n0 = normals[0] / np.linalg.norm(normals[0], axis=-1, keepdims=True)
    turned = np.arctan2(-np.einsum("ji,ji->j", t1, n0), np.einsum("ji,ji->j", t1, t0))
    arc = np.linalg.norm(np.diff(lines, axis=0), axis=-1).sum(axis=0)
    weights = _trapezoid(turned.size)
    return float(np.sum(weights * turned / arc) / weights.sum())


def surface_curvatures(x: np.ndarray, dx: float, dy: float) -> tuple[np.ndarray, np.ndarray]:
    """Normal curvatures along the deformed X and Y grid lines, kappa = -n.x_,aa/|x_,a|^2
    (positive convex toward +z), of a quarter surface grid (nx, ny, 3) with symmetry planes at
    index 0 of both axes."""
    a1, a11 = _derivatives(x, dx, 0)
    a2, a22 = _derivatives(x, dy, 1)
    n = np.cross(a1, a2)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    kxx = -np.einsum("xyi,xyi->xy", n, a11) / np.einsum("xyi,xyi->xy", a1, a1)
    kyy = -np.einsum("xyi,xyi->xy", n, a22) / np.einsum("xyi,xyi->xy", a2, a2)
    return kxx, kyy


def classify(values: dict[str, float], natural: tuple[float, float], thickness: float) -> int:
    """The shape code of the rule in the module docstring."""
    if values["height"] < FLAT_HEIGHT * thickness or natural[0] == 0.0:
        return 0
    k_par, k_perp = values["curvature_parallel_mean"], values["curvature_perpendicular_mean"]
    if (k_par * k_perp < 0 and abs(k_perp) >= HALF * abs(natural[1])
            and abs(k_par) >= HALF * abs(natural[0])):
        return 1
    return 2 if abs(k_par) >= abs(k_perp) else 3


def shape_name(code: int) -> str:
    return SHAPES[int(code)]


# ----------------------------------------------------------------------------- scene API
def build(case) -> Scene:
    plate = Plate(case)
    points, cells, cell_type = output_mesh(plate.mesh)
    return Scene("bilayer", plate.problem, plate.load, points, cells, cell_type,
                 info={"plate": plate, "problems": [plate.problem],
                       "mesh": {"divisions": plate.counts, "film_model": case.film.model,
                                "symmetry": "quarter"}})


def path_values(plate: Plate, state: np.ndarray, s: float) -> dict[str, float]:
    """Everything recorded per step: curvatures, natural curvatures, shape, film strain."""
    full = plate.problem.full_state(state, s)
    values = plate.curvatures(full)
    natural = plate.natural(s)
    values["curvature_parallel_laminate"] = natural["laminate"][0]
    values["curvature_perpendicular_laminate"] = natural["laminate"][1]
    values["curvature_parallel_finite_strain"] = natural["finite"][0]
    values["curvature_perpendicular_finite_strain"] = natural["finite"][1]
    values["eigen_strain_parallel"], values["eigen_strain_perpendicular"] = \
        natural["eigen_strain"]
    values["shape_code"] = float(classify(values, natural["finite"], plate.t))
    finite_perp = natural["finite"][1]
    values["perpendicular_fraction"] = (values["curvature_perpendicular_mean"] / finite_perp
                                        if finite_perp else math.nan)
    values["perpendicular_fraction_overall"] = (
        values["curvature_perpendicular_overall"] / finite_perp if finite_perp else math.nan)
    if plate.membrane is not None:
        low, high = plate.membrane.strain_range(full)
        values["film_strain_min"], values["film_strain_max"] = low, high
    values["energy"] = plate.total_energy(state, s)
    return values


def heating_targets(case, load) -> list[float]:
    """Load parameters of the report temperatures inside the heating range, then 1."""
    T0, T1 = case.temperature.reference, case.temperature.final
    low, high = min(T0, T1), max(T0, T1)
    targets = sorted({load.load_parameter_at(T) for T in case.study.report_temperatures
                      if low < T < high and T < case.lce.T_NI})
    return [s for s in targets if 0.0 < s < 1.0 - 1e-9] + [1.0]


HEATING_STAGE = "heating"  # checkpoint stages (``--resume``), in the order they run
STABILITY_STAGE = "stability"
COMPETING_STAGE = "competing shape"


def follow_heating(plate: Plate, case, callback, monitor=None, recorder=None,
                   data=None) -> dict:
    """Load control through the report temperatures to the final one.  Returns the states at
    the targets {load_parameter: state}.

    With a ``recorder`` every converged point is checkpointed (``HEATING_STAGE``, with
    ``data()``), and with ``--resume`` the path continues from the checkpoint: the rest of
    its segment from the checkpoint's state, load parameter and step size, then the later
    targets.  The states of targets passed before the interruption are not kept (None; the
    final state, the one the analysis uses, always is)."""
    from lce_cli.solver.continuation import load_control

    problem = plate.problem
    step_size = 1.0 / case.temperature.steps
    state, s0 = problem.initial_state(), 0.0
    states, offset = {}, {"steps": 0, "first": True}
    targets = heating_targets(case, plate.load)
    point = recorder.resume_point(HEATING_STAGE) if recorder is not None else None
    resumed_step = None
    if point is not None:
        state, s0 = point["state"], point["load_parameter"]
        offset.update(steps=point["step"], first=False)
        states = {target: None for target in targets if target < s0}
        if s0 in targets:
            states[s0] = state.copy()
        else:  # inside a segment: its step size goes on; a segment's start takes its own
            resumed_step = point["step_size"]

    def shifted(step, s, x, info):
        if step == 0 and not offset["first"]:
            return
        offset["first"] = False
        if monitor is not None:
            monitor(step, s, x, info)
        callback(offset["steps"] + step, s, x, info)

    options = dict(min_step=case.analysis.min_step, max_step=step_size,
                   newton_options=newton_options(case), keep_states=False)
    for target in targets:
        if target <= s0 and point is not None:
            continue  # reached before the interruption
        initial = resumed_step or min(step_size, target - s0)
        resumed_step = None
        if recorder is None:
            result = load_control(problem, state, s0, target, initial_step=initial,
                                  callback=shifted, **options)
        else:
            recorded = not offset["first"]
            offset["first"] = False
            result = checkpointed_load_control(
                problem, state, s0, target, recorder=recorder, stage=HEATING_STAGE,
                record=lambda k, s, x, info: callback(k, s, x, info), monitor=monitor,
                initial_step=initial, step_offset=offset["steps"], recorded=recorded,
                data=data, **options)
        offset["steps"] += result.steps
        state, s0 = result.final_state, target
        states[target] = state.copy()
    return states


CURVATURE_NAMES = ["curvature_parallel", "curvature_perpendicular", "curvature_parallel_mean",
                   "curvature_perpendicular_mean", "curvature_parallel_overall",
                   "curvature_perpendicular_overall"]
PER_TEMPERATURE = CURVATURE_NAMES + [
    "shape_code", "perpendicular_fraction", "perpendicular_fraction_overall",
    "curvature_parallel_finite_strain", "curvature_perpendicular_finite_strain",
    "curvature_parallel_laminate", "curvature_perpendicular_laminate"]


def _stability_values(tracker, s) -> dict:
    """The tracker's row at s as path values (empty if it has none there)."""
    if tracker is None or not tracker.rows or tracker.rows[-1][0] != s:
        return {}
    ratios = tracker.ratios()[-1]
    values = {"lowest_eigenvalue": float(np.nanmin(tracker.rows[-1][1:])),
              "eigenvalue_ratio": float(np.nanmin(ratios))}
    for name, mu, ratio, count in zip(tracker.classes, tracker.rows[-1][1:], ratios,
                                      tracker.unstable[-1], strict=True):
        values[f"lowest_eigenvalue_{name}"] = mu
        values[f"eigenvalue_ratio_{name}"] = float(ratio)
        values[f"unstable_directions_{name}"] = math.nan if count is None else float(count)
    return values


def _report(rows: list[dict], states: dict, load) -> tuple[dict, dict, dict, dict]:
    """Quantities, units, reference and the shapes from the path rows: the final state's,
    and each report temperature's under a ``_<T>`` suffix."""
    by_s = {row["load_parameter"]: row for row in rows}
    final = by_s[1.0]
    quantities = {name: final[name] for name in CURVATURE_NAMES + [
        "shape_code", "perpendicular_fraction", "perpendicular_fraction_overall"]}
    units = {name: "1/m" for name in CURVATURE_NAMES}
    units.update(shape_code="1", perpendicular_fraction="1", perpendicular_fraction_overall="1",
                 curvature_ratio="1", surface_roughness_max="1")
    quantities["surface_roughness_max"] = max(row["surface_roughness"] for row in rows)
    quantities["curvature_ratio"] = (final["curvature_perpendicular_mean"]
                                     / final["curvature_parallel_mean"]
                                     if final["curvature_parallel_mean"] else math.nan)
    reference = {}
    for key in ("parallel", "perpendicular"):
        reference[f"curvature_{key}"] = final[f"curvature_{key}_finite_strain"]
        reference[f"curvature_{key}_mean"] = final[f"curvature_{key}_finite_strain"]
        for route in ("laminate", "finite_strain"):
            quantities[f"curvature_{key}_{route}"] = final[f"curvature_{key}_{route}"]
            units[f"curvature_{key}_{route}"] = "1/m"
    shapes = {}
    for s in states:
        row = by_s[s]
        T = round(load.temperature_at(s), 6)
        tag = f"{T:g}".replace(".", "p")
        for name in PER_TEMPERATURE:
            quantities[f"{name}_{tag}"] = row[name]
            units[f"{name}_{tag}"] = units.get(name, "1/m" if "curvature" in name else "1")
        shapes[f"{T:g}"] = shape_name(row["shape_code"])
    return quantities, units, reference, shapes


def _self_checks(checks: Checks, plate: Plate, rows: list[dict], stability: dict | None,
                 regularisation: dict) -> None:
    """The run's own invariants: the film stays smooth (surface roughness), no symmetry class
    loses stability to the film's element-scale wrinkling, and the film-bending
    regularisation costs the natural curvatures at most 1 %."""
    roughest = max(rows, key=lambda row: row["surface_roughness"])
    first = next((row for row in rows if row["surface_roughness"] > ROUGH), None)
    checks.at_most("surface_roughness", roughest["surface_roughness"], ROUGH,
                   "the film surface is rough at the element scale"
                   + (f" from {first['temperature']:.1f} degC" if first else "")
                   + ": the compressed film wrinkles on this mesh; raise film.bending or refine"
                   " mesh.element_size (docs/bilayer.md)")
    if stability is not None:
        film_modes = [name for name, c in stability["crossings"].items()
                      if str(c.get("kind", "")).startswith("film wrinkling")]
        checks.add("film_mode_crossing", not film_modes, ",".join(film_modes) or "none", "none",
                   "a symmetry class turns unstable by the film's element-scale wrinkling (a "
                   "regularisation limit, not a plate bifurcation): raise film.bending or "
                   "refine mesh.element_size")
    rule = plate.bending_sizing["rule"]
    remedy = ("refine mesh.element_size (the auto modulus grows as the element size squared)"
              if rule == "auto" else "lower film.bending or use film.bending: auto")
    checks.at_most("film_bending_regularisation", regularisation["effect"],
                   REGULARISATION_LIMIT,
                   f"the film-bending term ({rule}) changes the natural (finite-strain) "
                   f"curvatures at T_final by more than 1 %; {remedy}")
    axis = AXIS_NAMES[plate.axis]
    if axis != "x":
        checks.note(f"director along {axis}: curvature_parallel is the {axis}-curvature, "
                    f"curvature_perpendicular the {AXIS_NAMES[1 - plate.axis]}-curvature")


def analyse(scene: Scene, case, recorder) -> SceneResult:
    """Heating path with stability in every class, the shapes, and the run's checks."""
    plate: Plate = scene.info["plate"]
    load = plate.load
    partial = getattr(recorder, "quantities", {})
    timing: dict[str, float] = {}
    tracker = (EigenTracker(plate, case.study.eigenvalues, case.study.symmetry_classes,
                            lanczos_at=heating_targets(case, plate.load))
               if case.analysis.stability else None)
    rows: list[dict] = []

    def callback(step, s, state, info):
        values = {**path_values(plate, state, s), **_stability_values(tracker, s)}
        rows.append({"load_parameter": s, "temperature": load.temperature_at(s), **values})
        partial.update({name: values[name] for name in CURVATURE_NAMES})
        if tracker is not None:  # a bracket holds states: checkpointed on its own, once,
            for stage, s_b, states_ab, data in tracker.bracket_checkpoints():  # before the step
                if stage not in written_brackets:
                    recorder.checkpoint(stage, step, s_b, states_ab, 0.0, data)
                    written_brackets.add(stage)
        recorder.record(step, s, state, values, info)

    def heating_data() -> dict:
        return {"rows": rows, "tracker": tracker.state_data() if tracker is not None else None,
                "done": bool(rows) and rows[-1]["load_parameter"] == 1.0}

    written_brackets: set[str] = set()
    resumed = recorder.resume_point(HEATING_STAGE)
    if resumed is not None:  # the path so far, as the interrupted run had it
        rows[:] = [{key: math.nan if value is None else value for key, value in row.items()}
                   for row in resumed["data"]["rows"]]
        partial.update({name: rows[-1][name] for name in CURVATURE_NAMES})
        if tracker is not None:
            tracker.restore(resumed["data"]["tracker"], resumed["load_parameter"],
                            resumed["state"], recorder.resume_point)
            written_brackets.update(stage for stage, *_ in tracker.bracket_checkpoints())
    started = time.perf_counter()
    states = follow_heating(plate, case, callback, tracker, recorder, heating_data)
    timing["heating_path"] = time.perf_counter() - started
    quantities, units, reference, shapes = _report(rows, states, load)
    final = rows[-1]
    regularisation = plate.regularisation_effect(1.0)
    quantities["film_bending_effect"] = regularisation["effect"]
    units["film_bending_effect"] = "1"
    extra: dict = {"paper": PAPER, "divisions": plate.counts, "film_model": case.film.model,
                   "length": plate.length, "width": plate.width,
                   "aspect_ratio": plate.length / plate.width,
                   "director_axis": AXIS_NAMES[plate.axis],
                   "curvature_axes": {"parallel": AXIS_NAMES[plate.axis],
                                      "perpendicular": AXIS_NAMES[1 - plate.axis]},
                   "film_bending": {**plate.bending_sizing, **regularisation},
                   "shape_rule": "flat: height < 1 % of t; saddle: mean curvatures of "
                                 "opposite sign, each >= 1/2 of its natural (finite-strain) "
                                 "value; else cylinder along the larger mean curvature",
                   "curvature_surface": "top (film) surface, positive convex toward the film",
                   "shape": shape_name(final["shape_code"]),
                   "shape_axis": SHAPE_AXES[int(final["shape_code"])], "shapes": shapes}
    if tracker is not None:
        done = recorder.resume_point(STABILITY_STAGE)
        if done is None:
            summary_q, summary_u, stability = stability_summary(tracker, load, case, recorder)
            recorder.checkpoint(STABILITY_STAGE, 0, 1.0, states[1.0], 0.0, {
                "done": True, "quantities": summary_q, "units": summary_u,
                "stability": stability})
        else:  # its table and modes are in results.h5 already
            summary_q = {key: math.nan if value is None else value
                         for key, value in done["data"]["quantities"].items()}
            summary_u, stability = done["data"]["units"], done["data"]["stability"]
        extra["stability"] = stability
        quantities.update(summary_q)
        units.update(summary_u)
    if case.study.competing_shape:
        done = recorder.resume_point(COMPETING_STAGE)
        if done is None:
            started = time.perf_counter()
            competing = competing_shape(plate, case, states[1.0], final)
            timing["competing_shape"] = time.perf_counter() - started
            recorder.checkpoint(COMPETING_STAGE, 0, 1.0, states[1.0], 0.0,
                                {"done": True, "competing": competing,
                                 "seconds": timing["competing_shape"]})
        else:
            competing = done["data"]["competing"]
            timing["competing_shape"] = done["data"]["seconds"]
        extra["competing_shape"] = competing
        quantities["competing_same_state"] = float(competing["same_state"])
        units["competing_same_state"] = "1"
    checks = Checks()
    _self_checks(checks, plate, rows, extra.get("stability"), regularisation)
    extra.update(stage_seconds=timing, **checks.summary_extra())
    return SceneResult(quantities, units, reference, extra)


# ----------------------------------------------------------------------------- competing shape
def cylinder_state(plate: Plate, curvature: float, axis: int, s: float) -> np.ndarray:
    """Free unknowns of the exact cylindrical bending (curvature of the top surface, signed,
    positive convex toward the film) about the in-plane axis normal to ``axis`` (axis 1: curved
    across the director)."""
    problem = plate.problem
    X = plate.assembler.basis.doflocs
    u = np.zeros((3, X.shape[1]))
    if curvature != 0.0:
        R = 1.0 / curvature
        r = R + (X[2] - plate.t)
        phi = X[axis] / R
        u[axis] = r * np.sin(phi) - X[axis]
        u[2] = plate.t - R + r * np.cos(phi) - X[2]
    full = np.zeros(plate.assembler.size)
    full[: plate.assembler.n_u] = u.T.ravel()
    state = np.zeros(problem.size)
    free = problem.mapping[: plate.assembler.n_u]
    keep = free >= 0
    state[free[keep]] = full[: plate.assembler.n_u][keep]
    return state


def relax(problem, state: np.ndarray, s: float, *, max_iterations: int = 400,
          rtol: float = 1e-9, damping: float | None = None) -> tuple[np.ndarray, dict]:
    """Pseudo-transient continuation to an equilibrium: (K + c M) dx = -R with c = c0 |R|/|R0|
    (switched evolution relaxation), each step capped at a tenth of the plate thickness (a cap
    that grows after descending steps was tried: 133 iterations instead of 105 on a 3 mm plate).
    A 4 mm plate uncurling from one cylinder to the other needs more than 200 steps."""
    from lce_cli.solver import linear
    from lce_cli.solver.newton import problem_norm, reference_norm

    norm = problem_norm(problem)
    mass = problem.mass()
    R = problem.residual(state, s)
    r0 = norm(R)
    reference = reference_norm(problem, state, s, R)
    K = problem.tangent(state, s)
    if damping is None:
        diag_k = np.abs(K.diagonal())
        diag_m = np.abs(mass.diagonal())
        active = diag_m > 0
        damping = 0.1 * float(np.median(diag_k[active] / diag_m[active]))
    cap = 0.1 * getattr(problem, "_plate_thickness", 1.0)
    history = [r0]
    for iteration in range(max_iterations):
        if history[-1] <= rtol * reference:
            return state, {"iterations": iteration, "converged": True, "residuals": history}
        c = damping * min(1.0, history[-1] / r0)
        step = linear.factorize(sp.csr_matrix(K + c * mass))(-R)
        biggest = np.abs(step[: problem.n_free_displacement]).max()
        if biggest > cap:
            step *= cap / biggest
        state = state + step
        R = problem.residual(state, s)
        history.append(norm(R))
        if not np.isfinite(history[-1]):
            break
        K = problem.tangent(state, s)
    return state, {"iterations": max_iterations, "converged": False, "residuals": history}


def competing_shape(plate: Plate, case, path_state: np.ndarray, path_values_final: dict) -> dict:
    """Start from a cylinder curved across the director at the final temperature, relax, and
    compare with the heating path's final state (module docstring)."""
    from lce_cli.solver.stability import lowest_eigenpairs

    problem = plate.problem
    problem._plate_thickness = plate.t
    natural = plate.natural(1.0)["finite"]
    start = cylinder_state(plate, natural[1], 1 - plate.axis, 1.0)  # across the director
    start_values = plate.curvatures(problem.full_state(start, 1.0))
    state, info = relax(problem, start, 1.0)
    values = path_values(plate, state, 1.0)
    mu, mode = lowest_eigenpairs(problem.tangent(state, 1.0), problem.mass(), 1)
    pushes = 0
    while mu[0] < 0 and pushes < 3:  # an unstable equilibrium: push along its mode, relax
        amplitude = 0.05 * plate.t / max(np.abs(mode[: problem.n_free_displacement, 0]).max(),
                                         1e-300)
        state, info = relax(problem, state + amplitude * mode[:, 0], 1.0)
        values = path_values(plate, state, 1.0)
        mu, mode = lowest_eigenpairs(problem.tangent(state, 1.0), problem.mass(), 1)
        pushes += 1
    difference = max(abs(values[k] - path_values_final[k]) / max(abs(path_values_final[k]),
                                                                 1e-300)
                     for k in ("curvature_parallel_mean", "curvature_perpendicular_mean"))
    return {"start": {k: start_values[k] for k in ("curvature_parallel_mean",
                                                   "curvature_perpendicular_mean")},
            "end": {k: values[k] for k in ("curvature_parallel", "curvature_perpendicular",
                                           "curvature_parallel_mean",
                                           "curvature_perpendicular_mean", "energy")},
            "end_shape": shape_name(values["shape_code"]),
            "end_axis": SHAPE_AXES[int(values["shape_code"])],
            "lowest_eigenvalue": float(mu[0]), "pushes": pushes,
            "relaxation_iterations": info["iterations"], "converged": info["converged"],
            "path_energy": path_values_final["energy"],
            "relative_difference_to_path": difference, "same_state": bool(difference < 1e-3)}
