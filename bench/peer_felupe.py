"""The microvalve's T_critical in FElupe, for bench_peers.py (run as its own process).

The same beam (3.9 x 0.3 x 0.63 mm, both ends fully clamped), the same eigen-stretch
(multiplicative, director e_z, paper eq. 1 with alpha 0.26, beta 0.5, T_NI 80.5 degC, stress
free at 52.4 degC) and an incompressible neo-Hookean solid (mu = E/3 = 20 kPa), in FElupe's
idiom: quadratic serendipity hexahedra (20 nodes) with an element-constant pressure condensed
(``SolidBodyNearlyIncompressible``, bulk modulus 5000 mu), on the quarter x in [0, L/2],
z in [0, H/2] with symmetry conditions (the fundamental path and the sideways mode are both
symmetric about mid-span and mid-height), a uniform mesh of nx x ny x nz elements.

T_critical: the fundamental path by Newton (FElupe's ``newtonraphson``, PARDISO where
pypardiso is installed) and the lowest (algebraic) eigenvalue of the condensed stiffness
(SciPy LOBPCG preconditioned by the unloaded stiffness: a shift-invert at 0 returns the
eigenvalue *nearest* 0, which skips the buckling mode as it jumps through zero between two
temperatures), located by a secant on temperature to 0.005 degC.  Prints one JSON line.

    python bench/peer_felupe.py --n 16,4,4

Measured (loaded 2-core machine): 8,2,2 -> 64.145 degC (1.1 K below the converged 65.261),
16,4,4 -> 64.985 (0.28 K), 24,6,6 -> 65.127 (0.13 K): the uniform mesh converges slowly
toward the clamps' stress singularity, which lce's graded mesh resolves.
"""

from __future__ import annotations

import argparse
import json
import time

START = time.perf_counter()

import numpy as np  # noqa: E402
import scipy.sparse.linalg as spla  # noqa: E402
from valve_data import ALPHA, BETA, HEIGHT, LENGTH, T_NI, T_REF, WIDTH, order_stretch  # noqa: E402

MU, BULK_RATIO = 20e3, 5000.0


def temperature(r: float) -> float:
    return T_NI * (1.0 - ((r - 1.0) / BETA) ** (1.0 / ALPHA))


def main(argv=None) -> None:
    import felupe as fem
    import tensortrax.math as tm

    parser = argparse.ArgumentParser()
    parser.add_argument("--n", default="16,4,4", help="elements along x (half), y, z (half)")
    args = parser.parse_args(argv)
    nx, ny, nz = (int(v) for v in args.n.split(","))
    mesh = fem.Cube(a=(0, 0, 0), b=(LENGTH / 2, WIDTH, HEIGHT / 2), n=(nx + 1, ny + 1, nz + 1))
    mesh = mesh.add_midpoints_edges()
    region = fem.RegionQuadraticHexahedron(mesh)
    field = fem.FieldContainer([fem.Field(region, dim=3)])
    inverse_square = {"along": 1.0, "across": 1.0}

    def lce(C, mu):
        # W = mu/2 (J^-2/3 tr(G^-1 C G^-1) - 3), G = diag(g, g, rho), g = rho^-1/2
        trace = (C[0, 0] + C[1, 1]) * inverse_square["across"] + C[2, 2] * inverse_square["along"]
        return mu / 2 * (tm.linalg.det(C) ** (-1 / 3) * trace - 3)

    umat = fem.Hyperelastic(lce, mu=MU)
    solid = fem.SolidBodyNearlyIncompressible(umat, field, bulk=BULK_RATIO * MU)
    bounds = {
        "clamp": fem.Boundary(field[0], fx=lambda v: np.isclose(v, 0.0)),
        "mid-span": fem.Boundary(field[0], fx=lambda v: np.isclose(v, LENGTH / 2),
                                 skip=(0, 1, 1)),
        "mid-height": fem.Boundary(field[0], fz=lambda v: np.isclose(v, HEIGHT / 2),
                                   skip=(1, 1, 0)),
    }
    dof0, dof1 = fem.dof.partition(field, bounds)
    try:
        from pypardiso import spsolve as solver
    except ImportError:
        from scipy.sparse.linalg import spsolve as solver
    r_ref = order_stretch(T_REF)
    r_final = order_stretch(T_NI)
    newton_solves, eigen_solves = [0], [0]
    preconditioner, guess = [], []

    def lowest(s: float) -> float:
        rho = (r_ref + s * (r_final - r_ref)) / r_ref
        inverse_square["along"], inverse_square["across"] = rho**-2, rho
        fem.newtonraphson(items=[solid], x0=field, dof1=dof1, dof0=dof0, solver=solver,
                          tol=1e-10, verbose=0)
        newton_solves[0] += 1
        K = solid.assemble.matrix().tocsr()[dof1][:, dof1]
        if not preconditioner:  # the unloaded stiffness (SPD), factorized once
            preconditioner.append(spla.splu(K.tocsc()))
        start = guess[0] if guess else np.random.default_rng(0).standard_normal((K.shape[0], 1))
        operator = spla.LinearOperator(K.shape, matvec=preconditioner[0].solve, dtype=float)
        values, vectors = spla.lobpcg(K, start, M=operator, largest=False, tol=1e-9,
                                      maxiter=200)
        guess[:] = [vectors]
        eigen_solves[0] += 1
        return float(values[0])

    # march in steps of 1 degC from T_ref until the lowest eigenvalue changes sign
    s_of = lambda T: (order_stretch(T) - r_ref) / (r_final - r_ref)  # noqa: E731
    T_a, mu_a = T_REF + 1.0, lowest(s_of(T_REF + 1.0))
    T_b = T_a
    while True:
        T_b = T_a + 2.0
        mu_b = lowest(s_of(T_b))
        if mu_b < 0 or T_b >= T_NI - 1:
            break
        T_a, mu_a = T_b, mu_b
    x_state = field[0].values.copy()
    for _ in range(30):  # secant (Illinois) on temperature
        T_c = T_b - mu_b * (T_b - T_a) / (mu_b - mu_a)
        field[0].values[:] = x_state
        mu_c = lowest(s_of(T_c))
        if abs(T_c - T_b) < 0.005 or abs(T_c - T_a) < 0.005:
            break
        if mu_c * mu_b < 0:
            T_a, mu_a = T_b, mu_b
        else:
            mu_a *= 0.5
        T_b, mu_b = T_c, mu_c
    print(json.dumps({"T_critical": T_c, "dofs": int(dof1.size), "elements": int(mesh.ncells),
                      "newton_solves": newton_solves[0], "eigen_solves": eigen_solves[0],
                      "seconds_inside": time.perf_counter() - START}))


if __name__ == "__main__":
    main()
