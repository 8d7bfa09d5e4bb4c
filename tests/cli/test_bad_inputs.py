"""The bad-input corpus (tests/cli/bad_inputs/): no input ends in a traceback.

Each case file goes through ``lce check`` and ``lce run`` in-process. A bad input must give
exit 2 and one ``lce: error: FILE: key: ...`` line holding the expected fragment, from both
commands, before anything is built; a valid one exits 0 from ``lce check`` (its fragment is
in the ok line or a warning), and the cases marked ``run: true`` also run (tiny settings).
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner

from lce_cli.cli.main import lce

CORPUS = Path(__file__).resolve().parent / "bad_inputs"
EXPECTATIONS = yaml.safe_load((CORPUS / "expectations.yaml").read_text(encoding="utf-8"))
FAST_RUN = ["--set", "output.plots=false", "--set", "output.xdmf=false", "--quiet"]


def test_the_corpus_is_complete():
    files = {path.name for path in CORPUS.glob("*.yaml")} - {"expectations.yaml"}
    assert files == set(EXPECTATIONS)
    assert len(files) >= 45
    assert sum(entry["exit"] == 2 for entry in EXPECTATIONS.values()) >= 40


def _invoke(*args: str):
    return CliRunner().invoke(lce, list(args))


def _assert_outcome(result, expected: dict, path: Path) -> None:
    text = result.stdout + result.stderr
    assert result.exception is None or isinstance(result.exception, SystemExit), text
    assert "Traceback" not in text
    assert result.exit_code == expected["exit"], text
    if expected["exit"] == 2:
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1, result.stderr
        assert lines[0].startswith(f"lce: error: {path}"), lines[0]
        assert expected["fragment"] in lines[0]
    else:
        assert expected["fragment"] in text


@pytest.mark.parametrize("name", sorted(EXPECTATIONS))
def test_check(name):
    path = CORPUS / name
    _assert_outcome(_invoke("check", str(path)), EXPECTATIONS[name], path)


@pytest.mark.parametrize("name", sorted(name for name, entry in EXPECTATIONS.items()
                                        if entry["exit"] == 2 or entry.get("run")))
def test_run(name, tmp_path):
    path = CORPUS / name
    expected = dict(EXPECTATIONS[name])
    result = _invoke("run", str(path), "-o", str(tmp_path / "out"), *FAST_RUN)
    if expected["exit"] == 0:
        expected["fragment"] = "results in"
    _assert_outcome(result, expected, path)
    if expected["exit"] == 2:
        assert not (tmp_path / "out").exists()  # refused before anything was written
