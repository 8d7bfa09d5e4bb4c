"""Analytic routes for the wrinkling scene (paper Fig. 5): pure functions, no meshes.

Plane-strain moduli Ebar = E / (1 - nu^2) throughout.

Half-space substrate (Chen & Hutchinson 2004; Huang, Hong & Suo 2005), film thickness h:

    eps_c = 1/4 (3 Ebar_s / Ebar_f)^(2/3),   lambda_c = 2 pi h (Ebar_f / (3 Ebar_s))^(1/3),
    A = h sqrt(eps / eps_c - 1) = (lambda_c / pi) sqrt(eps - eps_c)      (paper eq. 3)

The paper prints eq. 2 with E instead of Ebar (``paper_eq2_critical_strain``: 13 % low for
nu_f = 0.32, nu_s = 0.5) and eq. 4 without the factor 3 (``paper_eq4_wavelength``: 3^(1/3) =
1.44 x too long).

Finite substrate (``finite_depth_critical_strain``): an incompressible linear layer of shear
modulus mu and depth H on a rigid base (u = 0), loaded at its surface by a film deflection
w cos kx.  Stream function psi = f(y) sin kx, u_x = psi_,y, u_y = -psi_,x, biharmonic, so with
eta = y + H the height above the base

    f = (A + B eta) cosh k eta + (C + D eta) sinh k eta.

The base (f = f' = 0 at eta = 0) gives A = 0, C = -B/k:
f = B (eta cosh k eta - sinh(k eta)/k) + D eta sinh k eta.  At the surface eta = H:
u_y = w (f(H) = -w/k) and either

* ``shear_free``: sigma_xy = mu (f'' + k^2 f) = 0, or
* ``no_slip``: u_x = f'(H) = 0 (a film inextensible in its plane: its membrane stiffness is
  ~ E_f h / (mu lambda) ~ 1e3 times the substrate's, so a bonded film is close to this).

The pressure follows from x-equilibrium, p = -(mu/k)(f''' - k^2 f') cos kx, and the surface
normal stress sigma_yy = (mu/k)(f''' - 3 k^2 f') cos kx = K_s(k) w cos kx (the traction
that holds the surface at w; the film feels -K_s w) defines the substrate's stiffness K_s
(2 mu k for a half space with either condition: the two decouple at nu = 1/2).  The film
is a plate under the membrane force N = Ebar_f h eps:

    D k^4 - N k^2 + K_s(k) = 0,  D = Ebar_f h^3 / 12
    ->  eps(k) = (h k)^2 / 12 + K_s / (Ebar_f h k^2),

minimised over k.  Everything is divided by cosh(kH) so large kH neither overflows nor loses
the ratio (H -> infinity reproduces the half-space result).

Free in-plane stretch of the substrate (``free_in_plane_stretch``): the traction-free
(sigma_xx = sigma_yy = 0) stretch of the incompressible neo-Hookean LCE with eigen-stretch G,
solved from the material law itself.  With F33 = 1 (plane strain) and the multiplicative G =
diag(rho, rho^-1/2, rho^-1/2) it is rho^(3/4), not rho = r(T)/r(T_ref); with F33 = G33
(generalised plane strain) it is G_xx = rho.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize_scalar, root

INTERFACES = ("no_slip", "shear_free")
ROUTES = INTERFACES + ("bonded",)


# ----------------------------------------------------------------------------- half space
def plane_strain_modulus(E: float, nu: float) -> float:
    """Ebar = E / (1 - nu^2)."""
    return E / (1.0 - nu**2)


def critical_strain_half_space(E_f: float, nu_f: float, E_s: float, nu_s: float = 0.5) -> float:
    """eps_c = 1/4 (3 Ebar_s / Ebar_f)^(2/3)."""
    ratio = plane_strain_modulus(E_s, nu_s) / plane_strain_modulus(E_f, nu_f)
    return 0.25 * (3.0 * ratio) ** (2.0 / 3.0)


def wavelength_half_space(h: float, E_f: float, nu_f: float, E_s: float,
                          nu_s: float = 0.5) -> float:
    """lambda_c = 2 pi h (Ebar_f / (3 Ebar_s))^(1/3)."""
    ratio = plane_strain_modulus(E_f, nu_f) / plane_strain_modulus(E_s, nu_s)
    return 2.0 * math.pi * h * (ratio / 3.0) ** (1.0 / 3.0)


def amplitude_eq3(h: float, strain, strain_critical: float):
    """Paper eq. 3, A = h sqrt(eps/eps_c - 1) (0 below eps_c); array-friendly."""
    strain = np.asarray(strain, dtype=float)
    value = h * np.sqrt(np.clip(strain / strain_critical - 1.0, 0.0, None))
    return value if value.ndim else float(value)


def paper_eq2_critical_strain(E_f: float, E_s: float) -> float:
    """Eq. 2 as printed, with E where Ebar belongs."""
    return 0.25 * (3.0 * E_s / E_f) ** (2.0 / 3.0)


def paper_eq4_wavelength(h: float, E_f: float, nu_f: float, E_s: float, nu_s: float = 0.5) -> float:
    """Eq. 4 as printed: 2 pi h (Ebar_f / Ebar_s)^(1/3), the factor 3 missing."""
    ratio = plane_strain_modulus(E_f, nu_f) / plane_strain_modulus(E_s, nu_s)
    return 2.0 * math.pi * h * ratio ** (1.0 / 3.0)


def film_modulus_from_wavelength(wavelength: float, h: float, nu_f: float, E_s: float,
                                 nu_s: float = 0.5) -> float:
    """Invert lambda_c for E_f (the metrology use of eq. 4, with the factor 3)."""
    Ebar_f = 3.0 * plane_strain_modulus(E_s, nu_s) * (wavelength / (2.0 * math.pi * h)) ** 3
    return Ebar_f * (1.0 - nu_f**2)


# ----------------------------------------------------------------------------- finite depth
def substrate_response(k: float, H: float, mu: float) -> np.ndarray:
    """2x2 surface response of the incompressible layer on a rigid base: the traction
    amplitudes (S_yy, S_xy) [sigma_yy = S_yy cos kx, sigma_xy = S_xy sin kx] for the surface
    displacement amplitudes (w, U) [u_y = w cos kx, u_x = U sin kx] (module docstring)."""
    e = H
    t = math.tanh(k * e)  # sinh/cosh at the surface; everything is divided by cosh(k e)
    # f = B g1 + D g2, g1 = eta cosh - sinh/k, g2 = eta sinh, and derivatives at eta = H
    g1 = [e - t / k, k * e * t, k * t + k**2 * e, 2 * k**2 + k**3 * e * t]
    g2 = [e * t, t + k * e, 2 * k + k**2 * e * t, 3 * k**2 * t + k**3 * e]
    matrix = np.array([[g1[0], g2[0]], [g1[1], g2[1]]])  # f(H) = -w/k, f'(H) = U
    response = np.empty((2, 2))
    for column, rhs in enumerate(([-1.0 / k, 0.0], [0.0, 1.0])):
        B, D = np.linalg.solve(matrix, rhs)
        f = [B * g1[i] + D * g2[i] for i in range(4)]
        response[0, column] = mu / k * (f[3] - 3 * k**2 * f[1])
        response[1, column] = mu * (f[2] + k**2 * f[0])
    return response


def substrate_stiffness(k: float, H: float, mu: float, interface: str = "no_slip") -> float:
    """K_s(k): surface normal stiffness (per unit area, per unit deflection) of an
    incompressible layer of depth H on a rigid base with a no-slip (u_x = 0) or a
    shear-free surface (module docstring)."""
    if interface not in INTERFACES:
        raise ValueError(f"interface must be one of {INTERFACES}, got {interface!r}")
    a = substrate_response(k, H, mu)
    if interface == "no_slip":
        return float(a[0, 0])
    return float(a[0, 0] - a[0, 1] * a[1, 0] / a[1, 1])


def bonded_plate_strain(k: float, h: float, H: float, E_f: float, nu_f: float,
                        mu_s: float) -> float:
    """eps(k) of a Kirchhoff plate bonded by its lower face to the layer: the face moves by
    u_m + (h/2) w_x (u_m the mid-plane displacement, resisted by the membrane stiffness
    Ebar_f h), and the interface shear acts on the plate with the lever arm h/2:

        Ebar_f h k^2 U_m = -S_xy,     (D k^4 - N k^2) w = -S_yy + (h/2) k S_xy,

    with (S_yy, S_xy) = response (w, U_m - (h/2) k w).  The no-slip route is its limit of an
    inextensible plate of vanishing lever arm (at fixed bending stiffness)."""
    Ebar_f = plane_strain_modulus(E_f, nu_f)
    if math.isfinite(H):
        a = substrate_response(k, H, mu_s)
    else:
        a = np.diag([2 * mu_s * k, 2 * mu_s * k])
    offset = 0.5 * h * k
    U_m = -(a[1, 0] - a[1, 1] * offset) / (Ebar_f * h * k**2 + a[1, 1])
    U = U_m - offset
    S_yy, S_xy = a[0, 0] + a[0, 1] * U, a[1, 0] + a[1, 1] * U
    N = (Ebar_f * h**3 / 12.0 * k**4 + S_yy - offset * S_xy) / k**2
    return N / (Ebar_f * h)


def critical_strain_at_wavenumber(k: float, h: float, H: float, E_f: float, nu_f: float,
                                  mu_s: float, interface: str = "no_slip") -> float:
    """eps(k) = (h k)^2 / 12 + K_s(k) / (Ebar_f h k^2) (``no_slip``, ``shear_free``; H = inf is
    the half space), or the bonded plate (``bonded``, :func:`bonded_plate_strain`)."""
    if interface == "bonded":
        return bonded_plate_strain(k, h, H, E_f, nu_f, mu_s)
    Ebar_f = plane_strain_modulus(E_f, nu_f)
    K_s = 2.0 * mu_s * k if math.isinf(H) else substrate_stiffness(k, H, mu_s, interface)
    return (h * k) ** 2 / 12.0 + K_s / (Ebar_f * h * k**2)


def finite_depth_critical_strain(h: float, H: float, E_f: float, nu_f: float, E_s: float,
                                 interface: str = "no_slip") -> tuple[float, float]:
    """(eps_c, lambda_c) of a plate on an incompressible layer of depth H on a rigid base,
    minimised over the wavenumber (bounded Brent on log k around the half-space value);
    ``interface``: no_slip, shear_free or bonded."""
    if interface not in ROUTES:
        raise ValueError(f"interface must be one of {ROUTES}, got {interface!r}")
    mu_s = E_s / 3.0
    k0 = 2.0 * math.pi / wavelength_half_space(h, E_f, nu_f, E_s, 0.5)

    def eps(log_k):
        return critical_strain_at_wavenumber(k0 * math.exp(log_k), h, H, E_f, nu_f, mu_s,
                                             interface)

    best = minimize_scalar(eps, bounds=(-1.5, 2.5), method="bounded",
                           options={"xatol": 1e-9})
    k = k0 * math.exp(best.x)
    return float(best.fun), 2.0 * math.pi / k


# ----------------------------------------------------------------------------- substrate
def free_in_plane_stretch(eigen_stretch, kinematics: str = "plane_strain",
                          shear_modulus: float = 1.0) -> tuple[float, float]:
    """(lambda_x, lambda_y): the traction-free in-plane stretch of the incompressible
    neo-Hookean substrate with eigen-stretch G (3x3, diagonal in x, y, z), F33 = 1
    (``plane_strain``) or F33 = G33 (``generalized_plane_strain``).

    Root-find of sigma_xx = sigma_yy = 0 and J_e = 1 on the material law of the FE model
    (:func:`lce_cli.material.neo_hookean.mixed_neo_hookean`), unknowns lambda_x, lambda_y, p.
    """
    from lce_cli.material.neo_hookean import mixed_neo_hookean

    G = np.asarray(eigen_stretch, dtype=float)
    if kinematics == "plane_strain":
        F33 = 1.0
    elif kinematics == "generalized_plane_strain":
        F33 = G[2, 2]
    else:
        raise ValueError(f"kinematics must be plane_strain or generalized_plane_strain, "
                         f"got {kinematics!r}")
    G_inv = np.linalg.inv(G)[:, :, None]
    det_G = np.array([np.linalg.det(G)])
    mu = np.array([shear_modulus])

    def equations(x):
        lx, ly, p = x
        F = np.diag([lx, ly, F33])[:, :, None]
        resp = mixed_neo_hookean(F, G_inv, det_G, np.array([p * shear_modulus]), mu,
                                 np.zeros(1), with_tangent=False)
        return [resp.stress[0, 0, 0] / shear_modulus, resp.stress[1, 1, 0] / shear_modulus,
                resp.constraint[0]]

    guess = [G[0, 0], G[1, 1] * G[2, 2] / F33, 0.0]
    solution = root(equations, guess, tol=1e-14)
    if np.max(np.abs(equations(solution.x))) > 1e-12:
        raise RuntimeError(f"free_in_plane_stretch did not converge: {solution.message}")
    return float(solution.x[0]), float(solution.x[1])


def film_strain_from_stretch(stretch_x: float) -> float:
    """Compressive engineering strain imposed on the film by the substrate, 1 - lambda_x."""
    return 1.0 - stretch_x
