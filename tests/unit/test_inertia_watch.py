"""InertiaWatch takes the counts of Newton's own LDL^T where they describe the state (lag 1,
no perturbed pivots), and computes its own otherwise; it skips its own only where Newton's
and its own last count both had perturbed pivots (intrinsic to the matrix family)."""

from __future__ import annotations

import numpy as np

from lce_cli.analysis.postbuckling import InertiaWatch

STATE = np.zeros(2)


def _watch(own_counts: dict[float, tuple[int, int, int]]):
    """A watch whose own tangent at s is just the counts its inertia returns (calls logged)."""
    calls: list[float] = []

    def tangent_of(state, s):
        calls.append(s)
        return own_counts[s]

    return InertiaWatch(tangent_of, lambda counts: counts), calls


def test_newtons_count_at_lag_1_is_taken_and_an_older_one_is_not():
    watch, calls = _watch({0.2: (10, 3, 0)})
    assert watch(0.1, STATE, (10, 2, 0), 1) == 0  # the reference count: taken, no own
    assert calls == []
    assert watch(0.2, STATE, (10, 2, 0), 2) == 1  # a reused factorization: own count (3)
    assert calls == [0.2]
    assert watch.bracket is not None and watch.bracket[0][0] == 0.1


def test_perturbed_counts_are_skipped_only_once_the_own_ones_were_perturbed_too():
    watch, calls = _watch({0.1: (10, 2, 0), 0.2: (10, 2, 4), 0.3: (10, 2, 4)})
    assert watch(0.1, STATE, (10, 2, 5), 1) == 0  # Newton's perturbed, its own trusted
    assert calls == [0.1]
    assert watch(0.2, STATE, (10, 2, 5), 1) is None  # both perturbed: untrusted
    assert calls == [0.1, 0.2]
    assert watch(0.3, STATE, (10, 2, 5), 1) is None  # not computed again
    assert calls == [0.1, 0.2]
    assert watch.counts == [(0.1, 0), (0.2, None), (0.3, None)]
