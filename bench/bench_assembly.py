"""Per-Newton-iteration cost of the 3D mixed Q2/P1disc model: assembly against the linear solve.

A clamped LCE beam (3.9 x 0.3 x 0.63 mm, director e_z, incompressible, all displacement dofs
fixed at x = 0 and x = L) is meshed to about the requested number of unknowns.  The state is
realistic: one Newton step at s = 0.3 from zero.  At that state the script times, per Newton
iteration, the residual assembly, the tangent assembly, the factorization and one solve, for
each available linear solver (pardiso, SciPy SuperLU), and reports peak memory (tracemalloc
for the Python/NumPy allocations of one residual + tangent assembly, ru_maxrss for the whole
process) and the BLAS kernel in use.

The tangent is symmetric, so ``factor`` is the symmetric route: with PARDISO the LDL^T
under the analysis the Newton step's factorization made (the pattern is the same), i.e. what
every Newton iteration after a pattern's first costs; bench/bench_solver.py separates the
first factorization and the general LU.

Each (size, solver) runs in its own subprocess, so ru_maxrss belongs to that row alone.
SuperLU is skipped where one factorization is predicted (power law fitted to the smaller sizes
measured in this run) to exceed ``--superlu-limit`` seconds; the output says so.

    python bench/bench_assembly.py                      # 10k, 50k, 200k unknowns
    python bench/bench_assembly.py --sizes 10000,50000
    python bench/bench_assembly.py --quick              # 10k only, one repetition

BLAS timings are only meaningful with the machine's OpenBLAS work-arounds lifted for this
command alone (never in tests or CI):

    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE python bench/bench_assembly.py
"""

from __future__ import annotations

import lce_cli.cli  # noqa: F401 -- the CLI's thread policy (OpenBLAS on one thread), before NumPy

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import time
import tracemalloc

LENGTH, WIDTH, THICKNESS = 3.9e-3, 0.3e-3, 0.63e-3


def _counts(target: int) -> tuple[int, int, int]:
    """Element counts (nx, ny, nz) of near-cubic elements giving about ``target`` unknowns."""
    best = None
    for k in range(400):
        h = THICKNESS / (1 + 0.05 * k)
        n = [max(1, round(side / h)) for side in (LENGTH, WIDTH, THICKNESS)]
        nx, ny, nz = n
        dofs = 3 * (2 * nx + 1) * (2 * ny + 1) * (2 * nz + 1) + 4 * nx * ny * nz
        if best is None or abs(dofs - target) < abs(best[0] - target):
            best = (dofs, (nx, ny, nz))
    return best[1]


def build_problem(target: int):
    import numpy as np
    from skfem import MeshHex

    from lce_cli.forms.mixed import MixedAssembler
    from lce_cli.material.thermo import ThermalLoad
    from lce_cli.model import Constraints, FEProblem, Region

    nx, ny, nz = _counts(target)
    mesh = MeshHex.init_tensor(np.linspace(0, LENGTH, nx + 1), np.linspace(0, WIDTH, ny + 1),
                               np.linspace(0, THICKNESS, nz + 1))
    assembler = MixedAssembler(mesh, "3d")
    load = ThermalLoad(0.26, 0.5, 80.5, 25.0, 80.5, (0.0, 0.0, 1.0), "multiplicative")
    regions = [Region("lce", np.arange(mesh.nelements), 20e3, 0.0, True)]
    x = assembler.basis.doflocs[0]
    nodes = np.flatnonzero(np.isclose(x, 0.0) | np.isclose(x, LENGTH))
    fixed = (3 * nodes[:, None] + np.arange(3)).ravel()
    return FEProblem(assembler, regions, load, Constraints(assembler.n_u, fixed))


def blas_info() -> str:
    try:
        from threadpoolctl import threadpool_info
    except ImportError:
        return "unknown (threadpoolctl not installed)"
    parts = []
    for lib in threadpool_info():
        if lib.get("user_api") != "blas":
            continue
        arch = lib.get("architecture") or "-"
        parts.append(f"{lib['internal_api']} {lib.get('version')} {arch} "
                     f"x{lib.get('num_threads')}")
    return "; ".join(parts) or "none found"


def _best(fn, repeats: int) -> tuple[float, object]:
    best, out = math.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - start)
    return best, out


def run_one(target: int, backend: str, repeats: int) -> dict:
    """One row: build, one Newton step at s = 0.3, then time one iteration's pieces."""
    import numpy as np

    from lce_cli.solver import linear

    s = 0.3
    start = time.perf_counter()
    problem = build_problem(target)
    setup = time.perf_counter() - start
    x0 = problem.initial_state()
    step = linear.factorize(problem.tangent(x0, s), backend=backend)
    state = x0 - step(problem.residual(x0, s))
    del step

    from lce_cli.forms import parallel

    t_res, R = _best(lambda: problem.residual(state, s), repeats)
    t_tan, K = _best(lambda: problem.tangent(state, s), repeats)
    threads = parallel.assembly_threads()
    parallel._threads = 1  # the same tangent with the element matrices on one thread
    t_tan_one, _ = _best(lambda: problem.tangent(state, s), repeats)
    parallel._threads = threads
    rss_assembly = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss

    tracemalloc.start()
    problem.residual(state, s)
    problem.tangent(state, s)
    py_peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()

    fact_repeats = 1 if problem.size > 60000 else repeats
    t_fac, solve = _best(lambda: linear.factorize(K, backend=backend), fact_repeats)
    t_sol, dx = _best(lambda: solve(R), repeats)
    residual_after = float(np.linalg.norm(problem.residual(state - dx, s)))
    return {
        "dofs": problem.size, "elements": problem.assembler.n_elements, "backend": backend,
        "nnz": int(K.nnz), "setup": setup, "residual": t_res, "tangent": t_tan,
        "tangent_one_thread": t_tan_one, "threads": threads,
        "factorize": t_fac, "solve": t_sol, "py_peak_mb": py_peak / 2**20,
        "rss_assembly_mb": rss_assembly / 1024,
        "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "blas": blas_info(), "R0": float(np.linalg.norm(R)), "R1": residual_after,
    }


def _child(target: int, backend: str, repeats: int) -> dict:
    cmd = [sys.executable, __file__, "--_child", f"{target}:{backend}:{repeats}"]
    done = subprocess.run(cmd, capture_output=True, text=True, env=os.environ.copy())
    if done.returncode != 0:
        raise RuntimeError(f"{target}/{backend} failed:\n{done.stderr}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def _predict(measured: list[tuple[int, float]], dofs: int) -> float:
    """Power-law extrapolation of factorization time (exponent 2 if only one point)."""
    measured = sorted(measured)
    if len(measured) == 1:
        (n0, t0), exponent = measured[0], 2.0
    else:
        (n1, t1), (n0, t0) = measured[-2], measured[-1]
        exponent = max(1.0, math.log(t0 / t1) / math.log(n0 / n1))
    return t0 * (dofs / n0) ** exponent


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", default=None, help="comma-separated target unknown counts")
    parser.add_argument("--quick", action="store_true", help="10k only, one repetition")
    parser.add_argument("--superlu-limit", type=float, default=300.0,
                        help="skip SuperLU where one factorization is predicted above this (s)")
    parser.add_argument("--json", default=None, help="also write the rows to this file")
    parser.add_argument("--_child", default=None, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)

    if args._child:
        target, backend, repeats = args._child.split(":")
        print(json.dumps(run_one(int(target), backend, int(repeats))))
        return 0

    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    from lce_cli.solver import linear

    sizes = [int(v) for v in (args.sizes or ("10000" if args.quick else
                                              "10000,50000,200000")).split(",")]
    repeats = 1 if args.quick else 3
    backends = (["pardiso"] if linear.pardiso_available() else []) + ["scipy"]
    for var in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE"):
        if var in os.environ:
            print(f"note: {var}={os.environ[var]} is set; BLAS timings may be pessimistic")

    header = (f"{'dofs':>8} {'elems':>6} {'solver':>8} {'resid s':>8} {'tangent s':>9} "
              f"{'1 thread':>9} {'factor s':>9} {'solve s':>8} {'iter s':>8} {'asm/slv':>7} "
              f"{'py MB':>7} {'rss MB':>7}")
    print(header)
    print("-" * len(header))
    rows, superlu_times, notes = [], [], []
    blas = None
    for target in sizes:
        for backend in backends:
            if backend == "scipy" and superlu_times:
                nx, ny, nz = _counts(target)
                dofs = 3 * (2 * nx + 1) * (2 * ny + 1) * (2 * nz + 1) + 4 * nx * ny * nz
                predicted = _predict(superlu_times, dofs)
                if predicted > args.superlu_limit:
                    line = (f"{dofs:>8} {nx * ny * nz:>6} {'scipy':>8}  skipped: one SuperLU "
                            f"factorization predicted ~{predicted:.0f} s > "
                            f"{args.superlu_limit:.0f} s (power law from smaller sizes)")
                    print(line, flush=True)
                    notes.append(line.strip())
                    continue
            row = _child(target, backend, repeats)
            rows.append(row)
            blas = row["blas"]
            if backend == "scipy":
                superlu_times.append((row["dofs"], row["factorize"]))
            assembly = row["residual"] + row["tangent"]
            solve = row["factorize"] + row["solve"]
            print(f"{row['dofs']:>8} {row['elements']:>6} {backend:>8} {row['residual']:>8.3f} "
                  f"{row['tangent']:>9.3f} {row['tangent_one_thread']:>9.3f} "
                  f"{row['factorize']:>9.3f} {row['solve']:>8.3f} "
                  f"{assembly + solve:>8.3f} {assembly / solve:>7.2f} {row['py_peak_mb']:>7.0f} "
                  f"{row['rss_mb']:>7.0f}", flush=True)
    print()
    print("resid/tangent: one assembly at the state after one Newton step at s = 0.3 (best of "
          f"{repeats}); factor/solve: linear.factorize and one solve; iter = their sum; "
          "asm/slv = assembly / (factor + solve).")
    print("py MB: tracemalloc peak of one residual + tangent assembly; rss MB: ru_maxrss of "
          "the row's process (setup, assembly and factorization).")
    if rows:
        print(f"tangent: its element matrices on {rows[-1]['threads']} assembly thread(s)"
              " (LCE_ASSEMBLY_THREADS; lce_cli.forms.parallel); 1 thread: the same tangent on"
              " one.")
    print(f"BLAS kernel: {blas}")
    if args.json:
        with open(args.json, "w") as handle:
            json.dump({"rows": rows, "notes": notes}, handle, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
