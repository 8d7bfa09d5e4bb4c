"""Cost of locating one critical point (issue: stability engine), printed as figures.

The clamped strut (the microvalve scene in plane stress) at about 10k and 50k unknowns on the
symmetric half model: Newton solves, eigen-solves, factorizations and wall time of
`critical_point` (linearised buckling prediction, bracket, Illinois refinement to 0.01 degC),
against the cost of one monitored path step at the same size (a load-control step plus the
eigen-solve a stability-monitored path makes at every step).

    python bench/bench_critical.py [--sizes 10000,50000]

``reused``: factorizations that reused their pattern's PARDISO analysis (phase 22 only).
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


if __name__ == "__main__":
    main()
