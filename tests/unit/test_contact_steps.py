"""A continuation step that starts clear of a wall is shortened until its predictor presses at
most mu_max / penalty into it (FEProblem.step_fraction, used by load_control).

The scene: a plane-strain block whose bottom is moved up rigidly by s * lift (no eigen-stretch,
so every equilibrium is the rigid translation), under a wall a gap g0 above its top.  The
block first touches at s = g0 / lift; a predictor of the translation to s presses
s * lift - g0 in, so the fraction that presses exactly delta = mu / penalty is
(g0 + delta) / (s * lift), computed here from those numbers alone."""

from __future__ import annotations

import numpy as np
import pytest
from skfem import MeshQuad

from lce_cli.contact.walls import PenaltyWall
from lce_cli.forms.mixed import MixedAssembler
from lce_cli.material.thermo import ThermalLoad
from lce_cli.model import Constraints, FEProblem, Region
from lce_cli.solver.continuation import load_control

WIDTH, HEIGHT, GAP, LIFT = 1.0, 0.5, 0.2, 1.0
SHEAR_MODULUS, PENALTY = 2.0, 2.0e4


def _block():
    mesh = MeshQuad.init_tensor(np.linspace(0, WIDTH, 5), np.linspace(0, HEIGHT, 3))
    assembler = MixedAssembler(mesh, "plane_strain", order=2)
    x = assembler.basis.doflocs
    bottom = np.flatnonzero(np.isclose(x[1], 0.0))
    fixed = np.concatenate([2 * bottom, 2 * bottom + 1])

    def prescribed(s):
        out = np.zeros(assembler.n_u)
        out[2 * bottom + 1] = s * LIFT
        return out

    wall = PenaltyWall(assembler.basis, lambda p: np.isclose(p[1], HEIGHT), (0.0, -1.0),
                       -(HEIGHT + GAP), PENALTY)
    load = ThermalLoad(0.26, 0.0, 80.5, 30.0, 40.0, (1.0, 0.0, 0.0))  # beta = 0: no stretch
    problem = FEProblem(assembler, [Region("block", np.arange(mesh.nelements), SHEAR_MODULUS,
                                           0.0)], load,
                        Constraints(assembler.n_u, fixed, offset=prescribed), extra_terms=[wall])
    return problem, wall


def _translation(problem, s):
    """The free-unknown vector of the rigid translation by s * LIFT (pressures zero)."""
    state = np.zeros(problem.size)
    n_u = problem.assembler.n_u
    full = np.zeros(n_u)
    full[1::2] = s * LIFT
    mapped = np.flatnonzero(problem.mapping[:n_u] >= 0)
    state[problem.mapping[mapped]] = full[mapped]
    return state


def test_fraction_of_a_step_into_the_wall():
    problem, wall = _block()
    delta = SHEAR_MODULUS / PENALTY
    target = 0.5  # the predictor presses 0.5 - 0.2 = 0.3 in
    fraction = problem.step_fraction(_translation(problem, 0.0), 0.0,
                                     _translation(problem, target), target)
    assert fraction == pytest.approx((GAP + delta) / (target * LIFT), rel=1e-12)
    # its predictor presses exactly delta in
    shortened = fraction * target
    assert wall.gap(problem.full_state(_translation(problem, shortened), shortened),
                    shortened).min() == pytest.approx(-delta, rel=1e-9)


def test_a_step_clear_of_the_wall_or_already_in_contact_keeps_its_length():
    problem, _ = _block()
    clear = problem.step_fraction(_translation(problem, 0.0), 0.0,
                                  _translation(problem, 0.1), 0.1)
    shallow = problem.step_fraction(_translation(problem, 0.0), 0.0,
                                    _translation(problem, 0.2 + 0.5 * SHEAR_MODULUS / PENALTY),
                                    0.2 + 0.5 * SHEAR_MODULUS / PENALTY)
    touching = problem.step_fraction(_translation(problem, 0.21), 0.21,
                                     _translation(problem, 0.6), 0.6)
    assert (clear, shallow, touching) == (1.0, 1.0, 1.0)


def test_load_control_enters_contact_at_the_shortened_step():
    """From s = 0 in one step of 0.5: the first point past the touch (s = 0.2) is the one whose
    predictor pressed delta in, and the path still reaches s = 0.5 in contact."""
    problem, wall = _block()
    delta = SHEAR_MODULUS / PENALTY
    path = load_control(problem, problem.initial_state(), 0.0, 0.5, initial_step=0.5,
                        min_step=1e-6)
    assert path.status == "completed"
    assert path.load_parameters[1] == pytest.approx((GAP + delta) / LIFT, rel=1e-9)
    final = problem.full_state(path.final_state, 0.5)
    assert wall.gap(final, 0.5).min() < 0.0  # pressed against the wall at the end
