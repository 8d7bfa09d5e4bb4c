"""Issue 14: ``lce run --resume`` of the real scenes gives the uninterrupted run's answer.

Each test runs a coarse case uninterrupted, then again in a subprocess that is killed with
SIGKILL (by pid) once it has checkpointed a given number of steps of a given stage, resumes
it (``run_case(..., resume=True)``, as ``lce run --resume``) and compares every summary
quantity with the uninterrupted run.

The subprocess is the real ``lce`` entry point with ``Recorder.checkpoint`` wrapped: after the
chosen checkpoint it writes a marker file and waits, so the kill lands at a known step of a
running analysis (results.h5 open, lock held, summary.json "running"), not at a random time.

Tolerance: a resumed load-control segment restarts from the checkpoint's state, load
parameter and step size, but without the secant through the two last points (its first
predictor is the Euler tangent), so its later steps converge to the same equilibria only
within the Newton tolerance (``analysis.rtol`` relative to the load force: 1e-9, the bilayer's
1e-5), not bit for bit.  Newton's quadratic convergence ends far below that tolerance, so
every quantity is compared to ``RESUME_RTOL`` = 1e-8 relative (measured: cuboid 2e-16,
wrinkling 3e-15, bilayer 3e-11); the cuboid's ``max_stress`` and ``stretch_error``, which are
round-off of a stress-free block, on their natural scales (E and 1).
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from lce_cli.pipeline import run_case
from lce_cli.results import read_results

REPO = Path(__file__).resolve().parents[2]
RESUME_RTOL = 1e-8
NO_FILES = ["output.plots=false", "output.xdmf=false"]

# the real lce, killed from outside once it has written a chosen checkpoint
PAUSING_LCE = """
import os, sys, time
from pathlib import Path
from lce_cli import pipeline

stage = os.environ["LCE_TEST_PAUSE_STAGE"]
after = int(os.environ["LCE_TEST_PAUSE_AFTER"])
marker = Path(os.environ["LCE_TEST_PAUSE_MARKER"])
original = pipeline.Recorder.checkpoint
seen = [0]

def checkpoint(self, name, *args, **kwargs):
    original(self, name, *args, **kwargs)
    if name == stage:
        seen[0] += 1
        if seen[0] == after:
            marker.write_text(str(os.getpid()))
            time.sleep(600)

pipeline.Recorder.checkpoint = checkpoint
from lce_cli.cli.main import main
sys.exit(main(sys.argv[1:]))
"""


def _sets(items) -> list[str]:
    return [part for item in items for part in ("--set", item)]


def _summary(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text())


def kill_after_checkpoints(case: Path, out: Path, overrides: list[str], stage: str,
                           after: int, *extra: str, timeout: float = 300.0) -> dict:
    """Run ``case`` into ``out`` in a subprocess, SIGKILL it by pid once it has written its
    ``after``-th checkpoint of ``stage`` (``extra``: more ``lce run`` options, e.g.
    ``--resume``); returns the number of path steps it left and that checkpoint's data."""
    marker = out.parent / f"{out.name}.paused"
    marker.unlink(missing_ok=True)
    env = {**os.environ, "LCE_TEST_PAUSE_STAGE": stage, "LCE_TEST_PAUSE_AFTER": str(after),
           "LCE_TEST_PAUSE_MARKER": str(marker)}
    process = subprocess.Popen([sys.executable, "-c", PAUSING_LCE, "run", str(case), "-o",
                                str(out), "--quiet", *_sets(overrides), *extra], env=env,
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + timeout
    try:
        while not marker.exists():
            if process.poll() is not None:
                raise AssertionError(f"the run ended before checkpoint {after} of {stage!r}: "
                                     f"{process.stderr.read()}")
            if time.monotonic() > deadline:
                raise AssertionError(f"no checkpoint {after} of {stage!r} in {timeout} s")
            time.sleep(0.05)
        os.kill(process.pid, signal.SIGKILL)
        process.wait(30)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait(30)
        process.stderr.close()
    assert process.returncode == -signal.SIGKILL
    assert _summary(out)["status"] == "running"  # killed mid-run: nothing was finalised
    return {"steps": len(read_results(out).steps), "data": last_checkpoint(out, stage)}


def last_checkpoint(out: Path, stage: str) -> dict:
    """The ``data`` of ``stage``'s last complete checkpoint in OUT/results.h5."""
    import h5py

    with h5py.File(out / "results.h5", "r") as file:
        groups = [g for g in file["checkpoint"][stage].values() if g.attrs.get("complete")]
        return json.loads(max(groups, key=lambda g: int(g.attrs["sequence"])).attrs["data"])


def relative_differences(expected: dict, got: dict,
                         scales: dict[str, float] | None = None) -> dict[str, float]:
    """|got - expected| / max(|expected|, scale) per quantity: ``scales`` names the natural
    scale of a quantity that is itself round-off (a stress-free block's stress: E; eq. 1's
    error: 1), whose relative change says nothing; 0 for two nulls, inf for one."""
    assert set(got) == set(expected)
    differences = {}
    for name, value in expected.items():
        other = got[name]
        if value is None or other is None:
            differences[name] = 0.0 if value is None and other is None else math.inf
            continue
        scale = max(abs(value), (scales or {}).get(name, 0.0)) or 1.0
        differences[name] = abs(other - value) / scale
    return differences


def resume_and_compare(tmp_path: Path, case: Path, overrides: list[str], stage: str,
                       after: int, scales: dict[str, float] | None = None
                       ) -> tuple[dict, dict, dict, dict]:
    """Uninterrupted run, killed run, resume: (reference, resumed, differences, what the
    killed run left: its path steps and last checkpoint's data)."""
    reference = run_case(case, out=tmp_path / "reference", overrides=overrides)
    out = tmp_path / "resumed"
    killed = kill_after_checkpoints(case, out, overrides, stage, after)
    resumed = run_case(case, out=out, overrides=overrides, resume=True)
    assert reference["status"] == resumed["status"]
    differences = relative_differences(reference["quantities"], resumed["quantities"], scales)
    worst = max(differences, key=differences.get)
    print(f"{case.stem}: killed after {killed['steps']} steps; largest relative difference "
          f"{differences[worst]:.3g} ({worst})")
    return reference, resumed, differences, killed


def assert_within(differences: dict[str, float], tolerance: float) -> None:
    beyond = {name: value for name, value in differences.items() if not value <= tolerance}
    assert not beyond, f"beyond {tolerance:g} relative: {beyond}"


def assert_same_path(reference: Path, resumed: Path, names, rtol: float) -> None:
    """The resumed results.h5 continues the path without a gap or a repeat."""
    import numpy as np

    path, path_resumed = read_results(reference).path, read_results(resumed).path
    assert len(path_resumed["load_parameter"]) == len(path["load_parameter"])
    for name in names:
        np.testing.assert_allclose(path_resumed[name], path[name], rtol=rtol, atol=1e-14,
                                   err_msg=name)


# -- the scenes ----------------------------------------------------------------------------
def test_cuboid_resumed_after_kill_9_equals_the_uninterrupted_run(tmp_path):
    overrides = [*NO_FILES, "temperature.steps=12"]
    # max_stress (~1e-11 E) and stretch_error (~1e-12) are round-off: compared on E and 1
    reference, resumed, differences, killed = resume_and_compare(
        tmp_path, REPO / "cases" / "cuboid.yaml", overrides, "heating", after=3,
        scales={"max_stress": 60e3, "stretch_error": 1.0})
    killed_at = killed["steps"]
    assert 0 < killed_at < len(read_results(tmp_path / "reference").steps)
    assert resumed["status"] == "ok"
    assert_within(differences, RESUME_RTOL)
    assert_same_path(tmp_path / "reference", tmp_path / "resumed",
                     ("load_parameter", "temperature", "stretch_x", "stretch_z"), RESUME_RTOL)


WRINKLING = [*NO_FILES, "mesh.refinement=1"]


@pytest.mark.parametrize(("steps", "stage", "after", "phase"), [
    (8, "critical point", 1, None),  # killed once the critical point is stored: no search again
    (40, "heating", 3, "below"),  # in the load control below the critical load
    (8, "heating", 5, "above"),  # past the branch switch
])
def test_wrinkling_resumed_after_kill_9_equals_the_uninterrupted_run(tmp_path, steps, stage,
                                                                     after, phase):
    overrides = [*WRINKLING, f"temperature.steps={steps}"]
    reference, resumed, differences, killed = resume_and_compare(
        tmp_path, REPO / "cases" / "wrinkling.yaml", overrides, stage, after)
    killed_at = killed["steps"]
    assert resumed["status"] == reference["status"] == "ok"
    if phase is not None:
        assert 0 < killed_at < len(read_results(tmp_path / "reference").steps)
    assert killed["data"].get("phase") == phase
    assert_within(differences, RESUME_RTOL)
    assert_same_path(tmp_path / "reference", tmp_path / "resumed",
                     ("load_parameter", "film_strain", "amplitude"), RESUME_RTOL)


BILAYER = [*NO_FILES, "geometry.length=1mm", "geometry.width=1mm", "mesh.element_size=0.25mm",
           "temperature.steps=4", "study.competing_shape=true"]


def test_bilayer_resumed_twice_after_kill_9_equals_the_uninterrupted_run(tmp_path):
    """Killed inside the second heating segment (70 -> 80 degC), resumed and killed again
    once the stability stage is stored (in the competing shape), resumed to the end."""
    import h5py

    case = REPO / "cases" / "bilayer.yaml"
    reference = run_case(case, out=tmp_path / "reference", overrides=BILAYER)
    out = tmp_path / "resumed"
    first = kill_after_checkpoints(case, out, BILAYER, "heating", 4)
    second = kill_after_checkpoints(case, out, BILAYER, "stability", 1, "--resume")
    resumed = run_case(case, out=out, overrides=BILAYER, resume=True)
    steps = len(read_results(tmp_path / "reference").steps)
    assert 0 < first["steps"] < steps and second["steps"] == steps
    assert not first["data"]["done"] and second["data"]["done"]
    with h5py.File(out / "results.h5", "r") as file:
        assert set(file["checkpoint"]) >= {"heating", "stability", "competing shape"}
    assert resumed["status"] == reference["status"]
    differences = relative_differences(reference["quantities"], resumed["quantities"])
    worst = max(differences, key=differences.get)
    print(f"bilayer: killed after {first['steps']} steps and in the competing shape; largest "
          f"relative difference {differences[worst]:.3g} ({worst})")
    assert_within(differences, RESUME_RTOL)


def test_bilayer_tracker_brackets_survive_the_checkpoint_store(tmp_path):
    """A crossing bracketed before the interruption (two states) is restored from its own
    checkpoint, a bracket taken after the restart point is not; rows and counts come back
    with their NaNs and Nones."""
    import numpy as np

    from lce_cli.results import ResultsWriter
    from lce_cli.scenes.bilayer_stability import EigenTracker

    tracker = EigenTracker.__new__(EigenTracker)
    tracker.classes = ("SS", "AA")
    tracker.rows = [(0.0, 2.0, 3.0), (0.5, 1.0, math.nan), (0.75, -1.0, 1.0)]
    tracker.unstable = [(0, 0), (0, None), (1, 0)]
    tracker._negatives0, tracker.seconds = {"SS": 7, "AA": 5}, 1.5
    x = [np.arange(4.0) + k for k in range(3)]
    tracker.brackets = {"SS": ([(0.5, x[1]), (0.75, x[2])], (1.0, -1.0))}
    tracker.inertia_brackets = {"SS": ([(0.5, x[1]), (0.75, x[2])], (0, 1)),
                                "AA": ([(0.75, x[2]), (0.9, x[2] + 1)], (0, 2))}
    points, cells = np.zeros((2, 3)), np.array([[0, 1]])
    with ResultsWriter(tmp_path, {"scene": "bilayer"}, points, cells, "line") as writer:
        for stage, s, state, data in tracker.bracket_checkpoints():
            writer.checkpoint(stage, 2, s, state, 0.0, data)
        writer.checkpoint("heating", 2, 0.75, x[2], 0.25, {"tracker": tracker.state_data()})
    with ResultsWriter(tmp_path, {"scene": "bilayer"}, points, cells, "line",
                       resume=True) as writer:
        stored = writer.checkpoints()
    restored = EigenTracker.__new__(EigenTracker)
    restored.classes, restored.brackets, restored.inertia_brackets = ("SS", "AA"), {}, {}
    heating = stored["heating"]
    restored.restore(heating["data"]["tracker"], heating["load_parameter"], heating["state"],
                     stored.get)
    assert restored.rows[:1] == tracker.rows[:1] and math.isnan(restored.rows[1][2])
    assert restored.unstable == tracker.unstable and restored._negatives0 == {"SS": 7, "AA": 5}
    assert set(restored.brackets) == {"SS"} and set(restored.inertia_brackets) == {"SS"}
    (s_a, x_a), (s_b, x_b) = restored.brackets["SS"][0]
    assert (s_a, s_b) == (0.5, 0.75) and restored.brackets["SS"][1] == (1.0, -1.0)
    np.testing.assert_array_equal(x_a, x[1])
    np.testing.assert_array_equal(x_b, x[2])
    assert restored.inertia_brackets["SS"][1] == (0, 1)
    assert restored._previous[0] == 0.75


def test_a_step_recorded_as_a_signal_arrives_is_checkpointed_and_not_redone(tmp_path,
                                                                            monkeypatch):
    """SIGINT during a cuboid step: the step is written, checkpointed, the run stops
    (interrupted); the resume continues after that step and equals the uninterrupted run."""
    from lce_cli import pipeline
    from lce_cli.pipeline import RunInterrupted

    case, overrides = REPO / "cases" / "cuboid.yaml", [*NO_FILES, "temperature.steps=12"]
    reference = run_case(case, out=tmp_path / "reference", overrides=overrides)
    original, calls = pipeline.Recorder.record, [0]

    def record(self, *args, **kwargs):
        calls[0] += 1
        if calls[0] == 3:  # arrives during the step: noted, raised once it is written
            os.kill(os.getpid(), signal.SIGINT)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(pipeline.Recorder, "record", record)
    out = tmp_path / "interrupted"
    with pytest.raises(RunInterrupted):
        run_case(case, out=out, overrides=overrides)
    monkeypatch.setattr(pipeline.Recorder, "record", original)
    assert _summary(out)["status"] == "interrupted"
    assert len(read_results(out).steps) == 3
    import h5py

    with h5py.File(out / "results.h5", "r") as file:
        (point,) = file["checkpoint/heating"].values()
        assert point.attrs["step"] == 2 and point.attrs["written_steps"] == 3
    resumed = run_case(case, out=out, overrides=overrides, resume=True)
    differences = relative_differences(reference["quantities"], resumed["quantities"],
                                       {"max_stress": 60e3, "stretch_error": 1.0})
    assert_within(differences, RESUME_RTOL)
    assert_same_path(tmp_path / "reference", out, ("load_parameter", "stretch_x"), RESUME_RTOL)
