"""Resume of the microvalve (issue 14 on the issue-10 analysis stage): kill -9 a run by pid
while it follows the path with the wall, resume it, and compare with a run never interrupted.

The resumed path restarts load control from the checkpoint's state with the step it had
planned; its first predictor is the Euler tangent instead of the secant through the previous
two points, so Newton reaches the same equilibria within its tolerance (analysis.rtol = 1e-9
on the residual): the quantities agree to 1e-7 relative (T_secondary, located to a quarter of
analysis.critical_tolerance, to that tolerance).
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from lce_cli.results import read_results

CASE = Path(__file__).resolve().parents[2] / "cases" / "microvalve.yaml"
SETTINGS = ["mesh.refinement=1", "temperature.steps=30", "output.plots=false",
            "output.xdmf=false"]


def _command(out: Path, *extra: str) -> list[str]:
    sets = [item for setting in SETTINGS for item in ("--set", setting)]
    return [sys.executable, "-m", "lce_cli.cli.main", "run", str(CASE), "-o", str(out),
            "--quiet", *sets, *extra]


def _steps(out: Path) -> int:
    try:
        return len(read_results(out).steps)
    except (OSError, KeyError, ValueError, RuntimeError):  # a file being written
        return 0


def test_microvalve_resumed_after_kill_9_equals_the_uninterrupted_run(tmp_path):
    reference = tmp_path / "reference"
    subprocess.run(_command(reference), check=True, capture_output=True, timeout=600)
    total = len(read_results(reference).path["load_parameter"])
    out = tmp_path / "resumed"
    process = subprocess.Popen(_command(out), stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 600
    while _steps(out) < total // 2 and time.monotonic() < deadline:
        if process.poll() is not None:
            break
        time.sleep(0.05)
    process.send_signal(signal.SIGKILL)
    process.wait(30)
    killed_at = _steps(out)
    assert 0 < killed_at < total, (killed_at, total)
    assert json.loads((out / "summary.json").read_text())["status"] == "running"
    resumed = subprocess.run(_command(out, "--resume"), capture_output=True, text=True,
                             timeout=600)
    assert resumed.returncode == 0, resumed.stderr
    expected = json.loads((reference / "summary.json").read_text())
    got = json.loads((out / "summary.json").read_text())
    assert got["status"] == expected["status"]
    assert set(got["quantities"]) == set(expected["quantities"])
    for name, value in expected["quantities"].items():
        if value is None:
            assert got["quantities"][name] is None, name
        elif name == "T_secondary":
            assert got["quantities"][name] == pytest.approx(value, abs=0.01)
        else:
            assert got["quantities"][name] == pytest.approx(value, rel=1e-7, abs=1e-12), name
    assert len(read_results(out).path["load_parameter"]) == total
