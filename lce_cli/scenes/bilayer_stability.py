"""Stability of the bilayer path in the symmetry classes of its quarter model.

The heating path is solved on the doubly symmetric (SS) quarter; the plate's other modes
(twist AA, and the mixed AS/SA) live in the other parity classes of the same mesh
(:meth:`lce_cli.scenes.bilayer.Plate.stability_view`).  At every converged step
:class:`EigenTracker` counts each class's unstable directions by Sylvester's inertia of an
LDL^T (rigorous: a mode far below zero cannot hide) and takes the lowest eigenvalue by
shift-invert Lanczos (how far from a crossing); :func:`stability_summary` refines what changed.
"""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING

import numpy as np

from lce_cli.scenes.base import newton_options

if TYPE_CHECKING:  # the Plate builds the class views; imported for the annotation only
    from lce_cli.scenes.bilayer import Plate


class EigenTracker:
    """Lowest eigenvalues of every tracked symmetry class at every converged step; the first
    sign change of each class's lowest eigenvalue is kept as a bracket for locate_class_crossing."""

    def __init__(self, plate: Plate, count: int, classes=("SS",), lanczos_at=None):
        from lce_cli.solver.stability import stability_mass

        self.count, self.classes = count, tuple(classes)
        # Lanczos values of the classes other than SS only at these load parameters (and the
        # start): their crossings are caught by the inertia at every step; None = every step
        self.lanczos_at = None if lanczos_at is None else {float(v) for v in lanczos_at}
        self.path_problem, self.top_grid = plate.problem, plate.top_grid
        self.views = {name: plate.stability_view(name) for name in self.classes}
        self.masses = {name: stability_mass(view) for name, view in self.views.items()}
        self.rows: list[tuple[float, ...]] = []  # (s, lowest of each class)
        self.unstable: list[tuple[int | None, ...]] = []  # unstable directions of each class
        self.brackets: dict[str, tuple] = {}
        self.inertia_brackets: dict[str, tuple] = {}
        self._negatives0: dict[str, int] = {}
        self._previous = None
        self._modes: dict[str, np.ndarray] = {}  # each class's last lowest mode: Lanczos' start
        self.seconds = 0.0

    def unstable_directions(self, name: str, tangent, counts=None) -> int | None:
        """Negative eigenvalues of the class's tangent beyond those of the stable start (the
        pressure multipliers' own), by Sylvester's inertia; None where no LDL^T is available.
        Unlike the Lanczos values this cannot miss a mode that dives far below zero.
        ``counts``: the inertia already read off a factorization of ``tangent``."""
        from lce_cli.solver.linear import inertia

        if counts is None:
            counts = inertia(tangent)
        if counts is None:
            return None
        self._negatives0.setdefault(name, counts[1])
        return counts[1] - self._negatives0[name]

    @staticmethod
    def _factorized(tangent):
        """(factorization of the tangent, its inertia or None); (None, None) where K is
        singular (a crossing hit exactly): Lanczos then moves its own shift."""
        from lce_cli.solver import linear

        try:
            factor = linear.factorize(tangent)
        except linear.LinearSolverError:
            return None, None
        return factor, factor.inertia

    def __call__(self, step, s, state, info=None):
        from lce_cli.solver.stability import lowest_eigenpairs, stability_tangent

        started = time.perf_counter()
        lowest, unstable = [], []
        for name in self.classes:
            view = self.views[name]
            tangent = stability_tangent(view, state, s)
            # one LDL^T of K gives the inertia and, while no direction is unstable (all
            # eigenvalues positive, so the ones nearest zero are the lowest), the
            # shift-invert operator at shift 0 as well
            factor, counts = self._factorized(tangent)
            unstable.append(self.unstable_directions(name, tangent, counts))
            # Lanczos at shift 0 on this factorization only where its own count says stable
            reuse = (factor is not None and counts is not None and unstable[-1] == 0
                     and counts[2] == 0)
            if (name == "SS" or not self.rows or self.lanczos_at is None
                    or float(s) in self.lanczos_at):
                # the path's own class keeps ``count`` values; the others need their lowest
                count = self.count if name == "SS" else 1
                values, vectors = lowest_eigenpairs(
                    tangent, self.masses[name], count, shift=0.0 if reuse else None,
                    start=self._modes.get(name), factorization=factor if reuse else None)
                self._modes[name] = vectors[:, 0]
                lowest.append(float(values[0]))
            else:
                lowest.append(math.nan)
        self.seconds += time.perf_counter() - started
        if self.rows:
            for k, name in enumerate(self.classes):
                if name not in self.brackets and self._last_value(k) * lowest[k] <= 0:
                    self.brackets[name] = (
                        [(self._previous[0], self._previous[1]), (s, state.copy())],
                        (self.rows[-1][k + 1], lowest[k]))
                before = self.unstable[-1][k]
                if (name not in self.inertia_brackets and before is not None
                        and unstable[k] is not None and unstable[k] != before):
                    self.inertia_brackets[name] = (
                        [(self._previous[0], self._previous[1]), (s, state.copy())],
                        (before, unstable[k]))
        self.rows.append((float(s), *lowest))
        self.unstable.append(tuple(unstable))
        self._previous = (float(s), state.copy())
        if info is not None:
            info["lowest_eigenvalue"] = float(np.nanmin(lowest))
        return lowest

    # -- resume: what a checkpoint keeps of the tracker ------------------------------------
    def state_data(self) -> dict:
        """The tracker's history as JSON (``--resume``): every row, inertia count and the
        start's negative counts; the brackets hold states and are checkpointed on their own
        (:meth:`bracket_checkpoints`)."""
        return {"rows": [list(row) for row in self.rows],
                "unstable": [list(counts) for counts in self.unstable],
                "negatives0": dict(self._negatives0), "seconds": self.seconds}

    def bracket_checkpoints(self) -> list[tuple[str, float, np.ndarray, dict]]:
        """Every bracket found so far as (stage, load parameter, state, data): the two
        bracketing states side by side and their load parameters and values."""
        found = []
        for kind, brackets in (("eigenvalue", self.brackets),
                               ("inertia", self.inertia_brackets)):
            for name, ((s_a, x_a), (s_b, x_b)), values in (
                    (name, points, values) for name, (points, values) in brackets.items()):
                found.append((f"bracket {kind} {name}", float(s_b),
                              np.concatenate([x_a, x_b]),
                              {"s": [float(s_a), float(s_b)], "values": list(values)}))
        return found

    def restore(self, data: dict, s: float, state: np.ndarray, brackets) -> None:
        """Continue a tracker from :meth:`state_data` at the converged point (s, state);
        ``brackets(stage)`` returns a bracket's checkpoint (or None): those taken up to s are
        kept."""
        def number(value):
            return math.nan if value is None else float(value)

        self.rows = [tuple(number(v) for v in row) for row in data["rows"]]
        self.unstable = [tuple(None if c is None else int(c) for c in counts)
                         for counts in data["unstable"]]
        self._negatives0 = {str(k): int(v) for k, v in data["negatives0"].items()}
        self.seconds = float(data.get("seconds", 0.0))
        self._previous = (float(s), np.array(state, dtype=float, copy=True))
        for kind, store in (("eigenvalue", self.brackets), ("inertia", self.inertia_brackets)):
            for name in self.classes:
                point = brackets(f"bracket {kind} {name}")
                if point is None or point["load_parameter"] > s:
                    continue
                (s_a, s_b), values = point["data"]["s"], point["data"]["values"]
                x_a, x_b = np.split(np.asarray(point["state"], dtype=float), 2)
                values = tuple(number(v) if kind == "eigenvalue"
                               else (None if v is None else int(v)) for v in values)
                store[name] = ([(float(s_a), x_a), (float(s_b), x_b)], values)

    def _last_value(self, k: int) -> float:
        """The latest Lanczos value of class k (nan-skipping); nan compares as no change."""
        for row in reversed(self.rows):
            if not math.isnan(row[k + 1]):
                return row[k + 1]
        return math.nan

    def ratios(self) -> np.ndarray:
        """Each class's lowest eigenvalue over its value at the first step (rows x classes)."""
        table = np.array(self.rows)[:, 1:]
        return table / table[0]


def stability_summary(tracker: EigenTracker, load, case, recorder) -> tuple[dict, dict, dict]:
    """Quantities, units and the summary's ``stability`` entry from a finished tracker: the
    eigenvalue table written to results.h5, each class's minimum ratio, every crossing refined
    (Lanczos sign change: :func:`locate_class_crossing`, its mode written; inertia change:
    bisection, an integer count has no sign change to interpolate)."""
    quantities: dict[str, float] = {}
    units: dict[str, str] = {}
    table = np.array(tracker.rows)
    write_array = getattr(recorder, "write_array", None) or recorder.writer.write_array
    write_mode = getattr(recorder, "write_mode", None) or recorder.writer.write_mode
    write_array("eigenvalues", table,
                                {"columns": "load_parameter " + " ".join(
                                    f"mu_{name}" for name in tracker.classes)})
    ratios = tracker.ratios()
    quantities["lowest_eigenvalue_min_ratio"] = float(np.nanmin(ratios))
    units["lowest_eigenvalue_min_ratio"] = "1"
    crossings = {}
    for k, name in enumerate(tracker.classes):
        quantities[f"lowest_eigenvalue_min_ratio_{name}"] = float(np.nanmin(ratios[:, k]))
        units[f"lowest_eigenvalue_min_ratio_{name}"] = "1"
        if name not in tracker.brackets:
            continue
        s_cross, mu_cross, mode = locate_class_crossing(tracker, name, case)
        crossings[name] = {"load_parameter": s_cross,
                           "temperature": load.temperature_at(s_cross),
                           "eigenvalue": mu_cross}
        view = tracker.views[name]
        owner = getattr(view, "stability_problem", view)
        u = _mode_displacement(owner, mode)
        write_mode(len(crossings) - 1, {"displacement": u},
                                   {"symmetry_class": name, **crossings[name]})
    for name, (points, counts) in tracker.inertia_brackets.items():
        if name in crossings:
            continue
        s_change, s_before = locate_inertia_change(tracker, name, points, counts, case)
        crossings[name] = {"load_parameter": s_change,
                           "temperature": load.temperature_at(s_change),
                           "temperature_last_stable": load.temperature_at(s_before),
                           "unstable_directions": counts[1],
                           "detected_by": "inertia (the Lanczos values stayed positive)",
                           **unstable_mode_at_end(tracker, name)}
    last_counts = dict(zip(tracker.classes, tracker.unstable[-1], strict=True))
    quantities["unstable_directions_final"] = float(sum(c or 0 for c in
                                                        last_counts.values()))
    units["unstable_directions_final"] = "1"
    first = min(crossings.values(), key=lambda c: c["load_parameter"], default=None)
    stability = {
        "classes": list(tracker.classes),
        "class_meaning": "parity of the displacement about x = 0, "
                         "then y = 0: S symmetric, A antisymmetric; the path is SS",
        "crossings": crossings,
        "crossing": first,
        "transition": ("bifurcation" if crossings else
                       "smooth (no eigenvalue crossing in any tracked class)"),
        "unstable_directions_final": last_counts,
        "inertia_checked": all(c is not None for c in tracker.unstable[-1]),
        "eigensolve_seconds": tracker.seconds,
        "lowest_eigenvalue_first": dict(zip(tracker.classes, map(float, table[0, 1:]),
                                            strict=True)),
        "lowest_eigenvalue_last": dict(zip(tracker.classes, map(float, table[-1, 1:]),
                                           strict=True)),
        "min_ratio": {name: float(np.nanmin(ratios[:, k]))
                      for k, name in enumerate(tracker.classes)},
    }
    quantities["eigenvalue_crossings"] = float(len(crossings))
    units["eigenvalue_crossings"] = "1"
    return quantities, units, stability


def locate_class_crossing(tracker: EigenTracker, name: str, case,
                          tolerance: float = 1e-6) -> tuple[float, float, np.ndarray]:
    """Where class ``name``'s lowest Lanczos eigenvalue changes sign inside the tracker's
    bracket, by the package's one sign-change routine
    (:func:`lce_cli.analysis.critical.locate_crossing`): each evaluation a Newton solve of the
    path from the nearer bracket end, then the class's eigen-solve.  Returns (s, mu, mode)."""
    from lce_cli.analysis.critical import locate_crossing
    from lce_cli.solver.newton import newton
    from lce_cli.solver.stability import lowest_eigenpairs, stability_tangent

    view, mass = tracker.views[name], tracker.masses[name]
    (s_a, x_a), (s_b, x_b) = tracker.brackets[name][0]
    mu_a, mu_b = tracker.brackets[name][1]

    def evaluate(s, start):
        state = newton(tracker.path_problem, start[0], s, **newton_options(case)).state
        values, vectors = lowest_eigenpairs(stability_tangent(view, state, s), mass, 1)
        return float(values[0]), (state, vectors[:, 0])

    lower = (s_a, mu_a, (x_a, None))
    upper = (s_b, mu_b, (x_b, None))
    s, mu, (state, mode) = locate_crossing(evaluate, lower, upper, tolerance)
    if mode is None:  # an end of the bracket was the closest: its mode was not kept
        mu, (state, mode) = evaluate(s, (state, None))
    return float(s), float(mu), mode


FILM_MODE_ROUGHNESS = 0.1  # zig-zag above which an unstable mode is the film's (< ~10 nodes)


def unstable_mode_at_end(tracker: EigenTracker, name: str) -> dict:
    """The lowest eigenpair of class ``name`` at the last tracked state (by spectrum slicing:
    it may lie far below the values Lanczos saw) and what it is: ``mode_roughness`` is the
    mode's out-of-plane displacement on the film lattice, ||second difference|| / (4 ||w||)
    along the worse axis (1 for a node-to-node zig-zag, ~(k h)^2 for a smooth plate mode);
    above ``FILM_MODE_ROUGHNESS`` the mode is the film wrinkling at the element scale (a
    regularisation limit: raise film.bending or refine), else a mode of the plate."""
    from lce_cli.solver.stability import lowest_by_slicing, stability_tangent

    if tracker._previous is None or name not in tracker._negatives0:
        return {}
    s, state = tracker._previous
    view = tracker.views[name]
    found = lowest_by_slicing(stability_tangent(view, state, s), tracker.masses[name],
                              tracker._negatives0[name])
    if found is None:
        return {}
    values, vectors = found
    owner = getattr(view, "stability_problem", view)
    full = np.zeros(owner.assembler.size)
    full[owner._mapped] = vectors[owner.mapping[owner._mapped], 0]
    w = full[: owner.assembler.n_u].reshape(-1, 3)[tracker.top_grid, 2]
    size = float(np.linalg.norm(w)) or 1.0
    roughness = max(float(np.linalg.norm(np.diff(w, n=2, axis=axis))) / (4.0 * size)
                    for axis in (0, 1))
    kind = ("film wrinkling at the element scale (raise film.bending or refine the mesh)"
            if roughness > FILM_MODE_ROUGHNESS else "plate mode")
    return {"eigenvalue_at_end": float(values[0]), "mode_roughness": roughness, "kind": kind}


def locate_inertia_change(tracker: EigenTracker, name: str, points, counts, case,
                          tolerance: float = 1e-3) -> tuple[float, float]:
    """Bisect the load parameter between two path points whose inertia differs until the
    interval is below ``tolerance``; each probe is a Newton solve from the nearer state and one
    LDL^T.  Returns (first load found with the new count, last with the old)."""
    from lce_cli.solver.newton import newton
    from lce_cli.solver.stability import stability_tangent

    (s_a, x_a), (s_b, x_b) = points
    problem, view = tracker.path_problem, tracker.views[name]
    for _ in range(30):
        if abs(s_b - s_a) <= tolerance:
            break
        s_mid = 0.5 * (s_a + s_b)
        guess = x_a + (s_mid - s_a) / (s_b - s_a) * (x_b - x_a)
        x_mid = newton(problem, guess, s_mid, **newton_options(case)).state
        count = tracker.unstable_directions(name, stability_tangent(view, x_mid, s_mid))
        if count == counts[0]:
            s_a, x_a = s_mid, x_mid
        else:
            s_b, x_b = s_mid, x_mid
    return float(s_b), float(s_a)


def _mode_displacement(problem, mode: np.ndarray) -> np.ndarray:
    full = np.zeros(problem.assembler.size)
    mapped = problem._mapped
    full[mapped] = mode[problem.mapping[mapped]]
    u = full[: problem.assembler.n_u].reshape(-1, 3)
    return u[problem.assembler.basis.nodal_dofs[0]]
