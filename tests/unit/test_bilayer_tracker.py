"""The bilayer's stability watch (EigenTracker) factorizes each class tangent once per step:
the inertia of that LDL^T is its Sylvester count and, while the count says stable, the same
factorization is Lanczos' shift-invert operator at shift 0.

Expected values by an independent route: each class's lowest eigenvalues by a fresh
``lowest_eigenpairs`` of the same pencil (its own factorization, no start vector), and the
inertia by ``linear.inertia`` of the tangent (tolerance 1e-8 relative on the eigenvalues:
ARPACK's own tolerance is 1e-10)."""

import numpy as np
import pytest

from lce_cli.config import load_case
from lce_cli.scenes import bilayer as B
from lce_cli.scenes.bilayer_stability import EigenTracker
from lce_cli.solver import linear
from lce_cli.solver.continuation import load_control
from lce_cli.solver.stability import lowest_eigenpairs, stability_mass, stability_tangent

BACKENDS = ["scipy"] + (["pardiso"] if linear.pardiso_available() else [])


@pytest.fixture(scope="module")
def plate_and_states():
    case = load_case({"scene": "bilayer"}, ["geometry.length=1mm", "geometry.width=0.75mm",
                                            "mesh.element_size=0.25mm", "mesh.min_elements=2",
                                            "mesh.thickness_elements=1"])
    plate = B.Plate(case)
    states = [(0.0, plate.problem.initial_state())]
    result = load_control(plate.problem, states[0][1], 0.0, 0.5, initial_step=0.25,
                          min_step=1e-4, max_step=0.25, keep_states=False,
                          newton_options={"rtol": case.analysis.rtol})
    states.append((0.5, result.final_state))
    return plate, states


@pytest.mark.parametrize("backend", BACKENDS)
def test_one_factorization_per_class_and_step_gives_the_independent_values(
        plate_and_states, backend, monkeypatch):
    plate, states = plate_and_states
    classes = ("SS", "AS", "SA", "AA")
    calls = {"factorize": 0, "inertia": 0}

    def counted(name, function):
        def wrapper(*args, **kwargs):
            calls[name] += 1
            return function(*args, **kwargs)
        return wrapper

    with linear.preferred_backend(backend):
        tracker = EigenTracker(plate, 2, classes)
        for step, (s, state) in enumerate(states):
            with monkeypatch.context() as patch:
                patch.setattr(linear, "factorize", counted("factorize", linear.factorize))
                patch.setattr(linear, "inertia", counted("inertia", linear.inertia))
                calls.update(factorize=0, inertia=0)
                lowest = tracker(step, s, state)
            # stable states: one decomposition per class serves its count and its Lanczos
            # solve (there were two: linear.inertia, then Lanczos' own factorization)
            assert tracker.unstable[-1] == (0, 0, 0, 0)
            assert calls == {"factorize": len(classes), "inertia": 0}
            for name, value in zip(classes, lowest, strict=True):
                view = plate.stability_view(name)
                tangent = stability_tangent(view, state, s)
                count = 2 if name == "SS" else 1
                expected = lowest_eigenpairs(tangent, stability_mass(view), count)[0][0]
                assert value == pytest.approx(expected, rel=1e-8)
                counts = linear.inertia(tangent)
                if counts is not None:  # the tracker's count is the independent one's
                    assert counts[1] - tracker._negatives0[name] == 0
    assert np.all(np.isfinite(np.array(tracker.rows)))
