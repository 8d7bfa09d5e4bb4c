"""Nonlinear solvers on an abstract Problem (see docs/internals.md): linear solves, Newton,
continuation (load control, pseudo-arclength) and stability (eigenpairs, critical points,
linearised buckling). Nothing here knows about YAML, meshes or plots."""

from .errors import ConvergenceError, LinearSolverError, SolverError, StepTooSmallError
from .linear import factorize, solver_name
from .newton import NewtonResult, newton

__all__ = [
    "ConvergenceError",
    "LinearSolverError",
    "NewtonResult",
    "SolverError",
    "StepTooSmallError",
    "factorize",
    "newton",
    "solver_name",
]
