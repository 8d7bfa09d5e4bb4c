"""Element-matrix loops on the assembly threads (lce_cli.forms.parallel).

Expected: the element matrices are the same bit for bit on one thread and on two (each
chunk's arithmetic is the same whichever thread does it; the chunks write disjoint slices),
on a 3D and a plane-stress mesh (split for the test below the size threshold); a mesh below
``MIN_PARALLEL_ENTRIES`` keeps one thread; the chunks of a loop do run on the pool's threads;
an error in any chunk reaches the caller; a bad ``LCE_ASSEMBLY_THREADS`` is refused with its
name and the allowed values."""

from __future__ import annotations

import threading

import numpy as np
import pytest

import lce_cli.forms.parallel as parallel
from lce_cli.config import load_case
from lce_cli.scenes import microvalve

WORTH = parallel.MIN_PARALLEL_ENTRIES  # a loop whose work is worth the threads


@pytest.fixture
def threads(monkeypatch):
    """Set the thread count for one test (the module reads the variable once)."""
    def set_threads(count):
        monkeypatch.setattr(parallel, "_threads", count)
    return set_threads


def _assembler_and_state(model, refinement):
    case = load_case({"scene": "microvalve", "model": model,
                      "mesh": {"refinement": refinement}})
    problem = microvalve.build(case).problem
    rng = np.random.default_rng(3)
    state = problem.initial_state() + 1e-6 * rng.standard_normal(problem.size)
    return problem.assembler, problem.full_state(state, 0.4), problem.fields(0.4)


@pytest.mark.parametrize("model, refinement", [("3d", 1), ("plane_stress", 2)])
def test_one_and_two_threads_assemble_the_same_numbers(model, refinement, threads,
                                                       monkeypatch):
    monkeypatch.setattr(parallel, "MIN_PARALLEL_ENTRIES", 0)  # share even a small mesh
    assembler, full, fields = _assembler_and_state(model, refinement)
    results = {}
    for count in (1, 2):
        threads(count)
        chunks = list(assembler._chunks(assembler._matrix_chunk()))
        results[count] = (assembler._element_matrices(full, fields), len(chunks))
    assert results[2][1] >= 2  # the mesh is split for two threads
    assert np.array_equal(results[1][0], results[2][0])


def test_a_small_mesh_keeps_one_thread(threads, monkeypatch):
    """The 3D valve at refinement 1 (32 elements, 0.23M entries) is below the threshold:
    its chunks are the cache's, and every one is filled on the calling thread."""
    threads(2)
    assembler, full, fields = _assembler_and_state("3d", 1)
    entries = assembler.n_elements * assembler.local_dofs.shape[0] ** 2
    assert entries < parallel.MIN_PARALLEL_ENTRIES
    used = set()
    original = assembler.response

    def response(*args, **kwargs):
        used.add(threading.current_thread().name)
        return original(*args, **kwargs)

    monkeypatch.setattr(assembler, "response", response)
    assembler._element_matrices(full, fields)
    assert used == {threading.current_thread().name}


def test_the_chunks_run_on_the_pool_threads_and_errors_reach_the_caller(threads):
    threads(2)
    seen = []

    def fill(chunk):
        seen.append((chunk.start, threading.current_thread().name))

    parallel.for_each_chunk(fill, [slice(i, i + 1) for i in range(6)], WORTH)
    assert sorted(start for start, _ in seen) == list(range(6))
    assert all(name.startswith("lce-assembly") for _, name in seen)

    def fail(chunk):
        if chunk.start == 3:
            raise ValueError("chunk 3")

    with pytest.raises(ValueError, match="chunk 3"):
        parallel.for_each_chunk(fail, [slice(i, i + 1) for i in range(6)], WORTH)


def test_one_thread_is_the_plain_loop(threads):
    threads(1)
    names = []
    parallel.for_each_chunk(lambda chunk: names.append(threading.current_thread().name),
                            [slice(0, 1), slice(1, 2)], WORTH)
    assert names == [threading.current_thread().name] * 2


@pytest.mark.parametrize("value", ["two", "0", "-1"])
def test_a_bad_thread_count_names_the_variable(value, monkeypatch):
    monkeypatch.setattr(parallel, "_threads", None)
    monkeypatch.setenv(parallel.THREADS_ENV, value)
    with pytest.raises(ValueError, match=f"{parallel.THREADS_ENV} must be"):
        parallel.assembly_threads()


def test_the_default_is_the_usable_cores_up_to_four(monkeypatch):
    monkeypatch.setattr(parallel, "_threads", None)
    monkeypatch.delenv(parallel.THREADS_ENV, raising=False)
    count = parallel.assembly_threads()
    import os

    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:
        cores = os.cpu_count() or 1
    assert count == max(1, min(cores, parallel.MAX_DEFAULT_THREADS))
