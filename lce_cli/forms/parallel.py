"""Element-matrix loops shared among a few threads.

Why: NumPy's batched products and ufuncs release the GIL, and OpenBLAS runs one thread (the
CLI's thread policy, :mod:`lce_cli.cli`), so an element loop left alone keeps one core
busy while PARDISO, the only other heavy user, is idle between factorizations.  The element
chunks of one assembly write disjoint slices of one output, so they can be filled in any
order, on any thread, with the same floating-point result bit for bit (each chunk's
arithmetic is the same whichever thread does it).  Measured on the 3D valve's post-buckling
model (256 Q2 hexahedra, 8 431 unknowns, 2 cores): an element-matrix set 49 ms on one
thread, 37 ms on two (medians of 6; 38-41 against 25 ms on a quieter hour).  Only the element
matrices of a mesh large enough (``MIN_PARALLEL_ENTRIES``) are shared.

``LCE_ASSEMBLY_THREADS`` sets the number (1: the plain loop); by default the cores this
process may use, at most four.  A sweep gives each worker its share (:mod:`lce_cli.sweep`).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from typing import Any

THREADS_ENV = "LCE_ASSEMBLY_THREADS"
MAX_DEFAULT_THREADS = 4
# the fewest element-matrix entries (elements x local dofs^2) worth sharing among threads:
# below it the threads' hand-offs (the GIL between NumPy calls on small arrays) cost more than
# the second core gives.  Measured on 2 cores, element-matrix sets: 3D Q2 valve, 128 elements
# (0.9M entries) 30.1 -> 20.1 ms and 256 (1.8M) 49.0 -> 36.7 ms on two threads; 32 elements
# (0.23M) 5.2 -> 5.4 ms; plane stress, 64 Q2 quads (21k) 0.77 -> 3.2 ms; a residual (85
# entries an element, not a matrix) 3.7 -> 4.8 ms at 256 elements, so residuals stay on one.
MIN_PARALLEL_ENTRIES = 500_000

_pool: Any = None  # the ThreadPoolExecutor, made on first use (its import: 8 ms)
_threads: int | None = None


def assembly_threads() -> int:
    """The number of threads element loops use (``LCE_ASSEMBLY_THREADS``, else the usable
    cores up to ``MAX_DEFAULT_THREADS``); an unreadable setting says so."""
    global _threads
    if _threads is None:
        value = os.environ.get(THREADS_ENV, "").strip()
        if value:
            try:
                _threads = int(value)
            except ValueError:
                raise ValueError(f"{THREADS_ENV} must be a whole number of threads (1 or more),"
                                 f" got {value!r}") from None
            if _threads < 1:
                raise ValueError(f"{THREADS_ENV} must be 1 or more, got {value!r}")
        else:
            _threads = min(usable_cores(), MAX_DEFAULT_THREADS)
    return _threads


def usable_cores() -> int:
    """The processors this process may run on (its affinity where the platform tells it)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # no affinity call on this platform
        return os.cpu_count() or 1


def worth_threads(entries: int) -> bool:
    """Are ``entries`` element-matrix entries worth the assembly threads?"""
    return entries >= MIN_PARALLEL_ENTRIES and assembly_threads() > 1


def for_each_chunk(fill: Callable[[slice], None], chunks: Sequence[slice],
                   entries: int) -> None:
    """``fill(chunk)`` for every chunk, on the assembly threads where the work of the loop
    (``entries`` element-matrix entries) is worth them (:func:`worth_threads`) and there
    are several chunks; else on this thread.  An exception in any chunk is raised here."""
    global _pool
    if not worth_threads(entries) or len(chunks) < 2:
        for chunk in chunks:
            fill(chunk)
        return
    threads = assembly_threads()
    if _pool is None:
        from concurrent.futures import ThreadPoolExecutor

        _pool = ThreadPoolExecutor(threads, thread_name_prefix="lce-assembly")
    for _ in _pool.map(fill, chunks):
        pass


def _forget_pool() -> None:
    """A forked child (the figures' process) has no pool threads: it makes its own if asked."""
    global _pool
    _pool = None


os.register_at_fork(after_in_child=_forget_pool)
