"""Factorization, solve and inertia costs of lce_cli.solver.linear on microvalve tangents.

Why these matrices: the ``auto`` rule (SuperLU below ``linear.PARDISO_MIN_SIZE`` unknowns,
PARDISO from it on) and the choice of the symmetric LDL^T are decided on the tangents the runs
factorize -- the microvalve's mixed u-p 3D tangents (symmetric indefinite) and its plane-stress
(displacement-only) ones -- at the heated state s = 0.5 (prestressed, before buckling).

Rows per matrix and backend:

* ``LU``: the general LU route (row/column equilibration; PARDISO ``mtype 11`` with a fresh
  analysis, or SuperLU), what every factorization was before;
* ``sym. new pattern``: the symmetric route, first factorization of a pattern: PARDISO
  ``mtype -2`` LDL^T including the symbolic analysis (phase 11 + 22); SciPy: SuperLU as on
  the LU route plus the symmetry test;
* ``sym. same pattern``: the same pattern again with other values (the next Newton
  iteration or step): PARDISO's phase 22 only;
* ``inertia``: ``linear.inertia`` with the pattern's analysis reused (PARDISO) or the dense
  LDL^T (SciPy, at most ``linear.DENSE_INERTIA_LIMIT`` unknowns).

Columns: factorization seconds (best of ``--repeat``), one solve, ``newton`` = factor + 2 solves
(an iteration), ``eig`` = factor + 30 solves (a shift-invert Lanczos), and ||x - x_LU|| / ||x||
against the LU route's solution.

    python bench/bench_solver.py                      # 3D refinement 2, 3, 4 (8k, 27k, 58k)
    python bench/bench_solver.py --refinements 2,3 --plane-stress 2,4,8

BLAS and MKL timings: run with ``env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE`` where those are
set (see the machine notes), and on an otherwise idle machine.
"""

from __future__ import annotations

import lce_cli.cli  # noqa: F401 -- the CLI's thread policy (OpenBLAS on one thread), before NumPy

import argparse
import math
import time

import numpy as np

from lce_cli.config import load_case
from lce_cli.scenes import microvalve
from lce_cli.solver import linear


def tangents(model: str, refinement: int):
    """The scene's tangent at s = 0.5 and at s = 0.55 (same pattern, other values)."""
    case = load_case({"scene": "microvalve", "model": model, "mesh": {"refinement": refinement}})
    problem = microvalve.build(case).problem
    x0 = problem.initial_state()
    return problem.tangent(x0, 0.5), problem.tangent(x0, 0.55)


def _best(function, repeat: int):
    best, out = math.inf, None
    for _ in range(repeat):
        start = time.perf_counter()
        out = function()
        best = min(best, time.perf_counter() - start)
    return best, out


def measure(matrix, other, backend: str, repeat: int) -> list[dict]:
    rng = np.random.default_rng(0)
    rhs = rng.standard_normal(matrix.shape[0])
    rows = []
    t_lu, lu = _best(lambda: linear.factorize(matrix, backend=backend, symmetric=False), repeat)
    t_lu_solve, x_lu = _best(lambda: lu(rhs), repeat)
    rows.append(dict(route="LU", factor=t_lu, solve=t_lu_solve, error=0.0))
    lu = None  # free the factorization before the next

    def fresh():
        linear.clear_cache()
        return linear.factorize(matrix, backend=backend)

    t_new, ldlt = _best(fresh, repeat)
    t_solve, x = _best(lambda: ldlt(rhs), repeat)
    error = float(np.linalg.norm(x - x_lu) / np.linalg.norm(x_lu))
    rows.append(dict(route="sym. new pattern", factor=t_new, solve=t_solve, error=error))
    ldlt = None
    linear.factorize(other, backend=backend)  # the pattern's analysis is made
    t_reused, ldlt = _best(lambda: linear.factorize(matrix, backend=backend), repeat)
    x = ldlt(rhs)
    error = float(np.linalg.norm(x - x_lu) / np.linalg.norm(x_lu))
    rows.append(dict(route="sym. same pattern", factor=t_reused, solve=t_solve, error=error))
    ldlt = None
    if backend == "pardiso" or matrix.shape[0] <= linear.DENSE_INERTIA_LIMIT:
        with linear.preferred_backend(backend):
            saved = linear._PARDISO_AVAILABLE
            linear._PARDISO_AVAILABLE = backend == "pardiso" and saved
            try:
                t_inertia, counts = _best(lambda: linear.inertia(matrix), repeat)
            finally:
                linear._PARDISO_AVAILABLE = saved
        rows.append(dict(route=f"inertia {counts}", factor=t_inertia, solve=math.nan,
                         error=math.nan))
    return rows


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--refinements", default="2,3,4", help="3D microvalve refinements")
    parser.add_argument("--plane-stress", default="2,4,8", help="plane-stress refinements")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--superlu-max", type=int, default=30_000,
                        help="skip SuperLU above this many unknowns (minutes per factorization)")
    args = parser.parse_args(argv)
    backends = (["pardiso"] if linear.pardiso_available() else []) + ["scipy"]
    print(f"auto: SuperLU below {linear.PARDISO_MIN_SIZE} unknowns (symmetric), "
          f"{linear.PARDISO_MIN_SIZE_UNSYMMETRIC} (unsymmetric), else "
          f"{'PARDISO' if linear.pardiso_available() else 'SuperLU (no PARDISO here)'}")
    header = (f"{'model':<12} {'unknowns':>8} {'backend':<8} {'route':<22} {'factor s':>9} "
              f"{'solve s':>8} {'newton s':>9} {'eig s':>7} {'|dx|/|x|':>9}")
    print(header)
    print("-" * len(header))
    jobs = [("3d", int(r)) for r in args.refinements.split(",") if r] + \
           [("plane_stress", int(r)) for r in args.plane_stress.split(",") if r]
    for model, refinement in jobs:
        matrix, other = tangents(model, refinement)
        for backend in backends:
            if backend == "scipy" and matrix.shape[0] > args.superlu_max:
                print(f"{model:<12} {matrix.shape[0]:>8} {backend:<8} skipped (> "
                      f"--superlu-max {args.superlu_max})")
                continue
            for row in measure(matrix, other, backend, args.repeat):
                solve = row["solve"]
                newton = row["factor"] + 2 * solve if solve == solve else math.nan
                eig = row["factor"] + 30 * solve if solve == solve else math.nan
                print(f"{model:<12} {matrix.shape[0]:>8} {backend:<8} {row['route']:<22} "
                      f"{row['factor']:>9.4f} {solve:>8.4f} {newton:>9.4f} {eig:>7.3f} "
                      f"{row['error']:>9.1e}", flush=True)
    print("\nnewton = factor + 2 solves (one Newton iteration's linear algebra); eig = factor + "
          "30 solves (one shift-invert Lanczos); |dx|/|x| against the LU route's solution.")


if __name__ == "__main__":
    main()
