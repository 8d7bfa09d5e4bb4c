"""The membrane film term: tangent vs finite differences, residual vs energy, invariance."""

import numpy as np
import pytest
import scipy.sparse as sp
from skfem import MeshHex

from lce_cli.forms.membrane import MembraneFilm
from lce_cli.forms.mixed import MixedAssembler


@pytest.fixture(scope="module")
def setup():
    mesh = MeshHex.init_tensor(np.linspace(0, 1, 3), np.linspace(0, 0.7, 3), np.linspace(0, 0.3, 2))
    assembler = MixedAssembler(mesh)
    film = MembraneFilm(assembler.basis, lambda x: x[2] > 0.3 - 1e-9, 0.01, 100.0, 0.3)
    return assembler, film


def test_tangent_matches_finite_differences(setup):
    assembler, film = setup
    u = 0.1 * np.random.default_rng(0).standard_normal(assembler.n_u)
    r, c, v = film.tangent(u, 0.0)
    K = sp.coo_matrix((v, (r, c)), shape=(assembler.n_u,) * 2).toarray()
    step = 1e-6
    fd = np.column_stack([(film.residual(u + step * e, 0) - film.residual(u - step * e, 0))
                          / (2 * step) for e in np.eye(assembler.n_u)])
    assert np.abs(K - fd).max() <= 1e-8 * np.abs(K).max()
    assert np.abs(K - K.T).max() <= 1e-12 * np.abs(K).max()


def test_residual_is_the_energy_gradient(setup):
    assembler, film = setup
    u = 0.05 * np.random.default_rng(1).standard_normal(assembler.n_u)
    step = 1e-6
    grad = np.array([(film.energy(u + step * e) - film.energy(u - step * e)) / (2 * step)
                     for e in np.eye(assembler.n_u)])
    assert grad == pytest.approx(film.residual(u, 0), abs=1e-8 * np.abs(grad).max())


def test_rigid_rotation_is_stress_free_and_uniaxial_stretch_energy(setup):
    assembler, film = setup
    X = assembler.basis.doflocs.T
    th = 0.7
    R = np.array([[np.cos(th), 0, np.sin(th)], [0, 1, 0], [-np.sin(th), 0, np.cos(th)]])
    u = (X @ R.T - X).ravel()
    assert np.abs(film.residual(u, 0)).max() < 1e-13
    stretch = np.zeros_like(X)
    stretch[:, 0] = 0.01 * X[:, 0]
    E11 = 0.5 * (1.01**2 - 1)
    expected = 0.7 * 0.01 * (0.5 * film.lame + film.shear) * E11**2  # area x h x w
    assert film.energy(stretch.ravel()) == pytest.approx(expected, rel=1e-12)
