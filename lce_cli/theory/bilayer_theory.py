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
method from the A-B-D solution, curvatures and top-surface strains, with the Jacobian by
central differences of that gradient; the residual is checked after, hybr's own test being on
the step only).  At small strain it reproduces A-B-D (tested); at 70-80 degC the
eigen-strains are 10-21 % and it is several per cent below A-B-D.

Optional film bending (``bending_modulus`` D, N m): the regularising term of the FE film
(:class:`lce_cli.forms.membrane.GridBending`, ``film.bending`` x D_f) adds, per reference area,
its uniform-curvature value D/2 (|x_,xx|^2 + |x_,yy|^2 + 2 nu_f x_,xx . x_,yy) with
|x_,aa| = a_a^2 k_a (second derivatives along the reference lattice of a line stretched by a_a
with normal curvature k_a), i.e. D/2 (a_x^4 k_x^2 + a_y^4 k_y^2 + 2 nu_f a_x^2 a_y^2 k_x k_y):
D/2 (k_x^2 + k_y^2 + 2 nu_f k_x k_y) up to the film strain (< 0.5 %).  Small strain: it adds
D [[1, nu_f], [nu_f, 1]] to the laminate's D matrix.

Cylinders: the interior of a wide plate (generalised plane strain)
---------------------------------------------------------------------
A plate curved along one axis (``axis``, x or y) and wide along the other cannot keep both
curvatures in its interior: a non-zero Gaussian curvature k_x k_y over a width W stretches the
mid-plane by ~ k_x k_y W^2, whose membrane energy grows as W^4 against the bending energy's W^2.
Far from the edges parallel to the curved axis the state is therefore independent of the
straight coordinate and developable: a cylinder with zero curvature along the straight axis
(the saddle -> cylinder transition of large plates).  Every layer then has the same, uniform
stretch a along the straight axis (lambda = a (1 - 0 d)): generalised plane strain, with a free
(unknown) a and zero net force along it, N = dW/da = 0, since nothing pulls on the plate.  The
moment about the curved axis, M = dW/dk_straight, is not zero: it is the reaction that keeps
the straight axis straight (carried to the plate's free edges parallel to the curved axis by
their boundary layers, outside the homogeneous interior).  So the interior is the stationary
point of W over (a_x, a_y, k_curved) at k_straight = 0 (``solve(fixed_curvature=...)``,
:func:`cylinder_curvature_finite_strain`), and in A-B-D terms eps0 from N = 0 (both
components), chi_curved from M_curved = 0, chi_straight = 0
(:func:`cylinder_curvature_small_strain`).  The FE counterpart is a strip one element wide
along the straight axis whose two faces normal to it are kept plane and parallel (a symmetry
plane and a free sliding one): :mod:`lce_cli.theory.bilayer_strip`.

Along the director the cylinder's curvature is ~3/4 of the free plate's k_par (588 against
797 /m at 80 degC: the transverse eigen-strain, no longer free to curl the plate across, loads
it through the film).  Across the director it is ~1 % of k_perp (-5.6 against -502 /m at 80
degC): held straight along the director by the nearly inextensible film, the incompressible
LCE (nu_s = 1/2) contracts across it by -eps_par/2, which cancels its transverse eigen-strain
eps_perp = rho^-1/2 - 1 to first order; what remains (3 (rho - 1)^2 / 8 and the finite-strain
terms) is second order, so A-B-D, first order only, overestimates it 16x at 80 degC.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import root

# the shape rule's vocabulary (shape_code -> name / axis) and its threshold: the minor
# curvature over its natural value at the saddle/cylinder boundary; shared by the scene and
# the plots, so it lives with the theory rather than in either
SHAPES = {0: "flat", 1: "saddle", 2: "cylinder", 3: "cylinder"}
SHAPE_AXES = {0: None, 1: None, 2: "director", 3: "across"}
HALF = 0.5

# ---------------------------------------------------------------------------- eigen-strains


def eigen_strains(G: np.ndarray) -> tuple[float, float]:
    """Engineering eigen-strains (parallel, perpendicular) = (G_xx - 1, G_yy - 1)."""
    G = np.asarray(G, dtype=float)
    return float(G[0, 0] - 1.0), float(G[1, 1] - 1.0)


def plane_stress_stiffness(E: float, nu: float) -> np.ndarray:
    """Q = E/(1 - nu^2) [[1, nu], [nu, 1]] (normal components only)."""
    return E / (1.0 - nu**2) * np.array([[1.0, nu], [nu, 1.0]])


# ---------------------------------------------------------------------------- A-B-D


def laminate_matrices(layers) -> tuple[np.ndarray, ...]:
    """(A, B, D, N*, M*) of the plane-stress layers ``(z0, z1, E, nu, eps_star)`` (module
    docstring)."""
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
    return A, B, D, N_star, M_star


def laminate_curvatures(layers: list[tuple[float, float, float, np.ndarray]]) -> dict:
    """Free warping of a laminate of plane-stress layers (small strain).

    ``layers``: (z_bottom, z_top, E, nu, eigen_strain[2]) tuples, any order (a layer is
    ``(z0, z1, E, nu, eps_star)``; the tuple has five entries).  Returns ``eps0`` (strain of
    the plane z = 0), ``kappa`` (x, y; positive convex toward +z) and the A, B, D matrices.
    """
    A, B, D, N_star, M_star = laminate_matrices(layers)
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


def laminate_with_film(t_s: float, E_s: float, h: float, E_f: float, nu_f: float,
                       eps_par: float, eps_perp: float, nu_s: float = 0.5,
                       bending_modulus: float = 0.0) -> dict:
    """The free A-B-D laminate LCE + film with an optional film-bending term ``bending_modulus``
    D (N m, added as D [[1, nu_f], [nu_f, 1]] to the laminate's D matrix: the uniform-curvature
    value of the FE's regularising term).  Returns ``kappa`` (along, across the eigen-strain
    axes, 1/m), the film's mid-plane ``film_strain`` and its membrane forces ``film_force``
    (N/m, negative in compression).  Why the force: a stiff film's strain falls as 1/(E_f h)
    while the force it carries hardly changes with h, so the force, not the film's own bending
    stiffness, measures what a regularisation must hold against."""
    eps_star = np.array([eps_par, eps_perp])
    A, B, D, N_star, M_star = laminate_matrices([
        (0.0, t_s, E_s, nu_s, eps_star),
        (t_s, t_s + h, E_f, nu_f, np.zeros(2)),
    ])
    D = D + bending_modulus * np.array([[1.0, nu_f], [nu_f, 1.0]])
    solution = np.linalg.solve(np.block([[A, B], [B, D]]), np.concatenate([N_star, M_star]))
    eps0, kappa = solution[:2], solution[2:]
    film_strain = eps0 + (t_s + 0.5 * h) * kappa
    force = plane_stress_stiffness(E_f, nu_f) @ film_strain * h
    return {"kappa": (float(kappa[0]), float(kappa[1])),
            "film_strain": (float(film_strain[0]), float(film_strain[1])),
            "film_force": (float(force[0]), float(force[1]))}


def curved_axis(axis) -> int:
    """Index (0: x, along the director; 1: y, across it) of a cylinder's curved axis, from
    ``"x"``/``"parallel"``/0 or ``"y"``/``"perpendicular"``/1."""
    names = {"x": 0, "parallel": 0, 0: 0, "y": 1, "perpendicular": 1, 1: 1}
    if axis not in names:
        raise ValueError(f"curved axis must be x/parallel or y/perpendicular, got {axis!r}")
    return names[axis]


def cylinder_curvature_small_strain(t_s: float, E_s: float, h: float, E_f: float, nu_f: float,
                                    eps_par: float, eps_perp: float, axis,
                                    nu_s: float = 0.5, bending_modulus: float = 0.0) -> dict:
    """A-B-D cylinder (module docstring, "Cylinders"): curved along ``axis`` (x/parallel or
    y/perpendicular), chi = 0 along the other, N = 0 (both components) and M = 0 along the
    curved axis only.  ``bending_modulus`` D adds D [[1, nu_f], [nu_f, 1]] to the laminate's D.

    Returns ``kappa`` (k_x, k_y; the straight one 0), ``eps0`` (strain of the plane z = 0) and
    ``moment`` (the reaction moment resultant along the straight axis, N m/m, on the
    eigen-strained laminate: M = B eps0 + D chi - M*)."""
    c = curved_axis(axis)
    A, B, D, N_star, M_star = laminate_matrices([
        (0.0, t_s, E_s, nu_s, np.array([eps_par, eps_perp])),
        (t_s, t_s + h, E_f, nu_f, np.zeros(2)),
    ])
    D = D + bending_modulus * np.array([[1.0, nu_f], [nu_f, 1.0]])
    # unknowns (eps0_x, eps0_y, chi_c): rows N_x, N_y, M_c
    system = np.zeros((3, 3))
    system[:2, :2] = A
    system[:2, 2] = B[:, c]
    system[2, :2] = B[c, :]
    system[2, 2] = D[c, c]
    solution = np.linalg.solve(system, np.array([N_star[0], N_star[1], M_star[c]]))
    chi = np.zeros(2)
    chi[c] = solution[2]
    moment = B @ solution[:2] + D @ chi - M_star
    return {"kappa": (float(chi[0]), float(chi[1])), "eps0": (float(solution[0]),
            float(solution[1])), "moment": float(moment[1 - c])}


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
    ``E_f, nu_f, h`` the film, ``bending_modulus`` (N m) the film's regularising bending term
    (module docstring; 0: none, the membrane film).  :meth:`solve` returns the natural state,
    or with ``fixed_curvature`` the cylinder of a wide plate's interior.
    """

    def __init__(self, t_s: float, mu_s: float, h: float, E_f: float, nu_f: float,
                 G: np.ndarray, points: int = 48, bending_modulus: float = 0.0):
        self.t_s, self.mu_s, self.h, self.E_f, self.nu_f = t_s, mu_s, h, E_f, nu_f
        self.bending_modulus = float(bending_modulus)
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
        if self.bending_modulus:
            bx, by = a_x**2 * k_x, a_y**2 * k_y  # |x_,aa| on the reference lattice
            total = total + 0.5 * self.bending_modulus * (bx**2 + by**2
                                                          + 2.0 * self.nu_f * bx * by)
        return total if np.iscomplexobj(total) else float(total)

    def _scaled_energy(self, y: np.ndarray) -> float:
        a_x, a_y = 1.0 + y[0], 1.0 + y[1]
        return self.energy(a_x, a_y, y[2] / self.t_s, y[3] / self.t_s)

    def _gradient(self, y: np.ndarray, step: float = 1e-30, free=(0, 1, 2, 3)) -> np.ndarray:
        """Exact gradient by the complex step dW/dy_i = Im W(y + i h e_i) / h (no round-off:
        the energy is analytic in the four unknowns), components ``free`` only."""
        grad = np.empty(len(free))
        for n, i in enumerate(free):
            e = np.zeros(4, dtype=complex)
            e[i] = 1j * step
            grad[n] = np.imag(self._scaled_energy(y + e)) / step
        return grad / (self.mu_s * self.t_s)

    def _hessian(self, y: np.ndarray, free=(0, 1, 2, 3), step: float = 1e-7) -> np.ndarray:
        """Central differences of the exact gradient (absolute step in the scaled unknowns:
        a relative one, as in MINPACK's own difference Jacobian, vanishes at a zero start)."""
        hessian = np.empty((len(free), len(free)))
        for n, i in enumerate(free):
            e = np.zeros(4)
            e[i] = step
            hessian[:, n] = (self._gradient(y + e, free=free)
                             - self._gradient(y - e, free=free)) / (2.0 * step)
        return hessian

    def solve(self, guess: tuple[float, float] | None = None,
              fixed_curvature: dict | None = None) -> dict:
        """Stationary state: ``kappa`` (k_x, k_y) of the top surface (the film), the film
        stretches, and ``kappa_mid`` the curvatures of the LCE mid-thickness layer (1/m).

        ``fixed_curvature``: e.g. ``{"y": 0.0}`` holds k_y at that value and makes W stationary
        in the other three unknowns (``{"y": 0.0}``: the cylinder curved along x of a wide
        plate's interior, module docstring); the result then also has ``moment``, dW/dk of
        the held curvature (N m/m: the reaction moment per reference length)."""
        fixed = {curved_axis(k): float(v) for k, v in (fixed_curvature or {}).items()}
        if len(fixed) > 1:
            raise ValueError("at most one curvature can be held (two: nothing left to bend)")
        stretch = (0.0, 0.0)
        if guess is None:  # the A-B-D state: its curvatures and top-surface strains
            eps_par, eps_perp = self.G_diag[0] - 1.0, self.G_diag[1] - 1.0
            if fixed and all(v == 0.0 for v in fixed.values()):
                small = cylinder_curvature_small_strain(
                    self.t_s, 3.0 * self.mu_s, self.h, self.E_f, self.nu_f, eps_par, eps_perp,
                    1 - next(iter(fixed)), bending_modulus=self.bending_modulus)
            else:
                small = laminate_curvatures([
                    (0.0, self.t_s, 3.0 * self.mu_s, 0.5, np.array([eps_par, eps_perp])),
                    (self.t_s, self.t_s + self.h, self.E_f, self.nu_f, np.zeros(2))])
            guess = tuple(float(k) for k in small["kappa"])
            stretch = tuple(float(e) + self.t_s * k for e, k in zip(small["eps0"], guess,
                                                                   strict=True))
        y0 = np.array([stretch[0], stretch[1], guess[0] * self.t_s, guess[1] * self.t_s])
        for i, value in fixed.items():
            y0[2 + i] = value * self.t_s
        free = tuple(i for i in range(4) if i - 2 not in fixed)

        def full(z):
            y = y0.copy()
            y[list(free)] = z
            return y

        def gradient(z):
            return self._gradient(full(z), free=free)

        def hessian(z):
            return self._hessian(full(z), free=free)

        def converged(solution):  # hybr's own test is on the step only: check the residual
            return solution.success and np.max(np.abs(gradient(solution.x))) < 1e-8

        solution = root(gradient, y0[list(free)], jac=hessian, method="hybr")
        if not converged(solution):
            solution = root(gradient, y0[list(free)], jac=hessian, method="lm")
        if not converged(solution):
            raise RuntimeError(f"finite-strain bilayer route did not converge: {solution.message}")
        y = y0.copy()
        y[list(free)] = solution.x
        a_x, a_y, k_x, k_y = 1.0 + y[0], 1.0 + y[1], y[2] / self.t_s, y[3] / self.t_s
        # curvature of the layer at mid reference thickness: radius grows by its depth
        d_mid = float(_depth(np.array([0.5 * self.t_s]), self.det_G / (a_x * a_y), k_x, k_y)[0])
        kappa_mid = (k_x / (1.0 - k_x * d_mid), k_y / (1.0 - k_y * d_mid))
        result = {"kappa": (k_x, k_y), "kappa_mid": kappa_mid, "film_stretch": (a_x, a_y),
                  "depth_mid": d_mid, "energy": self.energy(a_x, a_y, k_x, k_y)}
        for i in fixed:  # dW/dk = (dW/dy) t_s (y = k t_s), unscaled
            result["moment"] = float(self._gradient(y, free=(2 + i,))[0]
                                     * self.mu_s * self.t_s * self.t_s)
        return result


def natural_curvature_finite_strain(t_s: float, mu_s: float, h: float, E_f: float,
                                    nu_f: float, G: np.ndarray) -> dict:
    """Shorthand for ``FiniteStrainBilayer(...).solve()``."""
    return FiniteStrainBilayer(t_s, mu_s, h, E_f, nu_f, G).solve()


def cylinder_curvature_finite_strain(t_s: float, mu_s: float, h: float, E_f: float,
                                     nu_f: float, G: np.ndarray, axis,
                                     bending_modulus: float = 0.0) -> dict:
    """The finite-strain cylinder curved along ``axis`` (x/parallel or y/perpendicular), zero
    curvature and a free stretch (zero net force) along the other: a wide plate's interior
    (module docstring, "Cylinders").  The same dict as :meth:`FiniteStrainBilayer.solve`,
    with ``moment`` the reaction moment along the straight axis."""
    straight = "y" if curved_axis(axis) == 0 else "x"
    return FiniteStrainBilayer(t_s, mu_s, h, E_f, nu_f, G,
                               bending_modulus=bending_modulus).solve(
        fixed_curvature={straight: 0.0})


def curvature_ratio(kappa: tuple[float, float]) -> float:
    return kappa[1] / kappa[0] if kappa[0] != 0 else math.nan


__all__ = [
    "FiniteStrainBilayer",
    "curvature_ratio",
    "curved_axis",
    "cylinder_curvature_finite_strain",
    "cylinder_curvature_small_strain",
    "eigen_strains",
    "inextensible_film_curvature",
    "laminate_curvatures",
    "laminate_matrices",
    "laminate_with_film",
    "natural_curvature_finite_strain",
    "natural_curvature_small_strain",
    "plane_stress_stiffness",
    "svk_membrane_energy",
]
