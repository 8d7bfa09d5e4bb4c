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


def _class_watch(negatives: dict[str, dict[float, int]]):
    """A ClassWatch over fake class problems: each class's tangent at s is (label, s), whose
    inertia the table gives; ``_locate`` logs its calls and returns the bracket's middle."""
    from types import SimpleNamespace

    from lce_cli.analysis.postbuckling import ClassWatch

    def problem(label):
        return SimpleNamespace(
            size=2, residual=None, tangent=lambda x, s: (label, s), load_derivative=None,
            mass=None, initial_state=lambda: STATE, full_state=lambda x, s: x,
            tangent_at_full=lambda x, s: (label, s))

    counts = lambda tag: (10, negatives[tag[0]][tag[1]], 0)  # noqa: E731
    own = problem(ClassWatch.OWN)
    watch = ClassWatch(own, {label: problem(label) for label in negatives
                             if label != ClassWatch.OWN}, counts, None, 1e-6)
    calls: list[str] = []

    def locate(label, inertia_watch):
        calls.append(label)
        (low, _, _), (high, _, _) = inertia_watch.bracket
        return 0.5 * (low + high), -1.0

    watch._locate = locate
    return watch, calls


def test_a_class_bracketed_above_a_located_crossing_is_not_located():
    from lce_cli.analysis.postbuckling import ClassWatch

    steps = [0.1, 0.2, 0.3, 0.4]
    watch, calls = _class_watch({
        ClassWatch.OWN: dict.fromkeys(steps, 0),
        "a": {0.1: 0, 0.2: 1, 0.3: 1, 0.4: 1},      # crosses in (0.1, 0.2]
        "b": {0.1: 0, 0.2: 0, 0.3: 1, 0.4: 1},      # crosses later, in (0.2, 0.3]
        "c": {0.1: 0, 0.2: 1, 0.3: 1, 0.4: 1}})     # the same bracket as a: located too
    for s in steps:
        watch(s, STATE)
    assert sorted(calls) == ["a", "c"]
    assert watch.first_secondary() == (0.15000000000000002, "a")
    assert watch.later == {"b": (0.2, 0.3)}
    assert watch.state()["later"] == {"b": [0.2, 0.3]}
