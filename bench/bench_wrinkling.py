"""Wrinkling scene: cost and accuracy of its pieces, and the study behind the default mesh.

Prints (``python bench/bench_wrinkling.py [--quick]``):

1. mesh convergence of eps_c of a one-wavelength cell at the analytic wavelength, varying one
   count at a time from the default (elements per wavelength, film elements, substrate
   elements, first substrate element height): error against the half-space value, dofs and
   seconds per point (one critical strain = two linearised-buckling solves);
2. the wavenumber search (number of cells, seconds) and its eps_c / lambda against analytic;
3. thickness sweep h = 100..400 nm: eps_c, wavelength, T_onset (FE against analytic);
4. H/h = 20..100: FE eps_c against the no-slip, shear-free and bonded plate routes;
5. one full default run (``lce run``): wall time and stage seconds.
"""

from __future__ import annotations

import lce_cli.cli  # noqa: F401 -- the CLI's thread policy (OpenBLAS on one thread), before NumPy

import math
import sys
import tempfile
import time

from lce_cli.config import load_case
from lce_cli.scenes import wrinkling as W
from lce_cli.theory import wrinkling_theory as th


def geometry(overrides=()):
    case = load_case({"scene": "wrinkling"}, list(overrides))
    return case, W.Geometry(case), W.divisions(case)


def mesh_study(quick: bool) -> None:
    case, g, counts = geometry()
    eps = th.critical_strain_half_space(case.film.E, case.film.nu, case.lce.E)
    lam = th.wavelength_half_space(g.h, case.film.E, case.film.nu, case.lce.E)
    print("1. mesh convergence at lambda_c (default", counts, ")")
    print(f"   {'change':28s} {'dofs':>6s} {'eps_c/analytic-1':>17s} {'s/point':>8s}")
    variants = [{}, {"x": 8}, {"x": 12}, {"x": 24}, {"x": 32}, {"film": 2},
                {"substrate": 6}, {"substrate": 16}, {"first": 1.0}, {"first": 4.0}]
    if quick:
        variants = variants[:4]
    for change in variants:
        started = time.perf_counter()
        cell = W.Cell(g, lam, 1, {**counts, **change})
        result = W.critical_strain_of_cell(cell)
        seconds = time.perf_counter() - started
        print(f"   {str(change) or 'default':28s} {result['dofs']:6d} "
              f"{result['strain_critical'] / eps - 1:+17.5f} {seconds:8.2f}")


def search_line(overrides=()):
    case, g, counts = geometry(overrides)
    started = time.perf_counter()
    search = W.search_wavelength(g, counts)
    return case, g, search, time.perf_counter() - started


def search_study() -> None:
    case, g, search, seconds = search_line()
    eps = th.critical_strain_half_space(case.film.E, case.film.nu, case.lce.E)
    lam = th.wavelength_half_space(g.h, case.film.E, case.film.nu, case.lce.E)
    print(f"2. wavenumber search: {len(search['evaluations'])} cells, {seconds:.2f} s "
          f"({seconds / len(search['evaluations']):.2f} s/cell); eps_c/analytic = "
          f"{search['strain_critical'] / eps:.5f}, lambda/analytic = "
          f"{search['wavelength'] / lam:.5f}")


def thickness_study() -> None:
    print("3. thickness sweep (plane strain, H/h = 100)")
    print(f"   {'h nm':>5s} {'eps_c FE':>10s} {'analytic':>10s} {'lambda FE um':>13s} "
          f"{'analytic':>9s} {'T_onset FE':>10s} {'analytic':>9s}")
    for h in (100, 200, 300, 400):
        case, g, search, _ = search_line([f"film.thickness={h} nm"])
        eps = th.critical_strain_half_space(case.film.E, case.film.nu, case.lce.E)
        lam = th.wavelength_half_space(g.h, case.film.E, case.film.nu, case.lce.E)
        T_fe = g.load.temperature_at(search["s_critical"])
        T_an = g.load.temperature_at(g.load_parameter_at_strain(eps))
        print(f"   {h:5d} {search['strain_critical']:10.4e} {eps:10.4e} "
              f"{search['wavelength'] * 1e6:13.3f} {lam * 1e6:9.3f} {T_fe:10.3f} {T_an:9.3f}")


def ratio_study() -> None:
    print("4. H/h study (h = 400 nm): eps_c / eps_c(inf)")
    print(f"   {'H/h':>5s} {'FE':>8s} {'no-slip':>8s} {'shear-free':>10s} {'bonded':>8s} "
          f"{'FE/no-slip':>10s} {'FE/bonded':>9s}")
    for ratio in (20, 40, 60, 80, 100):
        case, g, search, _ = search_line([f"substrate.ratio={ratio}"])
        eps_inf = th.critical_strain_half_space(case.film.E, case.film.nu, case.lce.E)
        r = {i: th.finite_depth_critical_strain(g.h, g.H, case.film.E, case.film.nu,
                                                case.lce.E, i)[0] for i in th.ROUTES}
        fe = search["strain_critical"]
        print(f"   {ratio:5d} {fe / eps_inf:8.4f} {r['no_slip'] / eps_inf:8.4f} "
              f"{r['shear_free'] / eps_inf:10.4f} {r['bonded'] / eps_inf:8.4f} "
              f"{fe / r['no_slip']:10.4f} {fe / r['bonded']:9.4f}")


def full_run() -> None:
    from lce_cli import run_case

    with tempfile.TemporaryDirectory() as out:
        started = time.perf_counter()
        summary = run_case({"scene": "wrinkling"}, out=out,
                           overrides=["output.plots=false", "output.xdmf=false"])
        wall = time.perf_counter() - started
    q = summary["quantities"]
    print(f"5. default run: {wall:.2f} s wall, {summary['mesh']['dofs']} dofs; stages "
          f"{ {k: round(v, 2) for k, v in summary['stage_seconds'].items()} }; "
          f"amplitude_final/eq3 = {q['amplitude_final'] / q['amplitude_eq3_final']:.4f}")


if __name__ == "__main__":
    quick = "--quick" in sys.argv
    mesh_study(quick)
    search_study()
    if not quick:
        thickness_study()
        ratio_study()
    full_run()
    del math
