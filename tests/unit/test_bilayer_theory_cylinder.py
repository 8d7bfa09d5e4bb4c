"""The cylinder (wide-plate interior) of the bilayer's finite-strain route and of A-B-D theory:
small-strain limit, no film, a minimum in the free curvature, the film-bending term."""

import numpy as np
import pytest

from lce_cli.forms.membrane import plate_bending_modulus
from lce_cli.material.thermo import ThermalLoad
from lce_cli.theory import bilayer_theory as th

T_S, H, E_S, E_F, NU_F = 0.36e-3, 986e-9, 0.24e6, 3.25e9, 0.32
D_F = plate_bending_modulus(E_F, H, NU_F)
# a small eigen-stretch whose perpendicular drive is first order (the LCE's own eigen-stretch
# has eps_perp ~ -eps_par / 2, which the nu_s = 1/2 Poisson coupling cancels to first order
# in a cylinder curved across the director: that cylinder is a second-order effect)
EPS = (-1e-4, 1e-4)
G_SMALL = np.diag([1 + EPS[0], 1 + EPS[1], 1 / ((1 + EPS[0]) * (1 + EPS[1]))])


def eigen_stretch(T):
    return ThermalLoad(0.26, 0.5, 80.5, 30.0, T, (1, 0, 0)).eigen_stretch_at(1.0)


def abd_cylinder_by_hand(eps, axis, bending=0.0, h=H, E_f=E_F):
    """Independent small-strain cylinder: the A, B, D matrices of laminate_curvatures, D
    augmented by bending [[1, nu], [nu, 1]], unknowns (eps0_x, eps0_y, chi_c) from N = 0,
    M_c = 0 (the eigen-strain loads from a zero-curvature, zero-strain evaluation)."""
    layers = [(0.0, T_S, E_S, 0.5, np.array(eps)), (T_S, T_S + h, E_f, NU_F, np.zeros(2))]
    r = th.laminate_curvatures(layers)
    A, B, D = r["A"], r["B"], r["D"] + bending * np.array([[1, NU_F], [NU_F, 1]])
    Q = th.plane_stress_stiffness(E_S, 0.5)
    n_star = Q @ np.array(eps) * T_S
    m_star = Q @ np.array(eps) * T_S**2 / 2
    c = axis
    K = np.array([[A[0, 0], A[0, 1], B[0, c]], [A[1, 0], A[1, 1], B[1, c]],
                  [B[c, 0], B[c, 1], D[c, c]]])
    return np.linalg.solve(K, [n_star[0], n_star[1], m_star[c]])[2]


@pytest.mark.parametrize("axis", ["parallel", "perpendicular"])
def test_cylinder_tends_to_abd_cylinder_at_small_strain(axis):
    c = th.curved_axis(axis)
    fs = th.cylinder_curvature_finite_strain(T_S, E_S / 3, H, E_F, NU_F, G_SMALL, axis)
    ks = th.cylinder_curvature_small_strain(T_S, E_S, H, E_F, NU_F, *EPS, axis)
    assert fs["kappa"][1 - c] == 0.0 and ks["kappa"][1 - c] == 0.0
    assert fs["kappa"][c] == pytest.approx(ks["kappa"][c], rel=2e-3)
    assert ks["kappa"][c] == pytest.approx(abd_cylinder_by_hand(EPS, c), rel=1e-12)
    # the reaction moment that keeps the other axis straight
    assert fs["moment"] == pytest.approx(ks["moment"], rel=5e-3)
    # the cylinder is not the free plate: a curvature held at zero changes the other
    free = th.natural_curvature_small_strain(T_S, E_S, H, E_F, NU_F, *EPS)
    assert abs(ks["kappa"][c] - free[c]) > 0.05 * abs(free[c])


@pytest.mark.parametrize("axis", ["x", "y"])
def test_single_layer_gives_zero(axis):
    G = eigen_stretch(80.0)
    fs = th.cylinder_curvature_finite_strain(T_S, E_S / 3, 0.0, E_F, NU_F, G, axis)
    assert np.allclose(fs["kappa"], 0.0, atol=1e-9)
    assert fs["film_stretch"] == pytest.approx((G[0, 0], G[1, 1]), rel=1e-10)
    ks = th.cylinder_curvature_small_strain(T_S, E_S, 0.0, E_F, NU_F, *th.eigen_strains(G), axis)
    assert np.allclose(ks["kappa"], 0.0, atol=1e-9)


@pytest.mark.parametrize("axis", ["parallel", "perpendicular"])
@pytest.mark.parametrize("T", [70.0, 80.0])
def test_cylinder_is_a_minimum_in_the_free_curvature(axis, T):
    c = th.curved_axis(axis)
    b = th.FiniteStrainBilayer(T_S, E_S / 3, H, E_F, NU_F, eigen_stretch(T),
                               bending_modulus=100 * D_F)
    sol = b.solve(fixed_curvature={"y" if c == 0 else "x": 0.0})
    same = th.cylinder_curvature_finite_strain(T_S, E_S / 3, H, E_F, NU_F, eigen_stretch(T),
                                               axis, bending_modulus=100 * D_F)
    assert sol["kappa"] == pytest.approx(same["kappa"], rel=1e-12)
    (ax, ay), k = sol["film_stretch"], list(sol["kappa"])
    base = b.energy(ax, ay, *k)
    for factor in (1e-3, -1e-3, 0.05, -0.05):
        bent = list(k)
        bent[c] *= 1 + factor
        assert b.energy(ax, ay, *bent) > base
    # positive definite Hessian in the three free unknowns (a_x, a_y, k_c), scaled units
    y = np.array([ax - 1, ay - 1, k[0] * T_S, k[1] * T_S])
    free = (0, 1, 2 + c)
    hessian = np.empty((3, 3))
    for j, i in enumerate(free):
        step = np.zeros(4)
        step[i] = 1e-6
        hessian[:, j] = (b._gradient(y + step, free=free) - b._gradient(y - step, free=free)) / 2e-6
    assert np.allclose(hessian, hessian.T, rtol=1e-4, atol=1e-6 * np.abs(hessian).max())
    assert np.linalg.eigvalsh(0.5 * (hessian + hessian.T)).min() > 0


@pytest.mark.parametrize("axis", [0, 1])
def test_bending_modulus_lowers_the_curvature_as_abd_predicts(axis):
    """The drop k(D)/k(0) - 1 of the route against A-B-D with D + bending [[1, nu], [nu, 1]].
    The film is made 100x thinner and 100x stiffer (same E_f h): the route's film is a
    membrane on the top surface, A-B-D's a layer of thickness h above it, which shifts the
    drop by ~h/t_s (0.4 % of it with the real film, 0.03 % with the thin one)."""
    bending = 1000 * D_F  # large, for a drop of several per cent
    h, E = H / 100, E_F * 100
    k0 = th.cylinder_curvature_finite_strain(T_S, E_S / 3, h, E, NU_F, G_SMALL, axis)
    k1 = th.cylinder_curvature_finite_strain(T_S, E_S / 3, h, E, NU_F, G_SMALL, axis,
                                             bending_modulus=bending)
    drop = 1 - k1["kappa"][axis] / k0["kappa"][axis]
    expected = 1 - (abd_cylinder_by_hand(EPS, axis, bending, h, E)
                    / abd_cylinder_by_hand(EPS, axis, 0.0, h, E))
    assert 0.03 < expected < 0.1
    assert drop == pytest.approx(expected, rel=1e-3)
    ks = th.cylinder_curvature_small_strain(T_S, E_S, H, E_F, NU_F, *EPS, axis,
                                            bending_modulus=bending)
    assert ks["kappa"][axis] == pytest.approx(abd_cylinder_by_hand(EPS, axis, bending),
                                              rel=1e-12)
    # the default 0 changes nothing; the free plate with a bending term is still stationary
    b = th.FiniteStrainBilayer(T_S, E_S / 3, H, E_F, NU_F, G_SMALL)
    assert b.bending_modulus == 0.0
    free = th.FiniteStrainBilayer(T_S, E_S / 3, H, E_F, NU_F, G_SMALL,
                                  bending_modulus=bending).solve()
    assert "moment" not in free
    assert abs(free["kappa"][0]) < abs(b.solve()["kappa"][0])


def test_cylinder_across_the_director_is_a_second_order_effect():
    """The LCE's eigen-stretch: held straight along the director by the film, the
    incompressible LCE's Poisson contraction cancels its transverse eigen-strain to first
    order, so the cylinder curved across the director is ~1 % of the free plate's k_perp
    (finite strain; A-B-D, first order only, is far off)."""
    for T in (35.0, 80.0):
        G = eigen_stretch(T)
        eps = th.eigen_strains(G)
        free = th.natural_curvature_finite_strain(T_S, E_S / 3, H, E_F, NU_F, G)["kappa"]
        across = th.cylinder_curvature_finite_strain(T_S, E_S / 3, H, E_F, NU_F, G, "y")
        along = th.cylinder_curvature_finite_strain(T_S, E_S / 3, H, E_F, NU_F, G, "x")
        assert 0 < across["kappa"][1] / free[1] < 0.02
        assert 0.7 < along["kappa"][0] / free[0] < 0.8
        small = th.cylinder_curvature_small_strain(T_S, E_S, H, E_F, NU_F, *eps, "y")
        assert abs(small["kappa"][1]) > 1.5 * abs(across["kappa"][1])
