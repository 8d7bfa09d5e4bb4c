"""The microvalve's wall-free path past first contact in a second process
(:func:`lce_cli.scenes.microvalve.free_path`) against the same run in one process
(``LCE_PATH_PROCESSES=1``): the same summary to round-off (1e-9 relative: the same
equations, another process's PARDISO threads), the same wall-free tables, and the
wall-free deflection column complete; a child that fails leaves its share to the parent, with
the same answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lce_cli import forked, run_case
from lce_cli.results import read_results

CASE = "cases/microvalve.yaml"
COARSE = ["mesh.refinement=1", "output.plots=false", "output.xdmf=false"]
FORKABLE = pytest.mark.skipif(not forked.allowed(), reason="one processor or no fork")


def _same(a: dict, b: dict) -> None:
    assert a["status"] == b["status"]
    assert a["notes"] == b["notes"]
    for name, value in b["quantities"].items():
        if isinstance(value, float) and math.isfinite(value):
            assert a["quantities"][name] == pytest.approx(value, rel=1e-9, abs=1e-15), name


def _tables(out):
    results = read_results(out)
    return (np.asarray(results.path["midspan_deflection_free"]),
            np.asarray(results.tables["free_path/midspan_deflection"]))


@FORKABLE
def test_the_split_run_equals_the_one_process_run(tmp_path, monkeypatch):
    split = run_case(CASE, out=tmp_path / "split", overrides=COARSE)
    monkeypatch.setenv(forked.PATH_PROCESSES_ENV, "1")
    alone = run_case(CASE, out=tmp_path / "alone", overrides=COARSE)
    _same(split, alone)
    (column_a, table_a), (column_b, table_b) = _tables(tmp_path / "split"), \
        _tables(tmp_path / "alone")
    assert np.all(np.isfinite(column_a))
    np.testing.assert_allclose(column_a, column_b, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(table_a, table_b, rtol=1e-9, atol=1e-15)


@FORKABLE
def test_a_failing_child_leaves_the_rest_to_the_parent(tmp_path, monkeypatch):
    import lce_cli.scenes.microvalve as microvalve

    monkeypatch.setattr(microvalve.forked, "finish", lambda result: forked.fail())
    failed = run_case(CASE, out=tmp_path / "failed", overrides=COARSE)
    monkeypatch.undo()
    monkeypatch.setenv(forked.PATH_PROCESSES_ENV, "1")
    alone = run_case(CASE, out=tmp_path / "alone", overrides=COARSE)
    _same(failed, alone)
    np.testing.assert_allclose(_tables(tmp_path / "failed")[1], _tables(tmp_path / "alone")[1],
                               rtol=1e-9, atol=1e-15)
