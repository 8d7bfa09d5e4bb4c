"""A sweep killed mid-way: no orphaned worker, and --resume redoes only the unfinished points.

Why: point processes run in their own session (so Ctrl-C reaches only the sweep, which stops
them); a sweep killed by SIGKILL used to leave its running point alive, and ``--resume``
replaced the finished points' wall times by their runs' totals.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from lce_cli.sweep import point_folder, run_sweep

CUBOID = Path(__file__).resolve().parents[2] / "cases" / "cuboid.yaml"
# a few seconds per point: long enough to kill the sweep while a point runs
SLOW = ["output.plots=false", "output.xdmf=false", "temperature.steps=120",
        "analysis.max_steps=600", "mesh.refinement=2"]
VALUES = ["60", "70", "75"]


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # a zombie (exited, not yet reaped by its dead parent's reaper) is not running
        return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except OSError:
        return False


def _wait(condition, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.1)
    return False


def _status(folder: Path) -> str | None:
    try:
        return json.loads((folder / "summary.json").read_text())["status"]
    except (OSError, ValueError, KeyError):
        return None


def test_killed_sweep_leaves_no_worker_and_resume_redoes_only_unfinished_points(tmp_path):
    out = tmp_path / "sweep"
    command = [sys.executable, "-c", "import sys; from lce_cli.cli.main import main; "
               "sys.exit(main(sys.argv[1:]))", "sweep", str(CUBOID), "--param",
               "temperature.final", "--values", ",".join(VALUES), "-o", str(out), "--quiet"]
    for item in SLOW:
        command += ["--set", item]
    sweep = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    folders = [out / point_folder(i, {"temperature.final": v}) for i, v in enumerate(VALUES)]
    try:
        assert _wait(lambda: _status(folders[0]) == "ok"
                     and (folders[1] / ".lce.lock").is_file(), 120), "point 1 never started"
        worker = json.loads((folders[1] / ".lce.lock").read_text())["pid"]
        assert _alive(worker)
        sweep.send_signal(signal.SIGKILL)
        sweep.wait(10)
        # the orphaned point notices, finishes its step and stops
        assert _wait(lambda: not _alive(worker), 20), "the point's process outlived the sweep"
    finally:
        if sweep.poll() is None:
            sweep.kill()
    assert _status(folders[1]) in ("interrupted", "running")
    first = json.loads((out / "sweep.json").read_text())
    assert [p["folder"] for p in first["points"]] == [folders[0].name]
    first_wall = first["points"][0]["wall_time"]
    finished_mtime = (folders[0] / "summary.json").stat().st_mtime_ns

    result = run_sweep(CUBOID, [("temperature.final", VALUES)], out, overrides=SLOW,
                       resume=True)
    assert result.exit_status == 0
    assert [p["status"] for p in result.points] == ["ok", "ok", "ok"]
    assert result.points[0].get("resumed") and result.points[0]["wall_time"] == first_wall
    assert not result.points[1].get("resumed") and not result.points[2].get("resumed")
    assert (folders[0] / "summary.json").stat().st_mtime_ns == finished_mtime  # not redone
    table = json.loads((out / "sweep.json").read_text())
    assert table["points"][0]["wall_time"] == first_wall
