"""Symmetry classes of the bilayer quarter model: each rigid-body mode of the full plate obeys
exactly the symmetry-plane conditions of the class it is assigned to (so the point supports
remove exactly those), and every class's tangent at the flat state is positive definite on
its constraint kernel (no rigid mode left, nothing singular)."""

import numpy as np
import pytest

from lce_cli.config import load_case
from lce_cli.scenes import bilayer as B
from lce_cli.solver.stability import lowest_eigenpairs, stability_mass, stability_tangent

RIGID = {"T_x": "AS", "T_y": "SA", "T_z": "SS", "R_x": "SA", "R_y": "AS", "R_z": "AA"}


@pytest.fixture(scope="module")
def plate():
    case = load_case({"scene": "bilayer"}, ["geometry.length=1mm", "geometry.width=0.75mm",
                                            "mesh.element_size=0.25mm", "mesh.min_elements=2",
                                            "mesh.thickness_elements=1"])
    return B.Plate(case)


def rigid_mode(X: np.ndarray, name: str) -> np.ndarray:
    u = np.zeros_like(X)
    axis = "xyz".index(name[-1])
    if name[0] == "T":
        u[axis] = 1.0
    else:  # infinitesimal rotation about the axis: u = e_axis x X
        u = np.cross(np.eye(3)[axis], X.T).T
    return u.T.ravel()


def plane_dofs(plate, name: str) -> np.ndarray:
    """The symmetry-plane conditions of class ``name``, encoded here from the reflection rule:
    symmetric about x = 0 -> u_x = 0 there, antisymmetric -> u_y = u_z = 0 (likewise y = 0)."""
    X = plate.assembler.basis.doflocs
    on_x0, on_y0 = np.flatnonzero(np.abs(X[0]) < 1e-12), np.flatnonzero(np.abs(X[1]) < 1e-12)
    comps_x = [0] if name[0] == "S" else [1, 2]
    comps_y = [1] if name[1] == "S" else [0, 2]
    return np.unique(np.concatenate([3 * on_x0 + c for c in comps_x]
                                    + [3 * on_y0 + c for c in comps_y]))


@pytest.mark.parametrize("mode", sorted(RIGID))
def test_each_rigid_mode_belongs_to_its_class_only(plate, mode):
    u = rigid_mode(plate.assembler.basis.doflocs, mode)
    for name in ("SS", "AS", "SA", "AA"):
        planes = plane_dofs(plate, name)
        assert np.allclose(u[planes], 0.0, atol=1e-15) == (name == RIGID[mode]), (mode, name)
        fixed = plate.class_constraints(name).fixed
        points = np.setdiff1d(fixed, planes)
        assert set(planes) <= set(fixed) and 1 <= points.size <= 2
        if name == RIGID[mode]:  # the class's point supports stop the mode
            assert not np.allclose(u[points], 0.0)


@pytest.mark.parametrize("name", ["SS", "AS", "SA", "AA"])
def test_every_class_is_positive_definite_at_the_flat_state(plate, name):
    view = plate.stability_view(name)
    state = plate.problem.initial_state()
    values, _ = lowest_eigenpairs(stability_tangent(view, state, 0.0), stability_mass(view), 2)
    assert values[0] > 1e-3 * values[1] > 0, values
