"""The heating path's solvers, bound once to a case's analysis settings.

Every stage of the analysis (critical point, branch switch, post-buckling, events) advances
the same kind of path with the same options: load control with cut-back from one load
parameter to another, pseudo-arclength to the end of the load range, and a Newton correction
at a fixed load.  ``PathSolvers`` holds those options so that the stages see three callables
and no case.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def newton_options(case) -> dict:
    """The case's Newton settings (analysis.rtol/atol/max_newton_iterations/reuse_tangent)."""
    a = case.analysis
    return {"rtol": a.rtol, "atol": a.atol, "max_iterations": a.max_newton_iterations,
            "reuse_tangent": a.reuse_tangent}


@dataclass
class PathSolvers:
    step: float                       # the nominal load step (1 / temperature.steps)
    min_step: float
    max_steps: int | None
    newton_options: dict = field(default_factory=dict)
    arclength_tolerances: dict = field(default_factory=dict)

    @classmethod
    def from_case(cls, case) -> PathSolvers:
        a = case.analysis
        return cls(step=1.0 / case.temperature.steps, min_step=a.min_step,
                   max_steps=a.max_steps, newton_options=newton_options(case),
                   arclength_tolerances={"rtol": a.rtol, "atol": a.atol})

    def load_control(self, problem, state: np.ndarray, s_from: float, s_to: float,
                     callback=None, step: float | None = None,
                     initial_step: float | None = None):
        """Load control from s_from to s_to (steps of at most ``step``, default nominal; the
        first one ``initial_step``, e.g. the next step of a checkpoint being resumed)."""
        from lce_cli.solver.continuation import load_control

        step = self.step if step is None else step
        first = step if not initial_step or initial_step <= 0 else min(initial_step, step)
        return load_control(problem, state, s_from, s_to, callback=callback,
                            initial_step=first, min_step=self.min_step, max_step=step,
                            newton_options=self.newton_options, keep_states=False,
                            max_steps=self.max_steps)

    def advance(self, problem, state: np.ndarray, s_from: float, s_to: float,
                callback=None) -> np.ndarray:
        """The converged state at s_to, reached in one step (cut back if needed);
        ``callback(step, s, state, info)`` sees every converged point on the way."""
        if s_to == s_from:
            return self.newton(problem, state, s_to)
        return self.load_control(problem, state, s_from, s_to, callback=callback,
                                 step=abs(s_to - s_from)).final_state

    def arclength(self, problem, state: np.ndarray, s: float, callback=None):
        from lce_cli.solver.continuation import arclength

        return arclength(problem, state, s, load_end=1.0, step_size=self.step,
                         callback=callback, max_steps=self.max_steps, keep_states=False,
                         **self.arclength_tolerances)

    def arclength_to(self, problem, state: np.ndarray, s_from: float, s_to: float,
                     steps: int = 20) -> np.ndarray:
        """The state at s_to reached by pseudo-arclength from (state, s_from) in about
        ``steps`` steps: passes a sharp knee that a load step would jump across."""
        from lce_cli.solver.continuation import _euler_direction, arclength

        velocity = _euler_direction(problem, state, s_from)
        load_scale = float(np.linalg.norm(velocity)) if velocity is not None else 1.0
        load_scale = load_scale if np.isfinite(load_scale) and load_scale > 0 else 1.0
        # a step of the arclength norm sqrt(|du|^2 + c^2 ds^2) ~ sqrt(2) c ds on the way in
        step_size = np.sqrt(2.0) * load_scale * abs(s_to - s_from) / steps
        run = arclength(problem, state, s_from, load_end=s_to, step_size=step_size,
                        load_scale=load_scale, max_steps=50 * steps, keep_states=False,
                        **self.arclength_tolerances)
        if run.status != "completed":
            from lce_cli.solver.errors import SolverError

            raise SolverError(f"arclength did not reach s={s_to:.6g} ({run.status})")
        return run.final_state

    def newton(self, problem, guess: np.ndarray, s: float,
               max_iterations: int | None = None) -> np.ndarray:
        """Newton at s from ``guess``; ``max_iterations`` caps the case's limit (a corrector
        with a fallback fails early instead)."""
        from lce_cli.solver.newton import newton

        options = dict(self.newton_options)
        if max_iterations is not None:
            options["max_iterations"] = min(max_iterations, options.get("max_iterations",
                                                                        max_iterations))
        return newton(problem, guess, s, **options).state
