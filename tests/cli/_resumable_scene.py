"""A checkpointing stand-in for a scene, to test the pipeline's resume store end to end.

The real scenes' analyses are being rebuilt (lce_cli/analysis); this one shows the contract
they are to follow: heat the cuboid in ``temperature.steps`` equal load steps, record each
converged step, then ``recorder.checkpoint(...)``; on ``--resume`` start from
``recorder.resume_point(stage)``. ``LCE_TEST_STEP_DELAY`` (seconds) slows each step so a test
can kill the run mid-way.
"""

from __future__ import annotations

import os
import time

STAGE = "heating"


def analyse(scene, case, recorder):
    from lce_cli.scenes import cuboid
    from lce_cli.scenes.base import SceneResult, newton_options
    from lce_cli.solver.newton import newton

    problem = scene.problem
    steps = case.temperature.steps
    delay = float(os.environ.get("LCE_TEST_STEP_DELAY", "0"))
    start = recorder.resume_point(STAGE)
    if start is None:
        state, first = problem.initial_state(), 0
    else:
        state, first = start["state"], start["step"] + 1
    options = {k: v for k, v in newton_options(case).items() if k != "reuse_tangent"}
    for k in range(first, steps + 1):
        s = k / steps
        state = newton(problem, state, s, **options).state
        values = cuboid.stretches(scene, state, s)
        recorder.quantities.update(values)  # what a failure would keep
        recorder.record(k, s, state, values)
        recorder.checkpoint(STAGE, k, s, state, 1.0 / steps, {"stretch_z": values["stretch_z"]})
        time.sleep(delay)
    quantities = cuboid.stretches(scene, state, 1.0)
    return SceneResult(quantities, {name: "1" for name in quantities}, {})


def install() -> None:
    """Make get_scene('cuboid') return the cuboid with this analyse (in this process)."""
    import types

    import lce_cli.scenes as scenes
    from lce_cli.scenes import cuboid

    original = scenes.get_scene
    module = types.SimpleNamespace(build=cuboid.build, analyse=analyse)

    def get_scene(name):
        return module if name == "cuboid" else original(name)

    scenes.get_scene = get_scene
