"""Symmetry planes as data, and the parity classes a scene's stability is split into.

A mirror plane with unit normal e_a through x_a = c maps a point x to R x (x_a -> 2c - x_a)
and a displacement u to R u (the a-component changes sign).  If the body, its supports, its
director field and its temperature are all mirror symmetric, the tangent stiffness at a
mirror-symmetric state commutes with the reflection, so it splits exactly into two blocks:

* symmetric fields, u(R x) = R u(x): on the plane u_a = 0 (the normal component vanishes);
* antisymmetric fields, u(R x) = -R u(x): on the plane the in-plane components vanish.

With k planes there are 2^k parity classes; each class is the reduced model (one 2^k-th of the
body) with the conditions above on every plane.  The heating path stays in the fully
symmetric class (the fundamental path); stability asks for the lowest eigenvalue in every
class, and the first class whose eigenvalue crosses zero names the buckling mode.

A director n is mirror symmetric when R n = +-n (n is a line: n and -n are the same state),
i.e. when n_a = 0 or n is along e_a.  A tilted director breaks the plane; it is then dropped
(the model covers both sides of it) and the run says so, never imposing a symmetry the input
breaks.

Rigid-body modes of a free body fall into classes too: a translation along e_b is symmetric
about plane a unless b = a; a rotation about e_b (an axial vector) is symmetric about plane a
only if b = a.  A class that contains a rigid mode needs it removed (a point support) before
its lowest eigenvalue means anything.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

AXES = "xyz"


@dataclass(frozen=True)
class SymmetryPlane:
    """A mirror plane x[axis] = position; ``mode`` names a mode antisymmetric about it."""

    name: str
    axis: int
    position: float
    mode: str = ""

    def reflect(self, points: np.ndarray) -> np.ndarray:
        """Mirror images of points (dim, n)."""
        image = np.array(points, dtype=float, copy=True)
        image[self.axis] = 2.0 * self.position - image[self.axis]
        return image


@dataclass(frozen=True)
class ParityClass:
    """One parity (+1 symmetric, -1 antisymmetric) per plane."""

    planes: tuple[SymmetryPlane, ...]
    parities: tuple[int, ...]
    label: str

    @property
    def name(self) -> str:
        """'S'/'A' per plane in order, e.g. 'SAS' ('' with no planes)."""
        return "".join("S" if p > 0 else "A" for p in self.parities)

    @property
    def is_fundamental(self) -> bool:
        return all(p > 0 for p in self.parities)

    def parity(self, plane_name: str) -> int:
        for plane, parity in zip(self.planes, self.parities, strict=True):
            if plane.name == plane_name:
                return parity
        raise KeyError(plane_name)


def director_keeps(plane: SymmetryPlane, director: Sequence[float], tolerance: float = 1e-9
                   ) -> bool:
    """Does the reflection map the director n to +-n?  (n_a = 0 or n along e_a.)"""
    n = np.asarray(director, dtype=float)
    n = n / np.linalg.norm(n)
    normal_part = abs(n[plane.axis]) if plane.axis < n.size else 0.0
    return normal_part < tolerance or abs(normal_part - 1.0) < tolerance


def kept_planes(planes: Iterable[SymmetryPlane], director: Sequence[float] | None
                ) -> tuple[list[SymmetryPlane], list[str]]:
    """The planes the director keeps, and one note per plane it breaks."""
    kept, notes = [], []
    for plane in planes:
        if director is None or director_keeps(plane, director):
            kept.append(plane)
        else:
            shown = [round(float(c), 6) for c in np.asarray(director, dtype=float)]
            notes.append(f"director {shown} breaks the"
                         f" {plane.name} symmetry ({AXES[plane.axis]} = {plane.position:.6g} m):"
                         " the model covers both sides of it")
    return kept, notes


def class_label(planes: Sequence[SymmetryPlane], parities: Sequence[int],
                combined: dict[frozenset[str], str] | None = None) -> str:
    """'fundamental' for the symmetric class, else the antisymmetric planes' mode names (a
    scene may name combinations, e.g. {frozenset({'midwidth', 'midheight'}): 'twist'})."""
    antisymmetric = [p for p, parity in zip(planes, parities, strict=True) if parity < 0]
    if not antisymmetric:
        return "fundamental"
    key = frozenset(p.name for p in antisymmetric)
    if combined and key in combined:
        return combined[key]
    return "+".join(p.mode or f"antisymmetric_{p.name}" for p in antisymmetric)


def parity_classes(planes: Sequence[SymmetryPlane],
                   combined: dict[frozenset[str], str] | None = None) -> list[ParityClass]:
    """All 2^k classes, the fully symmetric one first, then by the number of antisymmetric
    planes (single-plane modes before combinations)."""
    planes = tuple(planes)
    combos = sorted(itertools.product((1, -1), repeat=len(planes)),
                    key=lambda parities: (sum(p < 0 for p in parities), parities))
    return [ParityClass(planes, tuple(c), class_label(planes, c, combined)) for c in combos]


def on_plane(doflocs: np.ndarray, plane: SymmetryPlane, tolerance: float) -> np.ndarray:
    return np.abs(doflocs[plane.axis] - plane.position) < tolerance


def plane_fixed_dofs(doflocs: np.ndarray, dim: int, plane: SymmetryPlane, parity: int,
                     tolerance: float) -> np.ndarray:
    """Displacement dofs (node-major numbering, dim per node) that vanish on the plane for the
    given parity: the normal component if symmetric, the in-plane ones if antisymmetric."""
    nodes = np.flatnonzero(on_plane(doflocs, plane, tolerance))
    components = [plane.axis] if parity > 0 else [c for c in range(dim) if c != plane.axis]
    return (dim * nodes[:, None] + np.asarray(components, dtype=int)[None, :]).ravel()


def class_fixed_dofs(doflocs: np.ndarray, dim: int, parity_class: ParityClass,
                     tolerance: float) -> np.ndarray:
    """The union of every plane's conditions for the class."""
    parts = [plane_fixed_dofs(doflocs, dim, plane, parity, tolerance)
             for plane, parity in zip(parity_class.planes, parity_class.parities, strict=True)]
    if not parts:
        return np.zeros(0, dtype=int)
    return np.unique(np.concatenate(parts))


# ----------------------------------------------------------------------------- rigid modes
def rigid_modes(doflocs: np.ndarray, dim: int) -> dict[str, np.ndarray]:
    """Translations 'T_x', ... and rotations 'R_z' (2D) / 'R_x', 'R_y', 'R_z' (3D) about the
    origin, as node-major displacement vectors."""
    n = doflocs.shape[1]
    modes = {}
    for b in range(dim):
        u = np.zeros((n, dim))
        u[:, b] = 1.0
        modes[f"T_{AXES[b]}"] = u.ravel()
    axes = [2] if dim == 2 else [0, 1, 2]
    for b in axes:
        omega = np.zeros(3)
        omega[b] = 1.0
        points = np.zeros((n, 3))
        points[:, :dim] = doflocs[:dim].T
        u = np.cross(omega, points)[:, :dim]
        modes[f"R_{AXES[b]}"] = u.ravel()
    return modes


def rigid_mode_parity(mode: str, plane: SymmetryPlane) -> int:
    """+1 if the rigid mode is symmetric about the plane, -1 if antisymmetric."""
    kind, axis = mode[0], AXES.index(mode[2])
    if kind == "T":
        return -1 if axis == plane.axis else 1
    return 1 if axis == plane.axis else -1


def class_rigid_modes(parity_class: ParityClass, dim: int) -> list[str]:
    """The rigid modes that live in the class (to be removed by point supports)."""
    names = [f"T_{AXES[b]}" for b in range(dim)] + (
        ["R_z"] if dim == 2 else ["R_x", "R_y", "R_z"])
    return [m for m in names
            if all(rigid_mode_parity(m, plane) == parity
                   for plane, parity in zip(parity_class.planes, parity_class.parities,
                                            strict=True))]


# ----------------------------------------------------------------------------- mirroring
def mirror_field(source_points: np.ndarray, source_values: np.ndarray,
                 target_points: np.ndarray, reflections: Sequence[tuple[SymmetryPlane, int]],
                 scale: float) -> np.ndarray:
    """A displacement field on a reduced mesh extended by mirroring to a larger mesh.

    ``source_points`` (dim, n_s), ``source_values`` (n_s, dim), ``target_points`` (dim, n_t);
    ``reflections``: (plane, parity) for each plane the target extends past, the source lying
    on the side x[axis] <= position.  A target node beyond a plane is reflected back and takes
    ``parity * R u`` of its image.  Nodes are matched exactly (to 1e-9 of ``scale``): the
    target mesh must be the source mesh and its mirror images.
    """
    from scipy.spatial import cKDTree

    points = np.array(target_points, dtype=float, copy=True)
    factor = np.ones(points.shape[1])
    flips = np.ones((points.shape[1], source_values.shape[1]))
    for plane, parity in reflections:
        beyond = points[plane.axis] > plane.position + 1e-12 * scale
        points[plane.axis, beyond] = 2.0 * plane.position - points[plane.axis, beyond]
        factor[beyond] *= parity
        flips[beyond, plane.axis] *= -1.0
    tree = cKDTree(np.asarray(source_points, dtype=float).T / scale)
    distance, index = tree.query(points.T / scale)
    if np.max(distance, initial=0.0) > 1e-9:
        raise ValueError("mirror_field: the target mesh is not the source mesh mirrored"
                         f" (a node is {np.max(distance) * scale:.3g} m from its image)")
    return source_values[index] * flips * factor[:, None]


def antisymmetric_planes(parity_class: ParityClass | None) -> set[str]:
    """Names of the planes a class is antisymmetric about (empty for None)."""
    if parity_class is None:
        return set()
    return {p.name for p, parity in zip(parity_class.planes, parity_class.parities,
                                        strict=True) if parity < 0}


def extend_mode(source_points: np.ndarray, mode: np.ndarray, target_points: np.ndarray,
                parity_class: ParityClass, scale: float) -> np.ndarray:
    """A class's mode (n_s, dim) on the reduced model extended to a model that spans the
    planes the class is antisymmetric about (mirrored with parity -1; the planes it is
    symmetric about are kept by both models).  Returns the node-major vector."""
    reflections = [(p, -1) for p in parity_class.planes
                   if p.name in antisymmetric_planes(parity_class)]
    return mirror_field(source_points, mode, target_points, reflections, scale).ravel()
