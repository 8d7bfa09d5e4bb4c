"""Neo-Hookean laws at quadrature points, in the elastic part F_e = F G^-1 of the deformation.

Pure NumPy; every array carries its tensor axes first and any number of trailing point axes
(``F[i, J, element, point]``), as scikit-fem does.

Mixed (u-p) law, per reference volume (c = det G converts intermediate to reference volume):

    Psi(F, p) = c [ mu/2 (J_e^(-2/3) I1_e - 3) + p (J_e - 1) - p^2 / (2 kappa) ],

with I1_e = tr(F_e^T F_e), J_e = det F_e.  The isochoric split keeps the deviatoric response
free of the pressure, which matters under compression: a non-isochoric energy
mu/2 (I1 - 3) - mu (J - 1) with an element-constant pressure gives spurious buckling modes.
kappa = inf (inv_bulk = 0) is the exactly incompressible LCE (p is then a Lagrange
multiplier and the Cauchy pressure); a finite kappa gives the compressible film with the same
code.  Derivatives (H = F^-T, all in F_e):

    P_e       = mu J^(-2/3) (F - I1/3 H) + p J H
    A_e,iJkL  = mu J^(-2/3) [d_ik d_JL - 2/3 (F_iJ H_kL + H_iJ F_kL) + 2/9 I1 H_iJ H_kL
                              + 1/3 I1 H_iL H_kJ] + p J (H_iJ H_kL - H_iL H_kJ)

and by the chain rule P = c P_e G^-T, A_iJkL = c A_e,iMkN G^-1_JM G^-1_LN,
dP/dp = det F F^-T, dPsi/dp = c (J_e - 1 - p/kappa).

Plane stress, incompressible, with the thickness stretch eliminated exactly: for G that keeps
the plane (director in it or normal to it), F_e,33 = 1/det F_e (2x2) makes J_e = 1 and
sigma_33 = 0 at once, leaving a displacement-only energy of the in-plane F_e:

    Psi = c mu/2 (I1_e + J_e^-2 - 3),   P_e = mu (F - J^-2 H),
    A_e = mu [d_ik d_JL + 2 J^-2 H_iJ H_kL + J^-2 H_iL H_kJ].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def _det(F: np.ndarray) -> np.ndarray:
    if F.shape[0] == 2:
        return F[0, 0] * F[1, 1] - F[0, 1] * F[1, 0]
    return (
        F[0, 0] * (F[1, 1] * F[2, 2] - F[1, 2] * F[2, 1])
        - F[0, 1] * (F[1, 0] * F[2, 2] - F[1, 2] * F[2, 0])
        + F[0, 2] * (F[1, 0] * F[2, 1] - F[1, 1] * F[2, 0])
    )


def _inverse_transpose(F: np.ndarray, detF: np.ndarray) -> np.ndarray:
    """F^-T by cofactors (vectorised over trailing axes)."""
    if F.shape[0] == 2:
        return np.array([[F[1, 1], -F[1, 0]], [-F[0, 1], F[0, 0]]]) / detF
    cof = np.empty_like(F)
    for i in range(3):
        for j in range(3):
            i1, i2 = (i + 1) % 3, (i + 2) % 3
            j1, j2 = (j + 1) % 3, (j + 2) % 3
            cof[i, j] = F[i1, j1] * F[i2, j2] - F[i1, j2] * F[i2, j1]
    return cof / detF


def inverse_and_determinant(G: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(G^-1, det G) of 2x2 or 3x3 tensors with trailing point axes, by cofactors.  Why not
    ``np.linalg.inv``: it loops LAPACK over every 3x3 matrix of a (e, q) stack (2408 calls of
    inv and det in a run of the mesh scene, a director per point) for what the cofactors give
    elementwise over the stack: ``cases/mesh_sheet.yaml`` took 57.2 s with it, 43.5 s without
    (whole commands, median of 3 pairs)."""
    det = _det(G)
    return np.swapaxes(_inverse_transpose(G, det), 0, 1), det


def _matmul(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    return np.einsum("ij...,jk...->ik...", A, B)


def _tangent_bases(H: np.ndarray, point_axes: int):
    """The fourth-order bases of both tangents: d_ik d_JL, H_iJ H_kL and H_iL H_kJ."""
    eye = np.eye(H.shape[0])
    eye_eye = np.einsum("ik,JL->iJkL", eye, eye)
    eye_eye = eye_eye.reshape(eye_eye.shape + (1,) * point_axes)
    HH = np.einsum("iJ...,kL...->iJkL...", H, H)
    HH_cross = np.einsum("iL...,kJ...->iJkL...", H, H)
    return eye_eye, HH, HH_cross


def _pull_tangent(A_e: np.ndarray, G_inv: np.ndarray) -> np.ndarray:
    """A_iJkL = A_e,iMkN G^-1_JM G^-1_LN."""
    return np.einsum("iMkN...,JM...,LN...->iJkL...", A_e, G_inv, G_inv, optimize=True)


@dataclass
class MixedResponse:
    """Stress, tangent and pressure coupling of the mixed law at the points."""

    energy: np.ndarray  # Psi per reference volume
    stress: np.ndarray  # first Piola P_iJ
    tangent: np.ndarray  # A_iJkL = dP_iJ / dF_kL
    pressure_coupling: np.ndarray  # dP_iJ / dp = det F F^-T
    constraint: np.ndarray  # dPsi/dp = c (J_e - 1 - p/kappa)
    constraint_pressure: np.ndarray  # d^2 Psi / dp^2 = -c/kappa
    elastic_jacobian: np.ndarray  # J_e


def mixed_neo_hookean(
    F: np.ndarray,
    G_inv: np.ndarray,
    det_G: np.ndarray,
    pressure: np.ndarray,
    shear_modulus: np.ndarray,
    inv_bulk: np.ndarray,
    with_tangent: bool = True,
) -> MixedResponse:
    """The mixed isochoric neo-Hookean law in F_e = F G^-1 (3x3 tensors, trailing point axes)."""
    F_e = _matmul(F, G_inv)
    J = _det(F_e)
    H = _inverse_transpose(F_e, J)
    I1 = np.einsum("iJ...,iJ...->...", F_e, F_e)
    with np.errstate(invalid="ignore"):  # an overshooting Newton iterate (J < 0) gives NaN,
        Jm23 = J ** (-2.0 / 3.0)  # which Newton reports as divergence and the step is cut
    mu = shear_modulus
    energy = det_G * (
        0.5 * mu * (Jm23 * I1 - 3.0) + pressure * (J - 1.0) - 0.5 * inv_bulk * pressure**2
    )
    P_e = mu * Jm23 * (F_e - I1 / 3.0 * H) + pressure * J * H
    stress = det_G * _matmul(P_e, np.swapaxes(G_inv, 0, 1))
    detF = det_G * J
    F_inv_T = _inverse_transpose(F, detF)
    tangent = None
    if with_tangent:
        eye_eye, HH, HH_cross = _tangent_bases(H, F.ndim - 2)
        FH = np.einsum("iJ...,kL...->iJkL...", F_e, H)
        A_e = mu * Jm23 * (
            eye_eye
            - 2.0 / 3.0 * (FH + np.einsum("iJkL...->kLiJ...", FH))
            + 2.0 / 9.0 * I1 * HH
            + 1.0 / 3.0 * I1 * HH_cross
        ) + pressure * J * (HH - HH_cross)
        tangent = det_G * _pull_tangent(A_e, G_inv)
    return MixedResponse(
        energy=energy,
        stress=stress,
        tangent=tangent,
        pressure_coupling=detF * F_inv_T,
        constraint=det_G * (J - 1.0 - inv_bulk * pressure),
        constraint_pressure=-det_G * inv_bulk * np.ones_like(J),
        elastic_jacobian=J,
    )


@dataclass
class PlaneStressResponse:
    energy: np.ndarray
    stress: np.ndarray  # 2x2 first Piola of the in-plane F
    tangent: np.ndarray  # 2x2x2x2
    thickness_stretch: np.ndarray  # F_33 = G_33 / det F_e (total out-of-plane stretch)


def plane_stress_neo_hookean(
    F: np.ndarray,
    G_inv: np.ndarray,
    det_G: np.ndarray,
    G_normal: np.ndarray,
    shear_modulus: np.ndarray,
    with_tangent: bool = True,
) -> PlaneStressResponse:
    """Incompressible plane stress with F_e,33 = 1/det F_e eliminated exactly (2x2 tensors).

    ``G_inv`` is the in-plane 2x2 block of G^-1 and ``G_normal`` = G_33; G must not couple the
    plane to its normal (the director lies in the plane or along the normal).
    """
    F_e = _matmul(F, G_inv)
    J = _det(F_e)
    H = _inverse_transpose(F_e, J)
    I1 = np.einsum("iJ...,iJ...->...", F_e, F_e)
    mu = shear_modulus
    Jm2 = J**-2.0
    energy = det_G * 0.5 * mu * (I1 + Jm2 - 3.0)
    P_e = mu * (F_e - Jm2 * H)
    stress = det_G * _matmul(P_e, np.swapaxes(G_inv, 0, 1))
    tangent = None
    if with_tangent:
        eye_eye, HH, HH_cross = _tangent_bases(H, F.ndim - 2)
        A_e = mu * (eye_eye + 2.0 * Jm2 * HH + Jm2 * HH_cross)
        tangent = det_G * _pull_tangent(A_e, G_inv)
    return PlaneStressResponse(
        energy=energy, stress=stress, tangent=tangent, thickness_stretch=G_normal / J
    )


def cauchy_stress(first_piola: np.ndarray, F: np.ndarray) -> np.ndarray:
    """sigma = P F^T / det F."""
    return _matmul(first_piola, np.swapaxes(F, 0, 1)) / _det(F)


def von_mises(sigma: np.ndarray) -> np.ndarray:
    """Von Mises equivalent of a 3x3 Cauchy stress."""
    dev = sigma - np.einsum("ii...->...", sigma) / 3.0 * np.eye(3).reshape(
        (3, 3) + (1,) * (sigma.ndim - 2)
    )
    return np.sqrt(1.5 * np.einsum("ij...,ij...->...", dev, dev))
