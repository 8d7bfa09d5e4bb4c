"""``lce run --until critical``: parsed into ``analysis.stop_after`` (the scene acts on it).

Only the flag's parsing is tested here, against a stand-in pipeline that records its call;
what the microvalve does with ``analysis.stop_after: critical`` is the scene's test.
"""

from __future__ import annotations

import sys
import types

import pytest
from click.testing import CliRunner

from lce_cli.cli.main import lce
from lce_cli.config import load_case


@pytest.fixture
def calls(monkeypatch):
    recorded = []
    module = types.ModuleType("lce_cli.pipeline")

    def run_case(case_path, out=None, overrides=None, quiet=False, **options):
        recorded.append({"case": case_path, "overrides": overrides})
        return {"quantities": {}}

    class RunInterrupted(BaseException):
        exit_code, resume_command = 130, ""

    module.run_case, module.RunInterrupted = run_case, RunInterrupted
    monkeypatch.setitem(sys.modules, "lce_cli.pipeline", module)
    return recorded


def run(*args: str):
    return CliRunner().invoke(lce, ["run", "cases/microvalve.yaml", *args],
                              catch_exceptions=False)


def test_until_critical_sets_stop_after_last(calls, tmp_path):
    result = run("--set", "analysis.stop_after=none", "--until", "critical",
                 "-o", str(tmp_path / "out"))
    assert result.exit_code == 0, result.output
    overrides = calls[0]["overrides"]
    assert overrides == ["analysis.stop_after=none", "analysis.stop_after=critical"]
    assert load_case("cases/microvalve.yaml", overrides).analysis.stop_after == "critical"


def test_without_until_the_overrides_are_the_users(calls, tmp_path):
    result = run("--set", "mesh.refinement=1", "-o", str(tmp_path / "out"))
    assert result.exit_code == 0, result.output
    assert calls[0]["overrides"] == ["mesh.refinement=1"]
    assert load_case("cases/microvalve.yaml", calls[0]["overrides"]).analysis.stop_after == \
        "none"


def test_an_unknown_until_stage_is_one_line_exit_2(calls):
    result = run("--until", "contact")
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("lce: error:") and "critical" in lines[0]
    assert not calls


def test_stop_after_is_validated_by_the_schema():
    from lce_cli.config import CaseError

    with pytest.raises(CaseError, match="analysis.stop_after"):
        load_case("cases/microvalve.yaml", ["analysis.stop_after=contact"])
