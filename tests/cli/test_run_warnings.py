"""Warnings of a run: one `lce: warning: ...` line each, recorded in summary.json."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

from click.testing import CliRunner

from lce_cli.cli.main import lce
from lce_cli.scenes import cuboid

CASE = str(Path(__file__).resolve().parents[2] / "cases" / "cuboid.yaml")


def test_warnings_print_one_line_and_are_recorded(tmp_path, monkeypatch):
    original = cuboid.analyse

    def analyse(scene, case, recorder):
        warnings.warn("the film surface is rough\n  at the element scale", stacklevel=2)
        warnings.warn("the film surface is rough\n  at the element scale", stacklevel=2)
        warnings.warn("a numerical note", RuntimeWarning, stacklevel=2)
        return original(scene, case, recorder)

    monkeypatch.setattr(cuboid, "analyse", analyse)
    out = tmp_path / "out"
    result = CliRunner().invoke(lce, ["run", CASE, "-o", str(out), "--quiet",
                                      "--set", "output.plots=false",
                                      "--set", "output.xdmf=false"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert lines == ["lce: warning: the film surface is rough at the element scale",
                     "lce: warning: RuntimeWarning: a numerical note"]
    assert "UserWarning" not in result.output and "warnings.warn" not in result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["warnings"] == ["the film surface is rough at the element scale",
                                   "RuntimeWarning: a numerical note"]
    assert summary["case_file"] == CASE
    assert summary["overrides"] == ["output.plots=false", "output.xdmf=false"]


def test_python_api_logs_warnings(tmp_path, monkeypatch, caplog):
    from lce_cli import run_case

    original = cuboid.analyse

    def analyse(scene, case, recorder):
        warnings.warn("look at this", stacklevel=2)
        return original(scene, case, recorder)

    monkeypatch.setattr(cuboid, "analyse", analyse)
    summary = run_case(CASE, out=tmp_path, overrides=["output.plots=false"])
    assert summary["warnings"] == ["look at this"]
    assert [r.getMessage() for r in caplog.records if r.name == "lce_cli"] == ["look at this"]
