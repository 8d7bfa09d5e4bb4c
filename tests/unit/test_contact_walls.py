"""Unit tests of the penalty wall: consistency of energy, residual and tangent, diagnostics.

The penalty residual is piecewise linear in u (linear on each active set), so a central
difference of it is exact up to round-off *as long as no point crosses the wall during the
difference*.  The tests therefore place the wall in the widest gap of the point gaps, check
that every point is at least 1e4 finite-difference steps away from it (a FROZEN active set:
points clearly inside or clearly outside), and that both active and inactive points exist.
"""

import numpy as np
import pytest
from skfem import CellBasis, ElementHex2, ElementQuad2, MeshHex, MeshQuad

from lce_cli.contact.walls import PenaltyWall, auto_penalty, resolve_penalty

STEP = 1e-7


def _basis(dim):
    if dim == 2:
        mesh = MeshQuad.init_tensor(np.linspace(0, 2, 5), np.linspace(0, 1, 3))
        return CellBasis(mesh, ElementQuad2())
    mesh = MeshHex.init_tensor(np.linspace(0, 1, 3), np.linspace(0, 1.5, 3), np.linspace(0, 1, 3))
    return CellBasis(mesh, ElementHex2())


def _frozen_wall(dim, seed=3, penalty=7.0e3):
    """A tilted wall on the top face cutting through a randomly deformed surface, placed in
    the widest gap between the sorted point gaps so the active set is frozen."""
    basis = _basis(dim)
    rng = np.random.default_rng(seed)
    u = 0.02 * rng.standard_normal(dim * basis.N)
    normal = np.array([0.3, -1.0] if dim == 2 else [0.3, -0.2, -1.0])
    top = lambda x: np.isclose(x[dim - 1], 1.0)  # noqa: E731
    probe = PenaltyWall(basis, top, normal, 0.0, penalty)
    g = np.sort(probe.gap(u).ravel())
    middle = slice(g.size // 4, 3 * g.size // 4)  # keep both sets populated
    gaps = np.diff(g[middle])
    k = np.argmax(gaps) + g.size // 4
    offset = 0.5 * (g[k] + g[k + 1])
    wall = PenaltyWall(basis, top, normal, offset, penalty)
    gap = wall.gap(u)
    assert np.abs(gap).min() > 1e4 * STEP, "active set not frozen under the difference step"
    assert (gap < 0).any() and (gap > 0).any(), "need both active and inactive points"
    return wall, u


def _dense(coo, n):
    K = np.zeros((n, n))
    np.add.at(K, (coo[0], coo[1]), coo[2])
    return K


@pytest.mark.parametrize("dim", [2, 3])
def test_tangent_matches_central_differences_with_frozen_active_set(dim):
    wall, u = _frozen_wall(dim)
    n = u.size
    K = _dense(wall.tangent(u, 0.0), n)
    fd = np.empty((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = STEP
        fd[:, j] = (wall.residual(u + e, 0.0) - wall.residual(u - e, 0.0)) / (2 * STEP)
    scale = np.abs(K).max()
    assert scale > 0
    assert np.abs(K - fd).max() < 1e-6 * scale
    assert np.allclose(K, K.T, atol=1e-13 * scale), "the penalty tangent must be symmetric"
    assert np.linalg.eigvalsh(K).min() > -1e-10 * scale, "penalty n(x)n is semidefinite"


@pytest.mark.parametrize("dim", [2, 3])
def test_residual_is_the_gradient_of_the_energy(dim):
    wall, u = _frozen_wall(dim, seed=11)
    rng = np.random.default_rng(5)
    residual = wall.residual(u, 0.0)
    h = 1e-6
    for _ in range(5):
        v = rng.standard_normal(u.size)
        v /= np.linalg.norm(v)
        directional = (wall.energy(u + h * v) - wall.energy(u - h * v)) / (2 * h)
        assert directional == pytest.approx(residual @ v, rel=1e-7, abs=1e-12)


def test_uniform_penetration_statistics_are_exact():
    basis = _basis(2)  # top face y = 1, width 2
    wall = PenaltyWall(basis, lambda x: np.isclose(x[1], 1.0), (0.0, -1.0), -1.0, 1.0e4)
    u = np.zeros(2 * basis.N)
    u[1::2] = 0.01  # the whole block moves 0.01 into the wall at y = 1
    stats = wall.statistics(u)
    assert stats["max_penetration"] == pytest.approx(0.01, rel=1e-12)
    assert stats["contact_length"] == pytest.approx(2.0, rel=1e-12)
    assert stats["max_contact_pressure"] == pytest.approx(100.0, rel=1e-12)
    assert stats["contact_force"] == pytest.approx(200.0, rel=1e-12)
    residual = wall.residual(u, 0.0)
    assert residual[1::2].sum() == pytest.approx(200.0, rel=1e-12)  # R = -f_ext, f_ext along -y
    assert np.abs(residual[0::2]).max() < 1e-12
    assert wall.energy(u) == pytest.approx(0.5 * 1.0e4 * 0.01**2 * 2.0, rel=1e-12)
    points, pressure = wall.pressure_profile(u)
    assert points.shape == (pressure.size, 2) and np.allclose(points[:, 1], 1.0)
    assert np.allclose(pressure, 100.0)


def test_contact_front_is_located_to_the_sampling_resolution():
    basis = _basis(2)  # facets of width 0.5 on the top face
    normal = np.array([0.2, -1.0]) / np.hypot(0.2, 1.0)
    front = 0.8  # inside the facet [0.5, 1]: g < 0 for x < 0.8 on the undeformed top face
    offset = normal @ np.array([front, 1.0])
    wall = PenaltyWall(basis, lambda x: np.isclose(x[1], 1.0), normal, offset, 1.0, samples=8)
    stats = wall.statistics(np.zeros(2 * basis.N))
    assert abs(stats["contact_length"] - front) <= 0.5 / 8 / 2 + 1e-12
    assert stats["max_penetration"] == pytest.approx(normal[0] * front, rel=1e-12)  # at x = 0


def test_area_in_3d_and_moving_wall():
    basis = _basis(3)  # top face z = 1 of area 1 x 1.5
    wall = PenaltyWall(basis, lambda x: np.isclose(x[2], 1.0), (0, 0, -1), lambda s: -1.0 + s,
                       2.0)
    u = np.zeros(3 * basis.N)
    assert wall.tangent(u, 0.0) is None  # touching, not penetrating: no active point
    stats = wall.statistics(u, 0.25)  # the wall moved 0.25 down into the block
    assert stats["contact_area"] == pytest.approx(1.5, rel=1e-12)
    assert stats["max_penetration"] == pytest.approx(0.25, rel=1e-12)
    assert stats["contact_force"] == pytest.approx(2.0 * 0.25 * 1.5, rel=1e-12)


def test_penalty_sizing():
    assert auto_penalty(3.0e4, 1.0e-4) == pytest.approx(100 * 3.0e4 / 1.0e-4)
    assert auto_penalty(3.0e4, 1.0e-4, factor=10) == pytest.approx(10 * 3.0e4 / 1.0e-4)
    assert resolve_penalty("auto", 3.0e4, 1.0e-4) == auto_penalty(3.0e4, 1.0e-4)
    assert resolve_penalty(5.0e9, 3.0e4, 1.0e-4) == 5.0e9
    with pytest.raises(ValueError):
        resolve_penalty("stiff", 3.0e4, 1.0e-4)
    with pytest.raises(ValueError):
        resolve_penalty(-1.0, 3.0e4, 1.0e-4)


def test_bad_inputs_are_rejected():
    basis = _basis(2)
    top = lambda x: np.isclose(x[1], 1.0)  # noqa: E731
    with pytest.raises(ValueError):
        PenaltyWall(basis, top, (0.0, 0.0), 0.0, 1.0)
    with pytest.raises(ValueError):
        PenaltyWall(basis, top, (0.0, 1.0, 0.5), 0.0, 1.0)
    with pytest.raises(ValueError):
        PenaltyWall(basis, lambda x: x[1] > 5, (0.0, 1.0), 0.0, 1.0)
    with pytest.raises(ValueError):
        PenaltyWall(basis, top, (0.0, 1.0), 0.0, 0.0)
