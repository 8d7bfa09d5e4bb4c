"""Vectorised total-Lagrangian assembly of the mixed u-p solid (quadratic displacement, P1-disc
pressure) on hexahedra, quadrilaterals, tetrahedra and triangles.

Weak form.  With the displacement u (quadratic, continuous) and the pressure p (linear,
discontinuous per element: 1, x - x_c, y - y_c[, z - z_c]) the potential
Pi(u, p) = int_Omega0 Psi(F, p) dV, F = I + grad u (material law in
:mod:`lce_cli.material.neo_hookean`), is stationary when

    R_u(du) = int P(F, p) : grad du dV = 0          for all du (quadratic, vanishing on the clamps)
    R_p(dp) = int dPsi/dp(F, p) dp dV = 0            for all dp (linear per element)

and its consistent tangent is the symmetric saddle-point matrix

    K_uu = int grad du : A : grad Du dV,   K_up = int grad du : (dP/dp) Dp dV,
    K_pp = int d^2Psi/dp^2 dp Dp dV   (zero for the incompressible LCE).

Q2/P1disc is inf-sup stable, so det F_e = 1 holds in the element mean and moments and the
pressure is free of checkerboards; it is the element the design names.  On simplices the
displacement is the conforming Crouzeix-Raviart element (P2 enriched by face bubbles and the
interior bubble: 15 nodes on a tetrahedron, 7 on a triangle) with the same element-local P1
pressure: the classical stable pair with a discontinuous linear pressure.  Plain P2/P1disc is
*not* inf-sup stable (in 3D its discrete inf-sup constant decays with h; measured in
``docs/elements.md``) and is selectable (``element="p2"``) only to show that failure.

Plane strain and generalised plane strain use the same 3x3 law with F_33 prescribed (1, or the
eigen-stretch G_33 so that the out-of-plane stretch follows eq. 1).  Plane stress uses the
displacement-only law with F_e,33 eliminated (no pressure field).  The eigen-stretch G is one
tensor per element, or one per quadrature point (director and temperature fields).

Why not scikit-fem's BilinearForm: assembling the hyperelastic tangent through a generic form
evaluates one scalar expression per pair of basis functions; contracting the tangent with the
basis gradients as two batched BLAS products per element block is 7-20x faster, and the result
is added into a CSR pattern computed once (``bincount`` into a fixed index map).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import numpy as np
from skfem import (
    CellBasis,
    ElementHex1,
    ElementHex2,
    ElementQuad1,
    ElementQuad2,
    ElementTetCCR,
    ElementTetP1,
    ElementTetP2,
    ElementTriP1,
    ElementTriP2,
    MeshHex,
    MeshQuad,
    MeshTet,
    MeshTri,
)
from skfem.element.element_h1 import ElementH1
from skfem.refdom import RefTri

from lce_cli.forms.parallel import assembly_threads, for_each_chunk, worth_threads
from lce_cli.material.neo_hookean import (
    MixedResponse,
    PlaneStressResponse,
    inverse_and_determinant,
    mixed_neo_hookean,
    plane_stress_neo_hookean,
)

KINEMATICS = ("3d", "plane_strain", "generalized_plane_strain", "plane_stress")
SIMPLEX_ELEMENTS = ("ccr", "p2")

# Quadrature orders of the cell rules (scikit-fem's ``intorder``; measured, docs/elements.md).
# Q2 hex/quad: Gauss order 4 (3 points per direction), as since the foundation: exact for the
# small-strain stiffness on affine cells.  CCR tetrahedron: skfem's tetrahedral rule "7" (Keast,
# 24 points, positive weights) is exact to degree 6 only (skfem's "6" to 5, "5" and "4" to 4,
# "4" with a negative weight): it is the smallest positive rule exact for the small-strain
# stiffness (gradients of degree 3) and the P1 pressure coupling on straight-sided tetrahedra.
# CCR triangle: order 4, 6 points with positive weights, exact for its stiffness (gradients of
# degree 2).  Positive weights matter for the stability analysis: a negative weight can make a
# point's tangent count against the inertia.
DEFAULT_INTORDER = {"hex": 4, "quad": 4, "tet": 7, "tri": 4}


class ElementTriCCRNodal(ElementH1):
    """Conforming Crouzeix-Raviart triangle (P2 + cubic bubble) in the *nodal* basis.

    scikit-fem's ``ElementTriCCR`` (= ``ElementTriP2B``) is hierarchical: its bubble dof has no
    location (``doflocs`` NaN), so dofs picked by coordinate and nodal interpolation would be
    wrong there.  Here every basis function is Lagrangian at the vertices, edge midpoints and
    the centroid, phi_i = phi_i^P2 - phi_i^P2(c) b with b = 27 x y (1 - x - y) (b(c) = 1),
    like skfem's ``ElementTetCCR``; the space is the same.
    """

    nodal_dofs = 1
    facet_dofs = 1
    interior_dofs = 1
    dim = 2
    maxdeg = 3
    dofnames = ["u", "u", "u"]
    doflocs = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0],
                        [0.5, 0.0], [0.5, 0.5], [0.0, 0.5],
                        [1.0 / 3.0, 1.0 / 3.0]])
    refdom = RefTri
    _P2_AT_CENTROID = (-1.0 / 9.0,) * 3 + (4.0 / 9.0,) * 3

    def lbasis(self, X, i):
        x, y = X
        bubble = 27.0 * x * y * (1.0 - x - y)
        dbubble = 27.0 * np.array([y * (1.0 - x - y) - x * y, x * (1.0 - x - y) - x * y])
        if i == 6:
            return bubble, dbubble
        if not 0 <= i < 6:
            self._index_error()
        phi, dphi = ElementTriP2().lbasis(X, i)
        weight = self._P2_AT_CENTROID[i]
        return phi - weight * bubble, dphi - weight * dbubble


def _element_for(mesh, order: int, element: str | None):
    """(element, dimension, kind) for the mesh type, the order and the simplex element name."""
    if isinstance(mesh, (MeshHex, MeshQuad)):
        if element is not None:
            raise ValueError(f"element={element!r} is for tetrahedral/triangular meshes")
        if isinstance(mesh, MeshHex):
            return (ElementHex2() if order == 2 else ElementHex1()), 3, "hex"
        return (ElementQuad2() if order == 2 else ElementQuad1()), 2, "quad"
    if isinstance(mesh, (MeshTet, MeshTri)):
        tet = isinstance(mesh, MeshTet)
        if order == 1:
            return (ElementTetP1() if tet else ElementTriP1()), (3 if tet else 2), \
                ("tet" if tet else "tri")
        element = element or "ccr"
        if element not in SIMPLEX_ELEMENTS:
            raise ValueError(f"element must be one of {SIMPLEX_ELEMENTS}, got {element!r}")
        if tet:
            return (ElementTetCCR() if element == "ccr" else ElementTetP2()), 3, "tet"
        return (ElementTriCCRNodal() if element == "ccr" else ElementTriP2()), 2, "tri"
    raise TypeError("the mixed assembler takes a MeshHex or MeshTet (3d), or a MeshQuad or "
                    "MeshTri (2d)")


@dataclass
class ElementFields:
    """Per-element material and eigen-stretch data.

    ``eigen_stretch`` is (3, 3, ne), one G per element broadcast over its quadrature points
    (uniform director and temperature in each region), or (3, 3, ne, nq), a G at every
    quadrature point (director and temperature fields)."""

    shear_modulus: np.ndarray  # (ne,)
    inv_bulk: np.ndarray  # (ne,)  1/kappa, 0 = incompressible
    eigen_stretch: np.ndarray  # (3, 3, ne) or (3, 3, ne, nq)


class MixedAssembler:
    """Residual and tangent of the mixed solid on one mesh, vectorised over elements and points."""

    def __init__(self, mesh, kinematics: str = "3d", intorder: int | None = None,
                 chunk: int = 512, order: int = 2, displacement_only: bool = False,
                 element: str | None = None):
        """``order=1, displacement_only=True`` is the classic locking element (Q1/P1, no
        pressure field, volumetric energy evaluated pointwise): kept only to show what the
        mixed elements avoid.  ``element`` picks the simplex displacement: ``"ccr"`` (default,
        stable) or ``"p2"`` (plain P2, unstable with P1-disc in 3D: only to show the failure).
        ``intorder`` defaults to :data:`DEFAULT_INTORDER` of the cell type."""
        if kinematics not in KINEMATICS:
            raise ValueError(f"kinematics must be one of {KINEMATICS}, got {kinematics!r}")
        element, dim, self.cell_type = _element_for(mesh, order, element)
        if (dim == 3) != (kinematics == "3d"):
            raise ValueError(f"a {dim}D mesh does not fit kinematics {kinematics!r}")
        if intorder is None:
            intorder = DEFAULT_INTORDER[self.cell_type]
        self.mesh, self.kinematics, self.dim, self.chunk = mesh, kinematics, dim, chunk
        self.intorder = intorder
        self.basis = CellBasis(mesh, element, intorder=intorder)
        self.n_nodes = self.basis.N
        self.grad = np.array([phi[0].grad for phi in self.basis.basis])  # (a, J, e, q)
        self.dx = self.basis.dx  # (e, q)
        self.n_elements = mesh.nelements
        self.node_dofs = self.basis.element_dofs  # (a, e) scalar node numbers
        self.n_local_nodes = self.node_dofs.shape[0]
        self.displacement_only = displacement_only or kinematics == "plane_stress"
        self.pressure_per_element = 0 if self.displacement_only else dim + 1
        self.n_u = dim * self.n_nodes
        self.n_p = self.pressure_per_element * self.n_elements
        self.size = self.n_u + self.n_p
        self.pressure_basis = self._pressure_basis()
        # local -> global dof numbers, ordering (node a, component i) then pressure m
        u_dofs = dim * self.node_dofs[:, None, :] + np.arange(dim)[None, :, None]
        u_dofs = u_dofs.reshape(-1, self.n_elements)
        p_dofs = self.n_u + (
            self.pressure_per_element * np.arange(self.n_elements)[None, :]
            + np.arange(self.pressure_per_element)[:, None]
        )
        self.local_dofs = np.vstack([u_dofs, p_dofs])  # (nl, e)
        # full-state index of the element-local displacements (a, i, e), gathered per chunk
        self._u_index = dim * self.node_dofs[:, None, :] + np.arange(dim)[None, :, None]
        self._matrix_cache: list[tuple[bytes, np.ndarray]] = []
        self.matrix_cache_hits = 0
        # what the problems on this assembler share (lce_cli.model), built on first use: the
        # unconstrained CSR pattern their own patterns are restricted from (from the second
        # problem on: ``problem_patterns`` counts them), the vector mass
        self.shared_pattern = None
        self.problem_patterns = 0
        self.shared_mass = None
        # the problems made on this assembler (lce_cli.model.FEProblem counts itself): with
        # more than one, a tangent's element matrices are kept for the others at that state
        self.problem_count = 0

    # ------------------------------------------------------------------ helpers
    @property
    def element_name(self) -> str:
        """The displacement/pressure pair, as the summary's ``mesh.element`` reports it."""
        names = {"ElementHex2": "Q2", "ElementQuad2": "Q2", "ElementHex1": "Q1",
                 "ElementQuad1": "Q1", "ElementTetP2": "P2", "ElementTriP2": "P2",
                 "ElementTetP1": "P1", "ElementTriP1": "P1", "ElementTetCCR": "P2+bubbles (CCR)",
                 "ElementTriCCRNodal": "P2+bubble (CCR)"}
        name = names.get(type(self.basis.elem).__name__, type(self.basis.elem).__name__)
        return f"{name}/P1disc" if self.pressure_per_element else name

    @property
    def simplex(self) -> bool:
        return self.cell_type in ("tet", "tri")

    def dof_blocks(self) -> tuple[np.ndarray, ...]:
        """The dofs as blocks, for :meth:`lce_cli.model._ReducedPattern.from_blocks`: a node's
        components (dofs dim * node + i) and an element's pressure coefficients (dofs
        n_u + npp * e + m) are one block each; ``(local_block, local_offset,
        element_blocks, block_start, block_size)`` in ``local_dofs``' ordering."""
        d, na, npp = self.dim, self.n_local_nodes, self.pressure_per_element
        local_block = np.concatenate([np.repeat(np.arange(na), d), np.full(npp, na)])
        local_offset = np.concatenate([np.tile(np.arange(d), na), np.arange(npp)])
        element_blocks = self.node_dofs
        block_start = d * np.arange(self.n_nodes)
        block_size = np.full(self.n_nodes, d)
        if npp:
            element_blocks = np.vstack([element_blocks,
                                        self.n_nodes + np.arange(self.n_elements)[None, :]])
            block_start = np.concatenate([block_start,
                                          self.n_u + npp * np.arange(self.n_elements)])
            block_size = np.concatenate([block_size, np.full(self.n_elements, npp)])
        return local_block, local_offset, element_blocks, block_start, block_size

    def point_coordinates(self, elements=slice(None)) -> np.ndarray:
        """Reference coordinates (3, ne, nq) of the quadrature points of ``elements`` (an index
        array or slice), where director and temperature fields are evaluated; z = 0 on a 2D
        mesh (the x-y plane), so the 3-vector patterns of :mod:`lce_cli.material.fields`
        apply unchanged."""
        x = np.asarray(self.basis.global_coordinates())[:, elements]
        if self.dim == 3:
            return x
        return np.concatenate([x, np.zeros((1,) + x.shape[1:])])

    def interpolate_vertex_values(self, values: np.ndarray, elements=slice(None)) -> np.ndarray:
        """(ne, nq) values at the quadrature points of ``elements`` of a field given at the mesh
        vertices (n_vertices,), interpolated linearly (P1 / Q1 on the mesh as drawn): a
        per-node temperature read from the mesh file.  Linear interpolation keeps the values
        within the vertex values' range (the weights are a partition of unity, >= 0)."""
        values = np.asarray(values, dtype=float)
        if values.shape != (self.mesh.nvertices,):
            raise ValueError(f"vertex values must have shape ({self.mesh.nvertices},), "
                             f"got {values.shape}")
        linear = {"hex": ElementHex1, "quad": ElementQuad1, "tet": ElementTetP1,
                  "tri": ElementTriP1}[self.cell_type]()
        basis = CellBasis(self.mesh, linear, quadrature=(self.basis.X, self.basis.W))
        return np.asarray(basis.interpolate(values))[elements]

    def mass_basis(self) -> CellBasis:
        """The displacement basis with a rule exact for the consistent mass on straight-sided
        cells (degree 2 maxdeg).  The Q2 cell rule is already exact for it; the CCR
        tetrahedron's stiffness rule (15 points) is not, and the mass is the stability
        metric, so it gets its own rule."""
        if not self.simplex:
            return self.basis
        return CellBasis(self.mesh, self.basis.elem, intorder=2 * self.basis.elem.maxdeg)

    def _pressure_basis(self) -> np.ndarray:
        """P1-disc basis 1, (x - x_c)/h at the points (physical coordinates: stable on any hex)."""
        if self.pressure_per_element == 0:
            return np.zeros((0, self.n_elements, self.dx.shape[1]))
        x = np.asarray(self.basis.global_coordinates())  # (dim, e, q)
        volume = self.dx.sum(axis=1)
        centre = np.einsum("deq,eq->de", x, self.dx) / volume
        size = volume ** (1.0 / self.dim)
        psi = [np.ones_like(self.dx)]
        for d in range(self.dim):
            psi.append((x[d] - centre[d][:, None]) / size[:, None])
        return np.array(psi)

    def split(self, full_state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Element-local displacement (a, i, e) and pressure coefficients (m, e)."""
        u_local = full_state[: self.n_u][self._u_index]
        p_local = full_state[self.n_u :].reshape(self.n_elements, -1).T
        return u_local, p_local

    def deformation_gradient(self, u_local: np.ndarray, elements=slice(None)) -> np.ndarray:
        """In-plane/3D F = I + grad u at the points of the selected elements."""
        return self._chunk_F(u_local[:, :, elements], elements)

    def _chunk_F(self, u_chunk: np.ndarray, elements) -> np.ndarray:
        """F from the displacements (a, i, e) of just ``elements``."""
        grad_u = np.einsum("aie,aJeq->iJeq", u_chunk, self.grad[:, :, elements])
        return grad_u + np.eye(self.dim)[:, :, None, None]

    def _full_F(self, F: np.ndarray, eigen_stretch: np.ndarray) -> np.ndarray:
        """The 3x3 F at the points: F itself in 3D, the in-plane F with F_33 = 1 (plane strain)
        or G_33 (generalised plane strain) in 2D; G may be per element or per point."""
        if self.dim == 3:
            return F
        F3 = np.zeros((3, 3) + F.shape[2:])
        F3[:2, :2] = F
        if self.kinematics == "generalized_plane_strain":
            G33 = eigen_stretch[2, 2]
            F3[2, 2] = G33[:, None] if G33.ndim == 1 else G33
        else:
            F3[2, 2] = 1.0
        return F3

    @staticmethod
    def _eigen_stretch_at_points(G: np.ndarray):
        """(G_inv, det G, G) broadcastable over (e, q): per-element G (3, 3, e) gains a point
        axis, per-point G (3, 3, e, q) is used as is."""
        G_inv, det_G = inverse_and_determinant(G)
        if G.ndim == 3:
            return G_inv[:, :, :, None], det_G[:, None], G[:, :, :, None]
        return G_inv, det_G, G

    def response(self, full_state, fields: ElementFields, elements=slice(None),
                 with_tangent: bool = True):
        """Material response at the points of ``elements`` (a slice or index array)."""
        # gather only this chunk's dofs (split() of the whole mesh per chunk is quadratic)
        F = self._chunk_F(full_state[self._u_index[:, :, elements]], elements)
        G_inv, det_G, G = self._eigen_stretch_at_points(fields.eigen_stretch[:, :, elements])
        mu = fields.shear_modulus[elements][:, None]
        if self.kinematics == "plane_stress":
            return plane_stress_neo_hookean(F, G_inv[:2, :2], det_G, G[2, 2], mu, with_tangent)
        F3 = self._full_F(F, G)
        inv_bulk = fields.inv_bulk[elements][:, None]
        if self.displacement_only:
            return self._pointwise_volumetric(F3, G_inv, det_G, mu, inv_bulk, with_tangent)
        p_local = full_state[self.n_u :].reshape(self.n_elements, -1)[elements].T
        pressure = np.einsum("me,meq->eq", p_local, self.pressure_basis[:, elements])
        return mixed_neo_hookean(F3, G_inv, det_G, pressure, mu, inv_bulk, with_tangent)

    @staticmethod
    def _pointwise_volumetric(F, G_inv, det_G, mu, inv_bulk, with_tangent):
        """Eliminate p = kappa (J_e - 1) at each point: Psi = W_iso + kappa/2 (J_e - 1)^2.

        The mixed energy at that p already equals it, and by the envelope theorem so does P;
        A gains c kappa J_e^2 F^-T (x) F^-T from dp/dF = kappa J_e F^-T."""
        if np.any(inv_bulk == 0):
            raise ValueError("a displacement-only element needs a finite bulk modulus")
        probe = mixed_neo_hookean(F, G_inv, det_G, np.zeros_like(det_G * inv_bulk), mu,
                                  inv_bulk, with_tangent=False)
        pressure = (probe.elastic_jacobian - 1.0) / inv_bulk
        resp = mixed_neo_hookean(F, G_inv, det_G, pressure, mu, inv_bulk, with_tangent)
        if with_tangent:
            F_inv_T = resp.pressure_coupling / (det_G * resp.elastic_jacobian)
            resp.tangent = resp.tangent + (det_G / inv_bulk * resp.elastic_jacobian**2) * np.einsum(
                "iJ...,kL...->iJkL...", F_inv_T, F_inv_T)
        return resp

    def _chunks(self, chunk: int | None = None):
        chunk = chunk or self.chunk
        for start in range(0, self.n_elements, chunk):
            yield slice(start, min(start + chunk, self.n_elements))

    # The tangent's largest temporary is (q, J, i, k, b) per element (19683 doubles for Q2 hex):
    # keeping a chunk of them in cache (~5 MB) beats large chunks by 1.5x (measured on a 2-core
    # SkylakeX at 50k unknowns: 32 elements 212 ms, 512 elements 460 ms per tangent).
    _MATRIX_CHUNK_DOUBLES = 640_000

    def _matrix_chunk(self) -> int:
        d, na, nq = self.dim, self.n_local_nodes, self.dx.shape[1]
        return self._parallel_chunk(
            max(1, min(self.chunk, self._MATRIX_CHUNK_DOUBLES // (nq * d**3 * na))))

    def _parallel_chunk(self, chunk: int) -> int:
        """``chunk``, made small enough that every assembly thread gets two chunks, where the
        element matrices are work enough to share (:func:`worth_threads`)."""
        nl = self.local_dofs.shape[0]
        if not worth_threads(self.n_elements * nl * nl):
            return chunk
        return max(1, min(chunk, -(-self.n_elements // (2 * assembly_threads()))))

    # ------------------------------------------------------------------ forms
    def energy(self, full_state: np.ndarray, fields: ElementFields) -> float:
        total = 0.0
        for elements in self._chunks():
            resp = self.response(full_state, fields, elements, with_tangent=False)
            total += float(np.sum(resp.energy * self.dx[elements]))
        return total

    def residual(self, full_state: np.ndarray, fields: ElementFields) -> np.ndarray:
        """Full residual vector (internal forces and constraint residuals)."""
        local = np.empty((self.local_dofs.shape[0], self.n_elements))
        d = self.dim
        for elements in self._chunks():  # on one thread: too little work to share (parallel)
            resp = self.response(full_state, fields, elements, with_tangent=False)
            dx = self.dx[elements]
            P = resp.stress[:d, :d]
            f_u = np.einsum("iJeq,aJeq->aie", P * dx, self.grad[:, :, elements])
            local[: self.n_local_nodes * d, elements] = f_u.reshape(-1, f_u.shape[-1])
            if self.pressure_per_element:
                f_p = np.einsum("eq,meq->me", resp.constraint * dx,
                                self.pressure_basis[:, elements])
                local[self.n_local_nodes * d :, elements] = f_p
        return np.bincount(self.local_dofs.ravel(), weights=local.ravel(), minlength=self.size)

    # The last element-matrix sets, by the digest of (state, fields).  Why: the problems of a
    # model's parity classes share this assembler and differ only in constraints, and their
    # tangents are asked for at the same state one after another (every class's eigen-solve at
    # a path point, the linearised buckling of each class about the reference state, the class
    # watch at every converged step): one evaluation serves them all.  Three entries (a state
    # and its two finite-difference neighbours of linearised buckling, asked for class after
    # class), at most ``MATRIX_CACHE_BYTES`` in all.
    MATRIX_CACHE_ENTRIES = 3
    MATRIX_CACHE_BYTES = 1 << 29

    def release_caches(self) -> None:
        """Drop what this assembler keeps for its problems (the element-matrix sets, the
        shared pattern and mass): a stage whose models are done calls it (the critical
        stage's models: 15 to 340 MB each on the 3D valves)."""
        self._matrix_cache = []
        self.shared_pattern = None
        self.shared_mass = None

    @staticmethod
    def _digest(full_state: np.ndarray, fields: ElementFields) -> bytes:
        digest = hashlib.blake2b(digest_size=20)
        for array in (full_state, fields.shear_modulus, fields.inv_bulk, fields.eigen_stretch):
            array = np.ascontiguousarray(array, dtype=float)
            digest.update(repr(array.shape).encode())
            digest.update(array.data)
        return digest.digest()

    def element_matrices(self, full_state: np.ndarray, fields: ElementFields,
                         keep: bool = True) -> np.ndarray:
        """Element tangents (e, nl, nl) as :meth:`_element_matrices`, read-only, the last
        ones kept (``MATRIX_CACHE_ENTRIES``) for problems that ask at the same state;
        ``keep=False``: taken from the cache if there, not put in it."""
        key = self._digest(full_state, fields)
        for cached_key, matrices in self._matrix_cache:
            if cached_key == key:
                self.matrix_cache_hits += 1
                return matrices
        matrices = self._element_matrices(full_state, fields)
        matrices.flags.writeable = False
        if not keep:
            return matrices
        kept, total = [(key, matrices)], matrices.nbytes
        for entry in self._matrix_cache[: self.MATRIX_CACHE_ENTRIES - 1]:
            total += entry[1].nbytes
            if total > self.MATRIX_CACHE_BYTES:
                break
            kept.append(entry)
        self._matrix_cache = kept if matrices.nbytes <= self.MATRIX_CACHE_BYTES else []
        return matrices

    def _element_matrices(self, full_state: np.ndarray, fields: ElementFields) -> np.ndarray:
        """Element tangents (e, nl, nl), in the ordering of ``local_dofs``.

        K[a i, b k] = sum_q grad[a, J] A[i J k L] dx grad[b, L] as two batched matmuls with the
        element axis outermost: M[e, q, (J i k), b] = A dx [e, q, (J i k), L] @ grad[e, q, L, b]
        over the points, then K[e, a, (i k b)] = grad[e, a, (q J)] @ M[e, (q J), (i k b)]; the
        result is written straight into the (a, i, b, k) block of ``out``."""
        d, na = self.dim, self.n_local_nodes
        nu_loc = na * d
        nl = self.local_dofs.shape[0]
        nq = self.dx.shape[1]
        npp = self.pressure_per_element
        out = np.empty((self.n_elements, nl, nl))

        def fill(elements):
            resp = self.response(full_state, fields, elements, with_tangent=True)
            dx = self.dx[elements]
            ne = dx.shape[0]
            grad = self.grad[:, :, elements]  # (a, J, e, q)
            grad_qLb = np.ascontiguousarray(grad.transpose(2, 3, 1, 0))  # (e, q, L, b)
            grad_aqJ = np.ascontiguousarray(grad.transpose(2, 0, 3, 1)).reshape(ne, na, nq * d)
            A = resp.tangent[:d, :d, :d, :d] * dx  # (i, J, k, L, e, q)
            A = np.ascontiguousarray(A.transpose(4, 5, 1, 0, 2, 3)).reshape(ne, nq, d**3, d)
            M = np.matmul(A, grad_qLb)  # (e, q, J i k, b)
            K = np.matmul(grad_aqJ, M.reshape(ne, nq * d, d * d * na))  # (e, a, i k b)
            block = out[elements, :nu_loc, :nu_loc].reshape(ne, na, d, na, d)  # a view
            block[...] = K.reshape(ne, na, d, d, na).transpose(0, 1, 2, 4, 3)
            if npp:
                psi = self.pressure_basis[:, elements]  # (m, e, q)
                C = resp.pressure_coupling[:d, :d] * dx  # (i, J, e, q)
                # CP[e, q, J, i, m] = C[i, J] psi[m]
                CP = C.transpose(2, 3, 1, 0)[..., None] * psi.transpose(1, 2, 0)[:, :, None, None]
                K_up = np.matmul(grad_aqJ, CP.reshape(ne, nq * d, d * npp))  # (e, a, i m)
                K_up = K_up.reshape(ne, nu_loc, npp)
                K_pp = np.einsum("eq,meq,neq->emn", resp.constraint_pressure * dx, psi, psi)
                out[elements, :nu_loc, nu_loc:] = K_up
                out[elements, nu_loc:, :nu_loc] = K_up.transpose(0, 2, 1)
                out[elements, nu_loc:, nu_loc:] = K_pp

        for_each_chunk(fill, list(self._chunks(self._matrix_chunk())), self.n_elements * nl * nl)
        return out

    def point_response(self, full_state,
                       fields: ElementFields) -> MixedResponse | PlaneStressResponse:
        return self.response(full_state, fields, slice(None), with_tangent=False)
