"""Start-up: the light commands import none of the numerical stack.

Why: `lce --version`, `lce check` and `lce init` are what a user types first and what scripts
call per case; scikit-fem, SciPy's sparse solvers and matplotlib cost most of a second of
imports that these commands never use; pint (0.6 s with its registry) is needed only for a
unit outside lce_cli.config.units' table.  Each command runs in a fresh interpreter, which
reports the heavy modules present when it exits.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HEAVY = ("skfem", "scipy.sparse", "scipy.sparse.linalg", "matplotlib", "h5py", "pypardiso",
         "lce_cli.solver", "lce_cli.scenes", "pint")
PROBE = """
import atexit, json, sys
atexit.register(lambda: print("MODULES " + json.dumps(
    [m for m in {heavy!r} if m in sys.modules]), file=sys.stderr))
from lce_cli.cli.main import main
sys.argv = ["lce"] + {args!r}
main()
"""


def loaded_by(*args: str) -> list[str]:
    done = subprocess.run([sys.executable, "-c", PROBE.format(heavy=HEAVY, args=list(args))],
                          capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert done.returncode == 0, done.stderr
    line = [x for x in done.stderr.splitlines() if x.startswith("MODULES ")][-1]
    return json.loads(line.removeprefix("MODULES "))


def test_version_loads_no_numerical_module():
    assert loaded_by("--version") == []


def test_help_loads_no_numerical_module():
    assert loaded_by("run", "--help") == []


@pytest.mark.parametrize("args", [("check", "cases/microvalve.yaml"), ("init", "microvalve")])
def test_check_and_init_load_no_numerical_module(args):
    assert loaded_by(*args) == []


THREADS_PROBE = """
import os, sys
import lce_cli.cli.main
print(os.environ.get("OPENBLAS_NUM_THREADS"), "numpy" in sys.modules)
"""


def _threads_seen(environment: dict) -> str:
    done = subprocess.run([sys.executable, "-c", THREADS_PROBE], capture_output=True,
                          text=True, cwd=ROOT, timeout=120, env=environment)
    assert done.returncode == 0, done.stderr
    value, numpy_loaded = done.stdout.split()
    assert numpy_loaded == "False"  # set before OpenBLAS is loaded, or it has no effect
    return value


def test_the_command_line_runs_openblas_on_one_thread_unless_told():
    """The CLI sets OPENBLAS_NUM_THREADS=1 before NumPy loads OpenBLAS (which reads it once,
    at load): OpenBLAS's spinning pool took the cores from PARDISO's (lce_cli.cli's
    docstring has the figures); a value the user set is kept."""
    import os

    bare = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    assert _threads_seen(bare) == "1"
    assert _threads_seen({**bare, "OPENBLAS_NUM_THREADS": "2"}) == "2"


EXECUTABLE_PROBE = """
import atexit, gc, sys
atexit.register(lambda: print("FROZEN", gc.get_freeze_count() > 0, file=sys.stderr))
sys.argv = ["lce"] + {args!r}
from lce_cli.cli.main import console
console()
"""


@pytest.mark.parametrize(("args", "status"), [(["--version"], 0),
                                              (["check", "no/such/case.yaml"], 2)])
def test_executable_keeps_main_status_and_freezes_before_exit(args, status):
    """The ``lce`` executable (``console``, the project's script) exits with :func:`main`'s
    status and freezes what is left for the interpreter's exit (no final collection over it),
    while the atexit handlers still run (this probe's is one)."""
    done = subprocess.run([sys.executable, "-c", EXECUTABLE_PROBE.format(args=args)],
                          capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert done.returncode == status, done.stderr
    assert "FROZEN True" in done.stderr


def test_project_script_is_the_console_entry_point():
    text = (ROOT / "pyproject.toml").read_text()
    assert 'lce = "lce_cli.cli.main:console"' in text
