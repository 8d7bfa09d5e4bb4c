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
