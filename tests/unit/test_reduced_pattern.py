"""A problem's CSR pattern restricted from its assembler's unconstrained one is the pattern
built directly from the element dofs (the route it replaces), entry for entry; with ties
(periodic cells) the direct route is taken."""

from __future__ import annotations

import numpy as np
import pytest
from skfem import MeshHex, MeshQuad, MeshTet, MeshTri

from lce_cli.forms.mixed import MixedAssembler
from lce_cli.model import Constraints, _ReducedPattern


def _assert_same(a: _ReducedPattern, b: _ReducedPattern) -> None:
    assert a.nnz == b.nnz and a.n_free == b.n_free
    for name in ("slot", "indices", "indptr", "_keys"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def _problem_mapping(assembler, fixed) -> tuple[np.ndarray, int]:
    """(mapping, size) of a problem on ``assembler`` with the displacement dofs ``fixed``."""
    mapping_u = Constraints(assembler.n_u, np.sort(fixed)).reduction_map()
    n_free_u = int(mapping_u.max()) + 1
    mapping = np.concatenate([mapping_u, n_free_u + np.arange(assembler.n_p)])
    return mapping, n_free_u + assembler.n_p


@pytest.mark.parametrize("mesh, kinematics", [
    (MeshHex.init_tensor(np.linspace(0, 1, 4), np.linspace(0, 0.5, 3), np.linspace(0, 0.3, 2)),
     "3d"),
    (MeshQuad.init_tensor(np.linspace(0, 1, 5), np.linspace(0, 0.4, 3)), "plane_strain")],
    ids=["hex", "quad"])
def test_restricted_pattern_equals_the_direct_one(mesh, kinematics):
    assembler = MixedAssembler(mesh, kinematics)
    rng = np.random.default_rng(1)
    for fixed in (np.zeros(0, dtype=int), rng.choice(assembler.n_u, 40, replace=False),
                  np.arange(0, assembler.n_u, 3)):
        mapping, size = _problem_mapping(assembler, fixed)
        _assert_same(_ReducedPattern.for_problem(assembler, mapping, size),
                     _ReducedPattern(assembler.local_dofs, mapping, size))
    # the first problem built its own; the later ones were restricted from the shared one
    assert assembler.shared_pattern is not None


@pytest.mark.parametrize("mesh, kinematics", [
    (MeshHex.init_tensor(np.linspace(0, 1, 5), np.linspace(0, 0.5, 3), np.linspace(0, 0.3, 3)),
     "3d"),
    (MeshQuad.init_tensor(np.linspace(0, 1, 5), np.linspace(0, 0.4, 3)), "plane_strain"),
    (MeshQuad.init_tensor(np.linspace(0, 1, 5), np.linspace(0, 0.4, 3)), "plane_stress"),
    (MeshTet.init_tensor(np.linspace(0, 1, 4), np.linspace(0, 0.5, 3), np.linspace(0, 0.3, 3)),
     "3d"),
    (MeshTri.init_tensor(np.linspace(0, 1, 4), np.linspace(0, 0.5, 3)), "plane_strain")],
    ids=["hex", "quad", "quad_plane_stress", "tet_ccr", "tri_ccr"])
def test_block_pattern_equals_the_element_dof_one(mesh, kinematics):
    """The unconstrained pattern from the dof blocks (node components, element pressures) is
    the one sorted from every element entry, slot for slot, with and without pressures."""
    assembler = MixedAssembler(mesh, kinematics)
    size = assembler.size
    _assert_same(_ReducedPattern.from_blocks(*assembler.dof_blocks(), size),
                 _ReducedPattern(assembler.local_dofs, np.arange(size), size))


def test_a_model_of_several_problems_restricts_all_from_the_shared_pattern():
    """Problems made before the first tangent (a model's parity classes): the first one's
    pattern is restricted from the shared pattern too (no pattern of its own sorted first)."""
    mesh = MeshHex.init_tensor(np.linspace(0, 1, 4), np.linspace(0, 0.5, 3),
                               np.linspace(0, 0.3, 2))
    assembler = MixedAssembler(mesh, "3d")
    assembler.problem_count = 2
    mapping, size = _problem_mapping(assembler, np.arange(0, 30))
    _assert_same(_ReducedPattern.for_problem(assembler, mapping, size),
                 _ReducedPattern(assembler.local_dofs, mapping, size))
    assert assembler.shared_pattern is not None


def test_ties_take_the_direct_route():
    mesh = MeshQuad.init_tensor(np.linspace(0, 1, 4), np.linspace(0, 0.4, 3))
    assembler = MixedAssembler(mesh, "plane_strain")
    x = assembler.basis.doflocs
    left = np.flatnonzero(np.isclose(x[0], 0.0))
    right = np.flatnonzero(np.isclose(x[0], 1.0))
    left, right = left[np.argsort(x[1, left])], right[np.argsort(x[1, right])]
    slaves = np.concatenate([2 * right, 2 * right + 1])
    masters = np.concatenate([2 * left, 2 * left + 1])
    mapping_u = Constraints(assembler.n_u, tie_slaves=slaves, tie_masters=masters).reduction_map()
    n_free_u = int(mapping_u.max()) + 1
    mapping = np.concatenate([mapping_u, n_free_u + np.arange(assembler.n_p)])
    size = n_free_u + assembler.n_p
    _assert_same(_ReducedPattern.for_problem(assembler, mapping, size),
                 _ReducedPattern(assembler.local_dofs, mapping, size))


def test_a_term_beyond_the_element_pattern_extends_it_once():
    """A constant extra term coupling dofs of elements apart (as the film's bending
    stencils): the tangent is the sum of the two, its pattern the same at every state."""
    import scipy.sparse as sp

    from lce_cli.forms.membrane import QuadraticTerm
    from lce_cli.model import FEProblem, Region

    mesh = MeshHex.init_tensor(np.linspace(0, 1, 4), np.linspace(0, 0.5, 2),
                               np.linspace(0, 0.3, 2))
    assembler = MixedAssembler(mesh, "3d")
    x = assembler.basis.doflocs
    clamp = np.flatnonzero(np.isclose(x[0], 0.0))
    fixed = (3 * clamp[:, None] + np.arange(3)).ravel()
    far = [int(np.argmax(x[0])), int(np.argmin(x[0] + x[1]))]  # nodes at opposite ends
    coupling = sp.coo_matrix(([2.0, -1.0, -1.0, 2.0], ([3 * far[0], 3 * far[0], 3 * far[1],
                                                        3 * far[1]],
                                                       [3 * far[0], 3 * far[1], 3 * far[0],
                                                        3 * far[1]])),
                             shape=(assembler.n_u,) * 2)
    term = QuadraticTerm()
    term.n_u = assembler.n_u
    term._set_matrix(coupling * 1e3)
    region = Region("solid", np.arange(assembler.n_elements), 1.0, 1e-3, thermal=False)
    plain = FEProblem(assembler, [region], None, Constraints(assembler.n_u, fixed))
    with_term = FEProblem(assembler, [region], None, Constraints(assembler.n_u, fixed),
                          extra_terms=[term])
    rng = np.random.default_rng(0)
    patterns = []
    for _ in range(2):
        state = 1e-3 * rng.standard_normal(plain.size)
        expected = plain.tangent(state, 0.0) + plain._reduce_coo(*term.tangent(None, 0.0))
        got = with_term.tangent(state, 0.0)
        np.testing.assert_allclose(got.toarray(), expected.toarray(), rtol=1e-13, atol=1e-12)
        patterns.append((got.indptr.copy(), got.indices.copy()))
    np.testing.assert_array_equal(patterns[0][0], patterns[1][0])
    np.testing.assert_array_equal(patterns[0][1], patterns[1][1])

