"""Microvalve mesh study and speed-accuracy chart (`make study`; minutes, not in the tests).

For each model (3d, plane_stress) and mesh refinement it measures T_critical (the stability
engine on the symmetric half model) and its wall time, fits the observed convergence order
and the Richardson-extrapolated limit from the three finest meshes, and, with full runs,
max_deflection at the final temperature.  It writes docs/microvalve_study.md (tables) and
docs/microvalve_speed_accuracy.png (|error| against wall time, log-log: every model against
the 3D extrapolated value, which is the most complete model, and the Euler formula).

    python bench/study_microvalve.py [--quick] [--out docs]
"""

from __future__ import annotations

import lce_cli.cli  # noqa: F401 -- the CLI's thread policy (OpenBLAS on one thread), before NumPy

import argparse
import math
import tempfile
import time
from pathlib import Path

from lce_cli import run_case
from lce_cli.config import load_case
from lce_cli.scenes import microvalve


def critical(model: str, refinement: int, grading: float) -> dict:
    case = load_case({"scene": "microvalve", "model": model,
                      "mesh": {"refinement": refinement, "grading": grading}})
    start = time.perf_counter()
    result = microvalve.critical_point(case)
    return {"model": model, "refinement": refinement, "grading": grading,
            "dofs": result["dofs"], "T_critical": result["T_critical"],
            "T_critical_linear": result["T_critical_linear"],
            "seconds": time.perf_counter() - start}


def full_run(model: str, refinement: int) -> dict:
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        summary = run_case("cases/microvalve.yaml", out=out, overrides=[
            f"model={model}", f"mesh.refinement={refinement}", "output.plots=false",
            "output.xdmf=false"])
        seconds = time.perf_counter() - start
    q = summary["quantities"]
    return {"model": model, "refinement": refinement, "dofs": summary["mesh"]["dofs"],
            "max_deflection": q["max_deflection"], "max_deflection_free": q["max_deflection_free"],
            "T_first_contact": q["T_first_contact"], "seconds": seconds,
            "assembly": summary["timing"]["assembly"], "solve": summary["timing"]["solve"]}


def richardson(levels: list[int], values: list[float]) -> tuple[float, float]:
    """(limit, observed order) from the three finest levels, h ~ 1/level."""
    (k1, k2, k3), (f1, f2, f3) = levels[-3:], values[-3:]

    def mismatch(p):
        return (f1 - f2) / (f2 - f3) - (k1**-p - k2**-p) / (k2**-p - k3**-p)

    from scipy.optimize import brentq

    try:
        order = brentq(mismatch, 0.2, 8.0)
    except ValueError:
        order = math.nan
    if not math.isfinite(order):
        return f3, order
    limit = f3 - (f2 - f3) * k3**-order / (k2**-order - k3**-order)
    return limit, order


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="fewer meshes")
    parser.add_argument("--out", default="docs")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    levels = {"plane_stress": [1, 2, 3, 4, 6] if not args.quick else [1, 2, 3],
              "3d": [1, 2, 3] if not args.quick else [1, 2, 3]}
    rows = []
    critical("plane_stress", 1, 4.0)  # warm-up: imports and caches do not belong to a mesh
    for model, ks in levels.items():
        for grading in (4.0, 1.0):
            for k in ks:
                row = critical(model, k, grading)
                rows.append(row)
                print(f"{model:13s} grading {grading:3.1f} refinement {k}: dofs {row['dofs']:6d}"
                      f" T_critical {row['T_critical']:.5f} linear {row['T_critical_linear']:.5f}"
                      f" ({row['seconds']:.2f} s)", flush=True)
    fits = {}
    for model, ks in levels.items():
        for grading in (4.0, 1.0):
            values = [r["T_critical"] for r in rows
                      if r["model"] == model and r["grading"] == grading]
            fits[(model, grading)] = richardson(ks, values)
    full_levels = {"plane_stress": [1, 2, 3, 4] if not args.quick else [1, 2],
                   "3d": [1, 2] if not args.quick else [1, 2]}
    runs = []
    for model, ks in full_levels.items():
        for k in ks:
            run = full_run(model, k)
            runs.append(run)
            print(f"{model:13s} full run refinement {k}: dofs {run['dofs']:6d} max_deflection "
                  f"{run['max_deflection']:.6e} free {run['max_deflection_free']:.6e} "
                  f"T_first_contact {run['T_first_contact']:.3f} ({run['seconds']:.1f} s)",
                  flush=True)
    case = load_case("cases/microvalve.yaml")
    euler = microvalve.euler_critical_temperature(case)
    reference_3d = fits[("3d", 4.0)][0]
    _write_tables(out, rows, fits, runs, euler, reference_3d)
    _chart(out, rows, fits, runs, euler, reference_3d)


def _write_tables(out, rows, fits, runs, euler, reference_3d):
    lines = ["# Microvalve mesh study (generated by `make study`)", "",
             "T_critical on the symmetric half model (stability engine), multiplicative "
             "convention, full clamp; wall time of the critical-point calculation alone "
             "(2 cores; other jobs may have shared them).", "",
             "| model | grading | refinement | dofs | T_critical (degC) | T_critical_linear (degC) "
             "| error vs own extrapolation (K) | seconds |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        limit = fits[(r["model"], r["grading"])][0]
        lines.append(f"| {r['model']} | {r['grading']:.0f} | {r['refinement']} | {r['dofs']} | "
                     f"{r['T_critical']:.5f} | {r['T_critical_linear']:.5f} | "
                     f"{abs(r['T_critical'] - limit):.2e} | {r['seconds']:.2f} |")
    lines += ["", "| model | grading | extrapolated T_critical (degC) | observed order |",
              "|---|---|---|---|"]
    for (model, grading), (limit, order) in fits.items():
        lines.append(f"| {model} | {grading:.0f} | {limit:.5f} | {order:.2f} |")
    lines += ["", f"Clamped Euler formula: {euler:.4f} degC "
              f"({euler - reference_3d:+.3f} K from the 3D extrapolated value).", "",
              "Full runs (with contact, to 80.5 degC):", "",
              "| model | refinement | dofs | max_deflection (mm) | max_deflection_free (mm) | "
              "T_first_contact (degC) | seconds | assembly s | solve s |",
              "|---|---|---|---|---|---|---|---|---|"]
    for r in runs:
        lines.append(f"| {r['model']} | {r['refinement']} | {r['dofs']} | "
                     f"{1e3 * r['max_deflection']:.5f} | {1e3 * r['max_deflection_free']:.5f} | "
                     f"{r['T_first_contact']:.3f} | {r['seconds']:.1f} | {r['assembly']:.1f} | "
                     f"{r['solve']:.1f} |")
    (out / "microvalve_study.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def _chart(out, rows, fits, runs, euler, reference_3d):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(11, 4.5))
    FigureCanvasAgg(figure)
    left, right = figure.subplots(1, 2)
    markers = {"3d": "o", "plane_stress": "s"}
    for (model, grading), (limit, _) in fits.items():
        pts = [r for r in rows if r["model"] == model and r["grading"] == grading]
        t = [r["seconds"] for r in pts]
        own = [max(abs(r["T_critical"] - limit), 1e-6) for r in pts]
        left.loglog(t, own, marker=markers[model], linestyle="-" if grading > 1 else ":",
                    label=f"{model}, {'graded' if grading > 1 else 'uniform'}: vs own limit")
        if model == "plane_stress" and grading > 1:
            vs3d = [abs(r["T_critical"] - reference_3d) for r in pts]
            left.loglog(t, vs3d, marker="s", linestyle="--", color="grey",
                        label="plane_stress, graded: vs 3D limit (model error)")
    left.axhline(abs(euler - reference_3d), color="k", linestyle="-.",
                 label=f"Euler formula vs 3D limit ({abs(euler - reference_3d):.2f} K, ~0 s)")
    left.axhline(0.01, color="r", linewidth=0.8, label="0.01 K target")
    left.set_xlabel("wall time of the critical point (s)")
    left.set_ylabel("|T_critical - extrapolated| (K)")
    left.set_title("Critical temperature: accuracy vs cost")
    left.legend(fontsize=7)
    for model in ("3d", "plane_stress"):
        pts = [r for r in runs if r["model"] == model]
        if len(pts) < 2:
            continue
        finest = pts[-1]["max_deflection"]
        t = [r["seconds"] for r in pts[:-1]]
        err = [max(abs(r["max_deflection"] - finest), 1e-12) * 1e3 for r in pts[:-1]]
        right.loglog(t, err, marker=markers[model], label=f"{model}: vs its finest mesh")
    d3 = [r for r in runs if r["model"] == "3d"]
    if d3:
        ref = d3[-1]["max_deflection"]
        ps = [r for r in runs if r["model"] == "plane_stress"]
        right.loglog([r["seconds"] for r in ps],
                     [max(abs(r["max_deflection"] - ref), 1e-12) * 1e3 for r in ps],
                     marker="s", linestyle="--", color="grey", label="plane_stress vs finest 3D")
    right.set_xlabel("wall time of the full run with contact (s)")
    right.set_ylabel("|max_deflection - reference| (mm)")
    right.set_title("Mid-span deflection at 80.5 degC")
    right.legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(out / "microvalve_speed_accuracy.png", dpi=130)


if __name__ == "__main__":
    main()
