"""The microvalve's T_critical in CalculiX (``ccx`` on PATH), for bench_peers.py (its own
process; not in CI).

The same beam (3.9 x 0.3 x 0.63 mm, both ends fully clamped) on the quarter x in [0, L/2],
z in [0, H/2] with symmetry conditions (the fundamental path and the sideways mode are both
symmetric about mid-span and mid-height), a uniform mesh of nx x ny x nz C3D20R elements (20
nodes, reduced integration: CalculiX's element for nearly incompressible solids).

The material in CalculiX's idiom, which is not lce's: CalculiX's hyperelastic laws take only
isotropic thermal expansion, so the LCE is an isotropic elastic solid (shear modulus E/3 =
20 kPa, Poisson's ratio 0.499) under large deformation (NLGEOM) with an orthotropic thermal
strain equal to the eigen-stretch minus one (paper eq. 1: rho^-1/2 - 1 across the director,
rho - 1 along it, rho = r(T)/r(52.4 degC); ``*EXPANSION, TYPE=ORTHO`` as secant coefficients
from 52.4 degC).  That is the additive small-strain reading of the eigen-stretch, so its
T_critical differs from the multiplicative neo-Hookean one by the model, not by the mesh.

T_critical: *STATIC steps to temperatures T_i, each followed by a *FREQUENCY step (the lowest
eigenvalue of the tangent with the stress stiffness, on a unit-density mass), in one job per
round: a march by 1 degC until the eigenvalue changes sign, then three temperatures inside the
bracket (a quadratic through the bracket's points gives the crossing).  Prints one JSON line.

    python bench/peer_calculix.py --n 20,4,3
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
from valve_data import HEIGHT, LENGTH, T_REF, WIDTH, order_stretch

START = time.perf_counter()
SHEAR_MODULUS, POISSON = 20e3, 0.499


def thermal_strains(T: float) -> tuple[float, float]:
    """(across, along) the director: the eigen-stretch minus one."""
    rho = order_stretch(T) / order_stretch(T_REF)
    return rho**-0.5 - 1.0, rho - 1.0


# C3D20(R) node order: corners (bottom face, then top), mid-edges of the bottom face, of the
# top face, then the vertical ones; offsets in half-element units (i, j, k) in {0, 1, 2}
_CORNERS = [(0, 0, 0), (2, 0, 0), (2, 2, 0), (0, 2, 0), (0, 0, 2), (2, 0, 2), (2, 2, 2), (0, 2, 2)]
_EDGES = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4),
          (0, 4), (1, 5), (2, 6), (3, 7)]


def mesh(nx: int, ny: int, nz: int):
    """Nodes {number: (x, y, z)} and C3D20 connectivity of the quarter beam."""
    offsets = _CORNERS + [tuple((a + b) // 2 for a, b in zip(_CORNERS[p], _CORNERS[q],
                                                              strict=True))
                          for p, q in _EDGES]
    dx, dy, dz = LENGTH / 2 / nx / 2, WIDTH / ny / 2, HEIGHT / 2 / nz / 2
    numbers: dict[tuple[int, int, int], int] = {}
    elements = []
    for ex in range(nx):
        for ey in range(ny):
            for ez in range(nz):
                element = []
                for i, j, k in offsets:
                    key = (2 * ex + i, 2 * ey + j, 2 * ez + k)
                    element.append(numbers.setdefault(key, len(numbers) + 1))
                elements.append(element)
    nodes = {n: (i * dx, j * dy, k * dz) for (i, j, k), n in numbers.items()}
    return nodes, elements


def input_deck(nodes, elements, temperatures: list[float]) -> str:
    E = 2.0 * SHEAR_MODULUS * (1.0 + POISSON)
    lines = ["*HEADING", "LCE microvalve quarter, lce bench peer", "*NODE, NSET=NALL"]
    lines += [f"{n}, {x:.12e}, {y:.12e}, {z:.12e}" for n, (x, y, z) in nodes.items()]
    lines.append("*ELEMENT, TYPE=C3D20R, ELSET=EALL")
    for number, element in enumerate(elements, start=1):
        values = [number, *element]
        lines.append(", ".join(map(str, values[:16])) + ",")
        lines.append(", ".join(map(str, values[16:])))
    coords = np.array(list(nodes.values()))
    numbers = np.array(list(nodes.keys()))
    tolerance = 1e-9 * LENGTH

    def node_set(name, mask):
        lines.append(f"*NSET, NSET={name}")
        chosen = numbers[mask]
        for start in range(0, chosen.size, 12):
            lines.append(", ".join(map(str, chosen[start:start + 12])))

    node_set("CLAMP", np.abs(coords[:, 0]) < tolerance)
    node_set("MIDSPAN", np.abs(coords[:, 0] - LENGTH / 2) < tolerance)
    node_set("MIDHEIGHT", np.abs(coords[:, 2] - HEIGHT / 2) < tolerance)
    lines += ["*BOUNDARY", "CLAMP, 1, 3", "MIDSPAN, 1, 1", "MIDHEIGHT, 3, 3",
              "*MATERIAL, NAME=LCE", "*ELASTIC", f"{E:.6e}, {POISSON}", "*DENSITY", "1.0",
              f"*EXPANSION, TYPE=ORTHO, ZERO={T_REF}"]
    table = np.concatenate([np.arange(T_REF + 0.05, 75.0, 0.05), [75.0, 78.0, 80.0]])
    for T in table:
        across, along = thermal_strains(T)
        a, b = across / (T - T_REF), along / (T - T_REF)
        lines.append(f"{a:.10e}, {a:.10e}, {b:.10e}, {T:.6f}")
    lines += ["*SOLID SECTION, ELSET=EALL, MATERIAL=LCE", "*INITIAL CONDITIONS, TYPE=TEMPERATURE",
              f"NALL, {T_REF}"]
    for T in temperatures:
        lines += ["*STEP, NLGEOM, INC=200", "*STATIC", "0.25, 1.0, 1e-6, 0.25",
                  "*TEMPERATURE", f"NALL, {T:.8f}", "*END STEP",
                  "*STEP, PERTURBATION", "*FREQUENCY, SOLVER=SPOOLES", "1", "*END STEP"]
    return "\n".join(lines) + "\n"


_EIGEN = re.compile(r"^\s*1\s+([-+0-9.Ee]+)\s", re.MULTILINE)


def lowest_eigenvalues(nodes, elements, temperatures: list[float], work: Path) -> list[float]:
    """The lowest eigenvalue of the stressed tangent (on the unit-density mass) at each
    temperature, from one ccx job."""
    (work / "valve.inp").write_text(input_deck(nodes, elements, temperatures))
    done = subprocess.run(["ccx", "-i", "valve"], cwd=work, capture_output=True, text=True)
    dat = (work / "valve.dat").read_text() if (work / "valve.dat").exists() else ""
    blocks = dat.split("E I G E N V A L U E   O U T P U T")[1:]
    values = []
    for block in blocks:
        match = _EIGEN.search(block)
        if match:
            values.append(float(match.group(1)))
    if done.returncode != 0 or len(values) != len(temperatures):
        raise RuntimeError(f"ccx failed ({done.returncode}; {len(values)} eigenvalues of"
                           f" {len(temperatures)}): {done.stdout[-600:]}")
    return values


def main(argv=None) -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--n", default="20,4,3", help="elements along x (half), y, z (half)")
    args = parser.parse_args(argv)
    if shutil.which("ccx") is None:
        raise SystemExit("ccx not on PATH")
    nx, ny, nz = (int(v) for v in args.n.split(","))
    nodes, elements = mesh(nx, ny, nz)
    jobs = 0
    with tempfile.TemporaryDirectory() as folder:
        work = Path(folder)
        march = list(np.arange(T_REF + 4.0, 72.0, 1.0))  # Euler's estimate: 64.6 degC
        values = lowest_eigenvalues(nodes, elements, march, work)
        jobs += 1
        crossing = next(i for i in range(1, len(values)) if values[i] < 0 < values[i - 1])
        T_a, T_b = march[crossing - 1], march[crossing]
        inside = list(np.linspace(T_a, T_b, 5)[1:-1])
        fine = lowest_eigenvalues(nodes, elements, inside, work)
        jobs += 1
        points = sorted(zip([T_a, *inside, T_b],
                            [values[crossing - 1], *fine, values[crossing]], strict=True))
        i = next(k for k in range(1, len(points)) if points[k][1] < 0 < points[k - 1][1])
        near = points[max(0, i - 2):i + 1] if i >= 2 else points[i - 1:i + 2]
        fit = np.polynomial.Polynomial.fit([p[0] for p in near], [p[1] for p in near], 2)
        roots = [r.real for r in fit.roots() if abs(r.imag) < 1e-12
                 and points[i - 1][0] <= r.real <= points[i][0]]
        T_critical = float(roots[0]) if roots else float(
            points[i - 1][0] - points[i - 1][1] * (points[i][0] - points[i - 1][0])
            / (points[i][1] - points[i - 1][1]))
    dofs = 3 * len(nodes)
    print(json.dumps({"T_critical": T_critical, "dofs": dofs, "elements": len(elements),
                      "ccx_jobs": jobs, "static_steps": len(march) + len(inside),
                      "seconds_inside": time.perf_counter() - START}))


if __name__ == "__main__":
    main()
