"""The results mesh of each linear cell type is what skfem's meshio export gives (the route
it replaces, to keep meshio out of a run's start-up)."""

from __future__ import annotations

import numpy as np
import pytest
from skfem import MeshHex, MeshQuad, MeshTet, MeshTri
from skfem.io.meshio import to_meshio

from lce_cli.scenes.base import output_mesh

X, Y, Z = np.linspace(0, 1, 3), np.array([0.0, 0.3, 1.1, 2.0]), np.array([0.0, 0.7])


@pytest.mark.parametrize("mesh", [MeshHex.init_tensor(X, Y, Z), MeshQuad.init_tensor(X, Y),
                                  MeshTet.init_tensor(X, Y, Z), MeshTri.init_tensor(X, Y)],
                         ids=["hex", "quad", "tet", "tri"])
def test_output_mesh_matches_skfem_to_meshio(mesh):
    expected = to_meshio(mesh)
    points, cells, cell_type = output_mesh(mesh)
    assert cell_type == expected.cells[0].type
    np.testing.assert_array_equal(points, expected.points)
    np.testing.assert_array_equal(cells, expected.cells[0].data)
