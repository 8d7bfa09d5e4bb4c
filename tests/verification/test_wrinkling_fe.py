"""Verification of the wrinkling FE model against the analytic routes.

Expected values are computed here from the formulas: the half-space eps_c and lambda_c, and the
finite-depth plate routes (the module's routes are themselves unit-tested against a direct
solution in tests/unit/test_wrinkling_theory.py).
"""

import math

import numpy as np
import pytest

from lce_cli.config import load_case
from lce_cli.scenes import wrinkling as W
from lce_cli.theory import wrinkling_theory as th


def ebar(E, nu):
    return E / (1 - nu**2)


def half_space(h, E_f=3.25e9, nu_f=0.32, E_s=0.24e6):
    eps = 0.25 * (3 * ebar(E_s, 0.5) / ebar(E_f, nu_f)) ** (2 / 3)
    lam = 2 * math.pi * h * (ebar(E_f, nu_f) / (3 * ebar(E_s, 0.5))) ** (1 / 3)
    return eps, lam


def _geometry(overrides=()):
    case = load_case({"scene": "wrinkling"}, list(overrides))
    return case, W.Geometry(case), W.divisions(case)


def test_flat_state_is_an_equilibrium_of_the_periodic_cell():
    """The column's x-invariant state, mapped onto the cell, has zero periodic residual."""
    from lce_cli.solver.newton import newton

    case, geometry, counts = _geometry()
    cell = W.Cell(geometry, 40e-6, 1, counts)
    s = 0.3
    state = newton(cell.path, cell.path.initial_state(), s, rtol=1e-13, atol=0).state
    full = cell.cell_full_state(state, s)
    periodic = cell.periodic
    residual = periodic.reduce(periodic.assembler.residual(full, periodic.fields(s)))
    scale = np.abs(periodic.reduce(periodic.assembler.residual(
        periodic.full_state(np.zeros(periodic.size), s), periodic.fields(s)))).max()
    assert np.abs(residual).max() < 1e-9 * scale
    # the substrate is stress free and the film strain is 1 - rho^(3/4) (plane strain)
    rho = geometry.load.order_stretch_at(s) / geometry.load.r_reference
    assert geometry.film_strain(s) == pytest.approx(1 - rho**0.75, rel=1e-10)


def test_critical_strain_and_wavelength_at_H_100():
    case, geometry, counts = _geometry()
    eps, lam = half_space(case.film.thickness)
    search = W.search_wavelength(geometry, counts)
    assert search["strain_critical"] == pytest.approx(eps, rel=0.01)
    assert search["wavelength"] == pytest.approx(lam, rel=0.01)
    assert len(search["evaluations"]) <= 7


def test_wide_cell_buckles_at_the_same_strain_and_wavelength():
    """Domain independence: a 3-wavelength cell admits W/1, W/2, W/3, ...; its lowest mode
    is the third harmonic with the single cell's critical strain."""
    case, geometry, counts = _geometry()
    lam = half_space(case.film.thickness)[1]
    single = W.critical_strain_of_cell(W.Cell(geometry, lam, 1, counts))
    wide_cell = W.Cell(geometry, 3 * lam, 3, counts)
    wide = W.critical_strain_of_cell(wide_cell)
    assert wide["strain_critical"] == pytest.approx(single["strain_critical"], rel=1e-6)
    mode = wide_cell.expand(wide_cell.periodic, wide["mode"])
    assert wide_cell.dominant_wavelength(mode) == pytest.approx(lam, rel=1e-9)


def _ratio_check(ratio):
    case, geometry, counts = _geometry([f"substrate.ratio={ratio}"])
    h, H = case.film.thickness, ratio * case.film.thickness
    fe = W.search_wavelength(geometry, counts)["strain_critical"]
    routes = {i: th.finite_depth_critical_strain(h, H, 3.25e9, 0.32, 0.24e6, i)[0]
              for i in th.ROUTES}
    # the bonded plate (face offset, membrane compliance): within 1 %
    assert fe == pytest.approx(routes["bonded"], rel=0.01)
    # the no-slip route: within 1.5 % (the converged FE sits 1.3 % below it at H/h = 20)
    assert fe == pytest.approx(routes["no_slip"], rel=0.015)
    if ratio <= 40:  # the routes still differ: the bonded FE film lies between them
        assert routes["shear_free"] < fe < routes["no_slip"] * 1.001
    return fe, routes


def test_finite_substrate_at_H_20():
    _ratio_check(20)


@pytest.mark.slow
@pytest.mark.parametrize("ratio", [40, 60, 80, 100])
def test_finite_substrate_table(ratio):
    _ratio_check(ratio)


@pytest.mark.slow
def test_critical_strain_independent_of_thickness():
    """Everything scales with h: eps_c is the same and lambda proportional to h."""
    for h in ("100 nm", "200 nm", "300 nm"):
        case, geometry, counts = _geometry([f"film.thickness={h}"])
        eps, lam = half_space(case.film.thickness)
        search = W.search_wavelength(geometry, counts)
        assert search["strain_critical"] == pytest.approx(eps, rel=0.01)
        assert search["wavelength"] == pytest.approx(lam, rel=0.01)


@pytest.mark.slow
def test_mesh_convergence_of_the_critical_strain():
    """eps_c of a cell at the analytic wavelength converges toward the half-space value as
    the elements per wavelength double (the film bending is what the x-mesh resolves)."""
    case, geometry, counts = _geometry()
    eps, lam = half_space(case.film.thickness)
    errors = []
    for nx in (8, 16, 32):
        cell = W.Cell(geometry, lam, 1, {**counts, "x": nx})
        errors.append(W.critical_strain_of_cell(cell)["strain_critical"] / eps - 1)
    assert errors[0] > errors[1] > errors[2] > -1e-3
    assert errors[1] / errors[2] > 4  # better than second order
