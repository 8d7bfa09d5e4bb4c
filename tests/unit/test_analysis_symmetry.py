"""Symmetry planes and parity classes (lce_cli.analysis.symmetry).

The decisive check: the lowest eigenvalues of a full clamped strip equal the union of the
lowest eigenvalues of the 2^k parity classes posed on its 1/2^k part (the tangent splits
exactly at a symmetric state).  The expected values come from the full model, an independent
route that uses no symmetry at all.
"""

import numpy as np
import pytest
from skfem import MeshQuad

from lce_cli.analysis.symmetry import (
    SymmetryPlane,
    class_fixed_dofs,
    class_rigid_modes,
    director_keeps,
    kept_planes,
    mirror_field,
    parity_classes,
    rigid_modes,
)
from lce_cli.forms.mixed import MixedAssembler
from lce_cli.material.thermo import ThermalLoad
from lce_cli.model import Constraints, FEProblem, Region
from lce_cli.solver.stability import lowest_eigenpairs

X0 = SymmetryPlane("x0", 0, 0.0, "alpha")
Y0 = SymmetryPlane("y0", 1, 0.0, "beta")
Z0 = SymmetryPlane("z0", 2, 0.0, "gamma")


def test_classes_count_order_and_labels():
    classes = parity_classes([X0, Y0, Z0], combined={frozenset({"y0", "z0"}): "twist"})
    assert len(classes) == 8
    assert classes[0].is_fundamental and classes[0].label == "fundamental"
    assert [c.name for c in classes[1:4]] == ["ASS", "SAS", "SSA"]
    assert [c.label for c in classes[1:4]] == ["alpha", "beta", "gamma"]
    assert {c.label for c in classes if c.name == "SAA"} == {"twist"}
    assert {c.label for c in classes if c.name == "AAS"} == {"alpha+beta"}
    assert parity_classes([])[0].name == "" and len(parity_classes([])) == 1


@pytest.mark.parametrize("director, keeps", [
    ([0, 0, 1], (True, True, True)),
    ([1, 0, 0], (True, True, True)),
    ([0, 0.5, 0.866], (True, False, False)),
    ([1, 1, 0], (False, False, True)),
    ([0, 0, -1], (True, True, True)),
])
def test_director_keeps_planes(director, keeps):
    assert tuple(director_keeps(p, director) for p in (X0, Y0, Z0)) == keeps
    kept, notes = kept_planes([X0, Y0, Z0], director)
    assert len(kept) == sum(keeps) and len(notes) == 3 - sum(keeps)
    assert all("breaks" in note for note in notes)


def test_rigid_modes_fall_into_their_classes():
    """The bilayer's quarter model (planes x = 0, y = 0): SS holds T_z, AS holds T_x and R_y,
    SA T_y and R_x, AA R_z - checked against the reflection of each mode's field."""
    classes = {c.name: c for c in parity_classes([X0, Y0])}
    assert class_rigid_modes(classes["SS"], 3) == ["T_z"]
    assert class_rigid_modes(classes["AS"], 3) == ["T_x", "R_y"]
    assert class_rigid_modes(classes["SA"], 3) == ["T_y", "R_x"]
    assert class_rigid_modes(classes["AA"], 3) == ["R_z"]
    # independent route: reflect each mode's field numerically and compare
    rng = np.random.default_rng(0)
    points = rng.uniform(-1, 1, size=(3, 20))
    image = X0.reflect(points)
    modes, modes_image = rigid_modes(points, 3), rigid_modes(image, 3)
    for name, u in modes.items():
        u_image = modes_image[name].reshape(-1, 3) * np.array([-1.0, 1.0, 1.0])  # R u(R x)
        parity = 1 if np.allclose(u_image, u.reshape(-1, 3)) else -1
        assert np.allclose(u_image, parity * u.reshape(-1, 3))
        in_symmetric = name in class_rigid_modes(classes["SS"], 3) + class_rigid_modes(
            classes["SA"], 3)
        assert (parity > 0) == in_symmetric, name


def test_mirror_field_restores_a_field_of_known_parity():
    full = MeshQuad.init_tensor(np.linspace(-1, 1, 9), np.linspace(0, 1, 3))
    half = MeshQuad.init_tensor(np.linspace(-1, 0, 5), np.linspace(0, 1, 3))
    plane = SymmetryPlane("x0", 0, 0.0)

    def field(p, parity):  # u(Rx) = parity R u(x)
        x, y = p
        return np.stack([x * (1 + y), (x**2 + 1) * y], axis=1) if parity > 0 else \
            np.stack([x**2 + y, x * y], axis=1)

    for parity in (1, -1):
        values = mirror_field(half.p, field(half.p, parity), full.p, [(plane, parity)], 1.0)
        # the half mesh is on x <= 0 here: mirror_field reflects nodes beyond the plane
        assert np.allclose(values, field(full.p, parity), atol=1e-14)


def _strip_problem(mesh, fixed_predicates, dim_components):
    assembler = MixedAssembler(mesh, "plane_strain")
    load = ThermalLoad(alpha=0.26, beta=0.5, T_NI=80.5, T_reference=52.4, T_final=80.5,
                       director=(0.0, 0.0, 1.0), convention="multiplicative")
    x = assembler.basis.doflocs
    fixed = [np.flatnonzero(pred(x))[:, None] * 2 + np.array(comps)[None, :]
             for pred, comps in zip(fixed_predicates, dim_components, strict=True)]
    fixed = np.unique(np.concatenate([f.ravel() for f in fixed]))
    return assembler, FEProblem(assembler, [Region("lce", np.arange(mesh.nelements), 2e4)],
                                load, Constraints(assembler.n_u, fixed))


def test_class_spectra_union_equals_the_full_spectrum():
    """A strip clamped at x = +-L/2 under the eigen-stretch at s = 0.3 (a symmetric state):
    its 6 lowest eigenvalues equal the 6 lowest of the union over the four classes of the
    quarter x, y >= 0 (planes x = 0 and y = 0), to 1e-8 relative."""
    length, width = 4.0, 1.0
    tol = 1e-9
    full_mesh = MeshQuad.init_tensor(np.linspace(-length / 2, length / 2, 17),
                                     np.linspace(-width / 2, width / 2, 5))
    s = 0.3
    _, full = _strip_problem(full_mesh, [lambda x: np.abs(np.abs(x[0]) - length / 2) < tol],
                             [[0, 1]])
    state = full.initial_state()
    from lce_cli.solver.newton import newton

    state = newton(full, state, s).state
    expected, _ = lowest_eigenpairs(full.tangent(state, s), full.mass(), 6, shift=-1.0)

    quarter_mesh = MeshQuad.init_tensor(np.linspace(0, length / 2, 9),
                                        np.linspace(0, width / 2, 3))
    planes = [SymmetryPlane("x0", 0, 0.0, "antisymmetric"), SymmetryPlane("y0", 1, 0.0, "w")]
    values = []
    for parity_class in parity_classes(planes):
        assembler = MixedAssembler(quarter_mesh, "plane_strain")
        x = assembler.basis.doflocs
        fixed = class_fixed_dofs(x, 2, parity_class, tol)
        clamp = np.flatnonzero(np.abs(x[0] - length / 2) < tol)
        fixed = np.unique(np.concatenate([fixed, 2 * clamp, 2 * clamp + 1]))
        problem = FEProblem(assembler, [Region("lce", np.arange(quarter_mesh.nelements), 2e4)],
                            full.load, Constraints(assembler.n_u, fixed))
        # the class's state at s: the fundamental path is symmetric, so solve it in the class
        # SS and map it to every class by the same nodal values (pressures included)
        if parity_class.is_fundamental:
            class_state = newton(problem, problem.initial_state(), s).state
            full_quarter = problem.full_state(class_state, s)
        tangent = problem.tangent_at_full(full_quarter, s)
        found, _ = lowest_eigenpairs(tangent, problem.mass(), 3, shift=-1.0)
        values.extend(found)
    union = np.sort(values)[:6]
    # the quarter's mass is a quarter of the full body's: eigenvalues mu = K/M are the same
    assert np.allclose(union, expected, rtol=1e-8), (union, expected)
