"""A thin stiff film as a membrane on boundary facets of the solid (Saint-Venant-Kirchhoff).

Why a membrane: the bilayer's polystyrene film is 986 nm on a 0.36 mm plate.  Its bending
stiffness E_f h^3 / 12 is ~1e-4 of the plate's about the film, but its membrane stiffness
E_f h is ~37x the plate's, so the film enters through its membrane energy only, on the plate's
top face: no elements 360x thinner than the plate, no conditioning trouble, and the same dofs.

Weak form (derived once).  On a reference facet set Gamma_0 (in a coordinate plane with the
normal along axis ``normal_axis``, alpha, beta = the two in-plane axes; or any facets, each
with its own tangent frame t_alpha, see :class:`MembraneFilm`), the film's surface
deformation gradient is the 3x2 matrix F_s = dx/dX_alpha = t_{i alpha} + u_i,alpha (tangential
derivatives of the solid's displacement, continuous across the Q2 elements), its Green strain
E = (F_s^T F_s - I)/2 (2x2) and its energy per reference area (plane stress)

    w(E) = h [ Lambda_f/2 (tr E)^2 + mu_f E:E ],   Lambda_f = E_f nu_f / (1 - nu_f^2),
                                                    mu_f = E_f / (2 (1 + nu_f)),

so that S = dw/dE = h (Lambda_f tr E I + 2 mu_f E) is the membrane force (second Piola, N/m).
Exact for large rotations; the film's strains are small (~eps*/37, below 0.5 %), where the
Saint-Venant-Kirchhoff law and the resolved film's compressible neo-Hookean coincide.  Then

    R_ai  = int_Gamma0 F_s,i alpha S_alpha beta N_a,beta dA,
    K_ai,bk = int_Gamma0 [ N_a,alpha S_alpha beta N_b,beta delta_ik
                           + B_a,i^T D B_b,k ] dA,

with B (Voigt E11, E22, 2E12) of a unit variation of node a, component i:
B = (F_i1 N_a,1, F_i2 N_a,2, F_i1 N_a,2 + F_i2 N_a,1), and D = h [[Lambda+2mu, Lambda, 0],
[Lambda, Lambda+2mu, 0], [0, 0, mu]].  The membrane sits on the reference facets (the top face
of the plate), i.e. h/2 below the film's mid-plane: a relative offset h / (2 t_s) ~ 1e-3 of
the lever arm, negligible.  Integrated with the facet rule of ``intorder`` (4: exact for the
Q2 stiffness of an undeformed flat facet).  Vectorised over facets and points; only the
nodes of each facet (9 of the 27 of a Q2 hex) carry tangential derivatives.
"""

from __future__ import annotations

import numpy as np
from skfem import CellBasis, FacetBasis


class MembraneFilm:
    """Film term for :class:`lce_cli.model.FEProblem` ``extra_terms`` (residual, tangent).

    Parameters
    ----------
    basis: the assembler's scalar Q2 ``CellBasis`` (dof = dim * node + component).
    facets: boundary facet indices or a predicate for
        ``mesh.facets_satisfying(..., boundaries_only=True)``.
    thickness, youngs_modulus, poisson_ratio: the film (m, Pa, -).
    normal_axis: the reference normal of the facets (2: a top face z = const), which must
        then lie in planes normal to that axis; ``None``: any facets (a curved or tilted
        surface), each with the tangent frame of its own outward normal.

    Frames.  The surface gradient is F_s = F T with T = [t_1, t_2] an orthonormal tangent
    frame of the reference facet at each point, so E = (F_s^T F_s - I)/2 is the Green strain
    in that frame.  The isotropic energy depends on tr E and E:E only, which no in-plane
    rotation of the frame changes, so frames that differ from facet to facet (a faceted
    curved surface) give one consistent membrane; for ``normal_axis`` the frame is the two
    remaining coordinate axes (t_alpha = e_axes[alpha]), as before.
    """

    def __init__(self, basis: CellBasis, facets, thickness: float, youngs_modulus: float,
                 poisson_ratio: float, normal_axis: int | None = 2, intorder: int = 4):
        mesh = basis.mesh
        self.dim = mesh.dim()
        if self.dim != 3:
            raise ValueError("the membrane film is a 3D term (facets of a hex mesh)")
        if callable(facets):
            facets = mesh.facets_satisfying(facets, boundaries_only=True)
        self.facets = np.asarray(facets, dtype=np.int64)
        if self.facets.size == 0:
            raise ValueError("the membrane needs at least one facet")
        self.thickness = float(thickness)
        E, nu = float(youngs_modulus), float(poisson_ratio)
        self.lame = E * nu / (1.0 - nu**2)  # plane-stress Lambda
        self.shear = E / (2.0 * (1.0 + nu))
        self.n_u = 3 * basis.N
        fb = FacetBasis(mesh, basis.elem, facets=self.facets, intorder=intorder, dofs=basis.dofs)
        self.weights = np.asarray(fb.dx)  # (f, q)
        values = np.array([np.asarray(phi[0]) for phi in fb.basis])  # (a, f, q)
        grads = np.array([np.asarray(phi[0].grad) for phi in fb.basis])  # (a, 3, f, q)
        if normal_axis is None:
            from lce_cli.forms.pressure import tangent_frame

            frame = tangent_frame(np.asarray(fb.normals))  # (2, 3, f, q)
        else:
            normal_X = np.asarray(fb.global_coordinates())[normal_axis]
            # facets in several parallel planes are allowed; a tilted facet is not
            extent = np.ptp(np.asarray(fb.global_coordinates()), axis=(1, 2)).max()
            if np.any(np.ptp(normal_X, axis=1) > 1e-9 * extent):
                raise ValueError("membrane facets must lie in planes normal to normal_axis")
            axes = [a for a in range(3) if a != normal_axis]
            frame = np.zeros((2, 3) + self.weights.shape)
            for column, axis in enumerate(axes):
                frame[column, axis] = 1.0
        self.frame = frame  # (alpha, i, f, q): t_alpha
        # the nodes of each facet: those whose shape function does not vanish on it
        weight = np.abs(values).sum(axis=2)  # (a, f)
        count = int(np.count_nonzero(weight[:, 0] > 1e-10 * weight[:, 0].max()))
        local = np.argsort(-weight, axis=0, kind="stable")[:count]  # (n, f)
        f_index = np.arange(self.facets.size)[None, :]
        self.values = values[local, f_index]  # (n, f, q)
        # tangential derivatives grad N . t_alpha (n, 2, f, q)
        self.tangential = np.einsum("nfjq,ajfq->nafq", grads[local, :, f_index], frame)
        self.dofs = fb.element_dofs[local, f_index]  # (n, f) scalar node numbers
        self.n_nodes = count
        self.X = np.asarray(fb.global_coordinates())  # (3, f, q)

    # ------------------------------------------------------------------ kinematics
    def surface_gradient(self, u_full: np.ndarray) -> np.ndarray:
        """F_s (3, 2, f, q) = I_{i alpha} + u_i,alpha at the facet points."""
        u = np.asarray(u_full)[: self.n_u].reshape(-1, 3)[self.dofs]  # (n, f, 3)
        F = np.einsum("nfi,nafq->iafq", u, self.tangential)
        return F + np.moveaxis(self.frame, 0, 1)  # + t_alpha (the reference tangents)

    def green_strain(self, u_full: np.ndarray) -> np.ndarray:
        F = self.surface_gradient(u_full)
        C = np.einsum("iafq,ibfq->abfq", F, F)
        return 0.5 * (C - np.eye(2)[:, :, None, None])

    def membrane_force(self, u_full: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(F_s, S) with S the second Piola membrane force (2, 2, f, q) in N/m."""
        F = self.surface_gradient(u_full)
        C = np.einsum("iafq,ibfq->abfq", F, F)
        E = 0.5 * (C - np.eye(2)[:, :, None, None])
        trace = E[0, 0] + E[1, 1]
        S = 2.0 * self.shear * E
        S[0, 0] += self.lame * trace
        S[1, 1] += self.lame * trace
        return F, self.thickness * S

    # ------------------------------------------------------------------ FEProblem term
    def energy(self, u_full: np.ndarray, load_parameter: float = 0.0) -> float:
        E = self.green_strain(u_full)
        trace = E[0, 0] + E[1, 1]
        w = self.thickness * (0.5 * self.lame * trace**2
                              + self.shear * np.einsum("abfq,abfq->fq", E, E))
        return float(np.sum(w * self.weights))

    def residual(self, u_full: np.ndarray, load_parameter: float) -> np.ndarray:
        F, S = self.membrane_force(u_full)
        P = np.einsum("iafq,abfq->ibfq", F, S) * self.weights  # first Piola x dA
        local = np.einsum("ibfq,nbfq->nfi", P, self.tangential)  # (n, f, i)
        rows = 3 * self.dofs[:, :, None] + np.arange(3)
        return np.bincount(rows.ravel(), weights=local.ravel(), minlength=self.n_u)

    def tangent(self, u_full: np.ndarray, load_parameter: float):
        F, S = self.membrane_force(u_full)
        w = self.weights
        g = self.tangential  # (n, 2, f, q)
        # geometric part: N_a,alpha S_alpha beta N_b,beta delta_ik
        geo = np.einsum("nafq,abfq,mbfq,fq->fnm", g, S, g, w)
        # material part: B (voigt v, f, q, n, i)
        B = np.empty((3, self.n_nodes, 3) + w.shape)  # (v, n, i, f, q)
        B[0] = np.einsum("ifq,nfq->nifq", F[:, 0], g[:, 0])
        B[1] = np.einsum("ifq,nfq->nifq", F[:, 1], g[:, 1])
        B[2] = (np.einsum("ifq,nfq->nifq", F[:, 0], g[:, 1])
                + np.einsum("ifq,nfq->nifq", F[:, 1], g[:, 0]))
        h, lam, mu = self.thickness, self.lame, self.shear
        D = h * np.array([[lam + 2 * mu, lam, 0.0], [lam, lam + 2 * mu, 0.0], [0.0, 0.0, mu]])
        DB = np.einsum("vw,wnifq->vnifq", D, B)
        mat = np.einsum("vnifq,vmkfq,fq->fnimk", B, DB, w)
        nn = self.n_nodes
        block = mat.copy()
        idx = np.arange(3)
        block[:, :, idx, :, idx] += geo[None]  # broadcast (i=k) over (f, n, m)
        rows = np.broadcast_to((3 * self.dofs.T[:, :, None] + idx)[:, :, :, None, None],
                               block.shape)
        cols = np.broadcast_to((3 * self.dofs.T[:, :, None] + idx)[:, None, None, :, :],
                               block.shape)
        assert block.shape == (self.facets.size, nn, 3, nn, 3)
        return rows.ravel(), cols.ravel(), block.ravel()

    # ------------------------------------------------------------------ diagnostics
    def strain_range(self, u_full: np.ndarray) -> tuple[float, float]:
        """Smallest and largest principal Green strain of the film (at the facet points)."""
        E = self.green_strain(u_full)
        mean = 0.5 * (E[0, 0] + E[1, 1])
        radius = np.sqrt((0.5 * (E[0, 0] - E[1, 1])) ** 2 + E[0, 1] ** 2)
        return float((mean - radius).min()), float((mean + radius).max())


class QuadraticTerm:
    """An ``extra_terms`` object of energy 1/2 u^T K u with a constant matrix K: residual K u,
    tangent K (the film bending terms: quadratic in u, so their tangent never changes)."""

    def _set_matrix(self, matrix) -> None:
        import scipy.sparse as sp

        self.matrix = sp.csr_matrix(matrix)
        self.matrix.sum_duplicates()
        coo = self.matrix.tocoo()
        self._coo = (coo.row, coo.col, coo.data)

    def energy(self, u_full: np.ndarray, load_parameter: float = 0.0) -> float:
        u = np.asarray(u_full)[: self.n_u]
        return float(0.5 * u @ (self.matrix @ u))

    def residual(self, u_full: np.ndarray, load_parameter: float) -> np.ndarray:
        return self.matrix @ np.asarray(u_full)[: self.n_u]

    def tangent(self, u_full: np.ndarray, load_parameter: float):
        return self._coo


class GridBending(QuadraticTerm):
    """The film's bending energy on a regular node lattice of its surface (quadratic, exact
    tangent), an ``extra_terms`` object like :class:`MembraneFilm`.

    Energy (plate bending with modulus D = E_f h^3 / (12 (1 - nu^2)) of the film itself):

        W = D/2 sum_nodes A_n [ |x_,11|^2 + |x_,22|^2 + 2 nu x_,11 . x_,22 ]
            + D/2 sum_cells A_c 2 (1 - nu) |x_,12|^2,

    with x_,aa the central second differences of the deformed positions along the lattice
    lines and x_,12 the cell's mixed difference.  For a nearly inextensible film (strains
    < 1 %) |x_,aa| is the normal curvature of the line to O(strain gradient), so W is the
    Kirchhoff plate energy D/2 (k11^2 + k22^2 + 2 nu k11 k22 + 2 (1 - nu) k12^2) while being
    quadratic in u (x = X + u, and the second differences of the flat reference lattice
    vanish): rigid motions cost nothing, the tangent is a constant matrix.  Lattice lines
    through index 0 may be symmetry planes (``mirror``): the node at -1 is the mirror image of
    node 1 (the normal component of the mirrored axis changes sign) and the nodes on the plane
    carry half the area.  Free edges carry no moment: the edge node has no stencil and the
    last stencil inward covers its half spacing too.

    Parameters: ``grid`` (nx, ny) scalar node numbers (dof = 3 node + component) of a surface
    z = const, ``spacing`` (dx, dy), ``modulus`` D (N m), ``poisson_ratio``, ``n_u`` (number
    of displacement dofs), ``mirror`` (bool, bool) for the lines x = X[0], y = Y[0],
    ``axes`` the in-plane coordinate axes of the grid's two directions, ``parity`` (+1 or -1
    per mirrored line) whether the displacement is mirror symmetric or antisymmetric about it
    (the stability of the other symmetry classes of a quarter model).
    """

    def __init__(self, grid: np.ndarray, spacing, modulus: float, poisson_ratio: float,
                 n_u: int, mirror=(True, True), axes=(0, 1), parity=(1, 1)):
        import scipy.sparse as sp

        grid = np.asarray(grid, dtype=np.int64)
        nx, ny = grid.shape
        dx, dy = map(float, spacing)
        self.modulus, self.nu, self.n_u = float(modulus), float(poisson_ratio), int(n_u)

        def second(axis):
            """Per component c: sparse (nodes_with_stencil, n_u) operator and node weights."""
            n, h = grid.shape[axis], (dx, dy)[axis]
            start = 0 if mirror[axis] else 1
            centres = np.arange(start, n - 1)
            ops = []
            other = np.arange(grid.shape[1 - axis])
            ic, io = np.meshgrid(centres, other, indexing="ij")  # (centres, other)
            rows = np.arange(ic.size).reshape(ic.shape)

            def node(i):
                return grid[i, io] if axis == 0 else grid[io, i]

            for c in range(3):
                r, col, val = [], [], []
                for offset, coef in ((-1, 1.0), (0, -2.0), (1, 1.0)):
                    i = ic + offset
                    sign = np.ones(i.shape)
                    if offset == -1:
                        below = i < 0
                        i = np.abs(i)
                        # mirror image: the normal component flips; an antisymmetric field
                        # (parity -1) is minus that image
                        sign[below] = (-1.0 if axes[axis] == c else 1.0) * parity[axis]
                    r.append(rows.ravel())
                    col.append(3 * node(i).ravel() + c)
                    val.append(coef * sign.ravel() / h**2)
                ops.append(sp.csr_matrix((np.concatenate(val), (np.concatenate(r),
                                          np.concatenate(col))), shape=(ic.size, self.n_u)))
            w_along = np.full(centres.size, h)
            if mirror[axis]:
                w_along[0] = 0.5 * h
            else:  # a free edge at the start too: its first stencil covers the half spacing
                w_along[0] += 0.5 * h
            w_along[-1] += 0.5 * h  # the last stencil also covers the half spacing to the edge
            hy = (dy, dx)[axis]
            w_across = np.full(other.size, hy)
            w_across[-1] = 0.5 * hy
            if mirror[1 - axis]:
                w_across[0] = 0.5 * hy
            elif other.size:
                w_across[0] = 0.5 * hy
            weights = np.outer(w_along, w_across)
            return ops, weights, ic, io, dict(zip(centres.tolist(), w_along.tolist(), strict=True))

        ops_x, w_x, ix_c, ix_o, along_x = second(0)
        ops_y, w_y, iy_c, iy_o, along_y = second(1)
        D, nu = self.modulus, self.nu
        K = sp.csr_matrix((self.n_u, self.n_u))
        Wx, Wy = sp.diags(w_x.ravel()), sp.diags(w_y.ravel())
        # the nu coupling at nodes where both stencils exist: map y-node rows onto x-node rows
        pos_x = {(int(a), int(b)): k for k, (a, b) in enumerate(zip(ix_c.ravel(),
                                                                      ix_o.ravel(), strict=True))}
        y_nodes = zip(iy_c.ravel(), iy_o.ravel(), strict=True)
        pairs = [(pos_x[(int(b), int(a))], k) for k, (a, b) in enumerate(y_nodes)
                 if (int(b), int(a)) in pos_x]
        px = np.array([p[0] for p in pairs], dtype=np.int64)
        py = np.array([p[1] for p in pairs], dtype=np.int64)
        # the area of a node of both stencils: the product of the two along-line weights
        w_both = np.array([along_x[int(ix_c.ravel()[k])] * along_y[int(iy_c.ravel()[m])]
                           for k, m in zip(px, py, strict=True)])
        # mixed differences on the cells (i, j)-(i+1, j+1)
        a, b = np.meshgrid(np.arange(nx - 1), np.arange(ny - 1), indexing="ij")
        cell_rows = np.arange(a.size)
        for c in range(3):
            K = K + D * (ops_x[c].T @ Wx @ ops_x[c] + ops_y[c].T @ Wy @ ops_y[c])
            if px.size:
                cross = ops_x[c][px].T @ sp.diags(w_both) @ ops_y[c][py]
                K = K + D * nu * (cross + cross.T)
            mixed = sp.csr_matrix(
                (np.concatenate([np.full(a.size, v / (dx * dy)) for v in (1, -1, -1, 1)]),
                 (np.tile(cell_rows, 4),
                  3 * np.concatenate([grid[a + 1, b + 1].ravel(), grid[a + 1, b].ravel(),
                                      grid[a, b + 1].ravel(), grid[a, b].ravel()]) + c)),
                shape=(a.size, self.n_u))
            K = K + D * 2.0 * (1.0 - nu) * (dx * dy) * (mixed.T @ mixed)
        self._set_matrix(K)


def plate_bending_modulus(youngs_modulus: float, thickness: float, poisson_ratio: float) -> float:
    """D = E h^3 / (12 (1 - nu^2)) (N m)."""
    return youngs_modulus * thickness**3 / (12.0 * (1.0 - poisson_ratio**2))


__all__ = ["GridBending", "MembraneFilm", "QuadraticTerm", "plate_bending_modulus"]
