"""Issue 14: the output folder, interrupts, failures that keep what they computed, resume.

Runs are the cuboid at tiny settings (well under a second each); processes that must be
signalled or killed run as subprocesses of the real ``lce`` entry point.
"""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from _helpers import assert_user_error
from click.testing import CliRunner

from lce_cli.cli.main import lce
from lce_cli.pipeline import IncompleteRun, run_case
from lce_cli.results import read_results
from lce_cli.results.folder import LOCK_FILE, FolderLock, OutputFolderError
from lce_cli.solver.errors import SolverError

HERE = Path(__file__).resolve().parent
CASE = HERE.parents[1] / "cases" / "cuboid.yaml"
TINY = ["output.plots=false", "output.xdmf=false", "temperature.steps=2"]
LCE = [sys.executable, "-c", "import sys; from lce_cli.cli.main import main; "
       "sys.exit(main(sys.argv[1:]))"]


def invoke(*args: str):
    return CliRunner().invoke(lce, list(args), catch_exceptions=False)


def summary(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text())


def sets(items) -> list[str]:
    return [part for item in items for part in ("--set", item)]


def _dead_pid() -> int:
    process = subprocess.Popen([sys.executable, "-c", "pass"])
    process.wait()
    return process.pid


# -- the output folder ---------------------------------------------------------------------
def test_o_at_a_file_or_under_a_file_is_one_line(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert_user_error(invoke("run", str(CASE), "-o", str(blocker), *sets(TINY)),
                      str(blocker), "is a file")
    assert_user_error(invoke("run", str(CASE), "-o", str(blocker / "sub"), *sets(TINY)),
                      str(blocker / "sub"), "is a file")


def test_unwritable_folder_is_one_line(tmp_path, monkeypatch):
    out = tmp_path / "readonly"
    out.mkdir()

    def refuse(*args, **kwargs):
        raise PermissionError(errno.EACCES, "Permission denied")

    monkeypatch.setattr("lce_cli.results.folder.os.open", refuse)  # root ignores chmod
    assert_user_error(invoke("run", str(CASE), "-o", str(out), *sets(TINY)), str(out),
                      "not writable")


def test_a_second_writer_is_refused_and_a_stale_lock_is_taken_over(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    with FolderLock(out):  # a live owner: this process
        result = invoke("run", str(CASE), "-o", str(out), *sets(TINY))
        assert_user_error(result, str(out), f"pid {os.getpid()}", "another lce run")
        assert not (out / "results.h5").exists()
    (out / LOCK_FILE).write_text(json.dumps({"pid": _dead_pid(), "host": os.uname().nodename,
                                             "started": "earlier"}))
    assert invoke("run", str(CASE), "-o", str(out), *sets(TINY)).exit_code == 0
    assert summary(out)["status"] == "ok" and not (out / LOCK_FILE).exists()


def test_a_run_replaces_what_an_earlier_run_wrote_and_keeps_other_files(tmp_path):
    out = tmp_path / "out"
    run_case(CASE, out=out, overrides=["output.plots=true", "temperature.steps=2"])
    earlier_pngs = sorted(out.glob("*.png"))
    assert earlier_pngs
    (out / "stale_plot_of_another_scene.png").write_bytes(b"png")
    (out / "my_notes.txt").write_text("mine")
    run_case(CASE, out=out, overrides=TINY)
    assert not list(out.glob("*.png"))  # neither this scene's old plots nor the foreign one
    assert not (out / "results.xdmf").exists()  # output.xdmf=false this time
    assert (out / "my_notes.txt").read_text() == "mine"
    assert json.loads((out / ".lce-files").read_text()) == ["results.h5", "summary.json"]


# -- failures keep what they computed ------------------------------------------------------
def _with_analysis(monkeypatch, analyse):
    import types

    import lce_cli.scenes as scenes
    from lce_cli.scenes import cuboid

    module = types.SimpleNamespace(build=cuboid.build, analyse=analyse)
    monkeypatch.setattr(scenes, "get_scene", lambda name: module)


def test_a_failed_run_keeps_the_quantities_computed_before_the_failure(tmp_path, monkeypatch):
    def analyse(scene, case, recorder):
        recorder.quantities["T_critical"] = 64.5
        recorder.units["T_critical"] = "degC"
        raise SolverError("Newton diverged after the critical point")

    _with_analysis(monkeypatch, analyse)
    out = tmp_path / "failed"
    with pytest.raises(SolverError):
        run_case(CASE, out=out, overrides=TINY)
    written = summary(out)
    assert written["status"] == "failed" and "diverged" in written["error"]
    assert written["quantities"] == {"T_critical": 64.5}
    assert written["units"] == {"T_critical": "degC"}
    assert not (out / LOCK_FILE).exists()


def test_a_path_short_of_the_final_temperature_fails_naming_the_temperature(tmp_path,
                                                                            monkeypatch):
    from lce_cli.scenes import cuboid

    def analyse(scene, case, recorder):
        state = scene.problem.initial_state()
        recorder.record(0, 0.0, state, {})
        recorder.record(1, 0.5, state, {})
        return cuboid.SceneResult({"stretch_x": 1.0}, {"stretch_x": "1"}, {})

    _with_analysis(monkeypatch, analyse)
    out = tmp_path / "short"
    with pytest.raises(IncompleteRun) as info:
        run_case(CASE, out=out, overrides=TINY)
    from lce_cli.config import load_case
    from lce_cli.scenes.base import thermal_load

    reached = thermal_load(load_case(CASE, TINY)).temperature_at(0.5)
    assert f"{reached:.6g} °C" in str(info.value)
    written = summary(out)
    assert written["status"] == "failed" and written["reached"]["load_parameter"] == 0.5
    assert written["quantities"] == {"stretch_x": 1.0}
    result = invoke("run", str(CASE), "-o", str(tmp_path / "cli"), *sets(TINY))
    assert result.exit_code == 1 and "Traceback" not in result.output
    assert "short of temperature.final" in result.stderr


def test_a_scene_warning_status_is_not_overwritten(tmp_path, monkeypatch):
    from lce_cli.scenes import cuboid

    def analyse(scene, case, recorder):
        outcome = cuboid.analyse(scene, case, recorder)
        outcome.extra = {"status": "warning", "checks": {"x": {"ok": False}}, "notes": ["n"]}
        return outcome

    _with_analysis(monkeypatch, analyse)
    written = run_case(CASE, out=tmp_path / "warn", overrides=TINY)
    assert written["status"] == "warning" and written["checks"] == {"x": {"ok": False}}


# -- interrupts ----------------------------------------------------------------------------
def _start_slow_run(out: Path, *extra: str) -> subprocess.Popen:
    command = [*LCE, "run", str(CASE), "-o", str(out), "--quiet",
               *sets(["output.plots=false", "temperature.steps=400", "mesh.refinement=2"]),
               *extra]
    return subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for_steps(out: Path, count: int, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            if len(read_results(out).steps) >= count:
                return
        except (OSError, KeyError, ValueError, RuntimeError):  # a file being written
            pass
        time.sleep(0.1)
    raise AssertionError(f"{out} never reached {count} steps")


@pytest.mark.parametrize(("signum", "status"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_finishes_the_step_writes_interrupted_and_says_how_to_resume(tmp_path, signum,
                                                                              status):
    out = tmp_path / "run"
    process = _start_slow_run(out)
    _wait_for_steps(out, 3)
    process.send_signal(signum)
    stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == status, stderr
    assert "Traceback" not in stderr + stdout
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("lce: interrupted: by SIG")
    assert "--resume" in lines[0] and str(out) in lines[0]
    written = summary(out)
    assert written["status"] == "interrupted" and written["resume"].endswith("--resume")
    results = read_results(out)  # closed cleanly: every written step is readable
    assert len(results.steps) == len(results.path["temperature"]) >= 3
    assert written["reached"]["load_parameter"] == pytest.approx(
        results.path["load_parameter"][-1])
    assert not (out / LOCK_FILE).exists()


def test_kill_9_leaves_a_running_summary_and_a_stale_lock_the_next_run_clears(tmp_path):
    out = tmp_path / "run"
    process = _start_slow_run(out)
    _wait_for_steps(out, 2)
    process.kill()
    process.communicate(timeout=30)
    assert summary(out)["status"] == "running" and (out / LOCK_FILE).exists()
    assert invoke("run", str(CASE), "-o", str(out), *sets(TINY)).exit_code == 0
    assert summary(out)["status"] == "ok"


# -- resume --------------------------------------------------------------------------------
def test_checkpoint_store_truncates_steps_after_the_last_checkpoint(tmp_path):
    from lce_cli.results import ResultsWriter

    points, cells = np.zeros((2, 3)), np.array([[0, 1]])
    case = {"scene": "cuboid"}
    with ResultsWriter(tmp_path, case, points, cells, "line") as writer:
        for k in range(5):
            writer.write_step(k, {"load_parameter": k / 4}, {"u": np.full((2, 3), k)})
            if k in (1, 3):
                writer.checkpoint("heating", k, k / 4, np.arange(3.0) * k, 0.25, {"k": k})
        writer.checkpoint("critical", 0, 0.6, np.ones(2), 0.1, {"T": 65.0})
        writer.write_step(5, {"load_parameter": 0.9})  # after the last checkpoint: dropped
    with ResultsWriter(tmp_path, case, points, cells, "line", resume=True) as writer:
        assert writer.resumed and writer.n_steps == 5
        points_by_stage = writer.checkpoints()
        assert points_by_stage["heating"]["step"] == 3
        assert points_by_stage["heating"]["data"] == {"k": 3}
        np.testing.assert_array_equal(points_by_stage["heating"]["state"], [0.0, 3.0, 6.0])
        assert points_by_stage["critical"]["data"] == {"T": 65.0}
        writer.write_step(5, {"load_parameter": 1.0})
    results = read_results(tmp_path)
    assert list(results.path["load_parameter"]) == [0, 0.25, 0.5, 0.75, 1.0, 1.0]
    assert results.steps == [0, 1, 2, 3, 4, 5]
    with pytest.raises(ValueError, match="different case"):
        ResultsWriter(tmp_path, {"scene": "microvalve"}, points, cells, "line", resume=True)


def test_resume_after_kill_9_gives_the_uninterrupted_result(tmp_path):
    """kill -9 a checkpointing run mid-way by pid, resume it, compare with a run never
    interrupted: every quantity and the whole path to 1e-8 relative."""
    script = ("import sys; sys.path.insert(0, sys.argv[1]); import _resumable_scene as r; "
              "r.install(); from lce_cli.cli.main import main; sys.exit(main(sys.argv[2:]))")
    steps = ["temperature.steps=12", "output.plots=false", "output.xdmf=false"]

    def command(out: Path, *extra: str) -> list[str]:
        return [sys.executable, "-c", script, str(HERE), "run", str(CASE), "-o", str(out),
                "--quiet", *sets(steps), *extra]

    reference = tmp_path / "reference"
    subprocess.run(command(reference), check=True, capture_output=True, timeout=120)
    out = tmp_path / "resumed"
    process = subprocess.Popen(command(out), env={**os.environ, "LCE_TEST_STEP_DELAY": "0.3"},
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _wait_for_steps(out, 5)
    process.send_signal(signal.SIGKILL)
    process.wait(30)
    killed_at = len(read_results(out).steps)
    assert 5 <= killed_at < 13 and summary(out)["status"] == "running"
    resumed = subprocess.run(command(out, "--resume"), capture_output=True, text=True,
                             timeout=120)
    assert resumed.returncode == 0, resumed.stderr
    expected, got = summary(reference), summary(out)
    assert got["status"] == "ok" and set(got["quantities"]) == set(expected["quantities"])
    for name, value in expected["quantities"].items():
        assert got["quantities"][name] == pytest.approx(value, rel=1e-8, abs=1e-12), name
    path, path_resumed = read_results(reference).path, read_results(out).path
    assert len(path_resumed["load_parameter"]) == len(path["load_parameter"]) == 13
    for name in ("load_parameter", "temperature", "stretch_x", "stretch_z"):
        np.testing.assert_allclose(path_resumed[name], path[name], rtol=1e-8, atol=1e-12)


def test_resume_of_a_finished_run_returns_it(tmp_path):
    out = tmp_path / "done"
    first = run_case(CASE, out=out, overrides=TINY)
    assert run_case(CASE, out=out, overrides=TINY, resume=True) == first


def test_resume_of_another_case_is_one_line(tmp_path):
    out = tmp_path / "done"
    run_case(CASE, out=out, overrides=TINY)
    (out / "summary.json").unlink()  # as if it had been killed
    with pytest.raises(OutputFolderError, match="different case"):
        run_case(CASE, out=out, overrides=[*TINY, "temperature.final=70"], resume=True)


def test_plot_of_a_partial_run_says_so(tmp_path):
    out = tmp_path / "partial"
    run_case(CASE, out=out, overrides=TINY)
    assert invoke("plot", str(out)).stderr == ""
    written = summary(out)
    written.update(status="interrupted", reached={"temperature": 61.25})
    (out / "summary.json").write_text(json.dumps(written))
    result = invoke("plot", str(out))
    assert result.exit_code == 0
    assert "stopped at 61.25 °C (interrupted)" in result.stderr and "so far" in result.stderr
    (out / "summary.json").unlink()
    assert "no readable summary.json" in invoke("plot", str(out)).stderr


def test_a_run_stopped_while_its_scene_is_built_still_says_interrupted(tmp_path, monkeypatch):
    """SIGTERM before the run's first summary (a sweep's point killed at its start, the scene
    still importing or meshing): summary.json says interrupted and how to resume."""
    from lce_cli.interrupts import RunInterrupted
    from lce_cli.scenes import cuboid

    def stopped(case):
        raise RunInterrupted(signal.SIGTERM)

    monkeypatch.setattr(cuboid, "build", stopped)
    out = tmp_path / "run"
    with pytest.raises(RunInterrupted):
        run_case(Path(__file__).resolve().parents[2] / "cases" / "cuboid.yaml", out)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted"
    assert "--resume" in summary["resume"]
