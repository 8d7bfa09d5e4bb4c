"""A user's tetrahedral model end to end: `lce run` on the gmsh microvalve at growing sizes.

What a user runs, timed as the whole command (start-up, meshing the .geo, the critical point
over the model, post-buckling, contact, XDMF; plots off), with GNU time's peak memory:

    python bench/bench_mesh.py [--refinements 1,2] [--sizes 0.2] [--steps 20]

Rows: cases/mesh_microvalve_tet.yaml (732 tetrahedra) at each ``mesh.refinement`` (2: 5856
tetrahedra, about 110k unknowns: the issue's 100k-dof model), then each element size h (mm
along the beam, h/3 at the clamps) meshed from cases/mesh_microvalve_tet.geo with gmsh.  Each
row writes a case (the shipped one with that mesh, refinement and ``temperature.steps``) and
runs ``lce run CASE -o OUT --set output.plots=false`` once.  Printed per row: unknowns,
tetrahedra, recorded steps, factorizations and linear solves (the summary's timing), wall
time, peak resident memory, the summary's split of the time (assembly, solve), T_critical and
T_first_contact.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
GEO = ROOT / "cases" / "mesh_microvalve_tet.geo"
CASE = ROOT / "cases" / "mesh_microvalve_tet.yaml"


def mesh(size_mm: float, folder: Path) -> Path:
    """The tetrahedral beam at element size ``size_mm`` (gmsh's parser variable h)."""
    import gmsh

    target = folder / f"beam_h{size_mm:g}.msh"
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.parser.setNumber("h", [size_mm])
        gmsh.merge(str(GEO))  # merge, not open: open clears the parser's variables
        gmsh.model.mesh.generate(3)
        gmsh.write(str(target))
    finally:
        gmsh.finalize()
    return target


def recorded_steps(out: Path) -> int:
    """Steps written to results.h5's path group."""
    import h5py

    with h5py.File(out / "results.h5", "r") as results:
        return int(results["path/temperature"].shape[0]) if "path/temperature" in results else 0


def run(label: str, mesh_file: Path, refinement: int, steps: int, folder: Path) -> dict:
    case = yaml.safe_load(CASE.read_text())
    case["geometry"]["mesh"] = str(mesh_file)
    case["temperature"]["steps"] = steps
    case.setdefault("mesh", {})["refinement"] = refinement
    case_file = folder / f"case_{label}.yaml"
    case_file.write_text(yaml.safe_dump(case))
    out = folder / f"out_{label}"
    lce = Path(sys.executable).with_name("lce")
    command = ["/usr/bin/time", "-v", str(lce), "run", str(case_file), "-o", str(out),
               "--set", "output.plots=false"]
    done = subprocess.run(command, capture_output=True, text=True)
    report = done.stderr
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", report)
    rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", report)
    seconds = sum(float(part) * 60**i for i, part in
                  enumerate(reversed(wall.group(1).split(":")))) if wall else float("nan")
    row = {"label": label, "exit": done.returncode, "seconds": seconds,
           "peak_MB": int(rss.group(1)) / 1024 if rss else float("nan")}
    summary_file = out / "summary.json"
    if summary_file.exists():
        summary = json.loads(summary_file.read_text())
        quantities = summary.get("quantities", {})
        row.update(dofs=summary["mesh"]["dofs"], cells=summary["mesh"]["cells"],
                   status=summary.get("status"), assembly=summary["timing"].get("assembly"),
                   solve=summary["timing"].get("solve"),
                   T_critical=quantities.get("T_critical"),
                   T_first_contact=quantities.get("T_first_contact"))
        row["steps"] = recorded_steps(out)
        row["factorizations"] = summary["timing"].get("factorizations")
        row["solves"] = summary["timing"].get("solves")
    if done.returncode:
        row["error"] = done.stderr.strip().splitlines()[-25:-23]
    return row


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--refinements", default="1,2",
                        help="mesh.refinement of the shipped case (2: about 110k unknowns)")
    parser.add_argument("--sizes", default="",
                        help="element sizes along the beam in mm, meshed from the .geo")
    parser.add_argument("--steps", type=int, default=20, help="temperature.steps")
    args = parser.parse_args(argv)
    print(f"{'mesh':>8} {'dofs':>7} {'tets':>6} {'steps':>5} {'factor':>6} {'solves':>6} "
          f"{'wall s':>7} {'peak MB':>8} {'assembly':>8} {'solve':>7}  T_critical  "
          "T_first_contact  status")
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        rows = [(f"k={k}", CASE.with_suffix(".msh"), int(k))
                for k in args.refinements.split(",") if k]
        rows += [(f"h={h}", mesh(float(h), folder), 1) for h in args.sizes.split(",") if h]
        for label, mesh_file, refinement in rows:
            row = run(label, mesh_file, refinement, args.steps, folder)
            print(f"{row['label']:>8} {row.get('dofs', 0):>7} {row.get('cells', 0):>6} "
                  f"{row.get('steps', 0):>5} {row.get('factorizations', 0):>6} "
                  f"{row.get('solves', 0):>6} {row['seconds']:>7.1f} {row['peak_MB']:>8.0f} "
                  f"{row.get('assembly') or 0:>8.1f} {row.get('solve') or 0:>7.1f}  "
                  f"{row.get('T_critical')!s:>10}  {row.get('T_first_contact')!s:>15}  "
                  f"{row.get('status', 'exit ' + str(row['exit']))}", flush=True)
            if "error" in row:
                print("        ", " | ".join(row["error"]))


if __name__ == "__main__":
    main()
