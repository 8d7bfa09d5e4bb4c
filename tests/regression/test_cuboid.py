"""Regression: cases/cuboid.yaml runs end to end and its stretches follow eq. 1.

The expected stretches are computed here from eq. 1 and the eigen-stretch definition (not read
from the code under test's results): a free block heated uniformly is stress-free with F = G.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from lce_cli import run_case
from lce_cli.results import read_results

CASE = Path(__file__).resolve().parents[2] / "cases" / "cuboid.yaml"


def _eq1(T, alpha=0.26, beta=0.5, T_NI=80.5):
    return 1 + beta * max(1 - T / T_NI, 0.0) ** alpha


def _expected_stretches(director, convention, T_ref, T):
    n = np.asarray(director, float) / np.linalg.norm(director)
    r, r0 = _eq1(T), _eq1(T_ref)
    if convention == "multiplicative":
        G = (r / r0) * np.outer(n, n) + (r / r0) ** -0.5 * (np.eye(3) - np.outer(n, n))
    else:
        across = np.eye(3) - np.outer(n, n)
        G = np.eye(3) + (r - r0) * np.outer(n, n) + (r**-0.5 - r0**-0.5) * across
    return np.diag(G)


@pytest.mark.parametrize("director,convention,model", [
    ([0, 0, 1], "multiplicative", "3d"),
    ([1, 0, 0], "additive", "3d"),
    ([1, 2, 3], "multiplicative", "3d"),
    ([0, 0, 1], "additive", "plane_stress"),
])
def test_cuboid_case_follows_eq1(tmp_path, director, convention, model):
    summary = run_case(CASE, out=tmp_path, overrides=[
        f"lce.director={director}", f"lce.convention={convention}", f"model={model}",
        "temperature.final=70", "output.plots=false"])
    expected = _expected_stretches(director, convention, 30.0, 70.0)
    got = [summary["quantities"][f"stretch_{a}"] for a in "xyz"]
    assert np.allclose(got, expected, rtol=0, atol=1e-10)
    assert summary["quantities"]["max_stress"] < 1e-8 * 60e3  # stress-free to solver tolerance
    assert summary["scene"] == "cuboid" and summary["convention"] == convention
    results = read_results(tmp_path)
    temperatures = results.path["temperature"]
    assert temperatures[0] == pytest.approx(30.0) and temperatures[-1] == pytest.approx(70.0)
    for T, sx in zip(temperatures, results.path["stretch_x"], strict=True):
        assert sx == pytest.approx(_expected_stretches(director, convention, 30.0, T)[0], abs=1e-10)
    assert (tmp_path / "results.xdmf").exists()


def test_interrupted_run_leaves_readable_results(tmp_path):
    """Kill a real `lce run` after its first steps: results.h5 must still be readable."""
    out = tmp_path / "killed"
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    process = subprocess.Popen(
        [sys.executable, "-m", "lce_cli.cli.main", "run", str(CASE), "-o", str(out), "--quiet",
         "--set", "mesh.refinement=3", "--set", "temperature.steps=400",
         "--set", "output.plots=false"],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        deadline = time.time() + 120
        steps = 0
        while time.time() < deadline and process.poll() is None:
            time.sleep(0.5)
            if (out / "results.h5").exists():
                try:
                    steps = len(read_results(out).steps)
                except Exception:  # the file may be mid-write: try again
                    continue
                if steps >= 2:
                    break
        assert process.poll() is None, "the run finished before it could be interrupted"
        process.send_signal(signal.SIGKILL)
        process.wait(timeout=30)
    finally:
        if process.poll() is None:
            process.kill()
    results = read_results(out)
    assert len(results.steps) >= 2
    assert np.all(np.isfinite(results.path["stretch_x"]))
    assert json.loads(json.dumps(results.case))["scene"] == "cuboid"
