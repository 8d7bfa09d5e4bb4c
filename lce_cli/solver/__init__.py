"""Nonlinear solvers on an abstract Problem (see docs/internals.md): linear solves, Newton,
continuation (load control, pseudo-arclength) and stability (eigenpairs, critical points,
linearised buckling). Nothing here knows about YAML, meshes or plots."""

from .continuation import PathResult, arclength, load_control
from .errors import ConvergenceError, LinearSolverError, SolverError, StepTooSmallError
from .linear import factorize, solver_name
from .newton import NewtonResult, newton
from .stability import (
    CriticalPoint,
    LinearBuckling,
    StabilityMonitor,
    drift_check,
    linear_buckling,
    locate_critical,
    lowest_eigenpairs,
    monitor,
)

__all__ = [
    "ConvergenceError",
    "CriticalPoint",
    "LinearBuckling",
    "LinearSolverError",
    "NewtonResult",
    "PathResult",
    "SolverError",
    "StabilityMonitor",
    "StepTooSmallError",
    "arclength",
    "drift_check",
    "factorize",
    "linear_buckling",
    "load_control",
    "locate_critical",
    "lowest_eigenpairs",
    "monitor",
    "newton",
    "solver_name",
]
