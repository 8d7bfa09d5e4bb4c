"""The element-matrix cache of MixedAssembler: kept for the problems of one assembler that
ask at the same state (the parity classes), not held by a model of one problem.

Expected: a lone problem's tangent leaves the cache empty (its element matrices, 400 MB at
205k unknowns, would sit through the factorization); with other problems on the assembler
the tangent's matrices serve the next problem's tangent at that state (a hit).  Either way
the tangent is the one assembled afresh."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from lce_cli.config import load_case
from lce_cli.scenes import microvalve


@pytest.fixture(scope="module")
def case():
    return load_case({"scene": "microvalve", "mesh": {"refinement": 1}})


def _state(problem):
    rng = np.random.default_rng(4)
    return problem.initial_state() + 1e-7 * rng.standard_normal(problem.size)


def test_a_lone_problem_keeps_no_element_matrices(case):
    problem = microvalve.build(case).problem
    assembler = problem.assembler
    assert assembler.problem_count == 1  # the only problem on its assembler
    state = _state(problem)
    first = problem.tangent(state, 0.3)
    assert assembler._matrix_cache == []
    again = problem.tangent(state, 0.3)
    assert assembler.matrix_cache_hits == 0
    assert abs(sp.csr_matrix(first) - sp.csr_matrix(again)).max() == 0.0


def test_the_classes_of_one_assembler_share_the_element_matrices(case):
    load = microvalve.thermal_load(case)
    planes, _ = microvalve.kept_planes(microvalve.symmetry_planes(case), case.lce.director)
    model = microvalve.BeamModel(case, planes, None, load)
    classes = model.classes()
    path, other = model.problem(classes[0]), model.problem(classes[1])
    assembler = path.assembler
    assert assembler.problem_count == 2
    state = _state(path)
    path.tangent(state, 0.3)
    hits = assembler.matrix_cache_hits
    shared = other.tangent_at_full(path.full_state(state, 0.3), 0.3)
    assert assembler.matrix_cache_hits == hits + 1
    assembler.release_caches()
    fresh = other.tangent_at_full(path.full_state(state, 0.3), 0.3)
    assert abs(sp.csr_matrix(shared) - sp.csr_matrix(fresh)).max() == 0.0
