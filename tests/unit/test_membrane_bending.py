"""The film bending term (GridBending): tangent vs finite differences, residual vs energy,
exact cylinder energy D/2 k^2 A, no energy in symmetric rigid motions, nu coupling."""

import numpy as np
import pytest
import scipy.sparse as sp

from lce_cli.config import load_case
from lce_cli.forms.membrane import GridBending, plate_bending_modulus
from lce_cli.scenes import bilayer as B


@pytest.fixture(scope="module")
def plate():
    case = load_case({"scene": "bilayer"}, ["geometry.length=1mm", "geometry.width=0.8mm",
                                            "mesh.element_size=0.25mm", "mesh.min_elements=2",
                                            "mesh.thickness_elements=1", "film.bending=1"])
    return B.Plate(case)


def test_modulus_and_wiring(plate):
    assert plate.bending is plate.problem.extra_terms[-1]
    assert plate_bending_modulus(3.25e9, 986e-9, 0.32) == pytest.approx(
        3.25e9 * 986e-9**3 / 12 / (1 - 0.32**2))
    assert plate.bending.modulus == pytest.approx(plate_bending_modulus(3.25e9, 986e-9, 0.32))


def test_tangent_and_residual_match_finite_differences(plate):
    term = plate.bending
    rng = np.random.default_rng(0)
    u = 1e-5 * rng.standard_normal(term.n_u)
    r, c, v = term.tangent(u, 0.0)
    K = sp.coo_matrix((v, (r, c)), shape=(term.n_u,) * 2).tocsr()
    assert abs(K - K.T).max() <= 1e-12 * abs(K).max()
    dofs = 3 * plate.top_grid.ravel()[:: 5, None] + np.arange(3)
    step = 1e-9
    for dof in dofs.ravel():
        e = np.zeros(term.n_u)
        e[dof] = step
        fd_r = (term.residual(u + e, 0) - term.residual(u - e, 0)) / (2 * step)
        assert np.abs(fd_r - K[:, dof].toarray().ravel()).max() <= 1e-7 * abs(K).max()
        fd_e = (term.energy(u + e) - term.energy(u - e)) / (2 * step)
        assert fd_e == pytest.approx(term.residual(u, 0)[dof], abs=1e-7 * abs(K).max() * 1e-5)


@pytest.mark.parametrize("axis", [0, 1])
def test_exact_cylinder_energy(plate, axis):
    X = plate.assembler.basis.doflocs
    kappa = 300.0
    R = 1.0 / kappa
    r = R + (X[2] - plate.t)
    phi = X[axis] / R
    u = np.zeros_like(X)
    u[axis] = r * np.sin(phi) - X[axis]
    u[2] = plate.t - R + r * np.cos(phi) - X[2]
    area = 0.25 * plate.length * plate.width
    expected = 0.5 * plate.bending.modulus * kappa**2 * area
    assert plate.bending.energy(u.T.ravel()) == pytest.approx(expected, rel=1e-3)


def test_translation_is_free_and_anticlastic_coupling():
    grid = np.arange(25).reshape(5, 5)
    term = GridBending(grid, (0.1, 0.1), 2.0, 0.3, 75, mirror=(True, True))
    u = np.zeros((25, 3))
    u[:, 2] = 1.0
    assert term.energy(u.ravel()) <= 1e-14 * 2.0 / 0.1**4  # round-off of D/h^4
    # small-slope saddle z = (k1 x^2 + k2 y^2)/2: W = D/2 (k1^2 + k2^2 + 2 nu k1 k2) A
    x, y = np.meshgrid(np.arange(5) * 0.1, np.arange(5) * 0.1, indexing="ij")
    for k1, k2 in ((1e-3, 1e-3), (1e-3, -1e-3)):
        u[:, 2] = 0.5 * (k1 * x**2 + k2 * y**2).ravel()
        expected = 0.5 * 2.0 * (k1**2 + k2**2 + 2 * 0.3 * k1 * k2) * 0.4 * 0.4
        assert term.energy(u.ravel()) == pytest.approx(expected, rel=0.05)


@pytest.mark.parametrize("parity", [(1, 1), (-1, 1), (1, -1), (-1, -1)])
def test_quarter_lattice_is_a_quarter_of_the_full_lattice_in_every_symmetry_class(parity):
    """A field of the given parity about x = 0 and y = 0 on the full lattice (no mirror, free
    edges all round) has exactly 4x the energy of its quarter with ``parity``."""
    n, h = 4, 0.1  # quarter: nodes 0..n; full: -n..n
    coords = np.arange(-n, n + 1) * h
    X, Y = np.meshgrid(coords, coords, indexing="ij")
    rng = np.random.default_rng(3)
    base = rng.standard_normal((3, n + 1, n + 1))
    field = np.zeros((3, 2 * n + 1, 2 * n + 1))
    for c in range(3):
        # component c's parity about x = 0: the field's parity, flipped for u_x (normal to it)
        px = parity[0] * (-1 if c == 0 else 1)
        py = parity[1] * (-1 if c == 1 else 1)
        q = base[c].copy()
        if px == -1:
            q[0, :] = 0.0
        if py == -1:
            q[:, 0] = 0.0
        field[c, n:, n:] = q
        field[c, :n, n:] = px * q[:0:-1, :]
        field[c, n:, :n] = py * q[:, :0:-1]
        field[c, :n, :n] = px * py * q[:0:-1, :0:-1]
    full_grid = np.arange((2 * n + 1) ** 2).reshape(2 * n + 1, 2 * n + 1)
    full = GridBending(full_grid, (h, h), 2.0, 0.3, 3 * full_grid.size, mirror=(False, False))
    quarter_grid = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    quarter = GridBending(quarter_grid, (h, h), 2.0, 0.3, 3 * quarter_grid.size,
                          mirror=(True, True), parity=parity)
    u_full = np.moveaxis(field, 0, -1).reshape(-1, 3).ravel()
    u_quarter = np.moveaxis(field[:, n:, n:], 0, -1).reshape(-1, 3).ravel()
    assert full.energy(u_full) == pytest.approx(4.0 * quarter.energy(u_quarter), rel=1e-12)
    assert X.shape == Y.shape  # lattice built as intended
