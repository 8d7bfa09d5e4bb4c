"""``lce sweep``: exit statuses and one-line messages (status 2 before anything runs)."""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import pytest
from _helpers import assert_user_error
from click.testing import CliRunner

from lce_cli.cli.main import lce

CUBOID = str(Path(__file__).resolve().parents[2] / "cases" / "cuboid.yaml")
FAST = ["--set", "output.plots=false", "--set", "output.xdmf=false",
        "--set", "temperature.steps=2"]


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


def invoke(runner: CliRunner, *args: str):
    return runner.invoke(lce, ["sweep", *args], catch_exceptions=False)


@pytest.mark.parametrize(
    ("args", "fragments"),
    [
        (["--param", "temperature.fnal", "--values", "60,70"],
         ["--param temperature.fnal: unknown key", "did you mean 'final'"]),
        (["--param", "film.thickness", "--values", "100nm,200nm"],
         ["film is not used by scene 'cuboid'"]),
        (["--param", "temperature.final", "--values", "60", "--param", "lce.nu"],
         ["--param and --values come in pairs: got 2 --param and 1 --values"]),
        ([], ["give at least one --param"]),
        (["--param", "temperature.final", "--values", "60,,70"], ["non-empty"]),
        (["--param", "temperature.final", "--values", "60", "--workers", "0"],
         ["--workers"]),
        (["--param", "temperature.final", "--values", "60", "--executor", "slurm"],
         ["--executor"]),
        (["--param", "temperature.final", "--values", "60", "--scheduler", "tcp://x:1"],
         ["--scheduler is only used with --executor dask"]),
        (["--param", "temperature.final", "--values", "60", "--set", "lce.EE=1"],
         ["lce.EE: unknown key"]),
    ],
)
def test_bad_command_lines_exit_2_without_running(runner, tmp_path, args, fragments):
    out = tmp_path / "out"
    assert_user_error(invoke(runner, CUBOID, "-o", str(out), *args), *fragments)
    assert not out.exists()


def test_missing_case_file(runner, tmp_path):
    assert_user_error(invoke(runner, str(tmp_path / "nope.yaml"), "--param", "lce.nu",
                             "--values", "0.4"), "case file not found")


def test_dask_needs_a_scheduler(runner, tmp_path):
    pytest.importorskip("distributed")
    assert_user_error(invoke(runner, CUBOID, "--param", "temperature.final", "--values", "60",
                             "--executor", "dask"), "--executor dask needs --scheduler")


def test_dask_extra_missing(runner, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    assert_user_error(invoke(runner, CUBOID, "--param", "temperature.final", "--values", "60",
                             "--executor", "dask", "--scheduler", "tcp://127.0.0.1:1"),
                      "pip install 'lce_cli[dask]'")


def test_all_ok_exits_0_quietly(runner, tmp_path):
    out = tmp_path / "ok"
    result = invoke(runner, CUBOID, "--param", "temperature.final", "--values", "70",
                    "-o", str(out), "--quiet", "--plot", "stretch_z", *FAST)
    assert result.exit_code == 0, result.output
    assert result.stderr == ""
    assert result.stdout.splitlines() == [str(out / "sweep_stretch_z.png"),
                                          f"1 of 1 points ok; results in {out / 'sweep.csv'}"]


def test_a_failed_point_exits_1_and_is_listed(runner, tmp_path):
    out = tmp_path / "failing"
    result = invoke(runner, CUBOID, "--param", "temperature.final", "--values", "30,70",
                    "-o", str(out), "--plot", "no_such_quantity", *FAST)
    assert result.exit_code == 1, result.output
    assert "Traceback" not in result.output
    assert "1 of 2 points ok" in result.stdout
    err = result.stderr.splitlines()
    assert any(line.startswith("lce sweep: 2/2 done, 1 failed") for line in err)
    assert any(line.startswith("lce: warning: --plot: no_such_quantity: not a quantity")
               for line in err)
    assert (f"lce: point_000_temperature.final=30: {CUBOID}: temperature.final: 30.0 °C "
            "equals temperature.reference") in result.stderr
    assert err[-1] == f"lce: failed: 1 of 2 points failed; see {out / 'sweep.csv'}"
    with (out / "sweep.csv").open() as handle:
        statuses = [row["status"] for row in csv.DictReader(handle)]
    assert statuses == ["failed", "ok"]


def test_default_out_dir(runner, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = invoke(runner, CUBOID, "--param", "temperature.final", "--values", "30", "--quiet")
    assert result.exit_code == 1
    assert (tmp_path / "out" / "cuboid_sweep" / "sweep.csv").is_file()
