"""Time sparse factorization and solve for each available backend of lce_cli.solver.linear.

Matrices: 2D 5-point and 3D 7-point Dirichlet Laplacians (SPD, sparsity like a P1 FE
stiffness with Dirichlet conditions) of ~10k and ~50k unknowns. Prints seconds per
factorization and per solve. Run: ``python bench/bench_solver.py``.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp

from lce_cli.solver import linear


def laplacian(shape: tuple[int, ...]) -> sp.csr_matrix:
    """Kronecker-sum Laplacian on a regular grid of the given shape."""
    matrix = None
    for axis, n in enumerate(shape):
        one_d = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(n, n))
        term = one_d
        for other, m in enumerate(shape):
            if other < axis:
                term = sp.kron(sp.eye(m), term)
            elif other > axis:
                term = sp.kron(term, sp.eye(m))
        matrix = term if matrix is None else matrix + term
    return sp.csr_matrix(matrix)


def time_backend(matrix: sp.csr_matrix, backend: str, solves: int = 5) -> tuple[float, float]:
    rhs = np.random.default_rng(0).standard_normal(matrix.shape[0])
    start = time.perf_counter()
    solve = linear.factorize(matrix, backend=backend)
    factorization = time.perf_counter() - start
    start = time.perf_counter()
    for _ in range(solves):
        x = solve(rhs)
    solve_time = (time.perf_counter() - start) / solves
    residual = np.linalg.norm(matrix @ x - rhs) / np.linalg.norm(rhs)
    assert residual < 1e-8, residual
    return factorization, solve_time


def main() -> None:
    backends = ["scipy"] + (["pardiso"] if linear.pardiso_available() else [])
    cases = {"2D 100x100": (100, 100), "2D 224x224": (224, 224),
             "3D 22^3": (22, 22, 22), "3D 37^3": (37, 37, 37)}
    print(f"default backend: {linear.solver_name()}")
    print(f"{'matrix':<12} {'unknowns':>9} {'backend':<8} {'factorize [s]':>14} {'solve [s]':>10}")
    for name, shape in cases.items():
        matrix = laplacian(shape)
        for backend in backends:
            factorization, solve_time = time_backend(matrix, backend)
            print(f"{name:<12} {matrix.shape[0]:>9} {backend:<8} {factorization:>14.4f} "
                  f"{solve_time:>10.4f}", flush=True)


if __name__ == "__main__":
    main()
