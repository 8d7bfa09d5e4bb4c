"""Curvature measures of the bilayer scene on exact surfaces: a cylinder of known radius
(either axis) and a flat plate.  Expected values are the imposed curvatures."""

import pytest

from lce_cli.config import load_case
from lce_cli.scenes import bilayer as B


@pytest.fixture(scope="module")
def plate():
    case = load_case({"scene": "bilayer"}, ["geometry.length=2mm", "geometry.width=1.5mm",
                                            "mesh.element_size=0.25mm"])
    return B.Plate(case)


@pytest.mark.parametrize("axis", [0, 1])
@pytest.mark.parametrize("curvature", [800.0, -300.0])
def test_cylinder_curvatures_are_recovered(plate, axis, curvature):
    state = B.cylinder_state(plate, curvature, axis, 1.0)
    values = plate.curvatures(plate.problem.full_state(state, 1.0))
    curved, straight = (("parallel", "perpendicular") if axis == 0
                        else ("perpendicular", "parallel"))
    # second differences on a circle: relative error O((kappa h)^2), (kappa h)^2 = 1e-2 at the
    # 0.125 mm node spacing and 800 /m (measured 2.5e-3)
    assert values[f"curvature_{curved}"] == pytest.approx(curvature, rel=5e-3)
    assert values[f"curvature_{curved}_mean"] == pytest.approx(curvature, rel=5e-3)
    # turning angle over chord-summed arc length: exact up to the chord error (1e-4 here)
    assert values[f"curvature_{curved}_overall"] == pytest.approx(curvature, rel=1e-3)
    for name in ("", "_mean", "_overall"):
        assert abs(values[f"curvature_{straight}{name}"]) < 1e-6 * abs(curvature)


def test_flat_plate_has_no_curvature(plate):
    values = plate.curvatures(plate.problem.full_state(plate.problem.initial_state(), 0.0))
    assert all(abs(values[k]) < 1e-9 for k in values if k.startswith("curvature"))
    assert values["height"] == 0.0
