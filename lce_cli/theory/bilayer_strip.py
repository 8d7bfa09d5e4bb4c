"""The bilayer's wide-plate interior as an FE strip: a check of the 3D model at 70-80 degC.

Why a strip.  A small plate is a valid check of the FE against the uniform-curvature
finite-strain route only while its mid-plane need not stretch; at 80 degC the natural curvature
(~0.8 /mm) makes even a 0.75 mm plate stretch (its minor curvature is 63 % of natural), and a
smaller plate is no longer plate-like (t = 0.36 mm).  The homogeneous states the FE *can*
reach exactly are the cylinders of a wide plate's interior: curved along one axis, straight
along the other with a free, uniform stretch along it and zero net force (generalised plane
strain; :mod:`lce_cli.theory.bilayer_theory`, "Cylinders", derives why, and gives the route).

Model (:class:`StripPlate`, :func:`strip_plate`).  A :class:`lce_cli.scenes.bilayer.Plate` (same
LCE, film model, ``film.bending``, thickness layers, element size) on a quarter strip:

* ``axis="parallel"``: curved along the director x over the case's half length
  (``geometry.length``), straight along y; ``"perpendicular"``: curved along y over the case's
  half width, straight along x.
* The straight axis is ONE element (``mesh.min_elements = 1``, the short side = two element
  sizes).  Its two faces are kept plane and parallel: the symmetry face (u_n = 0, from the
  Plate) and the far face, whose u_n are all tied to one master dof (a sliding symmetry plane:
  uniform u_n, free; its net force is zero, its moment is the reaction that keeps the strip
  straight).  Besides these, only the Plate's symmetry plane of the curved axis and its one
  u_z at the bottom centre: the tangent is nonsingular (every rigid motion is removed:
  translations by the planes and the point, rotations by the planes' u_n being uniform).
* The exact solution of the discrete LCE + membrane problem is then independent of the
  straight coordinate (every row of Q2 nodes along it carries the same cross-section
  problem), so the strip is the 2D cross-section of the cylinder at finite strain, with the
  FE's 3D elements.  The film-bending term lumps the rows trapezoidally, not with the
  elements' consistent weights: the rows then differ by < 0.01 um at the centre (80 degC).

Film bending at the sliding plane (``far_face``).  The Plate's
:class:`lce_cli.forms.membrane.GridBending` is mirrored at index 0 of both lattice axes and
treats the far face of the straight axis as a free edge: no stencil centred on it, so (i) the
nu_f coupling D nu_f x_,cc . x_,ss has a non-zero gradient there, the moment nu_f D k_c of a
free edge, a self-equilibrated set of normal forces on the three node rows that bends the
strip locally across (centre straight-axis curvature -4.3 /m at 35 degC, -53 /m at 80 degC,
against k_c = 25 and 587 /m, parallel), and (ii) that row is not regularised at all, which
matters across the director: the film compressed along the director wrinkles on that row
from ~70 degC (film strain -0.30 %) and the path jumps to a wrinkled state by 80 degC
(curvature 10x the route's).  The default ``far_face="mirror"`` (:class:`MirroredBending`)
completes the lattice with the mirror image about the sliding plane, as in a wide plate's
interior: for the invariant state the energy is unchanged (both straight stencils vanish) and
the straight axis stays straight to round-off.  Even so the cylinder across the director is
beyond what 100 x D_f holds on 0.125 mm elements at 80 degC (film -0.74 % along the director;
negative tangent eigenvalues from 79.25-79.5 degC, -0.63 %): the FE there converges to the
route's state, an unstable equilibrium (:func:`unstable_directions`); 0.0625 mm or 300 x D_f
hold it.

Measurement (:meth:`StripPlate.curvatures`).  ``Plate.curvatures`` needs four nodes along each
axis (its one-sided stencil at the free edge), one Q2 element has three.  The strip's grid is
therefore mirrored about the sliding plane (exact: it is a symmetry plane of the infinite
strip) and the Plate's own functions (``surface_curvatures``, ``smooth``) applied (tested:
identical to ``Plate.curvatures`` of a plate two elements wide).  The values are the Plate's
centre and mean keys plus ``curvature_curved`` (centre of the curved axis: the value to
compare), ``curvature_curved_mean`` (over the curved axis minus the one-thickness free-end
strip, and over the strip's rows; the free end's boundary layer is ~1 mm long at 80 degC, so
on a 4 mm strip this mean is 1-4 % below the centre), ``curvature_curved_edge`` (at the free
end), ``curvature_straight`` (centre) and
``curvature_straight_mean`` (~0), ``straight_stretch`` (1 + u_n / w of the sliding plane: the
route's film stretch along the straight axis) and ``alternation`` (largest node-to-node jump of
the unfiltered curved-axis curvature along the centre row over its interior mean; a smooth film
has < 0.1, a wrinkled one ~1 or more).
"""

from __future__ import annotations

import numpy as np

from lce_cli.forms.membrane import GridBending, QuadraticTerm, plate_bending_modulus
from lce_cli.model import Constraints, FEProblem
from lce_cli.scenes import bilayer as B
from lce_cli.scenes.base import newton_options, shear_modulus
from lce_cli.theory import bilayer_theory as theory

AXES = {"parallel": (0, 1), "perpendicular": (1, 0)}  # (curved, straight) coordinate axes


def strip_case(case, axis: str):
    """A copy of ``case`` whose straight-axis side is two element sizes (one element in the
    quarter) with ``mesh.min_elements = 1``; the curved axis keeps the case's length (parallel)
    or width (perpendicular, ``geometry.aspect_ratio`` honoured)."""
    curved, _ = AXES[axis]
    length, width = B.plate_size(case)
    short = 2.0 * case.mesh.element_size / case.mesh.refinement
    strip = case.model_copy(deep=True)
    strip.geometry.aspect_ratio = None
    strip.geometry.length, strip.geometry.width = (length, short) if curved == 0 else (short,
                                                                                       width)
    strip.mesh.min_elements = 1
    return strip


class MirroredBending(QuadraticTerm):
    """The Plate's :class:`GridBending` with the far face of the straight axis made a symmetry
    plane of the lattice instead of a free edge (an ``extra_terms`` object, constant matrix).

    GridBending stops the straight-axis stencils one row short of a free edge and lets the
    last one cover the half spacing to it.  On the sliding plane (u_s = U on its row) the
    mirror image of the row before it is x_ghost = (2 (X_p + U) - x_s, x_t, x_z), so the
    stencil centred on the plane is x_,ss = 2 (x_{n-2} - x_{n-1}) / h^2 in the two components
    other than s and exactly 0 in s; it carries the half spacing 0.5 h (taken off the row
    before), and the nu_f coupling with the curved-axis stencil of the plane row follows (same
    weights as GridBending: along-s times along-c).  For a straight-axis-invariant state both
    straight stencils vanish, so the energy is unchanged, and the free edge's nu_f couple is
    gone (the plane row is an interior row of the wide plate)."""

    def __init__(self, base: GridBending, grid: np.ndarray, spacing, straight: int):
        import scipy.sparse as sp

        n_u, D, nu = base.n_u, base.modulus, base.nu
        g = np.moveaxis(np.asarray(grid), straight, 0)  # (straight rows, curved nodes)
        h_s, h_c = spacing[straight], spacing[1 - straight]
        curved = 1 - straight
        m = g.shape[1]
        across = np.full(m, h_c)  # GridBending's across weights (mirror at 0, free at m - 1)
        across[0] = across[-1] = 0.5 * h_c
        along_c = np.full(m - 1, h_c)  # the curved stencils' along weights (centres 0..m-2)
        along_c[0] = 0.5 * h_c
        along_c[-1] += 0.5 * h_c

        def operator(terms, component):
            """(m or m-1 rows, n_u): sum of coef * u[3 node + component] / h^2 per row."""
            rows, cols, vals = [], [], []
            for nodes, coef in terms:
                rows.append(np.arange(nodes.size))
                cols.append(3 * nodes + component)
                vals.append(np.broadcast_to(coef, nodes.shape).astype(float))
            return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows),
                                  np.concatenate(cols))), shape=(terms[0][0].size, n_u))

        def straight_stencil(i, c):  # centred on row i (interior: i - 1, i, i + 1)
            return operator([(g[i - 1], 1 / h_s**2), (g[i], -2 / h_s**2),
                             (g[i + 1], 1 / h_s**2)], c)

        def plane_stencil(c):  # centred on the plane row, ghost = mirror image of row n-2
            if c == straight:
                return sp.csr_matrix((m, n_u))
            return operator([(g[-2], 2 / h_s**2), (g[-1], -2 / h_s**2)], c)

        def curved_stencil(i, c):  # GridBending's curved-axis stencil on row i, centres 0..m-2
            row = g[i]
            below = np.concatenate([[row[1]], row[:-2]])  # centre 0: the mirror of node 1
            sign = np.ones(m - 1)
            if c == curved:
                sign[0] = -1.0  # mirror across the curved axis' symmetry plane
            return operator([(below, sign / h_c**2), (row[:-1], -2 / h_c**2),
                             (row[1:], 1 / h_c**2)], c)

        n = g.shape[0]
        half = sp.diags(0.5 * h_s * across)
        half_nu = sp.diags(0.5 * h_s * along_c)
        K = sp.csr_matrix((n_u, n_u))
        for c in range(3):
            far, before = plane_stencil(c), straight_stencil(n - 2, c) if n > 2 else None
            K = K + D * (far.T @ half @ far)
            cross = far[:-1].T @ half_nu @ curved_stencil(n - 1, c)
            K = K + D * nu * (cross + cross.T)
            if before is not None:
                K = K - D * (before.T @ half @ before)
                cross = before[:-1].T @ half_nu @ curved_stencil(n - 2, c)
                K = K - D * nu * (cross + cross.T)
        self.modulus, self.nu, self.n_u = D, nu, n_u
        self._set_matrix(base.matrix + K)


class StripPlate(B.Plate):
    """The quarter strip (module docstring): a Plate with the far face of the straight axis
    tied to one master dof.  ``axis``: ``"parallel"`` or ``"perpendicular"`` (the curved
    axis).  ``far_face``: how the film-bending term treats that face: ``"mirror"`` (default,
    :class:`MirroredBending`: the wide plate's interior) or ``"free"`` (the Plate's
    GridBending as built, a free edge there)."""

    def __init__(self, case, axis: str, load=None, far_face: str = "mirror"):
        if axis not in AXES:
            raise ValueError(f"axis must be one of {sorted(AXES)}, got {axis!r}")
        if far_face not in ("mirror", "free"):
            raise ValueError(f"far_face must be mirror or free, got {far_face!r}")
        self.axis, self.far_face = axis, far_face
        self.curved, self.straight = AXES[axis]
        super().__init__(strip_case(case, axis), load)
        if self.counts["xy"[self.straight]] != 1:
            raise RuntimeError("the strip's straight axis must be one element")
        extra = list(self.problem.extra_terms)
        if self.bending is not None and far_face == "mirror":
            spacing = (self.grid_x[1] - self.grid_x[0], self.grid_y[1] - self.grid_y[0])
            mirrored = MirroredBending(self.bending, self.top_grid, spacing, self.straight)
            extra = [mirrored if term is self.bending else term for term in extra]
            self.bending = mirrored
        X = self.assembler.basis.doflocs
        half = 0.5 * (self.length, self.width)[self.straight]
        far = np.flatnonzero(np.abs(X[self.straight] - half) < 1e-9 * half)
        self.master = 3 * far[0] + self.straight
        constraints = Constraints(self.assembler.n_u, self.problem.constraints.fixed,
                                  3 * far[1:] + self.straight,
                                  np.full(far.size - 1, self.master))
        self.half_width = half
        self.problem = FEProblem(self.assembler, self.problem.regions, self.load, constraints,
                                 extra)
        self.problem.total_energy = self.total_energy

    # ------------------------------------------------------------------ measurements
    def mirrored_top(self, full: np.ndarray) -> np.ndarray:
        """Top-surface grid positions with the straight axis mirrored about the sliding plane
        (its rows 0..n-1, then the images of n-2..0)."""
        x = np.moveaxis(self.top_positions(full), self.straight, 0)
        plane = x[-1, :, self.straight].mean()
        image = x[-2::-1].copy()
        image[..., self.straight] = 2.0 * plane - image[..., self.straight]
        return np.moveaxis(np.concatenate([x, image], axis=0), 0, self.straight)

    def curvatures(self, full: np.ndarray) -> dict[str, float]:
        x = self.mirrored_top(full)
        dx, dy = self.grid_x[1] - self.grid_x[0], self.grid_y[1] - self.grid_y[0]
        raw = B.surface_curvatures(x, dx, dy)
        kxx, kyy = B.smooth(raw[0]), B.smooth(raw[1])
        rows = (self.grid_x, self.grid_y)[self.straight].size  # the strip's own rows

        def curved_first(k):  # (curved, straight) index order, the strip's rows only
            return np.moveaxis(k, self.curved, 0)[:, :rows]

        k_c, k_s = curved_first((kxx, kyy)[self.curved]), curved_first((kxx, kyy)[self.straight])
        grid_c = (self.grid_x, self.grid_y)[self.curved]
        extent = (self.length, self.width)[self.curved]
        inside = grid_c <= max(0.5 * extent - self.t, 0.25 * extent) + 1e-12
        w = np.outer(_trapezoid(inside.sum()), _trapezoid(rows))
        w /= w.sum()
        centre_row = curved_first(raw[self.curved])[inside, 0]
        mean_c = float(np.sum(w * k_c[inside]))
        values = {"curvature_parallel": float(kxx[0, 0]),
                  "curvature_perpendicular": float(kyy[0, 0]),
                  "curvature_curved": float(k_c[0, 0]),
                  "curvature_curved_mean": mean_c,
                  "curvature_curved_edge": float(k_c[-1, 0]),
                  "curvature_straight": float(k_s[0, 0]),
                  "curvature_straight_mean": float(np.sum(w * k_s[inside])),
                  "height": float(x[..., 2].max() - x[..., 2].min()),
                  "alternation": float(np.abs(np.diff(centre_row)).max() / abs(mean_c))
                  if mean_c else float("nan")}
        key = ("curvature_parallel_mean", "curvature_perpendicular_mean")
        values[key[self.curved]] = mean_c
        values[key[self.straight]] = values["curvature_straight_mean"]
        u_master = full[self.master]
        values["straight_stretch"] = 1.0 + float(u_master) / self.half_width
        if self.membrane is not None:
            values["film_strain_min"], values["film_strain_max"] = \
                self.membrane.strain_range(full)
        return values

    def cylinder(self, load_parameter: float, regularised: bool = True) -> dict:
        """The finite-strain route's cylinder for this strip (with the film-bending term's
        modulus if ``regularised``), :func:`bilayer_theory.cylinder_curvature_finite_strain`."""
        case, film = self.case, self.case.film
        modulus = (film.bending * plate_bending_modulus(film.E, film.thickness, film.nu)
                   if regularised and self.bending is not None else 0.0)
        return theory.cylinder_curvature_finite_strain(
            self.t, shear_modulus(case.lce.E, 0.5), film.thickness, film.E, film.nu,
            self.load.eigen_stretch_at(load_parameter), self.axis, bending_modulus=modulus)


def _trapezoid(n: int) -> np.ndarray:
    w = np.ones(n)
    if n > 1:
        w[0] = w[-1] = 0.5
    return w


def strip_plate(case, axis: str, **options) -> StripPlate:
    """The strip of ``case`` curved along ``axis`` ("parallel": along the director x, straight
    along y; "perpendicular": along y, straight along x).  ``options``: see
    :class:`StripPlate`."""
    return StripPlate(case, axis, **options)


def unstable_directions(strip: StripPlate, state: np.ndarray, load_parameter: float) -> int:
    """Negative eigenvalues of the displacement tangent on the incompressibility kernel: the
    saddle-point tangent's negative eigenvalues minus the pressure count (Sylvester; the
    pressure block is zero and of full rank).  Dense (a strip has ~1-3k unknowns).  Unlike a
    shift-invert solve for the eigenvalues nearest a shift of 0 (``lowest_eigenpairs``), it
    cannot miss element-scale film modes, whose eigenvalues in the mass metric lie far below
    (~ -5e14 against +6e9 for the strip's global modes)."""
    K = strip.problem.tangent(state, load_parameter).toarray()
    values = np.linalg.eigvalsh(0.5 * (K + K.T))
    pressures = strip.problem.size - strip.problem.n_free_displacement
    return int(np.count_nonzero(values < 0.0)) - pressures


def heat(strip: StripPlate, temperatures, callback=None) -> dict[float, dict]:
    """Load control (the case's steps, ``analysis.rtol`` and Newton settings) from the
    reference temperature through ``temperatures`` (landing on each; at most the case's
    final one).  Returns {T: curvatures + ``load_parameter``, ``steps``, ``seconds`` (wall
    time from the start to landing on T), ``state``}."""
    import time

    from lce_cli.solver.continuation import load_control

    started = time.perf_counter()
    case, problem = strip.case, strip.problem
    step = 1.0 / case.temperature.steps
    state, s0, out = problem.initial_state(), 0.0, {}
    for T in sorted(temperatures):
        s = strip.load.load_parameter_at(T)
        if not 0.0 < s <= 1.0 + 1e-12:
            raise ValueError(f"{T} degC is outside the case's heating range")
        result = load_control(problem, state, s0, s, initial_step=min(step, s - s0),
                              min_step=case.analysis.min_step, max_step=step,
                              newton_options=newton_options(case), keep_states=False,
                              callback=callback)
        state, s0 = result.final_state, s
        values = strip.curvatures(problem.full_state(state, s))
        values.update(load_parameter=s, steps=result.steps, state=state,
                      seconds=time.perf_counter() - started)
        out[T] = values
    return out


__all__ = ["AXES", "MirroredBending", "StripPlate", "heat", "strip_case", "strip_plate",
           "unstable_directions"]
