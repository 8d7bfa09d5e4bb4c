"""How big a case's mesh is, before anything is built: unknowns, memory and time, roughly.

Why: ``mesh.refinement: 1000`` is a valid integer, and without this the run builds arrays
until NumPy fails to allocate tens of GiB (a traceback, minutes later). The element counts
come from :mod:`lce_cli.meshing` (pure functions of the case, which the scenes build their
meshes from), so the estimate cannot drift from what ``build`` makes; the cost model is a
fit to the measured figures of
docs/internals.md (peak memory and factorization time of the sparse direct solvers on the
3D beam meshes), deliberately on the generous side: it refuses only what cannot fit.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

# Memory per unknown of a sparse direct factorization (fill included), and a fixed base for
# the interpreter and libraries: 3D from the bench (10k dofs 0.56 GB, 49k 2.5 GB, 197k 6.9 GB
# PARDISO / 12.5 GB SuperLU: 35-64 kB per dof, the upper end taken); 2D fill is ~10x smaller.
BYTES_PER_DOF = {3: 64e3, 2: 6e3}
# quadratic tetrahedra with bubbles couple more unknowns per row: the 105k-unknown valve of
# cases/mesh_microvalve_tet.yaml peaked at 12.5 GB over its whole run (118 kB per unknown)
BYTES_PER_DOF_BY_ELEMENT = {"tetra": 120e3}
BASE_BYTES = 300e6
# The work of one model factorization (FACTORIZATIONS_PER_STEP of them per load step), ~n^1.5
# (fits 8k-197k): calibrated on the whole run of cases/mesh_microvalve_tet.yaml, 105,453
# unknowns, 2 cores, PARDISO LDL^T: 453 s of work over 20 steps, i.e. 3.8 s per model
# factorization (its 191 real ones took 2.4 s each, assembly and solves the rest).  It was
# 24.6 s at 197k from the LU figures, which now overstated a run 2.5-fold.
FACTOR_SECONDS_3D = (105_453, 3.8)
FACTORIZATIONS_PER_STEP = 6  # Newton, critical points and stability; the default valve: ~5
WARN_SECONDS = 300.0  # "a few minutes of work"
MEMORY_LIMIT_ENV = "LCE_MEMORY_LIMIT"  # bytes; overrides the machine's (for clusters, tests)
# scene mesh at mesh.refinement 1: T_critical_error_estimate solves the uniformly refined
# mesh (2^dim times the elements) while it has at most this many unknowns; its critical
# search took 3.1 min on the 105k tetrahedral valve: 49 of the model factorizations above
ERROR_ESTIMATE_MAX_UNKNOWNS = 150_000
ERROR_ESTIMATE_FACTORIZATIONS = 50


@dataclass(frozen=True)
class Estimate:
    """The largest problem a case solves: elements, unknowns, peak bytes, seconds."""

    dimension: int
    elements: int
    unknowns: int
    memory_bytes: float
    seconds: float
    companion_unknowns: int = 0  # the refined mesh of the error estimate (0: none solved)


def _q2_unknowns(counts: list[int], pressures_per_element: int) -> tuple[int, int]:
    """Elements and unknowns of a Q2/P1disc tensor mesh with ``counts`` elements per axis."""
    elements = math.prod(counts)
    nodes = math.prod(2 * n + 1 for n in counts)
    return elements, len(counts) * nodes + pressures_per_element * elements


def element_counts(case: Any) -> tuple[list[int], int]:
    """Elements per axis of the largest mesh the scene builds, and the pressures per element.

    Calls the scene's ``divisions(case)``; the cuboid's 2k elements a side is its ``build``.
    """
    k = case.mesh.refinement
    three_d = case.model == "3d"
    if case.scene == "cuboid":
        n = 2 * k
        counts = [n, n, n] if three_d else [n, n]
    elif case.scene == "microvalve":
        from lce_cli.meshing import microvalve_divisions as divisions

        d = divisions(case)  # half length, full width, half height (the quarter model)
        counts = [d["x"], d["y"], d["z"]] if three_d else [d["x"], d["y"]]
    elif case.scene == "wrinkling":
        from lce_cli.meshing import wrinkling_divisions as divisions

        d = divisions(case)
        wavelengths = case.geometry.cell_wavelengths
        counts = [int(d["x"]) * wavelengths, int(d["film"]) + int(d["substrate"])]
    elif case.scene == "bilayer":
        from lce_cli.meshing import bilayer_divisions as divisions

        d = divisions(case)
        counts = [d["x"], d["y"], d["z"] + d["film"]]
    else:  # a scene without an estimate yet: nothing to refuse
        counts = [1, 1, 1]
    return counts, (4 if len(counts) == 3 else 3)


# Scene mesh (unstructured): unknowns per element of the quadratic displacement times the
# components, plus the element-local pressures (P1-discontinuous: dimension + 1).  Nodes per
# element of the default (CCR) simplices: a tetrahedron's vertices, edges, faces and interior
# bubble ~0.17 + 1.17 + 2 + 1 in the bulk, 4.67 measured with the surface on the 5856-tetrahedron
# valve (82,029 displacement unknowns; 4.4 at refinement 3); a triangle's 0.5 + 1.5 + 1; Q2
# hexahedra ~8 (27 shared), Q2 quads ~4.
UNKNOWNS_PER_ELEMENT = {"tetra": 3 * 4.67 + 4, "hexahedron": 3 * 8 + 4,
                        "triangle": 2 * 3 + 3, "quad": 2 * 4 + 3}


def _mesh_file_size(case: Any) -> tuple[int, int, int, str] | None:
    """(dimension, elements, unknowns, cell type) of scene mesh's refined mesh; None for a
    .geo (its size is known once meshed)."""
    from lce_cli.mesh_input import describe_mesh

    mesh = describe_mesh(case.geometry.mesh_path)  # cached: the case check read it already
    if mesh.elements is None:
        return None
    children = float(2 ** mesh.dimension) ** (case.mesh.refinement - 1)
    elements = min(mesh.elements * children, 1e30)
    unknowns = elements * UNKNOWNS_PER_ELEMENT[mesh.element_type]
    return mesh.dimension, int(elements), int(unknowns), mesh.element_type


def estimate(case: Any) -> Estimate:
    """Unknowns, peak memory and factorization time of the case's largest problem."""
    element_type, found = None, None
    if case.scene == "mesh":
        found = _mesh_file_size(case)
        dimension, elements, unknowns, element_type = (found if found is not None
                                                       else (3, 1, 1, None))
    else:
        counts, pressures = element_counts(case)
        elements, unknowns = _q2_unknowns(counts, pressures)
        dimension = len(counts)
    bytes_per_dof = BYTES_PER_DOF_BY_ELEMENT.get(element_type, BYTES_PER_DOF[dimension])

    def factorization_seconds(unknowns_: float) -> float:
        n_ref, t_ref = FACTOR_SECONDS_3D
        seconds_ = t_ref * (unknowns_ / n_ref) ** 1.5
        # 2D separators are lines: ~n^1.5 work with a far smaller constant
        return seconds_ / 30.0 if dimension == 2 else seconds_

    size = float(min(unknowns, 10**30))  # beyond any machine; keeps the float math finite
    memory = BASE_BYTES + bytes_per_dof * size
    seconds = factorization_seconds(size) * FACTORIZATIONS_PER_STEP * case.temperature.steps
    companion = 0
    if case.scene == "mesh" and case.mesh.refinement == 1 and found is not None:
        refined = size * 2**dimension
        if refined <= ERROR_ESTIMATE_MAX_UNKNOWNS:
            companion = int(refined)
            # its critical search alone: 6.24 GB peak at 105k tetrahedral unknowns (59 kB
            # each; the whole run's 120 kB includes the path's factorizations with the walls)
            memory = max(memory, BASE_BYTES + BYTES_PER_DOF[dimension] * refined)
            seconds += factorization_seconds(refined) * ERROR_ESTIMATE_FACTORIZATIONS
    return Estimate(dimension, elements, unknowns, memory, seconds, companion)


def memory_limit() -> float | None:
    """Bytes this process may use: $LCE_MEMORY_LIMIT, else the smaller of the machine's
    physical memory and a cgroup limit (containers); None if unknown."""
    override = os.environ.get(MEMORY_LIMIT_ENV)
    if override:
        try:
            return float(override)
        except ValueError:
            pass
    limits = []
    try:
        limits.append(float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")))
    except (ValueError, OSError, AttributeError):
        pass
    for path in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            text = Path(path).read_text().strip()
        except OSError:
            continue
        if text.isdigit() and int(text) < 1 << 60:
            limits.append(float(text))
    return min(limits) if limits else None


def _gib(value: float) -> str:
    return f"{value / 2**30:.3g} GiB"


def _duration(seconds: float) -> str:
    if seconds < 3600:
        return f"{seconds / 60:.0f} min"
    if seconds < 86400 * 2:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.3g} days"


def check_resources(case: Any) -> list[str]:
    """Refuse a mesh that cannot fit in memory; return a warning if it will take long.

    Raises ``CaseError`` (key ``mesh.refinement``) naming the estimate and the limit.
    """
    from lce_cli.config.errors import CaseError

    found = estimate(case)
    limit = memory_limit()
    key = "mesh.refinement"
    if limit is not None and found.memory_bytes > limit:
        raise CaseError(
            f"{case.mesh.refinement}: an estimated {found.unknowns:.3g} unknowns "
            f"({found.elements:.3g} elements) need about {_gib(found.memory_bytes)} to "
            f"factorize, more than the {_gib(limit)} this machine has; lower mesh.refinement",
            key=key)
    if found.seconds > WARN_SECONDS:
        if found.companion_unknowns:
            return [f"{key}: {case.mesh.refinement} gives an estimated {found.unknowns:.3g} "
                    f"unknowns, and T_critical_error_estimate solves the refined mesh "
                    f"(~{found.companion_unknowns:.3g} unknowns, {_gib(found.memory_bytes)}):"
                    f" roughly {_duration(found.seconds)} of work"]
        return [f"{key}: {case.mesh.refinement} gives an estimated {found.unknowns:.3g} "
                f"unknowns and {_gib(found.memory_bytes)}: roughly {_duration(found.seconds)} "
                "of work"]
    return []
