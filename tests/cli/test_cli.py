"""The ``lce`` command line: exit statuses, one-line errors, init/check round trip.

``lce run`` is exercised only with a stand-in pipeline: the real one belongs to the numerical
stages, and what matters here is that bad input never reaches it.
"""

from __future__ import annotations

import sys
import types
from pathlib import Path

import pytest
from _helpers import assert_user_error
from click.testing import CliRunner

from lce_cli import __version__
from lce_cli.cli.main import lce, main
from lce_cli.config import SCENES


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


def invoke(runner: CliRunner, *args: str):
    return runner.invoke(lce, list(args), catch_exceptions=False)


@pytest.fixture
def fake_pipeline(monkeypatch):
    """A stand-in ``lce_cli.pipeline`` that records its calls."""
    calls = []
    module = types.ModuleType("lce_cli.pipeline")

    def run_case(case_path, out=None, overrides=None, quiet=False, **options):
        calls.append({"case": case_path, "out": out, "overrides": overrides, "quiet": quiet,
                      **options})
        return module.summary

    class RunInterrupted(BaseException):
        exit_code = 130
        resume_command = ""

    module.run_case = run_case
    module.RunInterrupted = RunInterrupted
    module.summary = {"quantities": {}}
    module.calls = calls
    monkeypatch.setitem(sys.modules, "lce_cli.pipeline", module)
    return module


def write(path: Path, text: str) -> str:
    path.write_text(text)
    return str(path)


def test_version(runner):
    result = invoke(runner, "--version")
    assert result.exit_code == 0
    assert result.stdout.strip() == f"lce {__version__}"


def test_main_returns_the_status(capsys):
    assert main(["--version"]) == 0
    assert main(["check", "no-such-case.yaml"]) == 2
    assert "lce: error: no-such-case.yaml: case file not found" in capsys.readouterr().err


def test_log_level_is_accepted_and_checked(runner, tmp_path):
    case = write(tmp_path / "c.yaml", "scene: cuboid\n")
    assert invoke(runner, "--log-level", "debug", "check", case).exit_code == 0
    assert_user_error(invoke(runner, "--log-level", "loud", "check", case), "--log-level")


def test_sweep_without_parameters_is_a_usage_error(runner):
    result = invoke(runner, "sweep")
    assert result.exit_code == 2
    assert "Traceback" not in result.output


@pytest.mark.parametrize("scene", [s for s in SCENES if s != "mesh"])  # mesh: a mesh file
def test_init_output_passes_check(runner, tmp_path, scene):
    result = invoke(runner, "init", scene)
    assert result.exit_code == 0
    assert result.stdout.startswith(f"# lce case: {scene}")
    case = write(tmp_path / f"{scene}.yaml", result.stdout)
    checked = invoke(runner, "check", case)
    assert checked.exit_code == 0, checked.output
    assert checked.stdout.startswith(f"{case}: ok (scene {scene}, model ")


def test_init_unknown_scene(runner):
    assert_user_error(
        invoke(runner, "init", "valve"), "'valve' is not a scene", "cuboid, microvalve"
    )


def test_check_with_overrides(runner, tmp_path):
    case = write(tmp_path / "valve.yaml", "scene: microvalve\n")
    result = invoke(runner, "check", case, "--set", "model=plane_stress")
    assert result.exit_code == 0
    assert "model plane_stress" in result.stdout


@pytest.mark.parametrize(
    ("text", "fragments"),
    [
        ("scene: microvalve\nlce:\n  E: 3 mm\n", ["lce.E: '3 mm' has units of length"]),
        ("scene: microvalve\nlce:\n  Ee: 3 kPa\n", ["lce.Ee: unknown key", "did you mean 'E'?"]),
        ("scene: microvalve\nlce:\n  E: sixty\n", ["lce.E: 'sixty' is not a number"]),
        ("scene: microvalve\ngeometry:\n  length: -1 mm\n", ["geometry.length", "> 0"]),
        ("scene: microvalve\nlce:\n  director: [0, 0, 0]\n", ["lce.director", "zero length"]),
        ("scene: microvalve\ntemperature:\n  final: 52.4\n", ["temperature.final", "equals"]),
        ("scene: microvalve\nlce:\n  alpha: 0\n", ["lce.alpha", "greater than 0"]),
        ("scene: microvalve\nlce:\n  nu: 0.7\n", ["lce.nu", "-1 < nu <= 0.5"]),
        ("scene: valve\n", ["scene: 'valve'", "cuboid, microvalve, wrinkling, bilayer"]),
        ("scene: wrinkling\nmodel: 3d\n", ["model: '3d'", "plane_strain, generalized"]),
        ("scene: microvalve\nclamp: glued\n", ["clamp: 'glued'", "full, free_height"]),
        ("- scene\n", ["must be a mapping"]),
        ("scene: microvalve\nlce:\n  E: 1\n   nu: 2\n", ["YAML syntax error at line 4"]),
    ],
)
def test_check_bad_cases(runner, tmp_path, text, fragments):
    case = write(tmp_path / "bad.yaml", text)
    result = invoke(runner, "check", case)
    assert_user_error(result, f"{case}: ", *fragments)


def test_check_missing_file(runner):
    assert_user_error(invoke(runner, "check", "missing.yaml"), "missing.yaml", "not found")


def test_check_set_without_equals(runner, tmp_path):
    case = write(tmp_path / "c.yaml", "scene: cuboid\n")
    assert_user_error(invoke(runner, "check", case, "--set", "lce.E"), "key.path=value")


def test_check_bad_set_value(runner, tmp_path):
    case = write(tmp_path / "c.yaml", "scene: cuboid\n")
    result = invoke(runner, "check", case, "--set", "lce.E=3 mm")
    assert_user_error(result, "lce.E: '3 mm' has units of length")


@pytest.mark.parametrize(
    "args",
    [["nope"], ["check"], ["check", "a.yaml", "b.yaml"], ["run", "--bogus", "x"], ["init"]],
)
def test_usage_errors_are_one_line(runner, args):
    assert_user_error(invoke(runner, *args))


def test_run_bad_case_exits_before_the_pipeline(runner, tmp_path, fake_pipeline):
    case = write(tmp_path / "bad.yaml", "scene: microvalve\nlce:\n  E: 3 mm\n")
    assert_user_error(invoke(runner, "run", case), "lce.E")
    assert_user_error(invoke(runner, "run", str(tmp_path / "missing.yaml")), "not found")
    good = write(tmp_path / "good.yaml", "scene: microvalve\n")
    assert_user_error(invoke(runner, "run", good, "--set", "lce.nu=2"), "lce.nu")
    assert fake_pipeline.calls == []


def test_run_calls_the_pipeline_and_prints_quantities(runner, tmp_path, fake_pipeline, monkeypatch):
    case = write(tmp_path / "valve.yaml", "scene: microvalve\n")
    fake_pipeline.summary = {
        "quantities": {
            "T_c_eigen": {"value": 64.61234, "unit": "°C"},
            "deflection_max": (1.2e-4, "m"),
            "first_contact": 70.0,
            "stretch_x": 1.2,
        },
        "units": {"first_contact": "°C", "stretch_x": "1"},
    }
    monkeypatch.chdir(tmp_path)
    result = invoke(runner, "run", case, "--set", "mesh.refinement=2", "--quiet")
    assert result.exit_code == 0, result.output
    (call,) = fake_pipeline.calls
    assert call["case"] == case
    assert Path(call["out"]) == Path("out") / "valve"
    assert call["overrides"] == ["mesh.refinement=2"]
    assert call["quiet"] is True
    assert "T_c_eigen      = 64.6123 °C" in result.stdout
    assert "deflection_max = 0.00012 m" in result.stdout
    assert "first_contact  = 70 °C" in result.stdout
    assert "stretch_x      = 1.2\n" in result.stdout


def test_run_scene_not_implemented_is_a_user_error(runner, tmp_path, fake_pipeline):
    def run_case(case_path, out=None, overrides=None, quiet=False, **options):
        raise NotImplementedError("scene 'bilayer' is not implemented yet")

    fake_pipeline.run_case = run_case
    case = write(tmp_path / "b.yaml", "scene: bilayer\n")
    assert_user_error(invoke(runner, "run", case), "scene 'bilayer' is not implemented yet")


def test_run_out_option(runner, tmp_path, fake_pipeline):
    case = write(tmp_path / "valve.yaml", "scene: microvalve\n")
    result = invoke(runner, "run", case, "-o", str(tmp_path / "here"))
    assert result.exit_code == 0, result.output
    assert Path(fake_pipeline.calls[0]["out"]) == tmp_path / "here"
    assert fake_pipeline.calls[0]["quiet"] is False


def test_run_numerical_failure_exits_1(runner, tmp_path, fake_pipeline, monkeypatch):
    class FakeSolverError(Exception):
        pass

    def run_case(case_path, out=None, overrides=None, quiet=False, **options):
        raise FakeSolverError("Newton diverged at T = 66.2 °C")

    fake_pipeline.run_case = run_case
    monkeypatch.setattr("lce_cli.cli.run.solver_error_class", lambda: FakeSolverError)
    case = write(tmp_path / "valve.yaml", "scene: microvalve\n")
    result = invoke(runner, "run", case, "-o", "results/v")
    assert result.exit_code == 1
    assert "Traceback" not in result.output
    assert result.stderr.strip() == (
        "lce: numerical failure: Newton diverged at T = 66.2 °C; results so far are in results/v"
    )


def test_plot_missing_directory(runner, tmp_path):
    assert_user_error(invoke(runner, "plot", str(tmp_path / "none")), "no such output directory")


def test_plot_missing_results(runner, tmp_path):
    assert_user_error(invoke(runner, "plot", str(tmp_path)), "no results.h5")


def test_plot_lists_the_files(runner, tmp_path, monkeypatch):
    (tmp_path / "results.h5").write_bytes(b"")
    module = types.ModuleType("lce_cli.post.plots")
    module.draw = lambda out: [Path(out) / "deflection.png", Path(out) / "modes.png"]
    monkeypatch.setitem(sys.modules, "lce_cli.post.plots", module)
    result = invoke(runner, "plot", str(tmp_path))
    assert result.exit_code == 0
    assert result.stdout.split() == [str(tmp_path / "deflection.png"), str(tmp_path / "modes.png")]


def test_a_bad_assembly_thread_count_is_a_user_error(monkeypatch):
    """LCE_ASSEMBLY_THREADS is read before any work: a bad value is one error line naming it
    and the allowed values (status 2), not a traceback from inside an assembly."""
    import lce_cli.forms.parallel as parallel

    monkeypatch.setattr(parallel, "_threads", None)
    monkeypatch.setenv(parallel.THREADS_ENV, "two")
    case = Path(__file__).resolve().parents[2] / "cases" / "microvalve.yaml"
    result = CliRunner().invoke(lce, ["check", str(case)])
    assert_user_error(result, "LCE_ASSEMBLY_THREADS", "1 or more", "'two'")
