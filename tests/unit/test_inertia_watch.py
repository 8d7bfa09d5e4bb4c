"""InertiaWatch screens with the counts of Newton's own LDL^T (an iterate near the state, no
perturbed pivots): an unchanged count is taken, a changed one is checked by the state's own
count, and a change confirmed right after a screened step is checked there too; it skips its
own only where Newton's and its own last count both had perturbed pivots (intrinsic to the
matrix family)."""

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


def test_newtons_unchanged_count_is_taken_at_any_lag():
    watch, calls = _watch({})
    assert watch(0.1, STATE, (10, 2, 0), 1) == 0  # the reference count: taken, no own
    assert watch(0.2, STATE, (10, 2, 0), 4) == 0  # a kept factorization, the same count
    assert calls == [] and watch.bracket is None


def test_a_change_in_newtons_count_is_checked_by_the_states_own():
    watch, calls = _watch({0.2: (10, 2, 0), 0.3: (10, 3, 0)})
    watch(0.1, STATE, (10, 2, 0), 1)
    assert watch(0.2, STATE, (10, 3, 0), 3) == 0  # a false alarm of the screen: own says 0
    assert calls == [0.2] and watch.bracket is None
    assert watch(0.3, STATE, (10, 3, 0), 2) == 1  # confirmed by its own count
    assert calls == [0.2, 0.3]
    assert watch.bracket[0][0] == 0.2 and watch.bracket[1][0] == 0.3


def test_a_change_the_screen_saw_one_step_late_is_bracketed_where_it_happened():
    """Newton's iterate at 0.2 lay before the crossing, its converged state after it: the
    screen takes 0 there; at 0.3 the change shows and is confirmed, and the own count at 0.2
    (a screened step) already has it: the bracket is (0.1, 0.2]."""
    states = {s: np.full(2, s) for s in (0.1, 0.2, 0.3)}
    own = {0.2: (10, 3, 0), 0.3: (10, 3, 0)}
    calls: list[float] = []

    def tangent_of(state, s):
        calls.append(s)
        assert np.all(state == states[s])  # each count is of that step's own state
        return own[s]

    watch = InertiaWatch(tangent_of, lambda counts: counts)
    watch(0.1, states[0.1], (10, 2, 0), 1)
    assert watch(0.2, states[0.2], (10, 2, 0), 2) == 0  # screened: the change not seen
    assert watch(0.3, states[0.3], (10, 3, 0), 1) == 1
    assert calls == [0.3, 0.2]
    (low, x_low, n_low), (high, x_high, n_high) = watch.bracket
    assert (low, high, n_low, n_high) == (0.1, 0.2, 0, 1)
    assert np.all(x_low == states[0.1]) and np.all(x_high == states[0.2])
    assert watch.counts == [(0.1, 0), (0.2, 1), (0.3, 1)]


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
