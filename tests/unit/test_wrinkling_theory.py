"""Unit tests of the analytic wrinkling routes (lce_cli.theory.wrinkling_theory).

Expected values are computed here from the formulas, independently of the module: the finite-
depth route is checked against a direct 4x4 solve of the stream-function solution
(A + B y) cosh ky + (C + D y) sinh ky written in the surface coordinate, not the base-centred,
cosh-scaled 2x2 form of the module.
"""

import math

import numpy as np
import pytest

from lce_cli.theory import wrinkling_theory as th

E_F, NU_F, E_S, NU_S = 3.25e9, 0.32, 0.24e6, 0.5


def ebar(E, nu):
    return E / (1 - nu**2)


def test_half_space_formulas_and_eq3_identity():
    h = 400e-9
    eps_c = 0.25 * (3 * ebar(E_S, NU_S) / ebar(E_F, NU_F)) ** (2 / 3)
    lam = 2 * math.pi * h * (ebar(E_F, NU_F) / (3 * ebar(E_S, NU_S))) ** (1 / 3)
    assert th.critical_strain_half_space(E_F, NU_F, E_S) == pytest.approx(eps_c, rel=1e-14)
    assert th.wavelength_half_space(h, E_F, NU_F, E_S) == pytest.approx(lam, rel=1e-14)
    assert lam == pytest.approx(39.1e-6, abs=0.05e-6)  # the paper's 40 um at 3.25 GPa
    # eq. 3 both ways: h sqrt(eps/eps_c - 1) = (lambda/pi) sqrt(eps - eps_c) at lambda_c
    for eps in (1.5 * eps_c, 4 * eps_c, 12 * eps_c):
        assert th.amplitude_eq3(h, eps, eps_c) == pytest.approx(
            lam / math.pi * math.sqrt(eps - eps_c), rel=1e-12)
    assert th.amplitude_eq3(h, 0.5 * eps_c, eps_c) == 0.0


def test_paper_inconsistencies():
    h = 400e-9
    # E_f misprint: 32.5 GPa gives 84 um, only 3.25 GPa gives the paper's 40 um
    assert th.wavelength_half_space(h, 32.5e9, NU_F, E_S) == pytest.approx(84.3e-6, abs=0.1e-6)
    assert th.film_modulus_from_wavelength(39.1e-6, h, NU_F, E_S) == pytest.approx(3.25e9,
                                                                                   rel=0.01)
    # eq. 4 as printed lacks the factor 3: 3^(1/3) = 1.442 x too long
    assert th.paper_eq4_wavelength(h, E_F, NU_F, E_S) / th.wavelength_half_space(
        h, E_F, NU_F, E_S) == pytest.approx(3 ** (1 / 3), rel=1e-12)
    # eq. 2 with E where Ebar belongs: Ebar form higher by ((1-nu_s^2)/(1-nu_f^2))^(-2/3)
    ratio = th.critical_strain_half_space(E_F, NU_F, E_S) / th.paper_eq2_critical_strain(E_F, E_S)
    assert ratio == pytest.approx(((1 - NU_S**2) / (1 - NU_F**2)) ** (-2 / 3), rel=1e-12)
    assert 0.12 < ratio - 1 < 0.14


def _direct_stiffness(k, H, mu, interface):
    """sigma_yy / w at the surface y = 0 of a layer -H < y < 0, u = 0 at y = -H, from the
    4x4 system of f = (A + B y) cosh ky + (C + D y) sinh ky (u_x = f' sin, u_y = -k f cos)."""
    def rows(y):
        c, s = math.cosh(k * y), math.sinh(k * y)
        f = [c, y * c, s, y * s]
        f1 = [k * s, c + k * y * s, k * c, s + k * y * c]
        f2 = [k * k * c, 2 * k * s + k * k * y * c, k * k * s, 2 * k * c + k * k * y * s]
        f3 = [k**3 * s, 3 * k * k * c + k**3 * y * s, k**3 * c, 3 * k * k * s + k**3 * y * c]
        return np.array([f, f1, f2, f3])
    base, top = rows(-H), rows(0.0)
    second = top[2] + k * k * top[0] if interface == "shear_free" else top[1]
    matrix = np.array([base[0], base[1], top[0], second])
    coefficients = np.linalg.solve(matrix, [0, 0, -1 / k, 0])  # w = 1
    return mu / k * (top[3] - 3 * k * k * top[1]) @ coefficients


@pytest.mark.parametrize("interface", ["no_slip", "shear_free"])
@pytest.mark.parametrize("kH", [0.3, 1.0, 3.0, 8.0])
def test_substrate_stiffness_matches_direct_solution(interface, kH):
    k, mu = 2 * math.pi / 40e-6, 8e4
    assert th.substrate_stiffness(k, kH / k, mu, interface) == pytest.approx(
        _direct_stiffness(k, kH / k, mu, interface), rel=1e-9)


@pytest.mark.parametrize("interface", ["no_slip", "shear_free", "bonded"])
def test_deep_layer_reproduces_half_space(interface):
    h = 200e-9
    eps_inf = th.critical_strain_half_space(E_F, NU_F, E_S)
    lam_inf = th.wavelength_half_space(h, E_F, NU_F, E_S)
    eps, lam = th.finite_depth_critical_strain(h, 1e4 * h, E_F, NU_F, E_S, interface)
    # the bonded plate carries its O((kh)^2) face-offset correction (0.07 % here)
    tolerance = 1e-3 if interface == "bonded" else 1e-6
    assert eps == pytest.approx(eps_inf, rel=tolerance)
    assert lam == pytest.approx(lam_inf, rel=tolerance)
    assert 2 * 8e4 * 1e3 == pytest.approx(th.substrate_stiffness(1e3, 1.0, 8e4, "no_slip"))


def test_finite_depth_ratios_from_direct_solution():
    """eps_c(H)/eps_c(inf) minimised over k with the direct 4x4 stiffness (independent)."""
    from scipy.optimize import minimize_scalar

    h = 400e-9
    mu = E_S / 3
    eps_inf = th.critical_strain_half_space(E_F, NU_F, E_S)
    k0 = 2 * math.pi / th.wavelength_half_space(h, E_F, NU_F, E_S)
    for interface in ("no_slip", "shear_free"):
        for ratio in (20, 40, 60, 100):
            def eps(x, interface=interface, ratio=ratio):
                k = k0 * math.exp(x)
                K = _direct_stiffness(k, ratio * h, mu, interface)
                return (h * k) ** 2 / 12 + K / (ebar(E_F, NU_F) * h * k * k)
            expected = minimize_scalar(eps, bounds=(-1, 2), method="bounded",
                                       options={"xatol": 1e-10}).fun
            got = th.finite_depth_critical_strain(h, ratio * h, E_F, NU_F, E_S, interface)[0]
            assert got == pytest.approx(expected, rel=1e-8)
            assert got > eps_inf
    # the shear-free layer is softer than the no-slip one; the bonded plate lies between
    for ratio in (20, 40):
        values = {i: th.finite_depth_critical_strain(h, ratio * h, E_F, NU_F, E_S, i)[0]
                  for i in th.ROUTES}
        assert values["shear_free"] < values["bonded"] < values["no_slip"]


@pytest.mark.parametrize("rho", [0.9, 0.97, 1.0, 1.02])
def test_free_in_plane_stretch_closed_forms(rho):
    """Traction-free incompressible neo-Hookean with G = diag(a, b, b): F_e = F G^-1, J_e = 1,
    sigma_xx = sigma_yy (the deviatoric parts equal): plane strain (F33 = 1) gives
    lx = a sqrt(b), generalised plane strain (F33 = b) gives lx = a."""
    for a, b in ((rho, rho**-0.5), (1 + (rho - 1), 1 + 0.3 * (1 - rho))):  # mult., additive-like
        G = np.diag([a, b, b])
        lx, ly = th.free_in_plane_stretch(G, "plane_strain", 8e4)
        assert lx == pytest.approx(a * math.sqrt(b), rel=1e-12)
        assert lx * ly == pytest.approx(a * b * b, rel=1e-12)
        lx, ly = th.free_in_plane_stretch(G, "generalized_plane_strain", 8e4)
        assert lx == pytest.approx(a, rel=1e-12)
    assert th.film_strain_from_stretch(0.99) == pytest.approx(0.01)
