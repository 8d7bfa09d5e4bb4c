"""Typed exceptions of the solver stage.

Callers (continuation, the pipeline, the CLI) react differently to a failed Newton solve (cut the
step back), a failed factorization (singular tangent: switch to a bordered system or report a
critical point) and a step that has been cut below its minimum (give up on the path), so each
failure mode has its own class; all derive from :class:`SolverError`.
"""

from __future__ import annotations


class SolverError(Exception):
    """Base class of every error raised by :mod:`lce_cli.solver`."""


class ConvergenceError(SolverError):
    """Newton iterations did not converge (NaN, divergence or iteration limit).

    ``residual_norms`` holds the history of residual norms so callers can log or inspect it;
    ``state`` the last iterate (useful for diagnostics only, it is not an equilibrium).
    """

    def __init__(self, message: str, residual_norms: list[float] | None = None,
                 state=None) -> None:
        super().__init__(message)
        self.residual_norms = list(residual_norms or [])
        self.state = state


class LinearSolverError(SolverError):
    """A factorization or a linear solve failed (singular or non-finite matrix / solution)."""


class StepTooSmallError(SolverError):
    """Continuation cut its step below the allowed minimum without regaining convergence."""

    def __init__(self, message: str, load_parameter: float | None = None,
                 step_size: float | None = None) -> None:
        super().__init__(message)
        self.load_parameter = load_parameter
        self.step_size = step_size
