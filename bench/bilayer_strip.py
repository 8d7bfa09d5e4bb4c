"""The bilayer FE strip (wide-plate interior, lce_cli.theory.bilayer_strip) against the
finite-strain cylinder route, with and without the film-bending regularisation.

    python bench/bilayer_strip.py                  # cases/bilayer.yaml, 4 mm strips
    python bench/bilayer_strip.py --length 6mm

Rows: both axes at 35/70/80 degC for film.bending 100 on 0.125 and 0.0625 mm elements, the
80 degC point for film.bending 30 and 300 (the regularisation's cost trend), and film.bending
100 on 0.125 mm with the Plate's own bending term (a free edge at the sliding plane,
``far face free``).  Columns: FE centre and mean curvature of the curved axis (1/m), the
route with the FE's bending modulus and without it, FE/route - 1, FE/bare route - 1, the
route's own regularisation cost, the straight-axis centre curvature, the number of unstable
directions of the tangent (dense inertia), the surface alternation (a wrinkled film > 1), the
wall time of the path to that temperature and the unknowns.
"""

import lce_cli.cli  # noqa: F401 -- the CLI's thread policy (OpenBLAS on one thread), before NumPy

import argparse
import time

from lce_cli.config import load_case
from lce_cli.theory import bilayer_strip as S

TEMPERATURES = (35.0, 70.0, 80.0)


def run(case_file, axis, length, size, bending, far_face="mirror", report=TEMPERATURES):
    side = "geometry.length" if axis == "parallel" else "geometry.width"
    case = load_case(case_file, [f"{side}={length}", f"mesh.element_size={size}",
                                 f"film.bending={bending}"])
    strip = S.strip_plate(case, axis, far_face=far_face)
    rows = []
    try:
        out = S.heat(strip, TEMPERATURES)
    except Exception as error:  # a film that wrinkles may stop Newton: say so
        return [f"| {axis} | – | {size} | {bending} | {far_face} | failed: "
                f"{type(error).__name__}: {str(error)[:80]} |"]
    for T in report:
        v = out[T]
        s, c = v["load_parameter"], strip.curved
        with_bending = strip.cylinder(s)["kappa"][c]
        bare = strip.cylinder(s, regularised=False)["kappa"][c]
        started = time.perf_counter()
        unstable = S.unstable_directions(strip, v["state"], s)
        check = time.perf_counter() - started
        fe = v["curvature_curved"]
        rows.append(
            f"| {axis} | {T:g} | {size} | {bending} | {far_face} | {fe:.5g} | "
            f"{v['curvature_curved_mean']:.5g} | {with_bending:.5g} | {bare:.5g} | "
            f"{fe / with_bending - 1:+.2e} | {fe / bare - 1:+.2e} | "
            f"{with_bending / bare - 1:+.2e} | {v['curvature_straight']:.2g} | {unstable} | "
            f"{v['alternation']:.2f} | {v['seconds']:.1f} (+{check:.1f}) | "
            f"{strip.problem.size} |")
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", default="cases/bilayer.yaml")
    parser.add_argument("--length", default="4mm", help="the strip's curved side")
    args = parser.parse_args()
    print("| axis | T (degC) | element | film.bending | far face | FE centre | FE mean | "
          "route | bare route | FE/route-1 | FE/bare-1 | route cost | straight | unstable | "
          "alt | time (s) (+ inertia) | unknowns |")
    print("|" + "---|" * 17)
    for axis in ("parallel", "perpendicular"):
        for size in ("0.125mm", "0.0625mm"):
            for row in run(args.case, axis, args.length, size, 100):
                print(row, flush=True)
            for bending in (30, 300):
                for row in run(args.case, axis, args.length, size, bending, report=(80.0,)):
                    print(row, flush=True)
        for row in run(args.case, axis, args.length, "0.125mm", 100, far_face="free"):
            print(row, flush=True)


if __name__ == "__main__":
    main()
