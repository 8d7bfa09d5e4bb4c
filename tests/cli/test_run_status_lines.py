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
