"""Rigid planar walls enforced by a penalty on the gap at surface quadrature points.

Convention
----------
A wall is the plane {x : n . x = offset} with the unit normal n pointing *from the wall into
the body*; the admissible side is n . x >= offset.  For a surface point with reference
position X and displacement u the gap is

    g(X, u) = n . (X + u) - offset,          g >= 0 admissible, g < 0 penetration.

``offset`` is n . (any point of the wall); it may depend on the load parameter s (a wall that
moves with the load).  Friction is not modelled: the wall pushes along n only.

Weak form (derived once)
------------------------
The penalty regularises the contact constraint g >= 0 by the energy, integrated over the
candidate contact surface Gamma_0 in the *reference* configuration,

    Pi_c(u) = 1/2 eps int_Gamma0 <-g>^2 dA,       <x> = max(0, x),

with eps the penalty (N/m^3 = Pa/m).  Its first variation, with dg = n . du, is

    dPi_c = int_Gamma0 eps <-g> (-n . du) dA = -int_Gamma0 t_N n . du dA,   t_N = eps <-g>,

so the wall exerts the traction t_N n on the body (t_N >= 0, in Pa, a *nominal* pressure:
force per reference area, because the surface measure is that of Gamma_0; the wall is not
a follower load, which keeps Pi_c a potential and the tangent symmetric).  In the residual
R = f_int - f_ext this adds, per node a (shape function N_a) and component i,

    R_ai += -int_Gamma0 t_N n_i N_a dA,

and the consistent tangent, d<-g>/du = -H(-g) n (H the Heaviside: the active set), is

    K_ai,bk += eps int_Gamma0 H(-g) n_i n_k N_a N_b dA,

positive semidefinite (penalty n (x) n on the active points).  Both are evaluated at the
quadrature points of the facets (the penalty itself is *defined* by that quadrature: the
integrand has a kink along the contact front, so the rule is not exact there, which is the
usual node-to-surface/Gauss-point penalty and converges as the facets are refined).  As
eps -> infinity the penetration ~ t_N / eps -> 0 and the solution tends to the constrained
one with an O(1/eps) error.

Facets and quadrature
---------------------
The facets are the quadrilaterals of Q2 hexahedra, the triangles of tetrahedra (P2 or the
CCR element: P2 plus face and interior bubbles) or, in 2D, the edges of quadrilaterals and
triangles.  Each is the image of a reference facet R, [0, 1]^2, the triangle
{xi, eta >= 0, xi + eta <= 1} (|R| = 1/2) or [0, 1], and a rule (xi_q, w_q) on R gives
dA_q = |det DG(xi_q)| w_q (scikit-fem's ``FacetBasis.dx``; |det DG| = 2 * area on an affine
triangle), so a rule's weights must sum to |R| for its dA to sum to the facet measure.
The default penalty rule integrates the smooth part of the tangent integrand N_a N_b
exactly: degree 4 on quadrilaterals and edges (Q2 / P2 traces; 3 x 3 or 3 Gauss points),
degree 6 on triangles, where the CCR trace is P2 plus the cubic face bubble (12 points; the
degree-4 rule has 6 points for a facet's 7 trace functions, so a contact zone of one facet,
a first touch, would have a penetration mode that no penalty point sees, and even a whole
face of 16 such facets has one: its 96 points see 60 of its 61 trace functions).  The
diagnostics of :meth:`PenaltyWall.statistics` use a separate, finer sampling of R
(:func:`_sampling_rule`, :func:`_triangle_sampling_rule`): the composite midpoint rule on
samples^(d-1) congruent sub-cells (sub-squares, or the sub-triangles of the uniform
subdivision of the triangle's edges into ``samples``), whose points all lie in R.

In 2D (plane strain/stress) dA is a length and forces are per unit out-of-plane thickness
(N/m), as in the assembler's residual.  Everything is vectorised over facets and points.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from skfem import CellBasis, FacetBasis
from skfem.refdom import RefTri

Offset = float | Callable[[float], float]


def auto_penalty(youngs_modulus: float, element_size: float, factor: float = 100.0) -> float:
    """eps = factor * E / h (N/m^3).

    Why: a contact pressure p that is a fraction eta of E (eta ~ 0.01-0.3 for the strains of
    interest) penetrates delta = p / eps = (eta / factor) h, i.e. a small fraction of an element
    (0.3 % of h at eta = 0.3 with the default factor 100), so the contact geometry is resolved
    better than the mesh itself.  At the same time the penalty stiffness of a surface node,
    ~ eps h^(d-1), is only ``factor`` times the elastic stiffness of its element,
    ~ E h^(d-2), so the tangent's conditioning and Newton's active-set iterations stay mild.
    Raising ``factor`` tightens the constraint at the cost of both, and the round-off floor
    of the residual grows with eps (at factor 1e4 a residual tolerance of 1e-11 relative to
    the load is no longer reachable in double precision); the wall statistics
    (``penetration_per_size``) show which side a chosen value is on.
    """
    if youngs_modulus <= 0 or element_size <= 0 or factor <= 0:
        raise ValueError("auto_penalty needs a positive modulus, element size and factor")
    return float(factor * youngs_modulus / element_size)


def resolve_penalty(setting: float | str, youngs_modulus: float, element_size: float,
                    factor: float = 100.0) -> float:
    """The penalty from a case setting: the string ``"auto"`` or a number (N/m^3) that
    overrides the automatic value."""
    if isinstance(setting, str):
        if setting.strip().lower() != "auto":
            raise ValueError(f"penalty must be 'auto' or a number in N/m^3, got {setting!r}")
        return auto_penalty(youngs_modulus, element_size, factor)
    value = float(setting)
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"penalty must be positive, got {setting!r}")
    return value


class PenaltyWall:
    """A rigid, frictionless planar wall acting on a set of boundary facets by a gap penalty.

    Parameters
    ----------
    basis: the assembler's scalar displacement ``CellBasis`` (``MixedAssembler.basis``: Q2 on
        hexahedra and quadrilaterals, P2 or CCR on tetrahedra and triangles); its dof
        numbering is reused so that node numbers match the displacement numbering
        dof = dim * node + component of :class:`lce_cli.model.FEProblem`.
    facets: boundary facet indices, or a predicate ``x -> bool array`` passed to
        ``mesh.facets_satisfying(..., boundaries_only=True)`` (the candidate contact surface).
    normal: unit normal of the wall pointing into the body (normalised here; in 2D a length-2
        vector, or length 3 with a zero third component).
    offset: n . (a point of the wall), a number or a function of the load parameter.
    penalty: eps in N/m^3 (see :func:`auto_penalty`).
    intorder: facet quadrature order of the penalty integral; ``None`` (default) is 4 on
        quadrilateral facets and edges (three Gauss points per facet direction, exact for the
        smooth part of the Q2 / P2 integrand) and 6 on triangular facets (exact for the CCR
        trace, P2 plus the cubic face bubble); see the module docstring.
    samples: sub-cells per facet edge of the sampling used by :meth:`statistics` for the
        contact measure (midpoint rule on samples^(d-1) sub-squares or sub-triangles) and the
        maximum penetration (those midpoints plus the closed lattice j/samples, facet edges
        and corners included), so that these are resolved to h / samples instead of to the
        spacing of the few Gauss points.
    """

    def __init__(self, basis: CellBasis, facets: np.ndarray | Callable, normal, offset: Offset,
                 penalty: float, intorder: int | None = None, samples: int = 8):
        mesh = basis.mesh
        self.dim = mesh.dim()
        if callable(facets):
            facets = mesh.facets_satisfying(facets, boundaries_only=True)
        self.facets = np.asarray(facets, dtype=np.int64)
        if self.facets.size == 0:
            raise ValueError("a contact wall needs at least one facet")
        n = np.asarray(normal, dtype=float).ravel()
        if n.size == 3 and self.dim == 2:
            if abs(n[2]) > 1e-12 * np.linalg.norm(n):
                raise ValueError("a 2D wall normal must lie in the plane")
            n = n[:2]
        if n.size != self.dim or np.linalg.norm(n) == 0:
            raise ValueError(f"the wall normal must be a non-zero {self.dim}-vector")
        self.normal = n / np.linalg.norm(n)
        self._offset = offset
        if penalty <= 0:
            raise ValueError("the penalty must be positive")
        self.penalty = float(penalty)
        self.n_u = self.dim * basis.N
        self.triangular_facets = issubclass(mesh.brefdom, RefTri)
        if intorder is None:
            intorder = 6 if self.triangular_facets else 4
        self.facet_basis = FacetBasis(mesh, basis.elem, facets=self.facets, intorder=intorder,
                                      dofs=basis.dofs)
        self._quad = _SurfacePoints(self.facet_basis, self.normal)
        rule = (_triangle_sampling_rule(samples) if self.triangular_facets
                else _sampling_rule(self.dim - 1, samples))
        self._sample = _SurfacePoints(
            FacetBasis(mesh, basis.elem, facets=self.facets, dofs=basis.dofs, quadrature=rule),
            self.normal)

    # ------------------------------------------------------------------ geometry
    def offset(self, load_parameter: float = 0.0) -> float:
        if callable(self._offset):
            return float(self._offset(load_parameter))
        return float(self._offset)

    @property
    def element_size(self) -> float:
        """Mean size h of the contact facets, for :func:`auto_penalty`: the length of an edge,
        sqrt(area) of a quadrilateral (the geometric mean of its sides), and sqrt(2 * area)
        of a triangle (the side of the square it is half of: exactly the spacing h of a
        tetrahedral mesh made by cutting h-cubes, i.e. the value of the hexahedral mesh of
        the same spacing, and 0.93 times the side of an equilateral triangle)."""
        measure = self.facet_basis.dx.sum(axis=1)
        if self.triangular_facets:
            return float(np.mean(np.sqrt(2.0 * measure)))
        return float(np.mean(measure ** (1.0 / (self.dim - 1))))

    def gap(self, u_full: np.ndarray, load_parameter: float = 0.0) -> np.ndarray:
        """g = n . (X + u) - offset at the penalty quadrature points (facets, points); a full
        state (displacements then pressures) is accepted and cut to its displacements."""
        return self._quad.gap(np.asarray(u_full)[: self.n_u], self.offset(load_parameter))

    # ------------------------------------------------------------------ FEProblem term
    def energy(self, u_full: np.ndarray, load_parameter: float = 0.0) -> float:
        """1/2 eps int <-g>^2 dA over the reference surface (J, or J/m in 2D)."""
        penetration = np.maximum(0.0, -self.gap(u_full, load_parameter))
        return float(0.5 * self.penalty * np.sum(penetration**2 * self._quad.weights))

    def residual(self, u_full: np.ndarray, load_parameter: float) -> np.ndarray:
        """-int t_N n_i N_a dA on every displacement dof (full numbering)."""
        u_full = np.asarray(u_full)[: self.n_u]
        q = self._quad
        pressure = self.penalty * np.maximum(0.0, -q.gap(u_full, self.offset(load_parameter)))
        nodal = np.einsum("afq,fq->af", q.values, pressure * q.weights)  # int t_N N_a dA
        values = -nodal[:, :, None] * self.normal  # (a, f, i)
        rows = self.dim * q.dofs[:, :, None] + np.arange(self.dim)
        return np.bincount(rows.ravel(), weights=values.ravel(), minlength=self.n_u)

    def active(self, u_full: np.ndarray, load_parameter: float) -> np.ndarray:
        """H(-g) at the penalty points (facets, points): the points the tangent includes."""
        return self.gap(u_full, load_parameter) < 0.0

    def tangent(self, u_full: np.ndarray, load_parameter: float):
        """COO triplets of eps int H(-g) n_i n_k N_a N_b dA, or None with no point active.

        Only facets with an active point are assembled, and entries whose shape-function
        product vanishes (Q2 functions not supported on the facet) or whose n_i n_k is zero
        (axis-aligned walls) are dropped, so the pattern stays that of the contact zone."""
        q = self._quad
        active = self.active(u_full, load_parameter)
        touched = np.flatnonzero(active.any(axis=1))
        if touched.size == 0:
            return None
        weights = self.penalty * active[touched] * q.weights[touched]
        N = q.values[:, touched]
        M = np.einsum("afq,bfq,fq->fab", N, N, weights)  # (f, a, b)
        nn = np.outer(self.normal, self.normal)
        keep_ab = np.abs(M) > 1e-14 * np.abs(M).max()
        f, a, b = np.nonzero(keep_ab)
        dofs = q.dofs[:, touched]
        node_a, node_b = dofs[a, f], dofs[b, f]
        i, k = np.nonzero(nn != 0.0)
        rows = (self.dim * node_a[:, None] + i[None, :]).ravel()
        cols = (self.dim * node_b[:, None] + k[None, :]).ravel()
        values = (M[f, a, b][:, None] * nn[i, k][None, :]).ravel()
        return rows, cols, values

    # ------------------------------------------------------------------ diagnostics
    def statistics(self, u_full: np.ndarray,
                   load_parameter: float = 0.0) -> dict[str, float | int]:
        """Contact diagnostics of a state, so that a too-soft or too-stiff penalty shows.

        ``max_penetration`` (m, >= 0), the contact measure on the reference surface where
        g < 0 (``contact_length`` in 2D, ``contact_area`` in 3D, also as ``contact_measure``)
        are taken on a fine sampling of the facets (``samples`` sub-cells per facet edge,
        facet edges and corners included, every point inside its facet) and at the penalty
        points, so the contact front is located to h / samples;
        ``max_contact_pressure`` = eps * (largest penetration at the penalty points) (Pa,
        nominal) is the largest pressure the discretisation applies.  ``contact_force`` =
        int t_N dA at the penalty quadrature points (N; N/m in 2D) is exactly the normal
        resultant of :meth:`residual`, i.e. the force the wall puts on the body along n.
        ``penetration_per_size`` is max_penetration / element_size (keep it << 1);
        ``active_points`` counts the penalty points with g < 0.
        """
        u_full = np.asarray(u_full)[: self.n_u]
        offset = self.offset(load_parameter)
        sample_gap = self._sample.gap(u_full, offset)
        quad_gap = self._quad.gap(u_full, offset)
        penetration = max(0.0, float(-min(sample_gap.min(), quad_gap.min())))
        measure = float(np.sum(self._sample.weights * (sample_gap < 0.0)))
        force = float(self.penalty * np.sum(np.maximum(0.0, -quad_gap) * self._quad.weights))
        name = "contact_length" if self.dim == 2 else "contact_area"
        return {
            "max_penetration": penetration,
            name: measure,
            "contact_measure": measure,
            # the pressure the discretisation applies lives at the penalty points; between
            # them the sampled surface may penetrate a little more (reported above), which
            # tends to a finite value, not zero, as the penalty grows
            "max_contact_pressure": self.penalty * max(0.0, float(-quad_gap.min())),
            "max_penetration_at_penalty_points": max(0.0, float(-quad_gap.min())),
            "contact_force": force,
            "penetration_per_size": penetration / self.element_size,
            "active_points": int(np.count_nonzero(quad_gap < 0.0)),
        }

    def pressure_profile(self, u_full: np.ndarray,
                         load_parameter: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(reference coordinates (n_points, dim), t_N (n_points,) in Pa) at the penalty
        quadrature points: the traction the discretisation actually applies.  Points come in
        facet order; sort along the wall direction of interest for a plot."""
        q = self._quad
        pressure = self.penalty * np.maximum(
            0.0, -q.gap(np.asarray(u_full)[: self.n_u], self.offset(load_parameter)))
        coordinates = q.X.reshape(self.dim, -1).T
        return coordinates, pressure.ravel()


class _SurfacePoints:
    """Shape values, weights, node numbers and reference positions at points of the facets."""

    def __init__(self, facet_basis: FacetBasis, normal: np.ndarray):
        self.values = np.array([np.asarray(phi[0]) for phi in facet_basis.basis])  # (a, f, q)
        self.weights = np.asarray(facet_basis.dx)  # (f, q), reference measure
        self.dofs = facet_basis.element_dofs  # (a, f) scalar node numbers
        self.X = np.asarray(facet_basis.global_coordinates())  # (dim, f, q)
        self.dim = self.X.shape[0]
        self.normal = normal
        self.normal_X = np.einsum("i,ifq->fq", normal, self.X)

    def gap(self, u_full: np.ndarray, offset: float) -> np.ndarray:
        u_normal = np.asarray(u_full).reshape(-1, self.dim) @ self.normal  # n . u per node
        return self.normal_X + np.einsum("afq,af->fq", self.values, u_normal[self.dofs]) - offset


def _sampling_rule(dim: int, samples: int) -> tuple[np.ndarray, np.ndarray]:
    """Points on the reference facet [0, 1]^dim for the statistics: the composite midpoint
    rule (weights 1/samples^dim, summing to 1: the contact measure) followed by the closed
    grid j/samples, j = 0..samples, with zero weight, so that the maximum penetration also
    sees the facet's edges and corners, where it usually peaks."""
    if samples < 1:
        raise ValueError("samples must be >= 1")
    centres = (np.arange(samples) + 0.5) / samples
    ends = np.arange(samples + 1) / samples
    mid = np.array([g.ravel() for g in np.meshgrid(*([centres] * dim), indexing="ij")])
    closed = np.array([g.ravel() for g in np.meshgrid(*([ends] * dim), indexing="ij")])
    weights = np.concatenate([np.full(mid.shape[1], 1.0 / samples**dim),
                              np.zeros(closed.shape[1])])
    return np.hstack([mid, closed]), weights


def _triangle_sampling_rule(samples: int) -> tuple[np.ndarray, np.ndarray]:
    """Points on the reference triangle {xi, eta >= 0, xi + eta <= 1} for the statistics: the
    centroids of the samples^2 congruent sub-triangles of its uniform subdivision (the
    samples (samples + 1) / 2 upright ones with corner (i, j) / samples, i + j <= samples - 1,
    and the samples (samples - 1) / 2 inverted ones, i + j <= samples - 2), each of weight
    1 / (2 samples^2) (summing to 1/2, the reference area: the composite midpoint rule of the
    contact measure), followed by the closed lattice (i, j) / samples, i + j <= samples, with
    zero weight (the facet's edges and corners, for the maximum penetration).  Every point
    lies in the triangle."""
    if samples < 1:
        raise ValueError("samples must be >= 1")
    i, j = (g.ravel() for g in np.meshgrid(np.arange(samples), np.arange(samples),
                                            indexing="ij"))
    up, down = i + j <= samples - 1, i + j <= samples - 2
    centroids = np.hstack([np.array([i[up] + 1.0 / 3.0, j[up] + 1.0 / 3.0]),
                           np.array([i[down] + 2.0 / 3.0, j[down] + 2.0 / 3.0])]) / samples
    k, m = (g.ravel() for g in np.meshgrid(np.arange(samples + 1), np.arange(samples + 1),
                                            indexing="ij"))
    lattice = np.array([k, m])[:, k + m <= samples] / samples
    weights = np.concatenate([np.full(centroids.shape[1], 0.5 / samples**2),
                              np.zeros(lattice.shape[1])])
    return np.hstack([centroids, lattice]), weights


__all__ = ["PenaltyWall", "auto_penalty", "resolve_penalty"]
