"""A real numerical failure: `lce run` exits 1 with one message and keeps what it wrote."""

import json
from pathlib import Path

from click.testing import CliRunner

from lce_cli.cli.main import lce
from lce_cli.results import read_results

CASE = Path(__file__).resolve().parents[2] / "cases" / "cuboid.yaml"


def test_numerical_failure_exits_1_and_keeps_results(tmp_path):
    out = tmp_path / "failed"
    # one Newton iteration per step cannot converge; steps are cut until below min_step
    result = CliRunner().invoke(lce, [
        "run", str(CASE), "-o", str(out), "--quiet", "--set", "analysis.max_newton_iterations=1",
        "--set", "analysis.min_step=0.01", "--set", "output.plots=false"])
    assert result.exit_code == 1
    assert "numerical failure" in result.output and "Traceback" not in result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed" and "min_step" in summary["error"]
    assert len(read_results(out).steps) >= 1  # the reference state was written
