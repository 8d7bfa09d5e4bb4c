"""The microvalve's wall-free path past first contact in a second process
(:func:`lce_cli.scenes.microvalve.free_path`) against the same run in one process
(``LCE_PATH_PROCESSES=1``): the same summary to round-off (1e-9 relative: the same
equations, another process's PARDISO threads), the same wall-free tables, and the
wall-free deflection column complete; a child that fails leaves its share to the parent, with
the same answers.  Each run is a fresh interpreter, as a user's command is: this test
process may hold GNU OpenMP (gmsh loads it), where the split is refused (tests/unit/
test_forked.py)."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lce_cli import forked
from lce_cli.results import read_results

ROOT = Path(__file__).resolve().parents[2]
CASE = str(ROOT / "cases" / "microvalve.yaml")
COARSE = ["mesh.refinement=1", "output.plots=false", "output.xdmf=false"]
FORKABLE = pytest.mark.skipif(not (hasattr(os, "fork") and sys.platform.startswith("linux")
                                   and forked.allowed()), reason="one processor or no fork")
RUN = """
import sys
from lce_cli import forked
if {fail!r}:
    forked.finish = lambda result: forked.fail()  # the child's share fails
import lce_cli.scenes.microvalve as microvalve
split = microvalve._follow_free
def watched(*args, **kwargs):
    result = split(*args, **kwargs)
    if result.get("pending"):
        print("SPLIT", file=sys.stderr)
    return result
microvalve._follow_free = watched
from lce_cli.cli.main import main
sys.exit(main(sys.argv[1:]))
"""


def _run(out: Path, fail: bool = False, one_process: bool = False) -> tuple[dict, str]:
    sets = [item for setting in COARSE for item in ("--set", setting)]
    environment = dict(os.environ)
    if one_process:
        environment[forked.PATH_PROCESSES_ENV] = "1"
    done = subprocess.run([sys.executable, "-c", RUN.format(fail=fail), "run", CASE, "-o",
                           str(out), "--quiet", *sets], capture_output=True, text=True,
                          cwd=ROOT, env=environment, timeout=600)
    assert done.returncode in (0, 1), done.stderr  # 1: status warning
    return json.loads((out / "summary.json").read_text()), done.stderr


def _same(a: dict, b: dict) -> None:
    assert a["status"] == b["status"]
    assert a["notes"] == b["notes"]
    for name, value in b["quantities"].items():
        if isinstance(value, float) and math.isfinite(value):
            assert a["quantities"][name] == pytest.approx(value, rel=1e-9, abs=1e-15), name


def _free_columns(out: Path):
    results = read_results(out)
    return (np.asarray(results.path["midspan_deflection_free"]),
            np.asarray(results.tables["free_path/midspan_deflection"]))


@FORKABLE
def test_the_split_run_equals_the_one_process_run(tmp_path):
    split, said = _run(tmp_path / "split")
    assert "SPLIT" in said  # the rest went to a child
    alone, said_alone = _run(tmp_path / "alone", one_process=True)
    assert "SPLIT" not in said_alone
    _same(split, alone)
    (column_a, table_a), (column_b, table_b) = _free_columns(tmp_path / "split"), \
        _free_columns(tmp_path / "alone")
    assert np.all(np.isfinite(column_a))
    np.testing.assert_allclose(column_a, column_b, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(table_a, table_b, rtol=1e-9, atol=1e-15)


@FORKABLE
def test_a_failing_child_leaves_the_rest_to_the_parent(tmp_path):
    failed, said = _run(tmp_path / "failed", fail=True)
    assert "SPLIT" in said
    alone, _ = _run(tmp_path / "alone", one_process=True)
    _same(failed, alone)
    np.testing.assert_allclose(_free_columns(tmp_path / "failed")[1],
                               _free_columns(tmp_path / "alone")[1], rtol=1e-9, atol=1e-15)
