"""A follower pressure on boundary facets: the load acts on the *deformed* face, normal to it.

Why a separate term: a fluid (or gas) pressing on a device's face pushes along the face's
current normal with a force proportional to its current area, so the load turns and grows
with the deformation.  A dead load (fixed nodal forces, :class:`lce_cli.model.NodalForce`)
would keep pushing along the reference normal and miss both effects, which matter as soon as
the face rotates (a pressurised membrane, a valve flap).

Weak form (derived once).  A pressure p > 0 *compresses* the face it acts on: the traction on
the deformed surface is t = -p n (n the outward unit normal, da the deformed area element),
so the external virtual work is

    W_ext(du) = -int_Gamma p n . du da.

Nanson's formula n da = J F^-T N dA maps it to the reference facets Gamma_0 (outward unit
normal N, area dA), and for an orthonormal reference frame t_1, t_2 of the facet with
t_1 x t_2 = N, J F^-T N = cof(F) N = (F t_1) x (F t_2): only the tangential derivatives of
the displacement enter (as they must: the deformed face is fixed by the face's own motion).
With a_alpha = F t_alpha = t_alpha + sum_b u_b (grad N_b . t_alpha) and the residual
convention R = f_int - f_ext of :class:`lce_cli.model.FEProblem`, node b and component i gain

    R_bi = + int_Gamma0 p(s) N_b (a_1 x a_2)_i dA.

Its consistent tangent follows from d(a_1 x a_2)/du_ck = D1_c (e_k x a_2) + D2_c (a_1 x e_k),
D_alpha_c = grad N_c . t_alpha:

    K_bi,ck = int_Gamma0 p N_b eps_ikm (D1_c a2_m - D2_c a1_m) dA,

which is *not* symmetric: the follower load has no potential in general (it has one on a
closed surface or where the loaded face's edge is held, and the discrete matrix is then
symmetric up to the quadrature of the edge terms).  Consequences for the solvers: Newton's
factorization takes the general LU route of :func:`lce_cli.solver.linear.factorize` (its
symmetry test sends an unsymmetric matrix there automatically: PARDISO mtype 11 or SuperLU),
so the LDL^T route, and with it the inertia of Newton's factorization, is not available for a
problem with a follower pressure.  Stability: the static (divergence) criterion is a real
eigenvalue of the unsymmetric pencil K v = mu M v through zero (scene ``mesh`` seeks it by
shift-invert Arnoldi on the full tangent, skipping complex pairs: flutter is dynamic and out
of scope); the tools that need a symmetric matrix (Lanczos, the LDL^T inertia of a class
watch) see its symmetric part, exact where the load is conservative.  The scene says so in
its notes.

In 2D (plane strain, the x-y plane) the facets are edges with tangent t = (-N_2, N_1), the
deformed area vector per unit reference length is the rotated edge vector
(a_2, -a_1), a = F t, and K_bi,ck = int p N_b D_c J_ik dL with J = [[0, 1], [-1, 0]];
forces are per unit out-of-plane (reference) thickness, as in the assembler.  The
out-of-plane stretch of plane stress or generalised plane strain does not scale the loaded
area here (the pressure acts on the deformed edge per unit reference thickness).

The pressure is ramped with the load parameter: p(s) = s * value (or any function of s).
Integrated with the facet rule of ``intorder`` (4 by default: exact for the Q2 integrand of a
flat facet at the reference state).  Vectorised over facets and points; only the nodes whose
shape function does not vanish on a facet carry it.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from skfem import CellBasis, FacetBasis

# the Levi-Civita symbol eps_ikm
_LEVI_CIVITA = np.zeros((3, 3, 3))
for _i, _k, _m in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
    _LEVI_CIVITA[_i, _k, _m] = 1.0
    _LEVI_CIVITA[_i, _m, _k] = -1.0
_ROTATION_2D = np.array([[0.0, 1.0], [-1.0, 0.0]])


def tangent_frame(normals: np.ndarray) -> np.ndarray:
    """Orthonormal tangents (dim - 1, dim, ...) of unit normals (dim, ...), right-handed:
    t_1 x t_2 = N in 3D; t = (-N_2, N_1) in 2D (so that N = (t_2, -t_1))."""
    N = np.asarray(normals, dtype=float)
    if N.shape[0] == 2:
        return np.array([-N[1], N[0]])[None]
    # the coordinate axis least aligned with N seeds t_1 (never parallel to it)
    seed = np.zeros_like(N)
    least = np.argmin(np.abs(N), axis=0)
    np.put_along_axis(seed, least[None], 1.0, axis=0)
    t1 = seed - np.sum(seed * N, axis=0) * N
    t1 /= np.linalg.norm(t1, axis=0)
    t2 = np.cross(N, t1, axis=0)
    return np.array([t1, t2])


class FollowerPressure:
    """Follower pressure for :class:`lce_cli.model.FEProblem` ``extra_terms``.

    Parameters
    ----------
    basis: the assembler's scalar displacement ``CellBasis`` (dof = dim * node + component).
    facets: boundary facet indices (any shape of surface: each facet has its own normal).
    pressure: the pressure at s = 1 in Pa (then p(s) = s * pressure), or a function p(s).
        Positive compresses the face (pushes against its outward normal).
    intorder: facet quadrature order.
    """

    def __init__(self, basis: CellBasis, facets, pressure: float | Callable[[float], float],
                 intorder: int = 4):
        mesh = basis.mesh
        self.dim = mesh.dim()
        self.facets = np.asarray(facets, dtype=np.int64)
        if self.facets.size == 0:
            raise ValueError("a pressure needs at least one facet")
        if callable(pressure):
            self.pressure_at = pressure
        else:
            value = float(pressure)
            self.pressure_at = lambda load_parameter: value * load_parameter
        self.n_u = self.dim * basis.N
        fb = FacetBasis(mesh, basis.elem, facets=self.facets, intorder=intorder,
                        dofs=basis.dofs)
        self.weights = np.asarray(fb.dx)  # (f, q) reference measure
        values = np.array([np.asarray(phi[0]) for phi in fb.basis])  # (a, f, q)
        grads = np.array([np.asarray(phi[0].grad) for phi in fb.basis])  # (a, d, f, q)
        self.normals = np.asarray(fb.normals)  # (d, f, q), outward on boundary facets
        frame = tangent_frame(self.normals)  # (d-1, d, f, q)
        # the nodes of each facet: those whose shape function does not vanish on it
        weight = np.abs(values).sum(axis=2)  # (a, f)
        count = int(np.count_nonzero(weight[:, 0] > 1e-10 * weight[:, 0].max()))
        local = np.argsort(-weight, axis=0, kind="stable")[:count]  # (n, f)
        f_index = np.arange(self.facets.size)[None, :]
        self.values = values[local, f_index]  # (n, f, q)
        grads = grads[local, :, f_index]  # (n, f, d, q)
        self.derivatives = np.einsum("nfjq,ajfq->nafq", grads, frame)  # (n, d-1, f, q)
        self.frame = frame
        self.dofs = fb.element_dofs[local, f_index]  # (n, f)
        self.n_nodes = count

    # ------------------------------------------------------------------ kinematics
    def deformed_tangents(self, u_full: np.ndarray) -> np.ndarray:
        """a_alpha = F t_alpha (d-1, d, f, q) at the facet points."""
        u = np.asarray(u_full)[: self.n_u].reshape(-1, self.dim)[self.dofs]  # (n, f, d)
        return self.frame + np.einsum("nfi,nafq->aifq", u, self.derivatives)

    def area_vectors(self, u_full: np.ndarray) -> np.ndarray:
        """cof(F) N = n da / dA (d, f, q): the deformed area vector per reference area."""
        a = self.deformed_tangents(u_full)
        if self.dim == 2:
            return np.array([a[0, 1], -a[0, 0]])
        return np.cross(a[0], a[1], axis=0)

    def force(self, u_full: np.ndarray, load_parameter: float) -> np.ndarray:
        """The resultant the pressure puts on the body, -p int n da (N; N/m in 2D)."""
        m = self.area_vectors(u_full)
        return -self.pressure_at(load_parameter) * np.einsum("ifq,fq->i", m, self.weights)

    def deformed_area(self, u_full: np.ndarray) -> float:
        """int da over the loaded facets (m^2; m in 2D)."""
        m = self.area_vectors(u_full)
        return float(np.sum(np.linalg.norm(m, axis=0) * self.weights))

    # ------------------------------------------------------------------ FEProblem term
    def residual(self, u_full: np.ndarray, load_parameter: float) -> np.ndarray:
        """+p int N_b (cof F N)_i dA on every displacement dof (R = f_int - f_ext)."""
        p = self.pressure_at(load_parameter)
        m = self.area_vectors(u_full)
        local = p * np.einsum("nfq,ifq,fq->nfi", self.values, m, self.weights)
        rows = self.dim * self.dofs[:, :, None] + np.arange(self.dim)
        return np.bincount(rows.ravel(), weights=local.ravel(), minlength=self.n_u)

    def tangent(self, u_full: np.ndarray, load_parameter: float):
        """COO triplets of the (unsymmetric) load stiffness, or None at zero pressure."""
        p = self.pressure_at(load_parameter)
        if p == 0.0:
            return None
        weighted = p * self.values * self.weights  # (n, f, q): p N_b dA
        if self.dim == 2:
            # K[f, b, i, c, k] = sum_q p N_b D_c dA J_ik
            base = np.einsum("bfq,cfq->fbc", weighted, self.derivatives[:, 0])
            block = base[:, :, None, :, None] * _ROTATION_2D[None, None, :, None, :]
        else:
            a = self.deformed_tangents(u_full)  # (2, 3, f, q)
            # W[c, m, f, q] = D1_c a2_m - D2_c a1_m
            W = (np.einsum("cfq,mfq->cmfq", self.derivatives[:, 0], a[1])
                 - np.einsum("cfq,mfq->cmfq", self.derivatives[:, 1], a[0]))
            block = np.einsum("bfq,ikm,cmfq->fbick", weighted, _LEVI_CIVITA, W)
        d, n = self.dim, self.n_nodes
        index = d * self.dofs.T[:, :, None] + np.arange(d)  # (f, n, d)
        rows = np.broadcast_to(index[:, :, :, None, None], (self.facets.size, n, d, n, d))
        cols = np.broadcast_to(index[:, None, None, :, :], (self.facets.size, n, d, n, d))
        return rows.ravel(), cols.ravel(), block.ravel()


__all__ = ["FollowerPressure", "tangent_frame"]
