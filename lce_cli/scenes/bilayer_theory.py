"""Natural curvatures of the LCE/film bilayer: lamination theory and a finite-strain route.

Pure functions (no FE, no YAML).  Sign convention used everywhere in the bilayer scene: the
film is on the top face (+z); a curvature is positive when the plate is convex toward the film
(centre higher than the edges, kappa = -d^2 w / dX^2 for small slopes).  ``parallel`` is along
the director (x), ``perpendicular`` across it (y).

Eigen-strains
-------------
Heating from T_ref to T contracts the LCE along the director and stretches it across:
G = diag(rho, rho^-1/2, rho^-1/2), rho = r(T)/r(T_ref) (multiplicative convention), i.e. the
engineering eigen-strains eps_par = rho - 1 (< 0) and eps_perp = rho^-1/2 - 1 (> 0).

Small strain: A-B-D lamination theory
-------------------------------------
Two plane-stress layers, LCE (0 <= z <= t_s, E_s, nu_s = 0.5, eigen-strain eps*) and film
(t_s <= z <= t_s + h, E_f, nu_f, no eigen-strain).  With the in-plane strain
eps(z) = eps0 + z chi (chi = -w_,aa the curvature vector, positive convex toward +z) and
sigma = Q_k (eps(z) - eps*_k) in layer k, the free plate has zero resultants

    N = A eps0 + B chi - N* = 0,   M = B eps0 + D chi - M* = 0,
    (A, B, D) = sum_k Q_k (z_k+1 - z_k, (z_k+1^2 - z_k^2)/2, (z_k+1^3 - z_k^3)/3),
    (N*, M*) = sum_k Q_k eps*_k ((z_k+1 - z_k), (z_k+1^2 - z_k^2)/2),

a 6x6 linear system (x, y components; no shear or twist for an orthotropic eigen-strain
aligned with the axes).  Inextensible-film limit (E_f h >> E_s t_s, here ~37x): the film plane
cannot stretch, eps0 + t_s chi = 0, and M about the film gives Q (chi t^3/3 - eps* t^2/2) = 0,
so chi = -1.5 eps*/t_s component by component, whatever Q: kappa_perp/kappa_par =
eps_perp/eps_par, the eigen-strain ratio (-0.50 at 35 degC, -0.54 at 70, -0.60 at 80).  With
the finite film stiffness the curvature is ~1 % below this limit.

Finite strain: uniform curvature, through-thickness 1D equilibrium
------------------------------------------------------------------
A patch of plate small enough that its mid-plane need not stretch (the natural state) takes a
uniform curvature.  Kinematics (exact for uniform principal curvatures k_x, k_y of the
deformed top surface, which is the film): a layer whose current distance below the top surface
is d has in-plane stretches lambda_a(d) = a_a (1 - k_a d) (a_a the stretches of the top
surface), and the incompressible LCE has det F = det G, so d(zeta) (zeta = t_s - Z the
reference depth) follows from

    dd/dzeta = det G / (a_x a_y (1 - k_x d)(1 - k_y d)),  i.e.
    d - (k_x + k_y) d^2/2 + k_x k_y d^3/3 = det G zeta / (a_x a_y),

which is Rivlin's exact family of incompressible bending deformations (the through-thickness
stress is the Lagrange pressure of the constraint, so no plane-stress assumption is made).  The
energy per reference area

    W(a_x, a_y, k_x, k_y) = int_0^t_s det G Psi_LCE(F G^-1) dzeta + h Psi_film(a_x, a_y)

(Psi_LCE the incompressible neo-Hookean of the FE model, Psi_film the plane-stress
Saint-Venant-Kirchhoff membrane of :mod:`lce_cli.forms.membrane`) is made stationary in its
four unknowns (Gauss-Legendre in zeta; the exact gradient by the complex step; Powell's hybrid
method from the A-B-D solution).  At small strain it reproduces A-B-D (tested); at 70-80 degC the
eigen-strains are 10-21 % and it is several per cent below A-B-D.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import root

# ---------------------------------------------------------------------------- eigen-strains


def eigen_strains(G: np.ndarray) -> tuple[float, float]:
    """Engineering eigen-strains (parallel, perpendicular) = (G_xx - 1, G_yy - 1)."""
    G = np.asarray(G, dtype=float)
    return float(G[0, 0] - 1.0), float(G[1, 1] - 1.0)


def plane_stress_stiffness(E: float, nu: float) -> np.ndarray:
    """Q = E/(1 - nu^2) [[1, nu], [nu, 1]] (normal components only)."""
    return E / (1.0 - nu**2) * np.array([[1.0, nu], [nu, 1.0]])


# ---------------------------------------------------------------------------- A-B-D


def laminate_curvatures(layers: list[tuple[float, float, float, np.ndarray]]) -> dict:
    """Free warping of a laminate of plane-stress layers (small strain).

    ``layers``: (z_bottom, z_top, E, nu, eigen_strain[2]) tuples, any order (a layer is
    ``(z0, z1, E, nu, eps_star)``; the tuple has five entries).  Returns ``eps0`` (strain of
    the plane z = 0), ``kappa`` (x, y; positive convex toward +z) and the A, B, D matrices.
    """
    A = np.zeros((2, 2))
    B = np.zeros((2, 2))
    D = np.zeros((2, 2))
    N_star = np.zeros(2)
    M_star = np.zeros(2)
    for z0, z1, E, nu, eps_star in layers:
        Q = plane_stress_stiffness(E, nu)
        eps_star = np.asarray(eps_star, dtype=float)
        A += Q * (z1 - z0)
        B += Q * (z1**2 - z0**2) / 2.0
        D += Q * (z1**3 - z0**3) / 3.0
        N_star += Q @ eps_star * (z1 - z0)
        M_star += Q @ eps_star * (z1**2 - z0**2) / 2.0
    system = np.block([[A, B], [B, D]])
    solution = np.linalg.solve(system, np.concatenate([N_star, M_star]))
    # chi = d eps / dz; convex toward +z means the top fibres are longer: kappa = chi
    return {"eps0": solution[:2], "kappa": solution[2:], "A": A, "B": B, "D": D}


def natural_curvature_small_strain(t_s: float, E_s: float, h: float, E_f: float,
                                   nu_f: float, eps_par: float, eps_perp: float,
                                   nu_s: float = 0.5) -> tuple[float, float]:
    """(kappa_par, kappa_perp) of the A-B-D laminate LCE (bottom) + film (top), 1/m."""
    result = laminate_curvatures([
        (0.0, t_s, E_s, nu_s, np.array([eps_par, eps_perp])),
        (t_s, t_s + h, E_f, nu_f, np.zeros(2)),
    ])
    return float(result["kappa"][0]), float(result["kappa"][1])


def inextensible_film_curvature(t_s: float, eps_star: float) -> float:
    """The rigid-film limit kappa = -1.5 eps*/t_s (positive, convex toward the film, when the
    LCE contracts: eps* < 0)."""
    return -1.5 * eps_star / t_s


# ---------------------------------------------------------------------------- finite strain


def _depth(zeta: np.ndarray, c: float, kx: float, ky: float) -> np.ndarray:
    """Current depth d below the top surface of the layer at reference depth zeta: the root
    of d - (kx + ky) d^2/2 + kx ky d^3/3 = c zeta nearest c zeta (Newton, vectorised)."""
    target = c * zeta
    d = np.array(target, dtype=complex if np.iscomplexobj(target) or np.iscomplexobj(kx)
                 or np.iscomplexobj(ky) else float)
    for _ in range(60):
        f = d - 0.5 * (kx + ky) * d**2 + kx * ky * d**3 / 3.0 - target
        df = (1.0 - kx * d) * (1.0 - ky * d)
        step = f / df
        d -= step
        if np.max(np.abs(step)) <= 1e-15 * max(1e-300, np.max(np.abs(d))):
            break
    return d


def svk_membrane_energy(a_x: float, a_y: float, E: float, nu: float) -> float:
    """Plane-stress Saint-Venant-Kirchhoff energy per reference volume of a film with
    principal stretches a_x, a_y: E/(2(1 - nu^2)) (Ex^2 + Ey^2 + 2 nu Ex Ey), E_a = (a^2-1)/2."""
    ex, ey = 0.5 * (a_x**2 - 1.0), 0.5 * (a_y**2 - 1.0)
    return E / (2.0 * (1.0 - nu**2)) * (ex**2 + ey**2 + 2.0 * nu * ex * ey)


class FiniteStrainBilayer:
    """The uniform-curvature finite-strain bilayer (module docstring), for one eigen-stretch.

    ``G``: the LCE eigen-stretch (3x3, diagonal in x, y, z), ``mu_s`` the LCE shear modulus,
    ``E_f, nu_f, h`` the film.  :meth:`solve` returns the natural state.
    """

    def __init__(self, t_s: float, mu_s: float, h: float, E_f: float, nu_f: float,
                 G: np.ndarray, points: int = 48):
        self.t_s, self.mu_s, self.h, self.E_f, self.nu_f = t_s, mu_s, h, E_f, nu_f
        G = np.asarray(G, dtype=float)
        if np.any(np.abs(G - np.diag(np.diag(G))) > 1e-12):
            raise ValueError("the finite-strain route needs an eigen-stretch diagonal in x, y, z")
        self.G_diag = np.diag(G).copy()
        self.det_G = float(np.prod(self.G_diag))
        nodes, weights = np.polynomial.legendre.leggauss(points)
        self.zeta = 0.5 * t_s * (nodes + 1.0)
        self.weights = 0.5 * t_s * weights

    def energy(self, a_x: float, a_y: float, k_x: float, k_y: float) -> float:
        """Energy per reference area (J/m^2) of the state (top-surface stretches, curvatures)."""
        c = self.det_G / (a_x * a_y)
        d = _depth(self.zeta, c, k_x, k_y)
        lam_x = a_x * (1.0 - k_x * d)
        lam_y = a_y * (1.0 - k_y * d)
        lam_z = self.det_G / (lam_x * lam_y)
        gx, gy, gz = self.G_diag
        I1_e = (lam_x / gx) ** 2 + (lam_y / gy) ** 2 + (lam_z / gz) ** 2
        lce = self.det_G * 0.5 * self.mu_s * (I1_e - 3.0)
        total = np.sum(lce * self.weights) + self.h * svk_membrane_energy(a_x, a_y, self.E_f,
                                                                          self.nu_f)
        return total if np.iscomplexobj(total) else float(total)

    def _scaled_energy(self, y: np.ndarray) -> float:
        a_x, a_y = 1.0 + y[0], 1.0 + y[1]
        return self.energy(a_x, a_y, y[2] / self.t_s, y[3] / self.t_s)

    def _gradient(self, y: np.ndarray, step: float = 1e-30) -> np.ndarray:
        """Exact gradient by the complex step dW/dy_i = Im W(y + i h e_i) / h (no round-off:
        the energy is analytic in the four unknowns)."""
        grad = np.empty(4)
        for i in range(4):
            e = np.zeros(4, dtype=complex)
            e[i] = 1j * step
            grad[i] = np.imag(self._scaled_energy(y + e)) / step
        return grad / (self.mu_s * self.t_s)

    def solve(self, guess: tuple[float, float] | None = None) -> dict:
        """Stationary state: ``kappa`` (k_x, k_y) of the top surface (the film), the film
        stretches, and ``kappa_mid`` the curvatures of the LCE mid-thickness layer (1/m)."""
        if guess is None:
            eps_par, eps_perp = self.G_diag[0] - 1.0, self.G_diag[1] - 1.0
            guess = natural_curvature_small_strain(
                self.t_s, 3.0 * self.mu_s, self.h, self.E_f, self.nu_f, eps_par, eps_perp)
        y0 = np.array([0.0, 0.0, guess[0] * self.t_s, guess[1] * self.t_s])
        solution = root(self._gradient, y0, method="hybr")
        if not solution.success:
            solution = root(self._gradient, y0, method="lm")
        if not solution.success:
            raise RuntimeError(f"finite-strain bilayer route did not converge: {solution.message}")
        y = solution.x
        a_x, a_y, k_x, k_y = 1.0 + y[0], 1.0 + y[1], y[2] / self.t_s, y[3] / self.t_s
        # curvature of the layer at mid reference thickness: radius grows by its depth
        d_mid = float(_depth(np.array([0.5 * self.t_s]), self.det_G / (a_x * a_y), k_x, k_y)[0])
        kappa_mid = (k_x / (1.0 - k_x * d_mid), k_y / (1.0 - k_y * d_mid))
        return {"kappa": (k_x, k_y), "kappa_mid": kappa_mid, "film_stretch": (a_x, a_y),
                "depth_mid": d_mid, "energy": self.energy(a_x, a_y, k_x, k_y)}


def natural_curvature_finite_strain(t_s: float, mu_s: float, h: float, E_f: float,
                                    nu_f: float, G: np.ndarray) -> dict:
    """Shorthand for ``FiniteStrainBilayer(...).solve()``."""
    return FiniteStrainBilayer(t_s, mu_s, h, E_f, nu_f, G).solve()


def curvature_ratio(kappa: tuple[float, float]) -> float:
    return kappa[1] / kappa[0] if kappa[0] != 0 else math.nan


__all__ = [
    "FiniteStrainBilayer",
    "curvature_ratio",
    "eigen_strains",
    "inextensible_film_curvature",
    "laminate_curvatures",
    "natural_curvature_finite_strain",
    "natural_curvature_small_strain",
    "plane_stress_stiffness",
    "svk_membrane_energy",
]
