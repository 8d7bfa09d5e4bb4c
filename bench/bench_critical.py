"""Cost of locating one critical point (issue: stability engine), printed as figures.

The clamped strut (the microvalve scene in plane stress) at about 10k and 50k unknowns on the
symmetric half model: Newton solves, eigen-solves, factorizations and wall time of
`critical_point` (linearised buckling prediction, bracket, Illinois refinement to 0.01 degC),
against the cost of one monitored path step at the same size (a load-control step plus the
eigen-solve a stability-monitored path makes at every step).

    python bench/bench_critical.py [--sizes 10000,50000] [--repeats 3]

``reused``: factorizations that reused their pattern's PARDISO analysis (phase 22 only).

Then the 3D valve's critical stage (``analysis.stop_after: critical``, every symmetry class and
the error estimate) with the classes screened on the coarser mesh (``class_screening:
coarse``, the default) and without (``none``): the median wall time of ``run_case`` over the
repeats (in this process, after a warm-up), its factorizations and T_critical.
"""

from __future__ import annotations

import lce_cli.cli  # noqa: F401 -- the CLI's thread policy (OpenBLAS on one thread), before NumPy

import argparse
import time

from lce_cli.config import load_case
from lce_cli.scenes import microvalve
from lce_cli.solver import linear
from lce_cli.solver.continuation import load_control
from lce_cli.solver.stability import lowest_eigenpairs, stability_mass, stability_tangent


def refinement_for(dofs: int) -> int:
    # the 2D half model has about 65 k^2 unknowns at refinement k (measured)
    return max(1, round((dofs / 65.0) ** 0.5))


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--sizes", default="10000,50000")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    print(f"{'dofs':>7} {'solves':>6} {'eig':>4} {'factor':>6} {'reused':>6} {'critical s':>10} "
          f"{'step s':>7} {'steps-worth':>11}  T_critical (degC)")
    for target in (int(v) for v in args.sizes.split(",")):
        case = load_case({"scene": "microvalve", "model": "plane_stress",
                          "mesh": {"refinement": refinement_for(target)}})
        before = dict(linear.STATS)
        start = time.perf_counter()
        result = microvalve.critical_point(case)
        seconds = time.perf_counter() - start
        factorizations = linear.STATS["factorizations"] - before["factorizations"]
        reused = linear.STATS["analysis_reuses"] - before["analysis_reuses"]
        symmetric = result["symmetric"]
        start = time.perf_counter()
        run = load_control(symmetric, symmetric.initial_state(), 0.0,
                           0.5 * result["s_critical"], initial_step=0.5 * result["s_critical"],
                           min_step=1e-6, keep_states=False,
                           newton_options={"reuse_tangent": True})
        lowest_eigenpairs(stability_tangent(symmetric, run.final_state, run.load_parameters[-1]),
                          stability_mass(symmetric), 1)
        step = time.perf_counter() - start
        print(f"{result['dofs']:7d} {result['solves']:6d} {result['eigensolves']:4d} "
              f"{factorizations:6d} {reused:6d} {seconds:10.2f} {step:7.2f} "
              f"{seconds / step:11.1f}  "
              f"{result['T_critical']:.4f}", flush=True)
    screening(args.repeats)


def screening(repeats: int) -> None:
    """The 3D valve's critical stage with and without the coarse mesh's class screening."""
    import statistics
    import tempfile

    from lce_cli import run_case

    print(f"\n{'3D valve, critical stage':<28} {'wall s':>7} {'factor':>6} {'fine classes':>12}"
          "  T_critical (degC)")
    overrides = ["analysis.stop_after=critical", "output.plots=false", "output.xdmf=false"]
    with tempfile.TemporaryDirectory() as folder:
        run_case("cases/microvalve.yaml", out=f"{folder}/warm", overrides=overrides)
        for mode in ("coarse", "none"):
            times, summary = [], None
            for repeat in range(repeats):
                start = time.perf_counter()
                summary = run_case("cases/microvalve.yaml", out=f"{folder}/{mode}{repeat}",
                                   overrides=[*overrides, f"analysis.class_screening={mode}"])
                times.append(time.perf_counter() - start)
            factorizations = summary["timing"]["factorizations"]
            fine = sum(row.get("mesh") == "fine" for row in summary["stability_classes"].values())
            print(f"{'class_screening: ' + mode:<28} {statistics.median(times):7.2f}"
                  f" {factorizations:6d} {fine:12d}  {summary['quantities']['T_critical']:.6f}",
                  flush=True)


if __name__ == "__main__":
    main()
