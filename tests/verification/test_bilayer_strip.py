"""The 3D bilayer FE at 35-80 degC against the finite-strain route, on the states the FE can
reach exactly: the cylinders of a wide plate's interior (lce_cli.theory.bilayer_strip).

The FE is the bilayer scene's (membrane film + film.bending 100 x D_f, 0.125 mm elements, 2 Q2
layers, analysis.rtol 1e-5) on a 4 mm strip one element wide along its straight axis.  The
expected values are computed here from bilayer_theory: the cylinder route WITH the FE's
bending modulus (then the discretisation is the only difference; tolerance 0.5 %, measured
<= 0.09 %, the largest at 35 degC where it is the Newton tolerance's), and WITHOUT it (the
regularisation's cost: 0.2-0.75 %, visible because it exceeds the FE's own error)."""

import numpy as np
import pytest

from lce_cli.config import load_case
from lce_cli.forms.membrane import plate_bending_modulus
from lce_cli.material.thermo import ThermalLoad
from lce_cli.scenes import bilayer as B
from lce_cli.theory import bilayer_strip as S
from lce_cli.theory import bilayer_theory as th

T_S, H, E_S, E_F, NU_F = 0.36e-3, 986e-9, 0.24e6, 3.25e9, 0.32
TEMPERATURES = (35.0, 70.0, 80.0)
TOL = 5e-3  # FE centre curvature vs the regularised route
# the same film model and mesh as cases/bilayer.yaml, stated explicitly
SETTINGS = ["film.model=membrane", "film.bending=100", "mesh.element_size=0.125mm",
            "mesh.thickness_elements=2", "analysis.rtol=1e-5"]


def strip_case(axis, extra=()):
    side = "geometry.length=4mm" if axis == "parallel" else "geometry.width=4mm"
    return load_case({"scene": "bilayer"}, SETTINGS + [side, *extra])


def route(T, axis, bending_multiple):
    G = ThermalLoad(0.26, 0.5, 80.5, 30.0, T, (1, 0, 0)).eigen_stretch_at(1.0)
    modulus = bending_multiple * plate_bending_modulus(E_F, H, NU_F)
    return th.cylinder_curvature_finite_strain(T_S, E_S / 3, H, E_F, NU_F, G, axis,
                                               bending_modulus=modulus)


def heated(axis, extra=()):
    strip = S.strip_plate(strip_case(axis, extra), axis)
    return strip, S.heat(strip, TEMPERATURES)


@pytest.fixture(scope="module", params=["parallel", "perpendicular"])
def path(request):
    return request.param, *heated(request.param)


def check_against_route(axis, strip, values, T):
    c = th.curved_axis(axis)
    fe = values["curvature_curved"]
    with_bending = route(T, axis, 100)
    bare = route(T, axis, 0)["kappa"][c]
    expected = with_bending["kappa"][c]
    cost = expected / bare - 1
    print(f"{axis} {T:g} degC: FE {fe:.5g}, route {expected:.5g} ({fe / expected - 1:+.2e}),"
          f" bare route {bare:.5g} ({fe / bare - 1:+.2e}; regularisation {cost:+.2e})")
    assert fe == pytest.approx(expected, rel=TOL)
    assert fe == pytest.approx(bare, rel=0.01)  # the regularisation costs < 1 %
    assert -0.01 < cost < -1e-3 and abs(fe) < abs(bare)  # ... and it is visible
    # the straight axis stays straight (the state is independent of it)
    assert abs(values["curvature_straight"]) < 1e-6 * abs(fe)
    assert abs(values["curvature_straight_mean"]) < 1e-6 * abs(fe)
    # the free uniform stretch along it is the route's (zero net force; the free end's
    # boundary layer shifts it by ~0.6 % of the strain on 4 mm, 0.3 % on 8 mm)
    a = with_bending["film_stretch"][1 - c]
    assert values["straight_stretch"] - 1 == pytest.approx(a - 1, rel=0.01)


@pytest.mark.parametrize("T", TEMPERATURES)
def test_strip_matches_the_cylinder_route(path, T):
    axis, strip, out = path
    check_against_route(axis, strip, out[T], T)


def test_strip_tangent_is_nonsingular_and_the_cylinders_stable(path):
    """The strip's constraints remove the rigid motions and nothing else; stability of the
    cylinders: along the director stable to 80 degC; across it the film is compressed along
    the director by 0.74 % at 80 degC, past what 100 x D_f holds on 0.125 mm elements
    (onset between 79.25 and 79.5 degC, -0.63 %): the FE state there is the route's, but an
    unstable equilibrium (the finer mesh holds it, see the slow test)."""
    axis, strip, out = path
    K = strip.problem.tangent(strip.problem.initial_state(), 0.0).toarray()
    values = np.linalg.eigvalsh(0.5 * (K + K.T))
    pressures = strip.problem.size - strip.problem.n_free_displacement
    assert np.count_nonzero(values < 0) == pressures
    assert np.abs(values).min() > 1e-12 * np.abs(values).max()
    unstable = {T: S.unstable_directions(strip, v["state"], v["load_parameter"])
                for T, v in out.items()}
    if axis == "parallel":
        assert unstable == {35.0: 0, 70.0: 0, 80.0: 0}
    else:
        assert unstable[35.0] == unstable[70.0] == 0 and unstable[80.0] > 0


def test_mirrored_bending_is_the_plate_term_on_a_cylinder_without_the_edge_couple():
    """The strip's film-bending term (far face a lattice symmetry plane): positive
    semidefinite, the GridBending energy for the exact cylinder, and row forces proportional
    to the rows' areas (the free edge's nu_f couple of the Plate's term is gone)."""
    case = strip_case("parallel", ["geometry.length=2mm"])
    mirror, free = S.strip_plate(case, "parallel"), S.strip_plate(case, "parallel",
                                                                  far_face="free")
    K = mirror.bending.matrix.toarray()
    assert np.abs(K - K.T).max() == 0.0
    assert np.linalg.eigvalsh(K).min() > -1e-12 * np.abs(K).max()
    full = mirror.problem.full_state(B.cylinder_state(mirror, 800.0, 0, 1.0), 1.0)
    assert mirror.bending.energy(full) == pytest.approx(free.bending.energy(full), rel=1e-10)
    force = mirror.bending.residual(full, 1.0).reshape(-1, 3)[mirror.top_grid[2:-2], 2]
    per_area = force / np.array([0.5, 1.0, 0.5])
    assert np.allclose(per_area, per_area[:, :1], rtol=1e-8)
    edge = free.bending.residual(full, 1.0).reshape(-1, 3)[free.top_grid[2:-2], 2]
    assert np.abs(edge[:, 1] / edge[:, 0] - 2.0).max() > 1.0  # not area-proportional


@pytest.mark.parametrize("axis", ["parallel", "perpendicular"])
def test_strip_measurement_is_the_plates_on_its_mirror_image(axis):
    """On an exact cylinder, the strip's curvatures (its one-element grid mirrored about the
    sliding plane) equal Plate.curvatures of a plate two elements wide."""
    case = strip_case(axis)
    strip = S.strip_plate(case, axis)
    wide = case.model_copy(deep=True)
    wide.mesh.min_elements = 1
    if axis == "parallel":
        wide.geometry.width = 4 * case.mesh.element_size
    else:
        wide.geometry.length = 4 * case.mesh.element_size
    plate = B.Plate(wide)
    assert plate.counts["xy"[strip.straight]] == 2
    name = ("curvature_parallel", "curvature_perpendicular")[strip.curved]
    for k in (600.0, -300.0):
        a = strip.curvatures(strip.problem.full_state(B.cylinder_state(strip, k, strip.curved,
                                                                       1.0), 1.0))
        b = plate.curvatures(plate.problem.full_state(B.cylinder_state(plate, k, strip.curved,
                                                                       1.0), 1.0))
        assert a["curvature_curved"] == pytest.approx(b[name], rel=1e-12)
        assert a["curvature_curved_mean"] == pytest.approx(b[name + "_mean"], rel=1e-12)
        assert a["curvature_curved"] == pytest.approx(k, rel=1e-3)
        assert abs(a["curvature_straight"]) < 1e-9 * abs(k)


@pytest.mark.slow
@pytest.mark.parametrize("axis", ["parallel", "perpendicular"])
def test_strip_matches_the_route_on_the_finer_mesh(axis):
    """0.0625 mm elements: the same agreement (measured <= 0.09 %), and the cylinder across
    the director is stable at 80 degC (the regularisation goes as D k^2)."""
    strip, out = heated(axis, ["mesh.element_size=0.0625mm"])
    for T, values in out.items():
        check_against_route(axis, strip, values, T)
        assert S.unstable_directions(strip, values["state"], values["load_parameter"]) == 0
