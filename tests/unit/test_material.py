"""Unit tests of the material laws: eq. 1, both eigen-stretch conventions, and every derivative
of the neo-Hookean laws against central finite differences of the quantity it differentiates."""

import numpy as np
import pytest

from lce_cli.material.neo_hookean import mixed_neo_hookean, plane_stress_neo_hookean
from lce_cli.material.thermo import (
    ThermalLoad,
    eigen_stretch,
    order_stretch,
    temperature_from_order_stretch,
)

ALPHA, BETA, T_NI = 0.26, 0.5, 80.5


def test_order_stretch_formula_and_inverse():
    temperatures = np.array([30.0, 52.4, 66.0, 80.0, 80.5, 90.0])
    expected = [1 + BETA * max(1 - t / T_NI, 0.0) ** ALPHA for t in temperatures]
    assert np.allclose(order_stretch(temperatures, ALPHA, BETA, T_NI), expected, rtol=0, atol=1e-15)
    below = temperatures[temperatures <= T_NI]
    r = order_stretch(below, ALPHA, BETA, T_NI)
    back = temperature_from_order_stretch(r, ALPHA, BETA, T_NI)
    assert np.allclose(back, below, atol=1e-10)


@pytest.mark.parametrize("director", [[0, 0, 1], [1, 0, 0], [1, 2, -0.5]])
def test_eigen_stretch_conventions(director):
    n = np.asarray(director, float) / np.linalg.norm(director)
    r_ref, r = 1.3803, 1.2944
    G = eigen_stretch(r, r_ref, director, "multiplicative")
    assert np.isclose(np.linalg.det(G), 1.0, atol=1e-14)
    assert np.isclose(n @ G @ n, r / r_ref)
    perpendicular = np.cross(n, [0.3, 0.1, 0.7])
    perpendicular /= np.linalg.norm(perpendicular)
    assert np.isclose(perpendicular @ G @ perpendicular, (r / r_ref) ** -0.5)
    G_add = eigen_stretch(r, r_ref, director, "additive")
    assert np.isclose(n @ G_add @ n, 1 + r - r_ref)
    assert np.isclose(perpendicular @ G_add @ perpendicular, 1 + r**-0.5 - r_ref**-0.5)
    assert np.allclose(eigen_stretch(r_ref, r_ref, director, "additive"), np.eye(3))


def test_thermal_load_parameter_is_linear_in_r():
    load = ThermalLoad(ALPHA, BETA, T_NI, 52.4, 80.5, (0, 0, 1))
    assert np.isclose(load.temperature_at(0.0), 52.4)
    assert np.isclose(load.temperature_at(1.0), 80.5)
    assert np.isclose(load.load_parameter_at(66.0), (order_stretch(66.0, ALPHA, BETA, T_NI)
                                                     - load.r_reference) / (1 - load.r_reference))


def _random_state(rng, dim=3, points=4):
    F = np.eye(dim)[:, :, None] + 0.15 * rng.standard_normal((dim, dim, points))
    return F


def _central(f, x, h=1e-6):
    grads = []
    for idx in np.ndindex(*x.shape[:-1]):
        xp, xm = x.copy(), x.copy()
        xp[idx] += h
        xm[idx] -= h
        grads.append((f(xp) - f(xm)) / (2 * h))
    return np.array(grads).reshape(x.shape[:-1] + grads[0].shape)


@pytest.mark.parametrize("inv_bulk", [0.0, 1 / 7.3])
@pytest.mark.parametrize("convention", ["multiplicative", "additive"])
def test_mixed_law_derivatives(inv_bulk, convention):
    rng = np.random.default_rng(1)
    F = _random_state(rng)
    G = eigen_stretch(1.2944, 1.3803, [0.2, 0.4, 1.0], convention)
    G_inv = np.broadcast_to(np.linalg.inv(G)[:, :, None], (3, 3, 4)).copy()
    det_G = np.full(4, np.linalg.det(G))
    p = rng.standard_normal(4) * 0.3
    mu = 1.7

    def resp(F_, p_=p):
        return mixed_neo_hookean(F_, G_inv, det_G, p_, mu, inv_bulk)

    r = resp(F)
    dW = _central(lambda x: resp(x).energy, F)
    assert np.allclose(dW, r.stress, atol=1e-7)
    dP = _central(lambda x: resp(x).stress, F)  # dP[k, L, i, J, pt]
    assert np.allclose(np.einsum("kLiJq->iJkLq", dP), r.tangent, atol=1e-6)
    h = 1e-6
    dP_dp = (resp(F, p + h).stress - resp(F, p - h).stress) / (2 * h)
    assert np.allclose(dP_dp, r.pressure_coupling, atol=1e-7)
    dW_dp = (resp(F, p + h).energy - resp(F, p - h).energy) / (2 * h)
    assert np.allclose(dW_dp, r.constraint, atol=1e-7)
    dC_dp = (resp(F, p + h).constraint - resp(F, p - h).constraint) / (2 * h)
    assert np.allclose(dC_dp, r.constraint_pressure, atol=1e-7)


def test_stress_free_at_eigen_stretch():
    G = eigen_stretch(1.2944, 1.3803, [1.0, 1.0, 0.0], "multiplicative")
    F = G[:, :, None]
    r = mixed_neo_hookean(F, np.linalg.inv(G)[:, :, None], np.ones(1), np.zeros(1), 1.0, 0.0)
    assert np.allclose(r.stress, 0.0, atol=1e-14)


@pytest.mark.parametrize("convention", ["multiplicative", "additive"])
def test_plane_stress_law_derivatives_and_zero_normal_stress(convention):
    rng = np.random.default_rng(2)
    F = _random_state(rng, dim=2)
    G = eigen_stretch(1.2944, 1.3803, [0.0, 0.0, 1.0], convention)
    G_inv = np.broadcast_to(np.linalg.inv(G)[:2, :2, None], (2, 2, 4)).copy()
    det_G = np.full(4, np.linalg.det(G))
    mu = 2.1
    r = plane_stress_neo_hookean(F, G_inv, det_G, np.full(4, G[2, 2]), mu)
    dW = _central(lambda x: plane_stress_neo_hookean(x, G_inv, det_G, G[2, 2], mu).energy, F)
    assert np.allclose(dW, r.stress, atol=1e-7)
    dP = _central(lambda x: plane_stress_neo_hookean(x, G_inv, det_G, G[2, 2], mu).stress, F)
    assert np.allclose(np.einsum("kLiJq->iJkLq", dP), r.tangent, atol=1e-6)
    # the eliminated thickness stretch is the one at which the 3D mixed law has sigma_33 = 0
    # with the pressure that makes it so: check against the 3D law directly
    F3 = np.zeros((3, 3, 4))
    F3[:2, :2] = F
    F3[2, 2] = r.thickness_stretch
    G_inv3 = np.broadcast_to(np.linalg.inv(G)[:, :, None], (3, 3, 4))
    F_e = np.einsum("ij...,jk...->ik...", F3, G_inv3)
    assert np.allclose(np.linalg.det(np.moveaxis(F_e, -1, 0)), 1.0)
    # isochoric 3D stress with p chosen to cancel the normal stress reproduces the 2D stress
    zero = np.zeros(4)
    iso = mixed_neo_hookean(F3, G_inv3, det_G, zero, mu, 0.0).stress
    coupling = mixed_neo_hookean(F3, G_inv3, det_G, zero, mu, 0.0).pressure_coupling
    pressure = -iso[2, 2] / coupling[2, 2]
    full = iso + pressure * coupling
    assert np.allclose(full[2, 2], 0.0, atol=1e-12)
    # both are the same energy; 3D isochoric + p at J_e = 1 differs from the 2D form by the
    # J-dependent split only through p, so the in-plane Piola stresses agree
    assert np.allclose(full[:2, :2], r.stress, atol=1e-10)


@pytest.mark.parametrize("dim, trailing", [(3, (40, 27)), (3, (12,)), (2, (9, 4))])
def test_inverse_and_determinant_by_cofactors_match_lapack(dim, trailing):
    """The eigen-stretch's inverse and determinant at every point (tensor axes first) equal
    NumPy's LAPACK inv and det of the same stack to 1e-12 relative; G G^-1 = I."""
    from lce_cli.material.neo_hookean import inverse_and_determinant

    rng = np.random.default_rng(4)
    G = np.eye(dim).reshape((dim, dim) + (1,) * len(trailing)) \
        + 0.2 * rng.standard_normal((dim, dim) + trailing)
    inverse, determinant = inverse_and_determinant(G)
    stack = np.moveaxis(G, (0, 1), (-2, -1))
    expected = np.moveaxis(np.linalg.inv(stack), (-2, -1), (0, 1))
    np.testing.assert_allclose(inverse, expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(determinant, np.linalg.det(stack), rtol=1e-12)
    identity = np.einsum("ij...,jk...->ik...", G, inverse)
    np.testing.assert_allclose(identity, np.broadcast_to(
        np.eye(dim).reshape((dim, dim) + (1,) * len(trailing)), identity.shape), atol=1e-12)
