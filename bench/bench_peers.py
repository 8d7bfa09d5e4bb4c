"""lce beside its peers on the microvalve: wall time and |T_critical - converged|.

Not in CI: it times whole commands on an idle machine.  Rows:

* ``lce --until critical rK``: ``lce run cases/microvalve.yaml --until critical`` at mesh
  refinement K = 1 (the coarsest) and the chosen one (3D, T_critical over every symmetry
  class and its error estimate, then the summary);
* ``lce 20-step path``: the same case to T_final in 20 load steps without the walls and
  without plots (``--set temperature.steps=20 --set contact.enabled=false``);
* ``FElupe nx,ny,nz``: bench/peer_felupe.py in its own process (``pip install -e
  ".[peers]"``): the same beam, eigen-stretch and material in FElupe (quadratic hexahedra, a
  condensed constant pressure, uniform quarter meshes), T_critical by the lowest eigenvalue;
* ``CalculiX nx,ny,nz`` (``ccx`` on PATH, Debian's ``calculix-ccx``): bench/peer_calculix.py,
  C3D20R quarter meshes, an isotropic elastic solid under NLGEOM with the eigen-stretch as an
  orthotropic thermal strain (CalculiX's hyperelastic laws take only isotropic expansion),
  T_critical by *FREQUENCY steps on the stressed tangent (a march by 1 degC, then three
  temperatures in the bracket).  Its error mixes mesh and material model.
  The peers' 20-step paths are not built (lce's goes through post-buckling; a fair peer needs
  the same imperfection and branch).

``converged``: the 3D extrapolated T_critical of docs/microvalve_study.md (graded mesh,
Richardson on refinements 1-3), 65.26134 degC.

    python bench/bench_peers.py [--repeat 3] [--refinement 2]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "cases" / "microvalve.yaml"
CONVERGED_T_CRITICAL = 65.26134  # degC, docs/microvalve_study.md (3D, grading 4, extrapolated)


def lce_command() -> list[str]:
    exe = Path(sys.executable).with_name("lce")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "lce_cli.cli.main"]


def time_lce(arguments: list[str], repeat: int) -> tuple[float, float | None]:
    """Median wall seconds of ``lce run CASE ARGUMENTS`` and the run's T_critical."""
    walls, T = [], None
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as out:
            start = time.perf_counter()
            done = subprocess.run([*lce_command(), "run", str(CASE), "-o", out, "--quiet",
                                   *arguments], capture_output=True, text=True, cwd=ROOT)
            walls.append(time.perf_counter() - start)
            if done.returncode != 0:
                raise RuntimeError(f"lce run {' '.join(arguments)} failed:\n{done.stderr}")
            quantities = json.loads((Path(out) / "summary.json").read_text())["quantities"]
            T = quantities.get("T_critical")
            T = T.get("value") if isinstance(T, dict) else T
    return statistics.median(walls), T


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--refinement", type=int, default=2)
    parser.add_argument("--felupe-meshes", default="16,4,4;24,6,6",
                        help="FElupe quarter meshes (elements along half x, y, half z)")
    parser.add_argument("--calculix-meshes", default="10,2,2;20,4,3",
                        help="CalculiX quarter meshes (elements along half x, y, half z)")
    args = parser.parse_args(argv)
    mesh = ["--set", f"mesh.refinement={args.refinement}"]
    rows = []
    for refinement in sorted({1, args.refinement}):  # refinement 1: lce's coarsest mesh
        wall, T = time_lce(["--until", "critical", "--set", f"mesh.refinement={refinement}"],
                           args.repeat)
        rows.append((f"lce --until critical r{refinement}", wall, T))
    wall, T = time_lce(["--set", "temperature.steps=20", "--set", "contact.enabled=false",
                        "--set", "output.plots=false", *mesh], args.repeat)
    rows.append(("lce 20-step path", wall, T))
    print(f"microvalve 3D, refinement {args.refinement}; converged T_critical "
          f"{CONVERGED_T_CRITICAL} degC; median of {args.repeat} (whole command)")
    print(f"{'tool':<26} {'wall s':>8} {'T_critical degC':>16} {'|T - converged| K':>18}")
    for name, wall, T in rows:
        error = abs(T - CONVERGED_T_CRITICAL) if isinstance(T, (int, float)) else float("nan")
        print(f"{name:<26} {wall:>8.2f} {T if T is not None else float('nan'):>16.5f} "
              f"{error:>18.2e}")
    felupe = all(importlib.util.find_spec(m) is not None for m in ("felupe", "tensortrax"))
    for mesh_counts in (args.felupe_meshes.split(";") if felupe else []):
        peer_row("FElupe", "peer_felupe.py", mesh_counts)
    if not felupe:
        print(f"{'FElupe':<26} not installed (pip install -e '.[peers]')")
    for mesh_counts in (args.calculix_meshes.split(";") if shutil.which("ccx") else []):
        peer_row("CalculiX", "peer_calculix.py", mesh_counts)
    if not shutil.which("ccx"):
        print(f"{'CalculiX':<26} ccx not on PATH (Debian: apt-get install calculix-ccx)")


def peer_row(name: str, script: str, mesh_counts: str) -> None:
    """One peer run in its own process: its wall time (start-up included) and T_critical."""
    start = time.perf_counter()
    done = subprocess.run([sys.executable, str(ROOT / "bench" / script), "--n", mesh_counts],
                          capture_output=True, text=True, cwd=ROOT)
    wall = time.perf_counter() - start
    label = f"{name} {mesh_counts}"
    if done.returncode != 0:
        print(f"{label:<26} failed: {done.stderr.strip()[-200:]}")
        return
    T = json.loads(done.stdout.strip().splitlines()[-1])["T_critical"]
    print(f"{label:<26} {wall:>8.2f} {T:>16.5f} {abs(T - CONVERGED_T_CRITICAL):>18.2e}")

if __name__ == "__main__":
    main()
