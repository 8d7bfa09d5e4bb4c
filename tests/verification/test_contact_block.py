"""Verification of the penalty wall inside the full model: an incompressible block cooled so
that it grows along its director (the wall normal) into a rigid wall touching its top face.

Eigen-stretch: ThermalLoad maps s linearly to r, r(s) = r_ref + s (r_final - r_ref); with
T_final < T_ref (cooling) r grows, so the multiplicative eigen-stretch along the director
rho = r(s)/r_ref > 1 and the block wants to lengthen by rho along n, but the wall stops it.

Analytic route (homogeneous block: frictionless wall on top, frictionless rollers below, free
sides).  The state is uniform, F = diag(lambda_x, lambda, [lambda_z]), and F_e = F G^-1 is
isochoric, so with a = lambda / rho the elastic stretch is diag(1/a, a, 1) in generalised plane
strain (F_33 = G_33 keeps the out-of-plane direction stress-free) and
diag(a^-1/2, a^-1/2, a) in 3D.  The reduced energy W(lambda) (pressure eliminated by the
traction-free sides, det G = 1) gives the nominal stress along n:

    2D:  W = mu/2 (a^2 + a^-2 - 2),   -P = mu (a^-3 - a) / rho
    3D:  W = mu/2 (a^2 + 2/a - 3),    -P = mu (a^-2 - a) / rho

The top face sits at H + delta (delta = penetration, lambda = 1 + delta/H), and equilibrium
with the wall is eps delta = -P(lambda): one scalar equation per penalty, solved here by
brentq.  As eps -> infinity, delta ~ -P/eps -> 0 and the force per reference area tends to
the rigid-wall value -P at a = 1/rho: mu (rho^2 - rho^-2) in 2D, mu (rho - rho^-2) in 3D.
Q2/P1disc represents the uniform state exactly, so the finite-element penetration and force
must match the penalty equation to solver tolerance for every penalty, not only in the limit.

Independent route (non-homogeneous block: the bottom clamped, so the sides barrel): the same
block with the top face held by a Dirichlet condition u_n = 0 (frictionless: tangential
displacement free).  The penalty solutions must converge to its reaction as eps grows, with
penetration ~ 1/eps.
"""

import numpy as np
import pytest
from scipy.optimize import brentq
from skfem import MeshHex, MeshQuad

from lce_cli.contact.walls import PenaltyWall, auto_penalty
from lce_cli.forms.mixed import MixedAssembler
from lce_cli.material.thermo import ThermalLoad
from lce_cli.model import Constraints, FEProblem, Region
from lce_cli.solver.continuation import load_control

MU = 20.0e3  # Pa
E = 3.0 * MU  # incompressible
L, H = 2.0e-3, 1.0e-3  # m
NEWTON = {"rtol": 1e-11, "atol": 1e-14, "max_iterations": 30}


def _load(dim):
    director = (0.0, 1.0, 0.0) if dim == 2 else (0.0, 0.0, 1.0)
    return ThermalLoad(0.26, 0.5, 80.5, 70.0, 50.0, director)  # cooling: r grows, rho > 1


def _dofs(nodes, component, dim):
    return dim * np.asarray(nodes) + component


def _block(dim, clamp_bottom: bool, top_dirichlet: bool, penalty: float | None):
    if dim == 2:
        mesh = MeshQuad.init_tensor(np.linspace(0, L, 9), np.linspace(0, H, 5))
        assembler = MixedAssembler(mesh, "generalized_plane_strain")
    else:
        mesh = MeshHex.init_tensor(np.linspace(0, L / 2, 3), np.linspace(0, L / 2, 3),
                                   np.linspace(0, H, 3))
        assembler = MixedAssembler(mesh, "3d")
    x = assembler.basis.doflocs
    up = dim - 1
    bottom = np.flatnonzero(np.isclose(x[up], 0.0))
    top = np.flatnonzero(np.isclose(x[up], H))
    if clamp_bottom:
        fixed = [_dofs(bottom, i, dim) for i in range(dim)]
    else:  # frictionless rollers; symmetry planes x = 0 (and y = 0) remove the rigid motions
        fixed = [_dofs(bottom, up, dim)]
        for i in range(dim - 1):
            fixed.append(_dofs(np.flatnonzero(np.isclose(x[i], 0.0)), i, dim))
    if top_dirichlet:
        fixed.append(_dofs(top, up, dim))
    fixed = np.unique(np.concatenate(fixed))
    extra = []
    if penalty is not None:
        normal = -np.eye(dim)[up]  # into the body (downward); wall plane x_up = H
        extra.append(PenaltyWall(assembler.basis, lambda p: np.isclose(p[up], H), normal,
                                 -H, penalty))
    problem = FEProblem(assembler, [Region("lce", np.arange(mesh.nelements), MU)], _load(dim),
                        Constraints(assembler.n_u, fixed), extra)
    path = load_control(problem, problem.initial_state(), 0.0, 1.0, initial_step=0.25,
                        min_step=1e-3, newton_options=NEWTON)
    full = problem.full_state(path.final_state, 1.0)
    internal = assembler.residual(full, problem.fields(1.0))[: assembler.n_u]
    reaction = {"bottom": internal[_dofs(bottom, up, dim)].sum(),
                "top": internal[_dofs(top, up, dim)].sum()}
    return problem, full, reaction, (extra[0] if extra else None)


def _analytic_penetration(dim, penalty):
    rho = _load(dim).eigen_stretch_at(1.0)[dim - 1, dim - 1]
    if dim == 2:
        stress = lambda a: MU * (a**-3 - a) / rho  # noqa: E731
    else:
        stress = lambda a: MU * (a**-2 - a) / rho  # noqa: E731
    return brentq(lambda d: penalty * d - stress((1 + d / H) / rho), 0.0, (rho - 1) * H,
                  xtol=1e-16, rtol=1e-14), stress(1.0 / rho)


@pytest.mark.parametrize("dim", [2, 3])
def test_homogeneous_block_matches_the_analytic_penalty_equilibrium(dim):
    penalty = auto_penalty(E, H / 4)
    _, full, reaction, wall = _block(dim, clamp_bottom=False, top_dirichlet=False,
                                     penalty=penalty)
    stats = wall.statistics(full[: wall.n_u])
    delta, _ = _analytic_penetration(dim, penalty)
    area = L if dim == 2 else (L / 2) ** 2
    assert stats["max_penetration"] == pytest.approx(delta, rel=1e-8)
    assert stats["contact_force"] == pytest.approx(penalty * delta * area, rel=1e-8)
    assert stats["max_contact_pressure"] == pytest.approx(penalty * delta, rel=1e-8)
    assert stats["contact_measure"] == pytest.approx(area, rel=1e-12)
    _, pressure = wall.pressure_profile(full)
    assert np.allclose(pressure, penalty * delta, rtol=1e-8)  # uniform
    # force balance: the rollers push the body up by what the wall pushes it down
    assert reaction["bottom"] == pytest.approx(stats["contact_force"], rel=1e-9)


def test_penalty_study_penetration_scales_as_inverse_penalty_and_force_converges():
    """Homogeneous 2D block at factors 10, 100, 1000 of E/h: the measured penetration follows
    1/eps (log-log slope -1) and the force tends to the rigid-wall value mu (rho^2 - rho^-2) L
    (N per metre of thickness), the error ~ 1/eps."""
    h = H / 4
    penalties = [auto_penalty(E, h, factor) for factor in (10.0, 100.0, 1000.0)]
    penetration, force = [], []
    for penalty in penalties:
        _, full, reaction, wall = _block(2, False, False, penalty)
        stats = wall.statistics(full)
        penetration.append(stats["max_penetration"])
        force.append(stats["contact_force"])
        assert reaction["bottom"] == pytest.approx(stats["contact_force"], rel=1e-9)
    slope = np.polyfit(np.log(penalties), np.log(penetration), 1)[0]
    assert slope == pytest.approx(-1.0, abs=0.02)
    _, rigid_stress = _analytic_penetration(2, penalties[0])
    rigid_force = rigid_stress * L
    rho = _load(2).eigen_stretch_at(1.0)[1, 1]
    assert rigid_force == pytest.approx(MU * (rho**2 - rho**-2) * L, rel=1e-12)
    errors = np.abs(np.array(force) - rigid_force) / rigid_force
    assert errors[-1] < 1e-2
    assert np.all(np.diff(errors) < 0)
    assert penetration[-1] / h < 1e-3


def test_clamped_block_converges_to_the_dirichlet_wall():
    """Non-homogeneous (barrelling) block: the penalty force converges to the reaction of the
    same block with the top face held by u_n = 0, the error and the penetration both ~ 1/eps,
    and the wall force balances the clamp reaction."""
    _, _, dirichlet, _ = _block(2, clamp_bottom=True, top_dirichlet=True, penalty=None)
    reference = -dirichlet["top"]  # what the top support pushes down with (positive)
    assert reference > 0 and dirichlet["bottom"] == pytest.approx(reference, rel=1e-9)
    h = H / 4
    penalties = [auto_penalty(E, h, factor) for factor in (10.0, 100.0, 1000.0)]
    penetration, errors = [], []
    for penalty in penalties:
        _, full, reaction, wall = _block(2, clamp_bottom=True, top_dirichlet=False,
                                         penalty=penalty)
        stats = wall.statistics(full)
        assert reaction["bottom"] == pytest.approx(stats["contact_force"], rel=1e-9)
        assert stats["contact_length"] == pytest.approx(L, rel=1e-12)  # all in contact
        penetration.append(stats["max_penetration"])
        errors.append(abs(stats["contact_force"] - reference) / reference)
    slope = np.polyfit(np.log(penalties), np.log(penetration), 1)[0]
    assert slope == pytest.approx(-1.0, abs=0.05)
    error_slope = np.polyfit(np.log(penalties), np.log(errors), 1)[0]
    assert error_slope == pytest.approx(-1.0, abs=0.1)
    assert errors[-1] < 1e-2
