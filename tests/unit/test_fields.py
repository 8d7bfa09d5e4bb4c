"""Director patterns, temperature weights and the per-point eigen-stretch (material.fields).

Expected values are worked out by hand from the pattern definitions (the mesh contract), the
eigen-stretch against the scalar :func:`lce_cli.material.thermo.eigen_stretch`, and a
:class:`FieldLoad` with a constant director against the uniform :class:`ThermalLoad`, also
through the assembled residual of a model (the per-point path against the per-element one).
"""

import numpy as np
import pytest
from skfem import MeshHex, MeshTet

from lce_cli.forms.mixed import MixedAssembler
from lce_cli.material import fields
from lce_cli.material.thermo import ThermalLoad, eigen_stretch, order_stretch
from lce_cli.model import Constraints, FEProblem, Region

ROOT_HALF = np.sqrt(0.5)


def _columns(*points):
    return np.array(points, dtype=float).T  # (3, n)


def test_constant_director_is_the_normalised_vector_everywhere():
    points = np.zeros((3, 2, 5))
    n = fields.constant_director(points, [0.0, 3.0, 4.0])
    assert n.shape == (3, 2, 5)
    assert np.allclose(n, np.array([0.0, 0.6, 0.8])[:, None, None], atol=0, rtol=1e-15)


def test_twisted_nematic_turns_linearly_through_the_coordinate():
    # z from 0 to 2, start e_x, 90 deg right-handed about +z: e_x -> e_y
    points = _columns([5, 1, 0], [0, 0, 1], [3, -2, 2], [0, 0, -1], [0, 0, 7], [0, 0, 2 / 3])
    n = fields.twisted_nematic(points, "z", 0.0, 2.0, [1, 0, 0], 90.0)
    expected = _columns([1, 0, 0], [ROOT_HALF, ROOT_HALF, 0], [0, 1, 0],
                        [1, 0, 0], [0, 1, 0],  # clipped below start and above end
                        [np.cos(np.pi / 6), np.sin(np.pi / 6), 0])
    assert np.allclose(n, expected, atol=1e-15)


def test_twisted_nematic_about_another_axis_and_a_negative_twist():
    # about +x, start e_y: +90 deg gives e_z (x cross y = z); -90 deg gives -e_z
    points = _columns([1.0, 0, 0])
    plus = fields.twisted_nematic(points, [2.0, 0, 0], 0.0, 1.0, [0, 1, 0], 90.0)
    minus = fields.twisted_nematic(points, "x", 0.0, 1.0, [0, 1, 0], -90.0)
    assert np.allclose(plus[:, 0], [0, 0, 1], atol=1e-15)
    assert np.allclose(minus[:, 0], [0, 0, -1], atol=1e-15)


def test_splay_bend_turns_from_planar_to_the_axis():
    points = _columns([0, 0, 0.1], [0, 0, 0.2], [0, 0, 0.4], [9, 9, 0.3])
    n = fields.splay_bend(points, "z", 0.1, 0.4, [1, 0, 0])
    theta = np.deg2rad([0.0, 30.0, 90.0, 60.0])
    expected = np.array([np.cos(theta), np.zeros(4), np.sin(theta)])
    assert np.allclose(n, expected, atol=1e-15)


def test_azimuthal_and_radial_about_an_offset_axis():
    center = [1.0, 1.0, 0.0]
    points = _columns([2, 1, 5], [1, 3, 0], [0, 0, -2], [1, 1, 7])
    azimuthal = fields.azimuthal(points, center, "z")
    radial = fields.radial(points, center, [0, 0, 3.0])
    # z x (1, 0, 5) = (0, 1, 0); z x (0, 2, 0) = (-2, 0, 0); z x (-1, -1, -2) = (1, -1, 0)
    assert np.allclose(azimuthal, _columns([0, 1, 0], [-1, 0, 0],
                                           [ROOT_HALF, -ROOT_HALF, 0], [0, 0, 1]), atol=1e-15)
    assert np.allclose(radial, _columns([1, 0, 0], [0, 1, 0],
                                        [-ROOT_HALF, -ROOT_HALF, 0], [0, 0, 1]), atol=1e-15)


@pytest.mark.parametrize("pattern", [
    lambda p: fields.twisted_nematic(p, [1, 2, 2], -0.5, 0.5, [2, -1, 0], 137.0),
    lambda p: fields.splay_bend(p, "y", -1.0, 1.0, [0, 0, 1]),
    lambda p: fields.azimuthal(p, [0.1, 0.2, 0.3], [1, 1, 0]),
    lambda p: fields.radial(p, [0.1, 0.2, 0.3], "x"),
])
def test_every_pattern_gives_unit_directors_of_the_points_shape(pattern):
    points = np.random.default_rng(1).uniform(-1, 1, size=(3, 7, 4))
    n = pattern(points)
    assert n.shape == points.shape
    assert np.abs(np.linalg.norm(n, axis=0) - 1.0).max() < 1e-15


def test_pattern_inputs_are_checked():
    points = np.zeros((3, 2))
    with pytest.raises(ValueError, match="normal"):
        fields.twisted_nematic(points, "z", 0, 1, [1, 0, 1], 90)
    with pytest.raises(ValueError, match="normal"):
        fields.splay_bend(points, "z", 0, 1, [0, 0, 1])
    with pytest.raises(ValueError, match="differ"):
        fields.splay_bend(points, "z", 1, 1, [1, 0, 0])
    with pytest.raises(ValueError, match="axis"):
        fields.radial(points, [0, 0, 0], "w")
    with pytest.raises(ValueError, match=r"\(3, \.\.\.\)"):
        fields.azimuthal(np.zeros((2, 4)), [0, 0, 0], "z")


def test_linear_weight_interpolates_and_clips():
    points = _columns([0, 0, 0.0], [0, 0, 0.1], [0, 0, 0.2], [0, 0, 0.5], [0, 0, -1.0])
    w = fields.linear_weight(points, "z", (0.0, 0.2), (1.0, 0.5))
    assert np.allclose(w, [1.0, 0.75, 0.5, 0.0, 1.0], atol=1e-15)  # 0.5 -> -0.25 clipped


def test_point_data_weight_and_its_range_check():
    w = fields.point_data_weight(np.array([52.4, 66.45, 80.5]), 52.4, 80.5)
    assert np.allclose(w, [0.0, 0.5, 1.0], atol=1e-15)
    with pytest.raises(ValueError, match="between"):
        fields.point_data_weight(np.array([52.4, 90.0]), 52.4, 80.5)
    with pytest.raises(ValueError, match="between"):
        fields.point_data_weight(np.array([40.0]), 52.4, 80.5)


@pytest.mark.parametrize("convention", ["multiplicative", "additive"])
def test_eigen_stretch_field_equals_the_scalar_eigen_stretch(convention):
    rng = np.random.default_rng(2)
    directors = rng.standard_normal((3, 4, 3))
    r = rng.uniform(1.05, 1.4, size=(4, 3))
    G = fields.eigen_stretch_field(r, 1.3, directors, convention)
    assert G.shape == (3, 3, 4, 3)
    for e in range(4):
        for q in range(3):
            expected = eigen_stretch(r[e, q], 1.3, directors[:, e, q], convention)
            assert np.abs(G[:, :, e, q] - expected).max() < 1e-15
    assert np.isnan(fields.eigen_stretch_field(np.array([1.2, -0.1]), 1.3,
                                               directors[:, 0, :2], convention)[:, :, 1]).all()


def _load(convention="multiplicative"):
    return ThermalLoad(0.26, 0.5, 80.5, 52.4, 80.5, (0.3, 0.2, 1.0), convention)


@pytest.mark.parametrize("convention", ["multiplicative", "additive"])
def test_field_load_with_a_constant_director_is_the_thermal_load(convention):
    base = _load(convention)
    points = np.random.default_rng(3).uniform(size=(3, 5, 6))
    directors = fields.constant_director(points, base.director)
    for weight in (None, np.ones((5, 6))):
        load = fields.FieldLoad(base, directors, weight)
        for s in (0.0, 0.37, 1.0):
            G = load.eigen_stretch_at(s)
            assert G.shape == (3, 3, 5, 6)
            assert np.abs(G - base.eigen_stretch_at(s)[:, :, None, None]).max() < 1e-15
    # the ramp's temperatures and attributes are the base's
    assert load.temperature_at(0.5) == base.temperature_at(0.5)
    assert load.load_parameter_at(70.0) == base.load_parameter_at(70.0)
    assert (load.T_reference, load.T_final, load.convention) == (52.4, 80.5, convention)


def test_field_load_local_temperature_follows_the_weight():
    base = _load()
    directors = fields.constant_director(np.zeros((3, 1, 3)), [1, 0, 0])
    load = fields.FieldLoad(base, directors, np.array([[0.0, 0.4, 1.0]]))
    s = 0.6
    T_ramp = base.temperature_at(s)
    r = order_stretch(52.4 + 0.4 * (T_ramp - 52.4), 0.26, 0.5, 80.5)
    rho = r / base.r_reference
    G = load.eigen_stretch_at(s)
    assert np.abs(G[:, :, 0, 0] - np.eye(3)).max() < 1e-15  # w = 0 stays at T_ref
    assert np.abs(G[:, :, 0, 1] - np.diag([rho, rho**-0.5, rho**-0.5])).max() < 1e-14
    rho_ramp = base.order_stretch_at(s) / base.r_reference
    assert np.abs(G[:, :, 0, 2] - np.diag([rho_ramp, rho_ramp**-0.5, rho_ramp**-0.5])).max() \
        < 1e-15


@pytest.mark.parametrize("mesh_type", [MeshHex, MeshTet])
def test_constant_field_load_gives_the_residual_of_the_uniform_load(mesh_type):
    """Per-point G (3, 3, ne, nq) through FEProblem and the assembler against per-element G."""
    mesh = mesh_type.init_tensor(*(np.linspace(0, 1, 3),) * 3)
    assembler = MixedAssembler(mesh, "3d")
    base = _load()
    ne = mesh.nelements
    half = np.arange(ne) < ne // 2
    lower, upper = np.flatnonzero(half), np.flatnonzero(~half)
    directors = fields.constant_director(assembler.point_coordinates(lower), base.director)
    fixed = np.flatnonzero(np.isclose(assembler.basis.doflocs[0], 0.0))
    fixed = (3 * fixed[:, None] + np.arange(3)).ravel()

    def problem(field: bool):
        load = fields.FieldLoad(base, directors) if field else None
        regions = [Region("lce", lower, 1.0, load=load), Region("film", upper, 5.0, 0.1, False)]
        return FEProblem(assembler, regions, base, Constraints(assembler.n_u, fixed))

    uniform, pointwise = problem(False), problem(True)
    assert pointwise.fields(0.4).eigen_stretch.shape == (3, 3, ne, assembler.dx.shape[1])
    state = 0.005 * np.random.default_rng(4).standard_normal(uniform.size)  # no inverted point
    R_uniform, R_field = uniform.residual(state, 0.4), pointwise.residual(state, 0.4)
    assert np.abs(R_field - R_uniform).max() <= 1e-14 * np.abs(R_uniform).max()
    K_uniform = uniform.tangent(state, 0.4)
    assert abs(pointwise.tangent(state, 0.4) - K_uniform).max() <= 1e-14 * abs(K_uniform).max()


def test_a_field_of_the_wrong_shape_is_refused():
    mesh = MeshHex.init_tensor(*(np.linspace(0, 1, 2),) * 3)
    assembler = MixedAssembler(mesh, "3d")
    base = _load()
    wrong = fields.FieldLoad(base, np.ones((3, 1, 5)))  # 5 points, the rule has 27
    problem = FEProblem(assembler, [Region("lce", np.arange(1), 1.0, load=wrong)], base,
                        Constraints(assembler.n_u))
    with pytest.raises(ValueError, match="region 'lce'"):
        problem.fields(0.5)
