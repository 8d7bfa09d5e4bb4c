"""The finite-element model as the abstract problem the solvers see.

A :class:`FEProblem` joins the assembler (:mod:`lce_cli.forms.mixed`), the material regions,
the thermal load (eq. 1 mapped to a smooth load parameter s in [0, 1]) and the constraints,
and exposes residual R(x, s), tangent dR/dx, load derivative dR/ds and a mass metric on the
*free* unknowns x only.

Constraints are of the form u_full = x[map] + offset(s): a dof is fixed (map = -1, value from
``offset``), free, or tied to a free master dof with an offset (periodic cells, rotation
locks).  Because each full dof maps to at most one free unknown with coefficient 1, the
reduced system T^T K T is assembled directly by scattering element entries into a CSR pattern
computed once; no sparse matrix product per Newton iteration.

Scaling: the pressure unknowns are p / s_e and the constraint rows are multiplied by s_e,
with s_e = mu_e / h_e per element (the pressures are element-local).  This symmetric
diagonal scaling makes every row a force (N) and every block O(mu h), so one residual norm
serves Newton and the continuation, and the pivots of the saddle-point system stay balanced
between a 20 kPa LCE and a 3 GPa film.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import scipy.sparse as sp
from skfem import BilinearForm, asm

from lce_cli.forms.mixed import ElementFields, MixedAssembler
from lce_cli.material.thermo import ThermalLoad


class EigenStretchLoad(Protocol):
    """What a region's load must provide: the eigen-stretch at the load parameter s."""

    def eigen_stretch_at(self, load_parameter: float) -> np.ndarray: ...


@dataclass
class Region:
    """A set of elements with one material; ``thermal`` regions carry the LCE eigen-stretch."""

    name: str
    elements: np.ndarray
    shear_modulus: float
    inv_bulk: float = 0.0
    thermal: bool = True
    # the region's own director / curve (defaults to the model's): anything with
    # ``eigen_stretch_at(s)`` returning one G (3, 3) for the whole region, as ThermalLoad, or a
    # G per quadrature point (3, 3, n_region_elements, nq), as material.fields.FieldLoad
    load: ThermalLoad | EigenStretchLoad | None = None


@dataclass
class Constraints:
    """Fixed dofs and ties on the displacement dofs of the full numbering."""

    size: int
    fixed: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    tie_slaves: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    tie_masters: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    offset: Callable[[float], np.ndarray] | None = None  # full-size prescribed part u_D(s)

    def reduction_map(self) -> np.ndarray:
        """Free index of every full dof (-1 where fixed); ties point at their master's index."""
        state = np.zeros(self.size, dtype=int)  # 0 free, 1 fixed, 2 slave
        state[self.fixed] = 1
        state[self.tie_slaves] = 2
        master_of = np.arange(self.size)
        master_of[self.tie_slaves] = self.tie_masters
        for _ in range(4):  # resolve chains of ties (corners of periodic cells)
            master_of = master_of[master_of]
        state[self.tie_slaves[state[master_of[self.tie_slaves]] == 1]] = 1
        free = np.flatnonzero(state == 0)
        mapping = -np.ones(self.size, dtype=int)
        mapping[free] = np.arange(free.size)
        slaves = np.flatnonzero(state == 2)
        mapping[slaves] = mapping[master_of[slaves]]
        return mapping

    def prescribed(self, load_parameter: float) -> np.ndarray:
        if self.offset is None:
            return np.zeros(self.size)
        return self.offset(load_parameter)


class NodalForce:
    """A dead load: nodal forces proportional to the load parameter (R gains -s f)."""

    def __init__(self, force: np.ndarray):
        self.force = force

    def residual(self, displacement: np.ndarray, load_parameter: float) -> np.ndarray:
        return -load_parameter * self.force

    def tangent(self, displacement: np.ndarray, load_parameter: float):
        return None


class _ReducedPattern:
    """Scatter map from element matrix entries to the data array of a fixed reduced CSR.

    ``slot`` gives, for every entry of the (e, nl, nl) element matrices, its position in the
    CSR data array, or the dump slot ``nnz`` for entries on fixed dofs: one ``bincount`` over
    the raw element matrices assembles (no gather of the valid entries first)."""

    def __init__(self, local_dofs: np.ndarray, mapping: np.ndarray, n_free: int):
        rows = mapping[local_dofs]  # (nl, e)
        nl, ne = rows.shape
        r = np.broadcast_to(rows.T[:, :, None], (ne, nl, nl)).ravel()
        c = np.broadcast_to(rows.T[:, None, :], (ne, nl, nl)).ravel()
        valid = np.flatnonzero((r >= 0) & (c >= 0))
        keys = r[valid].astype(np.int64) * n_free + c[valid]
        # np.unique(return_inverse) by hand: one argsort, no second sort for the inverse
        order = np.argsort(keys)
        keys = keys[order]
        first = np.empty(keys.size, dtype=bool)
        first[:1] = True
        np.not_equal(keys[1:], keys[:-1], out=first[1:])
        unique = keys[first]
        del keys
        self.slot = np.full(r.size, unique.size, dtype=np.intp)
        self.slot[valid[order]] = np.cumsum(first) - 1
        self._scale = None
        self._full_rows = None  # the row of every entry, int32, once patterns restrict this one
        self._set_keys(unique, n_free)

    def _set_keys(self, unique: np.ndarray, n_free: int) -> None:
        """The CSR structure of the stored entries' keys row * n_free + column (ascending);
        the scaling, if set, is applied anew."""
        self._set_structure(unique // n_free, unique % n_free, n_free)

    def _set_structure(self, rows: np.ndarray, cols: np.ndarray, n_free: int) -> None:
        """The CSR structure of the stored entries (rows, cols), in ascending (row, column)
        order; the scaling, if set, is applied anew.  The int64 keys row * n_free + column
        are made only when asked for (:attr:`_keys`: a contact term's entries, an
        extension, a class pattern restricted from this one): 8 bytes an entry that a
        model without them never holds (290 MB at 205k unknowns)."""
        indptr = np.zeros(n_free + 1, dtype=np.int64)
        np.cumsum(np.bincount(rows, minlength=n_free), out=indptr[1:])
        self._set_csr(cols, indptr, n_free)

    def _set_csr(self, indices: np.ndarray, indptr: np.ndarray, n_free: int) -> None:
        """The CSR structure (column ``indices`` row by row, ascending; row starts
        ``indptr``); the scaling, if set, is applied anew."""
        self.n_free, self.nnz, self._key_cache = n_free, indices.size, None
        self.indices = indices.astype(np.int32)
        self.indptr = indptr
        self._scaled_slots = self._slot_scale = None
        if self._scale is not None:
            self.set_scaling(self._scale)

    def _rows(self) -> np.ndarray:
        return np.repeat(np.arange(self.n_free, dtype=np.int64), np.diff(self.indptr))

    @property
    def _keys(self) -> np.ndarray:
        """row * n_free + column of every stored entry (ascending), made once asked for."""
        if self._key_cache is None:
            self._key_cache = self._rows() * self.n_free + self.indices
        return self._key_cache

    def add_entries(self, matrix: sp.csr_matrix, rows: np.ndarray, cols: np.ndarray,
                    values: np.ndarray) -> sp.csr_matrix | None:
        """``matrix`` (assembled on this pattern) plus the entries (rows, cols, values) added
        into its data, or None if one lies outside the pattern.  Why not ``matrix + coo``:
        SciPy's sum drops the entries that cancel, so every contact state gave the tangent
        another pattern (47 of the 3D valve's 71 Newton factorizations and 72 of its 100
        class counts missed the pattern cache, 3.4 s of pattern matching)."""
        keys = rows.astype(np.int64) * self.n_free + cols
        positions = np.searchsorted(self._keys, keys)
        if positions.size and (positions.max() >= self.nnz
                               or np.any(self._keys[positions] != keys)):
            return None
        data = matrix.data + np.bincount(positions, weights=values, minlength=self.nnz)
        return sp.csr_matrix((data, self.indices, self.indptr), shape=matrix.shape)

    @classmethod
    def from_blocks(cls, local_block: np.ndarray, local_offset: np.ndarray,
                    element_blocks: np.ndarray, block_start: np.ndarray,
                    block_size: np.ndarray, size: int) -> _ReducedPattern:
        """The unconstrained pattern from dof blocks: the dofs of a node (its components) or
        of an element's pressure are one block each, contiguous and in dof order
        (``block_start``, ``block_size``); element e holds blocks ``element_blocks[:, e]``,
        and its local dof j is dof ``local_offset[j]`` of its block ``local_block[j]``.

        Why: the entries couple whole blocks, so the sort that finds the pattern runs over
        block pairs (28^2 per Q2/P1disc hexahedron, not 85^2): every dof row of a block has
        the same columns (the blocks of its block row, expanded), and an element entry's
        position is its row's start plus its block pair's column offset plus its column's
        offset in that block.  The result is the element-dof route's (:meth:`__init__`)
        entry for entry (tested); measured on the 3D valve's models, best of 5: 68.8 -> 35.1
        ms at 5.0k unknowns, 131 -> 68 ms at 9.0k."""
        n_blocks = block_start.size
        n_local_blocks, ne = element_blocks.shape
        block_start = block_start.astype(np.int64)
        block_size = block_size.astype(np.int64)
        rows = np.broadcast_to(element_blocks.T[:, :, None], (ne,) + (n_local_blocks,) * 2)
        cols = np.broadcast_to(element_blocks.T[:, None, :], (ne,) + (n_local_blocks,) * 2)
        keys = rows.ravel().astype(np.int64) * n_blocks + cols.ravel()
        order = np.argsort(keys)
        sorted_keys = keys[order]
        first = np.empty(keys.size, dtype=bool)
        first[:1] = True
        np.not_equal(sorted_keys[1:], sorted_keys[:-1], out=first[1:])
        pair_of = np.empty(keys.size, dtype=np.intp)  # (e, la, lb) -> its block pair
        pair_of[order] = np.cumsum(first) - 1
        pairs = sorted_keys[first]
        pair_row, pair_col = pairs // n_blocks, pairs % n_blocks
        width = block_size[pair_col]  # columns a pair adds to each row of its block row
        before = np.cumsum(width) - width  # columns of all earlier pairs (exclusive)
        row_pairs = np.zeros(n_blocks + 1, dtype=np.int64)
        np.cumsum(np.bincount(pair_row, minlength=n_blocks), out=row_pairs[1:])
        row_length = np.bincount(pair_row, weights=width, minlength=n_blocks).astype(np.int64)
        template_start = before[row_pairs[:-1]]  # a block row's columns in ``template``
        offset_in_row = before - template_start[pair_row]  # a pair's first column in its row
        template = np.repeat(block_start[pair_col], width) + (
            np.arange(int(width.sum())) - np.repeat(before, width))
        entries = block_size * row_length
        base = np.cumsum(entries) - entries  # the first entry of each block's rows
        nnz = int(entries.sum())
        dof_block = np.repeat(np.arange(n_blocks), block_size)
        dof_offset = np.arange(size) - block_start[dof_block]
        indptr = np.empty(size + 1, dtype=np.int64)
        indptr[:-1] = base[dof_block] + dof_offset * row_length[dof_block]
        indptr[-1] = nnz
        row_of = np.repeat(np.arange(size), row_length[dof_block])
        indices = template[template_start[dof_block][row_of] + np.arange(nnz) - indptr[row_of]]
        del row_of
        pattern = cls.__new__(cls)
        pattern._scale, pattern._full_rows = None, None
        pattern._set_csr(indices, indptr, size)
        local_pairs = (local_block[:, None] * n_local_blocks + local_block[None, :]).ravel()
        pair = pair_of.reshape(ne, -1)[:, local_pairs]  # (e, nl * nl)
        row_block = element_blocks[local_block].T  # (e, nl): the block of each entry's row
        nl = local_block.size
        row_first = base[row_block] + local_offset[None, :] * row_length[row_block]
        slot = offset_in_row[pair].reshape(ne, nl, nl)
        slot += row_first[:, :, None]
        slot += local_offset[None, None, :]
        pattern.slot = slot.reshape(-1)
        return pattern

    @classmethod
    def for_problem(cls, assembler, mapping: np.ndarray, n_free: int) -> _ReducedPattern:
        """The pattern of a problem on ``assembler``: from the second problem on, restricted
        from the assembler's unconstrained pattern (built then, kept on it) where ``mapping``
        numbers the free dofs in order without ties, else built from the element dofs.  Why:
        the parity classes of a model are eight problems on one assembler, and building each
        pattern by its own sort took 65 ms of the 3D valve's critical stage each; a model of
        one problem keeps no second pattern (0.6 GB at 200k unknowns)."""
        free = mapping[mapping >= 0]
        if free.size and not np.all(np.diff(free) > 0):  # periodic ties: entries merge
            return cls(assembler.local_dofs, mapping, n_free)
        full = assembler.shared_pattern
        if full is None:
            assembler.problem_patterns += 1
            if assembler.problem_patterns == 1 and assembler.problem_count <= 1:
                return cls(assembler.local_dofs, mapping, n_free)  # no shared pattern
            full = cls.from_blocks(*assembler.dof_blocks(), assembler.size)
            assembler.shared_pattern = full
        if full._full_rows is None:
            full._full_rows = full._rows().astype(np.int32)
        rows = mapping[full._full_rows]
        cols = mapping[full.indices]
        keep = np.flatnonzero((rows >= 0) & (cols >= 0))
        pattern = cls.__new__(cls)
        lookup = np.full(full.nnz + 1, keep.size, dtype=np.intp)  # full dump slot -> the dump
        lookup[keep] = np.arange(keep.size)
        pattern.slot, pattern._scale, pattern._full_rows = lookup[full.slot], None, None
        # ``mapping`` numbers the free dofs in order: the kept entries stay sorted
        pattern._set_structure(rows[keep], cols[keep], n_free)
        return pattern

    def extend(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """Add the entries (rows, cols) to the pattern (an extra term's couplings beyond the
        elements': the film's bending stencils span neighbouring elements); returns the new
        position of every old entry.  Why: summed onto the tangent as a second matrix they
        made SciPy drop the tangent's zero entries, so its pattern changed with the values
        and the bilayer's factorizations met 32 new patterns (1.7 s of pattern work and a
        symbolic analysis each)."""
        keys = np.sort(np.concatenate([self._keys, rows.astype(np.int64) * self.n_free + cols]))
        unique = keys[np.concatenate([[True], keys[1:] != keys[:-1]])]  # np.unique: 0.5 s here
        old_to_new = np.searchsorted(unique, self._keys)
        self.slot = np.append(old_to_new, unique.size)[self.slot]  # the dump stays last
        self._set_keys(unique, self.n_free)
        return old_to_new

    def set_scaling(self, scale: np.ndarray) -> None:
        """Symmetric diagonal scaling D K D applied on every assembly (only the entries whose
        factor differs from 1 are touched: the pressure rows and columns)."""
        self._scale = scale
        rows = np.repeat(np.arange(self.n_free), np.diff(self.indptr))
        entry_scale = scale[rows] * scale[self.indices]
        self._scaled_slots = np.flatnonzero(entry_scale != 1.0)
        self._slot_scale = entry_scale[self._scaled_slots]

    def assemble(self, element_matrices: np.ndarray) -> sp.csr_matrix:
        data = np.bincount(self.slot, weights=element_matrices.ravel(),
                           minlength=self.nnz + 1)[: self.nnz]
        if self._scaled_slots is not None:
            data[self._scaled_slots] *= self._slot_scale
        return sp.csr_matrix((data, self.indices, self.indptr), shape=(self.n_free,) * 2)


class FEProblem:
    """Residual, tangent, load derivative and mass of the solid on its free unknowns."""

    def __init__(
        self,
        assembler: MixedAssembler,
        regions: list[Region],
        load: ThermalLoad,
        constraints: Constraints,
        extra_terms: list | None = None,
    ):
        """``extra_terms`` add to the displacement residual and tangent: objects with
        ``residual(u_full, s) -> vector`` and ``tangent(u_full, s) -> (rows, cols, values) | None``
        (contact walls, dead loads)."""
        self.assembler, self.regions, self.load = assembler, regions, load
        self.constraints, self.extra_terms = constraints, list(extra_terms or [])
        n_u = assembler.n_u
        u_map = constraints.reduction_map()
        n_free_u = int(u_map.max()) + 1
        p_map = n_free_u + np.arange(assembler.n_p)
        self.mapping = np.concatenate([u_map, p_map])
        self.size = n_free_u + assembler.n_p
        self.n_free_displacement = n_free_u
        self._pattern_made: _ReducedPattern | None = None  # :attr:`_pattern`, on first use
        assembler.problem_count += 1  # a tangent's element matrices are kept for the others
        self._mapped = np.flatnonzero(self.mapping >= 0)
        ne = assembler.n_elements
        self._mu = np.zeros(ne)
        self._inv_bulk = np.zeros(ne)
        self._thermal = np.zeros(ne, dtype=bool)
        covered = np.zeros(ne, dtype=bool)
        for region in regions:
            self._mu[region.elements] = region.shear_modulus
            self._inv_bulk[region.elements] = region.inv_bulk
            self._thermal[region.elements] = region.thermal
            covered[region.elements] = True
        if not covered.all():
            raise ValueError("every element must belong to a region")
        size_e = assembler.dx.sum(axis=1) ** (1.0 / assembler.dim)
        pressure_scale = np.repeat(self._mu / size_e, assembler.pressure_per_element)
        self.scale = np.concatenate([np.ones(n_free_u), pressure_scale])
        self._pressure_scale = pressure_scale
        # The problem's own force scale, max(mu) * V^((d-1)/d) (N in 3D, N/m in 2D): the force
        # a unit strain of the stiffest material gives over the body's cross-section. ``norm``
        # measures residuals against it, so Newton's absolute tolerance is relative to the
        # problem and a 100 nm cube converges as tightly as a 1 m one.
        volume = float(assembler.dx.sum())
        self.force_scale = float(self._mu.max()) * volume ** ((assembler.dim - 1) / assembler.dim)
        if not (np.isfinite(self.force_scale) and self.force_scale > 0.0):
            self.force_scale = 1.0
        self.timing = {"assembly": 0.0, "residuals": 0, "tangents": 0}
        self._n_u = n_u
        self._fields_cache: tuple[float, ElementFields] | None = None
        self._mass = None

    # ----------------------------------------------------------- state <-> fields
    def fields(self, load_parameter: float) -> ElementFields:
        if self._fields_cache is not None and self._fields_cache[0] == load_parameter:
            return self._fields_cache[1]
        ne = self.assembler.n_elements
        values = [(region, np.asarray(self._load_of(region).eigen_stretch_at(load_parameter)))
                  for region in self.regions if region.thermal]
        if all(value.ndim == 2 for _, value in values):  # one G per region: per element
            G = np.broadcast_to(np.eye(3)[:, :, None], (3, 3, ne)).copy()
            for region, value in values:
                G[:, :, region.elements] = value[:, :, None]
        else:  # some region has a field: a G at every quadrature point
            nq = self.assembler.dx.shape[1]
            G = np.broadcast_to(np.eye(3)[:, :, None, None], (3, 3, ne, nq)).copy()
            for region, value in values:
                G[:, :, region.elements] = self._region_points(region, value, nq)
        fields = ElementFields(self._mu, self._inv_bulk, G)
        self._fields_cache = (load_parameter, fields)
        return fields

    def _load_of(self, region: Region):
        return region.load if region.load is not None else self.load

    def _region_points(self, region: Region, value: np.ndarray, nq: int) -> np.ndarray:
        """A region's eigen-stretch as (3, 3, n_region_elements, nq) (or broadcastable)."""
        n_region = np.arange(self.assembler.n_elements)[region.elements].size
        if value.ndim == 2:
            return value[:, :, None, None]
        if value.ndim == 4 and value.shape[0:2] == (3, 3) and value.shape[3] == nq:
            if value.shape[2] == n_region:
                return value
            if region.load is None and value.shape[2] == self.assembler.n_elements:
                return value[:, :, region.elements]  # the model's field over the whole mesh
        raise ValueError(f"region {region.name!r}: the eigen-stretch must be (3, 3) or "
                         f"(3, 3, {n_region}, {nq}), got {value.shape}")

    def full_state(self, state: np.ndarray, load_parameter: float) -> np.ndarray:
        """Full dof vector (all displacements, all pressures) of the free unknowns."""
        full = np.zeros(self.assembler.size)
        full[self._mapped] = state[self.mapping[self._mapped]]
        full[: self._n_u] += self.constraints.prescribed(load_parameter)
        full[self._n_u :] *= self._pressure_scale
        return full

    def reduce(self, full_vector: np.ndarray) -> np.ndarray:
        """T^T f: sum full-dof contributions onto the free unknowns."""
        reduced = np.bincount(self.mapping[self._mapped], weights=full_vector[self._mapped],
                              minlength=self.size)
        return reduced * self.scale

    def initial_state(self) -> np.ndarray:
        """Zero displacement and zero pressure (det G != 1 under the additive convention)."""
        return np.zeros(self.size)

    # ----------------------------------------------------------- Problem protocol
    def norm(self, vector: np.ndarray) -> float:
        """||vector|| / force_scale: residuals are measured relative to the problem's forces
        (the solvers' optional ``norm``), so every tolerance is dimensionless."""
        return float(np.linalg.norm(vector)) / self.force_scale

    def residual(self, state: np.ndarray, load_parameter: float) -> np.ndarray:
        start = time.perf_counter()
        full = self.full_state(state, load_parameter)
        vector = self.assembler.residual(full, self.fields(load_parameter))
        for term in self.extra_terms:
            vector[: self._n_u] += term.residual(full[: self._n_u], load_parameter)
        self.timing["assembly"] += time.perf_counter() - start
        self.timing["residuals"] += 1
        return self.reduce(vector)

    @property
    def _pattern(self) -> _ReducedPattern:
        """The tangent's CSR pattern and scatter map, made when a tangent is first assembled.
        Why not at construction: a problem that never assembles one (the microvalve's output
        model, whose mesh and size the run reports) pays nothing for it (60 ms at 8k
        unknowns, a sort of every element-matrix entry)."""
        if self._pattern_made is None:
            pattern = _ReducedPattern.for_problem(self.assembler, self.mapping, self.size)
            pattern.set_scaling(self.scale)
            self._pattern_made = pattern
        return self._pattern_made

    def active_set(self, state: np.ndarray, load_parameter: float) -> bytes | None:
        """What decides which terms the tangent at ``state`` holds beyond the smooth ones:
        the penalty points in contact with each wall (packed bits), or None without walls.
        Newton reuses a factorization only while this stays the same
        (:func:`lce_cli.solver.newton.newton`)."""
        walls = [term for term in self.extra_terms if hasattr(term, "active")]
        if not walls:
            return None
        full = self.full_state(state, load_parameter)[: self._n_u]
        return b"".join(np.packbits(wall.active(full, load_parameter)).tobytes()
                        for wall in walls)

    def tangent(self, state: np.ndarray, load_parameter: float) -> sp.csr_matrix:
        """The reduced tangent.  Its element matrices are kept for other problems at the
        same state only where the assembler has other problems (a class view asks there):
        a model of one problem would hold them through the factorization for nothing (400 MB
        of 4.2 GB at 205k unknowns)."""
        return self.tangent_at_full(self.full_state(state, load_parameter), load_parameter,
                                    keep=self.assembler.problem_count > 1)

    def step_fraction(self, state: np.ndarray, load_parameter: float,
                      predictor: np.ndarray, target: float) -> float:
        """The fraction of a continuation step from (state, load_parameter) to its predictor
        at ``target`` worth taking (1: all of it).

        Why: a step that starts clear of every wall and whose predictor presses deep into one
        (the tetrahedral valve's first contact: 0.05 of the load range from no contact to a
        predictor residual 600 times the load's) leaves Newton to find the contact zone by
        damped steps: 25 iterations without converging, then 23 for the half step (165 s).
        So such a step is shortened until its predictor presses at most ``delta`` into any
        wall, delta = (the body's largest shear modulus) / penalty: the depth a contact
        pressure of that modulus would give, a few times the penetration at equilibrium.  A
        step that starts in contact keeps its length (its tangent knows the contact zone).
        The gaps are linear in the step (predictor and wall offset linear in it), so the
        fraction is exact for the predictor."""
        walls = [term for term in self.extra_terms if hasattr(term, "gap")]
        if not walls:
            return 1.0
        start = self.full_state(state, load_parameter)
        end = self.full_state(predictor, target)
        fraction = 1.0
        for wall in walls:
            gap_start, gap_end = wall.gap(start, load_parameter), wall.gap(end, target)
            if np.any(gap_start < 0.0):
                return 1.0
            allowed = float(self._mu.max()) / wall.penalty
            deep = gap_end < -allowed
            if np.any(deep):
                fraction = min(fraction, float(np.min(
                    (gap_start[deep] + allowed) / (gap_start[deep] - gap_end[deep]))))
        return fraction

    def tangent_at_full(self, full: np.ndarray, load_parameter: float,
                        keep: bool = True) -> sp.csr_matrix:
        """The reduced tangent at a full dof vector, which may come from another problem on
        the same mesh (the antisymmetric block at a symmetric state); ``keep``: its element
        matrices kept for the next problem asking at that state."""
        start = time.perf_counter()
        matrix = self._pattern.assemble(
            self.assembler.element_matrices(full, self.fields(load_parameter), keep=keep))
        for term in self.extra_terms:
            coo = term.tangent(full[: self._n_u], load_parameter)
            if coo is not None:
                matrix = self._add_coo(matrix, *coo)
        self.timing["assembly"] += time.perf_counter() - start
        self.timing["tangents"] += 1
        return matrix

    def _reduced_entries(self, rows, cols, values):
        """Full-dof matrix entries as (rows, cols, values) on the free unknowns, scaled."""
        r, c = self.mapping[rows], self.mapping[cols]
        keep = (r >= 0) & (c >= 0)
        r, c = r[keep], c[keep]
        return r, c, values[keep] * self.scale[r] * self.scale[c]

    def _reduce_coo(self, rows, cols, values) -> sp.csr_matrix:
        r, c, scaled = self._reduced_entries(rows, cols, values)
        return sp.csr_matrix((scaled, (r, c)), shape=(self.size,) * 2)

    def _add_coo(self, matrix: sp.csr_matrix, rows, cols, values) -> sp.csr_matrix:
        """``matrix`` plus a term's full-dof entries, reduced to the free unknowns: in the
        tangent's own pattern where they fit (:meth:`_ReducedPattern.add_entries`)."""
        r, c, scaled = self._reduced_entries(rows, cols, values)
        added = self._pattern.add_entries(matrix, r, c, scaled)
        if added is None:  # entries beyond the pattern: it grows to hold them, once
            old_to_new = self._pattern.extend(r, c)
            data = np.zeros(self._pattern.nnz)
            data[old_to_new] = matrix.data
            matrix = sp.csr_matrix((data, self._pattern.indices, self._pattern.indptr),
                                   shape=matrix.shape)
            added = self._pattern.add_entries(matrix, r, c, scaled)
        return added

    def load_derivative(self, state: np.ndarray, load_parameter: float) -> np.ndarray:
        """dR/ds by a central difference in s (R is smooth in s: the load is linear in r)."""
        step = 1e-6
        plus = self.residual(state, load_parameter + step)
        minus = self.residual(state, load_parameter - step)
        return (plus - minus) / (2.0 * step)

    def mass(self) -> sp.csr_matrix:
        """Consistent L2 mass on the free displacements, zero on the pressures."""
        if self._mass is None:
            vector_mass = self.assembler.shared_mass
            if vector_mass is None:  # one assembly per assembler: its problems share it
                scalar = asm(BilinearForm(lambda u, v, w: u * v), self.assembler.mass_basis())
                vector_mass = sp.kron(scalar, sp.eye(self.assembler.dim)).tocoo()
                self.assembler.shared_mass = vector_mass
            self._mass = self._reduce_coo(vector_mass.row, vector_mass.col, vector_mass.data)
        return self._mass

    def energy(self, state: np.ndarray, load_parameter: float) -> float:
        full = self.full_state(state, load_parameter)
        return self.assembler.energy(full, self.fields(load_parameter))


__all__ = ["Constraints", "EigenStretchLoad", "FEProblem", "Region"]


def vertex_displacement(problem: FEProblem, full: np.ndarray) -> np.ndarray:
    """Displacement at the mesh vertices (n_vertices, dim), for output on the linear mesh."""
    assembler = problem.assembler
    u = full[: assembler.n_u].reshape(-1, assembler.dim)
    return u[assembler.basis.nodal_dofs[0]]


def cauchy_at_points(problem: FEProblem, full: np.ndarray, load_parameter: float) -> np.ndarray:
    """Cauchy stress (3, 3, e, q) at the quadrature points (sigma_33 = 0 in plane stress)."""
    from lce_cli.material.neo_hookean import cauchy_stress

    assembler = problem.assembler
    resp = assembler.point_response(full, problem.fields(load_parameter))
    u_local, _ = assembler.split(full)
    F = assembler.deformation_gradient(u_local)
    if assembler.kinematics == "plane_stress":
        sigma = np.zeros((3, 3) + F.shape[2:])
        sigma[:2, :2] = cauchy_stress(resp.stress, F)
        return sigma
    F3 = assembler._full_F(F, problem.fields(load_parameter).eigen_stretch)
    return cauchy_stress(resp.stress, F3)


def cell_means(problem: FEProblem, values: np.ndarray) -> np.ndarray:
    """Volume average over each element of a point quantity (..., e, q)."""
    dx = problem.assembler.dx
    return np.einsum("...eq,eq->...e", values, dx) / dx.sum(axis=1)


def mean_deformation_gradient(problem: FEProblem, full: np.ndarray) -> np.ndarray:
    """(1/V) int F dV of the in-plane/3D deformation gradient."""
    assembler = problem.assembler
    u_local, _ = assembler.split(full)
    F = assembler.deformation_gradient(u_local)
    return np.einsum("iJeq,eq->iJ", F, assembler.dx) / assembler.dx.sum()


def cell_pressure(problem: FEProblem, full: np.ndarray) -> np.ndarray:
    """Element-mean Lagrange pressure (the P1-disc constant coefficient); zeros if none."""
    assembler = problem.assembler
    if assembler.pressure_per_element == 0:
        return np.zeros(assembler.n_elements)
    return assembler.split(full)[1][0].copy()
