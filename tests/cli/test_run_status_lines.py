"""`lce run` says when a run's own checks failed (status warning) and prints its notes."""

from pathlib import Path

from click.testing import CliRunner

from lce_cli.cli.main import lce

CASE = str(Path(__file__).resolve().parents[2] / "cases" / "microvalve.yaml")
FAST = ["--set", "model=plane_stress", "--set", "mesh.refinement=1", "--set",
        "output.plots=false", "--set", "output.xdmf=false", "--quiet"]


def test_a_failed_check_is_a_warning_line_and_exit_0(tmp_path):
    result = CliRunner().invoke(lce, ["run", CASE, "-o", str(tmp_path), *FAST,
                                      "--set", "contact.penalty=1"], catch_exceptions=False)
    assert result.exit_code == 0
    assert "lce: warning: penetration:" in result.stderr
    assert "lce: warning: status warning" in result.stderr
    assert "Traceback" not in result.output + result.stderr


def test_no_instability_is_a_note_not_a_warning(tmp_path):
    result = CliRunner().invoke(lce, ["run", CASE, "-o", str(tmp_path), *FAST,
                                      "--set", "temperature.final=60"], catch_exceptions=False)
    assert result.exit_code == 0
    assert "note: no instability up to T_final = 60.00 degC" in result.stdout
    assert "status warning" not in result.stderr


def test_the_run_prints_its_time_and_peak_memory(tmp_path):
    import json
    import re

    result = CliRunner().invoke(lce, ["run", CASE, "-o", str(tmp_path), *FAST,
                                      "--set", "temperature.final=60"], catch_exceptions=False)
    assert result.exit_code == 0
    timing = json.loads((tmp_path / "summary.json").read_text())["timing"]
    # at least the interpreter and NumPy; below the machine's memory
    assert 20e6 < timing["peak_memory_bytes"] < 1e12
    line = re.search(r"^time ([\d.]+) s \(assembly [\d.]+ s, linear solves [\d.]+ s\), peak "
                     r"memory ([\d.]+) GiB$", result.stdout, re.MULTILINE)
    assert line is not None, result.stdout
    assert float(line.group(2)) == round(timing["peak_memory_bytes"] / 2**30, 2)


def test_resuming_a_finished_warning_run_leaves_it_as_it_is(tmp_path):
    """--resume on a run that reached its end with status warning (a failed check) is
    nothing to resume: its summary and results stay those of the finished run."""
    args = ["run", CASE, "-o", str(tmp_path), *FAST, "--set", "contact.penalty=1"]
    first = CliRunner().invoke(lce, args, catch_exceptions=False)
    assert first.exit_code == 0 and "status warning" in first.stderr
    summary = (tmp_path / "summary.json").read_bytes()
    results = (tmp_path / "results.h5").read_bytes()
    again = CliRunner().invoke(lce, [*args, "--resume"], catch_exceptions=False)
    assert again.exit_code == 0
    assert (tmp_path / "summary.json").read_bytes() == summary
    assert (tmp_path / "results.h5").read_bytes() == results
