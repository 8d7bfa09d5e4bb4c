"""run_sweep end to end on the cuboid (about 1-2 s per point, each in its own process)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from lce_cli.post.plots import free_stretches
from lce_cli.sweep import TEST_CRASH_ENV, SweepError, run_sweep

CUBOID = Path(__file__).resolve().parents[2] / "cases" / "cuboid.yaml"
FAST = ["output.plots=false", "output.xdmf=false", "temperature.steps=2"]


def rows(out: Path) -> list[dict[str, str]]:
    with (out / "sweep.csv").open() as handle:
        return list(csv.DictReader(handle))


def eq1_stretch_z(final: float, convention: str = "multiplicative") -> float:
    return float(free_stretches(np.array([final]), alpha=0.26, beta=0.5, T_NI=80.5,
                                director=[0, 0, 1], T_ref=30.0, convention=convention)[0, 2])


def test_two_points_two_workers(tmp_path):
    out = tmp_path / "sweep"
    result = run_sweep(CUBOID, [("temperature.final", ["60", "70"])], out, overrides=FAST,
                       workers=2)
    assert result.exit_status == 0
    assert (len(result.ok), len(result.failed), result.total) == (2, 0, 2)
    table = rows(out)
    assert list(table[0])[:4] == ["temperature.final", "status", "error", "wall_time"]
    assert {"stretch_x", "stretch_z", "max_stress"} <= set(table[0])
    assert [row["temperature.final"] for row in table] == ["60", "70"]
    for row in table:
        assert row["status"] == "ok" and row["error"] == ""
        assert float(row["wall_time"]) > 0
        final = float(row["temperature.final"])
        assert float(row["stretch_z"]) == pytest.approx(eq1_stretch_z(final), rel=1e-9)
    for folder in ("point_000_temperature.final=60", "point_001_temperature.final=70"):
        summary = json.loads((out / folder / "summary.json").read_text())
        assert summary["status"] == "ok"
    document = json.loads((out / "sweep.json").read_text())
    assert document["params"] == [{"name": "temperature.final", "values": ["60", "70"],
                                   "unit": "degC", "display_unit": "degC"}]
    assert document["overrides"] == FAST
    assert document["units"]["max_stress"] == "Pa"
    assert document["points"][1]["resolved"] == {"temperature.final": 70.0}


def test_grid_with_a_failing_point(tmp_path):
    out = tmp_path / "grid"
    seen = []
    result = run_sweep(str(CUBOID), [("temperature.final", ["30", "60"]),
                                     ("lce.convention", ["multiplicative", "additive"])],
                       out, overrides=FAST, on_point=seen.append, plot="stretch_z")
    assert result.exit_status == 1
    assert [point["status"] for point in result.points] == ["failed", "failed", "ok", "ok"]
    assert sorted(point["index"] for point in seen) == [0, 1, 2, 3]
    for point in result.failed:
        assert "temperature.final: 30.0 °C equals temperature.reference" in point["error"]
        assert not (out / point["folder"]).exists()  # never run
    table = rows(out)
    assert [(row["temperature.final"], row["lce.convention"]) for row in table] == [
        ("30", "multiplicative"), ("30", "additive"), ("60", "multiplicative"),
        ("60", "additive")]
    assert table[0]["stretch_z"] == ""
    for row in table[2:]:
        expected = eq1_stretch_z(60.0, row["lce.convention"])
        assert float(row["stretch_z"]) == pytest.approx(expected, rel=1e-9)
    assert result.plots == [out / "sweep_stretch_z.png"]
    assert result.plots[0].stat().st_size > 1000


def test_a_crashing_point_does_not_take_down_the_others_and_resume_reruns_it(
        tmp_path, monkeypatch):
    out = tmp_path / "crash"
    params = [("temperature.final", ["50", "60", "70"])]
    monkeypatch.setenv(TEST_CRASH_ENV, "1")
    result = run_sweep(CUBOID, params, out, overrides=FAST, workers=2)
    assert [point["status"] for point in result.points] == ["ok", "failed", "ok"]
    assert "died with exit status 70" in result.failed[0]["error"]
    assert result.exit_status == 1
    assert [row["status"] for row in rows(out)] == ["ok", "failed", "ok"]
    kept = (out / "point_000_temperature.final=50" / "summary.json").stat().st_mtime_ns

    monkeypatch.delenv(TEST_CRASH_ENV)
    resumed = run_sweep(CUBOID, params, out, overrides=FAST, workers=2, resume=True)
    assert resumed.exit_status == 0
    assert [point.get("resumed", False) for point in resumed.points] == [True, False, True]
    assert (out / "point_000_temperature.final=50" / "summary.json").stat().st_mtime_ns == kept
    assert [row["status"] for row in rows(out)] == ["ok", "ok", "ok"]
    assert rows(out)[0]["stretch_z"] != ""

    with pytest.raises(SweepError, match="holds a different sweep"):
        run_sweep(CUBOID, params, out, overrides=[*FAST, "lce.beta=0.4"], resume=True)


def test_a_rerun_without_resume_drops_a_stale_ok_summary(tmp_path, monkeypatch):
    out = tmp_path / "stale"
    params = [("temperature.final", ["60"])]
    assert run_sweep(CUBOID, params, out, overrides=FAST).exit_status == 0
    monkeypatch.setenv(TEST_CRASH_ENV, "0")
    assert run_sweep(CUBOID, params, out, overrides=FAST).exit_status == 1
    assert not (out / "point_000_temperature.final=60" / "summary.json").exists()


def test_an_interrupt_leaves_valid_tables(tmp_path):
    out = tmp_path / "interrupted"

    def interrupt(record):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(CUBOID, [("temperature.final", ["50", "60", "70"])], out, overrides=FAST,
                  on_point=interrupt)
    table = rows(out)
    assert [row["temperature.final"] for row in table] == ["50"]
    document = json.loads((out / "sweep.json").read_text())
    assert (document["total"], document["completed"]) == (3, 1)


def test_progress_on_stderr_unless_quiet(tmp_path, capfd):
    params = [("temperature.final", ["30", "60"])]
    run_sweep(CUBOID, params, tmp_path / "a", overrides=FAST, quiet=False)
    err = capfd.readouterr().err
    assert "lce sweep: 1/2 done, 1 failed" in err
    assert "lce sweep: 2/2 done, 1 failed | point_001_temperature.final=60 ok" in err
    run_sweep(CUBOID, params, tmp_path / "b", overrides=FAST, quiet=True)
    assert "lce sweep" not in capfd.readouterr().err


def test_dask_local_cluster(tmp_path):
    distributed = pytest.importorskip(
        "distributed", reason="dask.distributed is not installed (pip install 'lce_cli[dask]')")
    with distributed.LocalCluster(processes=True, n_workers=2, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        result = run_sweep(CUBOID, [("temperature.final", ["30", "60", "70"])],
                           tmp_path / "dask", overrides=FAST, executor="dask",
                           scheduler=cluster.scheduler_address)
    assert [point["status"] for point in result.points] == ["failed", "ok", "ok"]
    table = rows(tmp_path / "dask")
    for row in table[1:]:
        final = float(row["temperature.final"])
        assert float(row["stretch_z"]) == pytest.approx(eq1_stretch_z(final), rel=1e-9)
    assert json.loads((tmp_path / "dask" / "sweep.json").read_text())["executor"] == "dask"


def test_wrinkling_thickness_sweep_draws_fig_5c(tmp_path):
    """The scene's own sweep figure: amplitude vs temperature for every film thickness."""
    result = run_sweep(str(CUBOID.parent / "wrinkling.yaml"),
                       [("film.thickness", ["100nm", "200nm"])], out=tmp_path / "sweep",
                       workers=2, overrides=["output.xdmf=false"])
    assert result.exit_status == 0
    figure = tmp_path / "sweep" / "sweep_amplitude_vs_temperature.png"
    assert figure in result.plots and figure.stat().st_size > 10_000
