"""The run's one progress bar (pipeline.Recorder): stages with weights, never backwards."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from lce_cli.pipeline import Recorder


class FakeWriter:
    def __init__(self):
        self.rows = []

    def write_step(self, step, values, point_fields, cell_fields):
        self.rows.append(values)


def make_recorder(quiet=True, tail=(("plots", 0.05),)):
    scene = SimpleNamespace(name="toy", problem=None,
                            load=SimpleNamespace(temperature_at=lambda s: 20 + s))
    case = SimpleNamespace(output=SimpleNamespace(fields=[]))
    return Recorder(FakeWriter(), scene, case, quiet=quiet, tail=tail)


def test_fraction_is_monotone_over_the_microvalve_stage_sequence():
    """Two paths that both run s = 0 -> 1 used to send the bar from 51 % back to 13 %."""
    recorder = make_recorder()
    recorder.plan([("critical point", 1), ("path without the wall", 3),
                   ("path with the wall", 3)])
    assert recorder.stage_names == ["critical point", "path without the wall",
                                    "path with the wall", "plots"]
    seen = [recorder.fraction]

    def note():
        seen.append(recorder.fraction)

    recorder.enter("critical point")
    for s in (0.0, 0.1, 0.15, 0.12):  # a bracket-and-refine goes back and forth in s
        recorder.stage("critical point", s)
        note()
    recorder.enter("path without the wall")
    for step, s in enumerate(np.linspace(0, 1, 7)):
        recorder.stage(f"path without the wall: step {step}", s)
        note()
    after_free = recorder.fraction
    recorder.enter("path with the wall", start=0.15)  # resumes at s_critical
    for step, s in enumerate([0.15, 0.3, 0.25, 0.6, 1.0]):  # a cut-back retries lower s
        recorder.record(step, s, np.zeros(1), {}, fields=False)
        note()
    recorder.enter("plots")
    note()
    recorder.close(completed=True)
    note()
    assert np.all(np.diff(seen) >= 0), seen
    assert seen[-1] == 1.0
    # shares: critical point 1/7, each path 3/7 of the 95 % left by the plots
    assert after_free == pytest.approx(0.95 * 4 / 7)
    assert seen[-3] == pytest.approx(0.95)  # the wall path ends where the plots begin
    assert len(recorder.writer.rows) == 5


def test_without_a_plan_one_stage_maps_the_load_parameter():
    recorder = make_recorder(tail=())
    assert recorder.stage_names == ["analysis"]
    recorder.record(0, 0.5, np.zeros(1), {}, fields=False)
    assert recorder.fraction == pytest.approx(0.5)
    recorder.stage("second path", 0.2)  # a second sweep of s cannot pull the bar back
    assert recorder.fraction == pytest.approx(0.5)
    recorder.enter("not planned")  # only a label: the fraction stays
    assert recorder.fraction == pytest.approx(0.5)


def test_plan_weighs_plots_when_named_and_rejects_bad_plans():
    recorder = make_recorder()
    recorder.plan([("path", 9), ("plots", 1)])
    assert recorder.stage_names == ["path", "plots"]
    recorder.enter("plots")
    assert recorder.fraction == pytest.approx(0.9)
    with pytest.raises(ValueError, match="distinct"):
        recorder.plan([("a", 1), ("a", 2)])
    with pytest.raises(ValueError, match="weight"):
        recorder.plan([("a", -1)])


def test_bar_shows_the_stage_and_fills(capsys):
    recorder = make_recorder(quiet=False)
    recorder.progress.delay = 0  # draw at once
    recorder.plan([("critical point", 1), ("path", 1)])
    recorder.enter("path")
    assert recorder.progress.desc == "lce toy: path"
    recorder.record(0, 0.5, np.zeros(1), {}, fields=False)
    assert recorder.progress.n == round(Recorder.TOTAL * 0.95 * 0.75)
    recorder.close(completed=True)
    assert recorder.fraction == 1.0
    assert "100%" in capsys.readouterr().err
