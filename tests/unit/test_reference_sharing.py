"""The critical stage's reference state: one factorization of K0 per class
(lce_cli.analysis.critical.PathStability.reference).

The lowest eigenvalue at the stress-free state (shift-invert Lanczos at shift 0) and the
linearised buckling load (Arnoldi on K0^-1 K_sigma, started from that eigenvalue's mode) share
K0's LDL^T.  Expected values: the same two numbers from the unshared route (the eigen-solve at
its own default shift, Arnoldi from the uniform vector, each with its own factorization), on
every parity class of the 3D valve at refinement 1.
"""

from __future__ import annotations

import math

import pytest

from lce_cli.analysis.critical import class_stage
from lce_cli.analysis.path import PathSolvers
from lce_cli.config import load_case
from lce_cli.scenes import microvalve
from lce_cli.solver import linear


@pytest.fixture(scope="module")
def model():
    case = load_case({"scene": "microvalve", "mesh": {"refinement": 1}})
    load = microvalve.thermal_load(case)
    planes, _ = microvalve.kept_planes(microvalve.symmetry_planes(case), case.lce.director)
    return case, microvalve.BeamModel(case, planes, None, load)


def _stage(case, beam, share: bool):
    classes = beam.classes()
    stage = class_stage(beam.problem(classes[0]),
                        {c.label: beam.problem(c) for c in classes[1:]},
                        PathSolvers.from_case(case))
    stage.share_reference = share
    return stage


def test_the_shared_reference_gives_the_unshared_answers_with_one_factorization_less(model):
    case, beam = model
    results, factorizations = {}, {}
    for share in (False, True):
        linear.clear_cache()
        stage = _stage(case, beam, share)
        state0 = stage.path.initial_state()
        before = linear.STATS["factorizations"]
        results[share] = {label: stage.reference(label, state0) for label in stage.views}
        factorizations[share] = linear.STATS["factorizations"] - before
    labels = list(results[False])
    assert len(labels) == 8
    for label in labels:
        (mu_own, s_own), (mu_shared, s_shared) = results[False][label], results[True][label]
        assert mu_shared == pytest.approx(mu_own, rel=1e-8), label
        if math.isinf(s_own):
            assert math.isinf(s_shared), label
        else:
            assert s_shared == pytest.approx(s_own, rel=1e-8), label
    # one factorization of K0 per class instead of two (the eigen-solve's and Arnoldi's)
    assert factorizations[True] == factorizations[False] - len(labels)


@pytest.mark.parametrize("share", [False, True])
def test_the_shift_is_set_before_the_prediction(model, share):
    """The prediction may check its point with an eigen-solve (the mesh scene does): the
    class's shift, -mu0 / 2, must be in place by then (with the default shift, next to zero
    at that point, the tetrahedral valve's shifted tangent was too nearly singular to solve).
    """
    case, beam = model
    stage = _stage(case, beam, share)
    seen = {}
    predict = stage.predict

    def recording(label, state, s, **shared):
        seen[label] = stage.shift[label]
        return predict(label, state, s, **shared)

    stage.predict = recording
    label = "sideways"
    mu0, _ = stage.reference(label, stage.path.initial_state())
    assert seen[label] == pytest.approx(-0.5 * mu0, rel=1e-12)
