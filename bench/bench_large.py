"""One Newton iteration's linear algebra on a ~200k-unknown 3D tangent: time and peak memory.

The microvalve's 3D model at mesh refinement 6 (195k unknowns, Q2/P1disc, the 1/8 model at
the heated state s = 0.5): each route runs in its own process, which builds the tangent, then
factorizes it once and solves twice (an iteration), and reports the seconds of each part and
its peak resident memory (``ru_maxrss``) and its resident memory before the iteration's
tangent is assembled, so the iteration's own share is the difference.  As in Newton the
tangent is assembled into the factorization's call, which holds nothing of it but the scaled
upper copy PARDISO reads.  Routes:

* ``LU``: PARDISO's general LU (``mtype 11``, row/column equilibration), the route every
  factorization took before the symmetric one;
* ``LDL^T``: PARDISO's symmetric indefinite LDL^T (``mtype -2``, weighted matching and
  scaling), analysis included (a first factorization of the pattern);
* ``LDL^T reused``: the same after the pattern's analysis (every later Newton iteration).

    python bench/bench_large.py [--refinement 6]

Not in CI (minutes, several GB).
"""

from __future__ import annotations

import lce_cli.cli  # noqa: F401 -- the CLI's thread policy (OpenBLAS on one thread), before NumPy

import argparse
import json
import resource
import subprocess
import sys
import time


def _resident_kib() -> int:
    """The process's resident memory now (KiB), from /proc/self/statm."""
    import os

    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") // 1024


def child(refinement: int, route: str) -> None:
    from lce_cli.config import load_case
    from lce_cli.scenes import microvalve
    from lce_cli.solver import linear

    start = time.perf_counter()
    case = load_case({"scene": "microvalve", "model": "3d",
                      "mesh": {"refinement": refinement}})
    problem = microvalve.build(case).problem
    x0 = problem.initial_state()
    if route == "LDL^T reused":
        # the pattern's analysis, made (and its tangent let go) before the measured tangent
        # is assembled: a Newton iteration holds one tangent, not two
        linear.factorize(problem.tangent(x0, 0.55))
    built = time.perf_counter() - start
    import numpy as np

    rhs = np.random.default_rng(0).standard_normal(problem.size)
    before = _resident_kib()  # the model, before the iteration's tangent exists
    # as Newton does: the tangent is assembled into the call, so nothing but the
    # factorization holds it (it lets the values go before the numeric phase)
    marks = {}

    def tangent():
        matrix = problem.tangent(x0, 0.5)
        marks["assembled"] = time.perf_counter()
        return matrix

    solve = linear.factorize(tangent(), backend="pardiso",
                             symmetric=False if route == "LU" else None)
    factor = time.perf_counter() - marks["assembled"]
    start = time.perf_counter()
    x = solve(rhs)
    solve(rhs)
    solves = time.perf_counter() - start
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    matrix = problem.tangent(x0, 0.5)  # for the check only, after the peak was read
    residual = float(np.linalg.norm(matrix @ x - rhs) / np.linalg.norm(rhs))
    print(json.dumps({"unknowns": matrix.shape[0], "nonzeros": matrix.nnz, "built": built,
                      "factor": factor, "two_solves": solves, "residual": residual,
                      "peak_kib": peak, "before_kib": before}))


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--refinement", type=int, default=6)
    parser.add_argument("--child", default=None, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        child(args.refinement, args.child)
        return
    print(f"{'route':<14} {'unknowns':>9} {'factor s':>9} {'2 solves s':>10} {'iteration s':>11}"
          f" {'peak GB':>8} {'iter. GB':>9} {'residual':>9}")
    for route in ("LU", "LDL^T", "LDL^T reused"):
        done = subprocess.run([sys.executable, __file__, "--refinement", str(args.refinement),
                               "--child", route], capture_output=True, text=True)
        if done.returncode != 0:
            print(f"{route:<14} failed: {done.stderr.strip()[-300:]}")
            continue
        row = json.loads(done.stdout.strip().splitlines()[-1])
        gb = 1024**2
        print(f"{route:<14} {row['unknowns']:>9} {row['factor']:>9.2f} {row['two_solves']:>10.2f}"
              f" {row['factor'] + row['two_solves']:>11.2f} {row['peak_kib'] / gb:>8.2f}"
              f" {(row['peak_kib'] - row['before_kib']) / gb:>9.2f} {row['residual']:>9.1e}",
              flush=True)
    print("\niteration = factor + 2 solves; peak GB: the process (tangent and model included);"
          " iter. GB: the peak less the model's memory (the iteration's tangent and"
          " factorization).")


if __name__ == "__main__":
    main()
