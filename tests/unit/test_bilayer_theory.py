"""Lamination theory and the finite-strain route of the bilayer: limits and consistency."""

import numpy as np
import pytest

from lce_cli.material.thermo import ThermalLoad
from lce_cli.theory import bilayer_theory as th

T_S, H, E_S, E_F, NU_F = 0.36e-3, 986e-9, 0.24e6, 3.25e9, 0.32


def eigen_stretch(T):
    return ThermalLoad(0.26, 0.5, 80.5, 30.0, T, (1, 0, 0)).eigen_stretch_at(1.0)


def test_rigid_film_limit_is_one_and_a_half_eigenstrain_over_thickness():
    eps = (-0.05, 0.03)
    # membrane stiffness ~370x the plate's; its bending (E_f h^3) still negligible
    k = th.natural_curvature_small_strain(T_S, E_S, H, 10 * E_F, NU_F, *eps)
    assert k[0] == pytest.approx(-1.5 * eps[0] / T_S, rel=5e-3)
    assert k[1] == pytest.approx(-1.5 * eps[1] / T_S, rel=5e-3)
    assert th.inextensible_film_curvature(T_S, eps[0]) == pytest.approx(-1.5 * eps[0] / T_S)


def test_no_film_no_curvature_and_timoshenko_for_equal_layers():
    k = th.natural_curvature_small_strain(T_S, E_S, H, 1e-12, NU_F, -0.01, 0.005)
    assert np.allclose(k, 0.0, atol=1e-9)
    # Timoshenko: two equal layers (same E, nu), mismatch eps: kappa = 3 eps / (2 t_total)
    r = th.laminate_curvatures([(0.0, 1.0, 1.0, 0.3, np.array([-0.01, -0.01])),
                                (1.0, 2.0, 1.0, 0.3, np.zeros(2))])
    assert r["kappa"] == pytest.approx([1.5 * 0.01 / 2.0] * 2, rel=1e-12)


def test_curvature_ratio_follows_eigenstrain_ratio():
    for T in (35.0, 70.0, 80.0):
        eps_par, eps_perp = th.eigen_strains(eigen_stretch(T))
        k = th.natural_curvature_small_strain(T_S, E_S, H, E_F, NU_F, eps_par, eps_perp)
        assert k[0] > 0 > k[1]  # convex toward the film along n, concave across: a saddle
        assert k[1] / k[0] == pytest.approx(eps_perp / eps_par, rel=0.01)
        # within 1 % of the rigid-film limit (the film is ~37x stiffer in membrane)
        assert k[0] == pytest.approx(-1.5 * eps_par / T_S, rel=0.012)


def test_finite_strain_route_tends_to_laminate_at_small_strain():
    G = np.diag([1 - 1e-4, 1 + 5e-5, 1 / ((1 - 1e-4) * (1 + 5e-5))])
    fs = th.natural_curvature_finite_strain(T_S, E_S / 3, H, E_F, NU_F, G)
    ks = th.natural_curvature_small_strain(T_S, E_S, H, E_F, NU_F, -1e-4, 5e-5)
    assert fs["kappa"] == pytest.approx(ks, rel=2e-3)
    assert fs["kappa_mid"] == pytest.approx(ks, rel=2e-3)


def test_finite_strain_lowers_the_curvature_at_70_and_80():
    drops = []
    for T in (70.0, 80.0):
        G = eigen_stretch(T)
        eps = th.eigen_strains(G)
        ks = th.natural_curvature_small_strain(T_S, E_S, H, E_F, NU_F, *eps)
        fs = th.natural_curvature_finite_strain(T_S, E_S / 3, H, E_F, NU_F, G)["kappa"]
        drops.append(1 - fs[0] / ks[0])
    assert 0.03 < drops[0] < 0.07 and 0.08 < drops[1] < 0.13


def test_finite_strain_energy_is_stationary_at_the_solution():
    b = th.FiniteStrainBilayer(T_S, E_S / 3, H, E_F, NU_F, eigen_stretch(70.0))
    sol = b.solve()
    (ax, ay), (kx, ky) = sol["film_stretch"], sol["kappa"]
    base = b.energy(ax, ay, kx, ky)
    for dk in (1e-3 * kx, -1e-3 * kx):
        assert b.energy(ax, ay, kx + dk, ky) > base
