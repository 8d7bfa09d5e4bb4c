"""Microvalve plots (paper Figs. 2c and 3a-e), drawn from a run's output directory.

Imported by :func:`lce_cli.post.plots.draw` for a run of the ``microvalve`` scene; registers
:func:`microvalve` with ``@plotter("microvalve")``.  Four figures, each drawn only when its data
is in ``OUT`` (a run without contact has no contact plot, an interrupted run shows the steps
it wrote):

* ``deflection_vs_temperature.png`` (Fig. 2c): mid-span deflection with contact, without
  contact, the clamped elastica, the gap and the critical / first-contact temperatures;
* ``contact_pressure.png`` (Fig. 3e): the penalty traction on the wall against X/D, X from
  the contact centre (mid-span), D the contact length, at up to five temperatures;
* ``deformed_shapes.png`` (Figs. 3a-d): the deformed beam (top view) at four temperatures,
  coloured by the von Mises stress, between the channel walls;
* ``buckling_mode.png``: the first buckling mode on the mesh and its centre line against the
  clamped Euler mode.

The model is the half length x in [0, L/2] (and in 3D the half height z in [0, H/2]); the
pictures are mirrored about x = L/2 to the full beam: u_x is odd and u_y even about mid-span
on the symmetric path and for the first mode, so a point X + u maps to (L - X_x - u_x,
X_y + u_y).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from lce_cli.post import plots
from lce_cli.post.plots import plotter
from lce_cli.results.reader import Results

MM = 1e3  # m -> mm
KPA = 1e-3  # Pa -> kPa
MAX_PRESSURE_CURVES = 5
BIN_TOLERANCE = 1e-3  # x-binning of quadrature points, relative to L

# critical / contact temperatures of summary.json: (label, colour, line style)
_MARKERS = {
    "T_critical": ("T_critical (path, FE)", "tab:red", "-"),
    "T_critical_linear": ("T_critical_linear (linearised, FE)", "tab:purple", "--"),
    "T_critical_euler": ("T_critical_euler (clamped Euler strut)", "tab:brown", ":"),
    "T_first_contact": ("T_first_contact (FE)", "tab:green", "-."),
    "T_secondary": ("T_secondary (branch loses stability)", "tab:orange", (0, (3, 1, 1, 1))),
}


@plotter("microvalve")
def microvalve(results: Results, out_dir: Path) -> list[Path]:
    """Draw the microvalve figures that the data in ``out_dir`` supports; return their paths."""
    return plots.draw_each((deflection_vs_temperature, contact_pressure, deformed_shapes,
                            buckling_mode), results, out_dir)


# ----------------------------------------------------------------------------- data helpers
def _quantities(results: Results) -> dict[str, Any]:
    return dict((results.summary or {}).get("quantities") or {})


def _finite(value: Any) -> float | None:
    try:
        value = float(value)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def _geometry(results: Results) -> dict[str, float]:
    """L, b, H and the gap in m (NaN when the case does not say)."""
    geometry = results.case.get("geometry") or {}
    contact = results.case.get("contact") or {}

    def number(mapping: dict, key: str) -> float:
        value = _finite(mapping.get(key))
        return math.nan if value is None else value

    points = np.asarray(results.points, dtype=float)
    length = number(geometry, "length")
    if not math.isfinite(length) and points.size:  # the mesh is the half length
        length = 2.0 * float(points[:, 0].max())
    width = number(geometry, "width")
    if not math.isfinite(width) and points.size:
        width = float(np.ptp(points[:, 1]))
    gap = number(contact, "gap") if contact.get("enabled", True) else math.nan
    return {"L": length, "b": width, "H": number(geometry, "height"), "gap": gap}


def _step_temperatures(results: Results) -> dict[int, float]:
    temperature = results.path.get("temperature")
    if temperature is None:
        return {}
    return {int(step): float(t) for step, t in zip(results.step_index, temperature, strict=False)}


def _contact_tables(results: Results) -> list[tuple[int, np.ndarray, dict[str, Any]]]:
    """(step, table, attrs) of every ``contact_pressure/step_<k>[_<side>]`` table, by step."""
    tables = []
    for name, table in results.tables.items():
        head, _, tail = name.rpartition("/step_")
        tail = tail.split("_")[0]
        if head != "contact_pressure" or not tail.isdigit():
            continue
        table = np.asarray(table, dtype=float)
        if table.ndim != 2 or table.shape[1] < 3 or table.shape[0] == 0:
            continue
        tables.append((int(tail), table, results.table_attrs.get(name, {})))
    return sorted(tables, key=lambda entry: entry[0])


def _mirror(x: np.ndarray, length: float) -> np.ndarray:
    return length - x


def _view_axes(normal: int = 2) -> tuple[int, int]:
    """The two in-plane axes of a view along ``normal`` (2: top view x-y, 1: side view x-z)."""
    return (0, 1) if normal == 2 else (0, 2)


def _half_length(results: Results) -> bool:
    """Is the output model the half length x <= L/2 (mirrored about mid-span to draw)?  Not
    when the critical mode is antisymmetric about mid-span or the director breaks that
    plane."""
    planes = (results.summary or {}).get("post_buckling_planes")
    if planes is not None:
        return "midspan" in planes
    x = np.asarray(results.points, dtype=float)[:, 0]
    return bool(x.max() < 0.75 * _geometry(results)["L"])


def _face_polygons(results: Results, normal: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """Cells drawn in a view and their corner vertices, ordered around each polygon.

    2D: every quad (or triangle).  3D: the faces of the cells on the surface where the
    ``normal`` coordinate is smallest (z = 0 for the top view, y = 0 for the side view),
    projected on the other two axes.  Returns (cell indices (m,), vertex indices (m, k)).
    """
    points = np.asarray(results.points, dtype=float)
    cells = np.asarray(results.cells)
    if points.shape[1] >= 3 and np.ptp(points[:, normal]) > 0:
        z = points[:, normal]
        tolerance = 1e-9 * max(np.ptp(z), 1e-300)
        on_face = np.abs(z[cells] - z.min()) <= tolerance
        keep = np.flatnonzero(on_face.sum(axis=1) == 4)
        if keep.size:
            corners = cells[keep][on_face[keep]].reshape(-1, 4)
        else:  # not a hexahedral surface layer: draw every cell's projected corners
            keep, corners = np.arange(len(cells)), cells
    else:
        keep, corners = np.arange(len(cells)), cells
    # order the corners by angle about the centroid in the view's reference plane (robust to
    # the vertex numbering of quads, and gives the face quad of a hexahedron its cyclic order)
    xy = points[:, list(_view_axes(normal if points.shape[1] >= 3 else 2))]
    centre = xy[corners].mean(axis=1, keepdims=True)
    angle = np.arctan2(xy[corners][..., 1] - centre[..., 1], xy[corners][..., 0] - centre[..., 0])
    order = np.argsort(angle, axis=1)
    return keep, np.take_along_axis(corners, order, axis=1)


def _polygons(results: Results, displacement: np.ndarray | None, scale: float = 1.0,
              normal: int = 2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(cell indices, polygons of the model, polygons of its mirror image about mid-span
    (none when the model is the whole length)), in mm, in the view along ``normal``."""
    keep, corners = _face_polygons(results, normal)
    length = _geometry(results)["L"]
    points = np.asarray(results.points, dtype=float)
    axes = list(_view_axes(normal if points.shape[1] >= 3 else 2))
    xy = points[:, axes].copy()
    if displacement is not None:
        xy = xy + scale * np.asarray(displacement, dtype=float)[:, axes]
    half = xy[corners]
    if not _half_length(results):
        return keep, half * MM, half[:0] * MM
    mirrored = half.copy()
    mirrored[..., 0] = _mirror(mirrored[..., 0], length)
    return keep, half * MM, mirrored * MM


def _is_3d(results: Results) -> bool:
    points = np.asarray(results.points)
    return points.shape[1] >= 3 and bool(np.ptp(points[:, 2]) > 0)


# ----------------------------------------------------------------------------- Fig. 2c
def deflection_vs_temperature(results: Results, out_dir: Path) -> Path | None:
    """Mid-span deflection (mm) against temperature (paper Fig. 2c)."""
    path = results.path
    temperature = path.get("temperature")
    deflection = path.get("midspan_deflection")
    if temperature is None or deflection is None or temperature.size == 0:
        return None
    geometry = _geometry(results)
    quantities = _quantities(results)
    figure = plots._figure(figsize=(8.0, 5.6), layout="constrained")
    ax = figure.subplots()
    mode = str((results.summary or {}).get("critical_mode") or "")
    along_height = mode.startswith("along_height") and "buckling_amplitude" in path

    has_walls = "clearance" in path and bool(np.any(np.isfinite(path["clearance"])))
    label = "with contact (FE)" if has_walls else "FE (no walls in this run)"
    if along_height:  # the beam deflects along its height: that is the curve to read
        ax.plot(temperature, path["buckling_amplitude"] * MM, "o-", color="tab:purple", ms=4,
                lw=1.6, label="buckling amplitude along the height (FE: mean u_z at mid-span)",
                zorder=5)
        label += ", sideways u_y"
    ax.plot(temperature, deflection * MM, "o-", color="tab:blue", ms=4, lw=1.6, label=label,
            zorder=4)
    free_T = results.tables.get("free_path/temperature")
    free_d = results.tables.get("free_path/midspan_deflection")
    if free_T is not None and free_d is not None and len(free_T) == len(free_d) and len(free_T):
        ax.plot(free_T, np.asarray(free_d) * MM, "s-", color="tab:orange", ms=3.5, mfc="none",
                lw=1.2, label="without contact (FE, same imperfection)", zorder=3)
    elif "midspan_deflection_free" in path:
        ax.plot(temperature, path["midspan_deflection_free"] * MM, "s-", color="tab:orange",
                ms=3.5, mfc="none", lw=1.2, label="without contact (FE, interpolated)")
    if "midspan_deflection_elastica" in path:
        ax.plot(temperature, path["midspan_deflection_elastica"] * MM, "--", color="0.25",
                lw=1.4, label="clamped elastica (FE critical strain)")

    finite = deflection[np.isfinite(deflection)]
    sign = -1.0 if finite.size and finite[np.argmax(np.abs(finite))] < 0 else 1.0
    gap = geometry["gap"]
    if math.isfinite(gap) and has_walls:
        ax.axhline(sign * gap * MM, color="k", lw=1.2, ls=(0, (1, 1)),
                   label=f"gap = {gap * MM:.3g} mm (wall)")
    for name, (text, colour, style) in _MARKERS.items():
        value = _finite(quantities.get(name))
        if value is not None:
            ax.axvline(value, color=colour, ls=style, lw=1.1, label=f"{text} = {value:.2f} °C")

    note = _widening_note(results, geometry, sign)
    if note:
        ax.text(0.01, 0.99, note, transform=ax.transAxes, fontsize=7.5, va="top", ha="left",
                color="0.25", wrap=True)
    ax.set_xlabel("temperature T (°C)")
    ax.set_ylabel("mid-span deflection (mm)\n(mean u_y of the mid-span section"
                  + (", u_z for the mode along the height)" if along_height else ")"))
    ax.set_title(f"Microvalve ({plots.case_name(results)}): mid-span deflection vs temperature,"
                 f" {plots.temperature_span(results)} (paper Fig. 2c)", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7.5, loc="center left")
    plots.footer(figure, results)
    return plots._save(figure, out_dir / "deflection_vs_temperature.png")


def _widening_note(results: Results, geometry: dict[str, float], sign: float) -> str:
    """Why the contact curve sits below the gap: the beam widens across the director."""
    if not results.steps or not math.isfinite(geometry["gap"]):
        return ""
    step = results.steps[-1]
    displacement = results.step_fields(step).get("displacement")
    points = np.asarray(results.points, dtype=float)
    if displacement is None or displacement.shape[0] != points.shape[0]:
        return ""
    length, width = geometry["L"], geometry["b"]
    tolerance = 1e-6 * length
    mid = np.abs(points[:, 0] - length / 2) < tolerance
    top = mid & (np.abs(points[:, 1] - width) < 1e-6 * width)
    bottom = mid & (np.abs(points[:, 1]) < 1e-6 * width)
    if not top.any() or not bottom.any():
        return ""
    deformed = (np.mean(points[top, 1] + displacement[top, 1])
                - np.mean(points[bottom, 1] + displacement[bottom, 1]))
    T = _step_temperatures(results).get(step, math.nan)
    return (f"At T = {T:.2f} °C the mid-span section is {deformed * MM:.3f} mm wide (b = "
            f"{width * MM:.3f} mm):\nin contact its centre line sits about "
            f"{(deformed - width) / 2 * MM:.3f} mm inside the gap line.")


# ----------------------------------------------------------------------------- Fig. 3e
def contact_pressure(results: Results, out_dir: Path) -> Path | None:
    """Penalty traction on the wall (kPa) at up to five temperatures (paper Fig. 3e).

    Left: against X/D (X from the contact centre, mid-span; D the recorded contact length).
    Right: the same curves against X in mm, which stays readable when D is tiny or zero.
    """
    tables = [entry for entry in _contact_tables(results) if np.nanmax(entry[1][:, -1]) > 0]
    if not tables:
        return None
    length = _geometry(results)["L"]
    three_d = tables[0][1].shape[1] >= 4
    with_length = [entry for entry in tables
                   if (_finite(entry[2].get("contact_length")) or 0.0) > 0]
    normalise = bool(with_length)
    candidates = with_length if normalise else tables
    skipped = len(tables) - len(candidates)
    picks = np.unique(np.linspace(0, len(candidates) - 1,
                                  min(MAX_PRESSURE_CURVES, len(candidates))).round().astype(int))
    step_T = _step_temperatures(results)

    figure = plots._figure(figsize=(12.0, 5.4), layout="constrained")
    left, right = figure.subplots(1, 2, sharey=True)
    reach = {"left": 0.0, "right": 0.0}
    top = 0.0
    for colour, index in zip(_colours(len(picks)), picks, strict=True):
        step, table, attrs = candidates[index]
        D = _finite(attrs.get("contact_length")) or 0.0
        T = _curve_T(candidates[index], step_T)
        # x from mid-span (<= 0); in 3D the largest and the mean traction over z at each x
        x, mean, pressure = _profile(table, length)
        x = np.concatenate([x, -x[::-1]])  # mirrored about mid-span
        pressure = np.concatenate([pressure, pressure[::-1]]) * KPA
        mean = np.concatenate([mean, mean[::-1]]) * KPA
        top = max(top, float(pressure.max()))
        nonzero = np.flatnonzero(pressure > 0)
        # show each curve out to the first zero point beyond its contact
        outer = min(int(nonzero.max()) + 1, len(x) - 1)
        label = f"T = {T:.2f} °C" + (f", D = {D * MM:.3f} mm" if normalise else "")
        style = dict(color=colour, marker="o", ms=4, lw=0.9, label=label)
        right.plot(x * MM, pressure, **style)
        if three_d and index == picks[-1]:
            right.plot(x * MM, mean, color=colour, ls="--", lw=0.9,
                       label=f"T = {T:.2f} °C, mean over the height")
        reach["right"] = max(reach["right"], abs(x[outer]) * MM)
        if normalise:
            left.plot(x / D, pressure, **style)
            reach["left"] = max(reach["left"], abs(x[outer]) / D)
    if normalise:
        for edge in (-0.5, 0.5):
            left.axvline(edge, color="0.4", ls=":", lw=1,
                         label="contact edges X = ±D/2" if edge < 0 else None)
        # a tiny D (first touch) would stretch the axis: show at most |X/D| <= 3
        left.set_xlim(-1.1 * min(max(reach["left"], 0.75), 3.0),
                      1.1 * min(max(reach["left"], 0.75), 3.0))
        left.set_xlabel("X / D  (X from the contact centre x = L/2; D = contact length)")
    else:
        left.text(0.5, 0.5, "no contact length recorded:\nX / D not drawn",
                  transform=left.transAxes, ha="center", va="center")
        left.set_xlabel("X / D (–)")
    right.set_xlim(-1.1 * reach["right"], 1.1 * reach["right"])
    right.set_xlabel("X = x − L/2 (mm), from mid-span")
    handles, labels = (left if normalise else right).get_legend_handles_labels()
    figure.legend(handles, labels, loc="outside lower right", ncols=3, fontsize=8)
    left.set_ylabel("contact pressure (kPa), nominal")
    left.set_ylim(0.0, 1.35 * top if top > 0 else 1.0)
    left.set_title("normalised by the contact length D", fontsize=9)
    right.set_title("in mm (the same quadrature points)", fontsize=9)
    for ax in (left, right):
        ax.grid(alpha=0.3)
    lines = ["markers: penalty traction at the wall's quadrature points",
             "(lines only join them; no data in between)"]
    if three_d:
        lines.append("dashed: the mean over the height at the last temperature drawn")
    if skipped:
        lines.append(f"{skipped} contact step(s) with D = 0 left out")
    right.text(0.02, 0.98, "\n".join(lines), transform=right.transAxes, ha="left", va="top",
               fontsize=7, color="0.25")
    where = ("3D: the largest traction over the height at each x" if three_d
             else "plane stress")
    figure.suptitle(f"Microvalve ({plots.case_name(results)}): contact pressure on the channel "
                    f"wall (paper Fig. 3e)\n{where}; the half model mirrored about mid-span\n"
                    + _agreement(results, top / KPA), fontsize=10)
    plots.footer(figure, results)
    return plots._save(figure, out_dir / "contact_pressure.png")


def _agreement(results: Results, drawn_max: float) -> str:
    """The title's line that ties the drawn peak to summary.json's max_contact_pressure."""
    reported = _finite(_quantities(results).get("max_contact_pressure"))
    if reported is None:
        return f"peak drawn {drawn_max * KPA:.3g} kPa (summary.json has no max_contact_pressure)"
    if abs(drawn_max - reported) <= 1e-6 * max(abs(reported), 1e-300):
        return (f"peak {drawn_max * KPA:.3g} kPa = summary.json max_contact_pressure "
                "(at the final temperature)")
    return (f"peak drawn {drawn_max * KPA:.3g} kPa; summary.json max_contact_pressure "
            f"{reported * KPA:.3g} kPa is at a step not drawn")


def _curve_T(entry: tuple[int, np.ndarray, dict[str, Any]], step_T: dict[int, float]) -> float:
    T = _finite(entry[2].get("temperature"))
    return step_T.get(entry[0], math.nan) if T is None else T


def _profile(table: np.ndarray, length: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(x - L/2 sorted, mean pressure, largest pressure) with the points binned by x (over z
    in 3D; in 2D each x holds one point and the two agree).

    Points are clustered along x with a tolerance of 1e-3 L: the reference coordinates are
    those of the imperfect mesh, so points of one quadrature row differ by round-off and by
    the imperfection's u_x (~1e-11 m here), far below the spacing of the Gauss points."""
    x = table[:, 0] - length / 2
    order = np.argsort(x, kind="stable")
    x, pressure = x[order], table[order, -1]
    starts = np.concatenate([[True], np.diff(x) > BIN_TOLERANCE * length])
    label = np.cumsum(starts) - 1
    counts = np.bincount(label)
    xs = np.bincount(label, weights=x) / counts
    largest = np.full(counts.size, -np.inf)
    np.maximum.at(largest, label, pressure)
    return xs, np.bincount(label, weights=pressure) / counts, largest


def _colours(n: int) -> list:
    from matplotlib import colormaps

    cmap = colormaps["plasma"]
    return [cmap(v) for v in np.linspace(0.05, 0.8, max(n, 1))][:n]


# ----------------------------------------------------------------------------- Figs. 3a-d
def _pick_steps(results: Results) -> list[tuple[int, str]]:
    """Four steps spanning the path: start, near T_critical, first contact, final."""
    steps = list(results.steps)
    if not steps:
        return []
    step_T = _step_temperatures(results)
    quantities = _quantities(results)
    temperatures = np.array([step_T.get(k, math.nan) for k in steps])

    def nearest(T: float | None) -> int | None:
        if T is None or not np.any(np.isfinite(temperatures)):
            return None
        return steps[int(np.nanargmin(np.abs(temperatures - T)))]

    wanted: list[tuple[int | None, str]] = [(steps[0], "start")]
    T_critical = _finite(quantities.get("T_critical"))
    wanted.append((nearest(T_critical), f"near T_critical = {T_critical:.2f} °C"
                   if T_critical is not None else "near T_critical"))
    contact_step = None
    clearance = results.path.get("clearance")
    if clearance is not None:
        touching = [int(k) for k, c in zip(results.step_index, clearance, strict=False)
                    if np.isfinite(c) and c <= 0 and int(k) in steps]
        contact_step = touching[0] if touching else None
    if contact_step is None:
        tables = _contact_tables(results)
        contact_step = next((k for k, _, _ in tables if k in steps), None)
    if contact_step is None:
        contact_step = nearest(_finite(quantities.get("T_first_contact")))
    wanted.append((contact_step, "first contact"))
    wanted.append((steps[-1], "final"))

    chosen: list[tuple[int, str]] = []
    for step, label in wanted:
        if step is not None and step not in [c[0] for c in chosen]:
            chosen.append((step, label))
    for step in (steps[int(i)] for i in np.linspace(0, len(steps) - 1, 6).round()):
        if len(chosen) >= min(4, len(steps)):
            break
        if step not in [c[0] for c in chosen]:
            chosen.append((step, "intermediate"))
    return sorted(chosen)


def deformed_shapes(results: Results, out_dir: Path) -> Path | None:
    """Deformed beam (top view, full length) at four temperatures, von Mises colours."""
    from matplotlib.collections import PolyCollection
    from matplotlib.colors import Normalize

    picks = []
    for step, label in _pick_steps(results):
        fields = results.step_fields(step)
        if "displacement" in fields and fields["displacement"].shape[0] == len(results.points):
            picks.append((step, label, fields))
    if not picks:
        return None
    geometry = _geometry(results)
    length, width, gap = geometry["L"], geometry["b"], geometry["gap"]
    step_T = _step_temperatures(results)
    keep = _face_polygons(results)[0]
    stresses = [np.asarray(f["von_mises"], dtype=float)[keep] * KPA
                if "von_mises" in f and len(f["von_mises"]) == len(results.cells) else None
                for _, _, f in picks]
    top = max((float(np.nanmax(s)) for s in stresses if s is not None and s.size), default=0.0)
    norm = Normalize(vmin=0.0, vmax=top if top > 0 else 1.0)

    figure = plots._figure(figsize=(9.0, 2.3 * len(picks) + 1.2), layout="constrained")
    axes = np.atleast_1d(figure.subplots(len(picks), 1, sharex=True, sharey=True))
    mappable = None
    for ax, (step, label, fields), stress in zip(axes, picks, stresses, strict=True):
        _, half, mirrored = _polygons(results, fields["displacement"])
        polygons = np.concatenate([half, mirrored])
        collection = PolyCollection(polygons, edgecolors="0.15", linewidths=0.3,
                                    cmap="viridis", norm=norm)
        if stress is not None:
            collection.set_array(np.concatenate([stress, stress]))
            mappable = collection
        else:
            collection.set_facecolor("0.75")
        ax.add_collection(collection)
        _reference_outline(ax, length, width)
        _walls(ax, width, gap, length)
        ax.axvline(length / 2 * MM, color="0.5", lw=0.8, ls="-.",
                   label="mid-span x = L/2 (mirror plane)")
        T = step_T.get(step, math.nan)
        ax.set_title(f"T = {T:.2f} °C ({label}, step {step})", fontsize=9)
        ax.set_aspect("equal")
        ax.set_ylabel("y (mm)")
    margin = 0.15 * (gap if math.isfinite(gap) else width)
    low = -(gap if math.isfinite(gap) else 0.5 * width) - margin
    high = width + (gap if math.isfinite(gap) else 0.5 * width) + margin
    axes[0].set_xlim(-0.02 * length * MM, 1.02 * length * MM)
    axes[0].set_ylim(low * MM, high * MM)
    axes[-1].set_xlabel("x (mm)")
    handles, labels = axes[0].get_legend_handles_labels()
    figure.legend(handles, labels, loc="outside lower right", ncols=3, fontsize=8)
    if mappable is not None:
        figure.colorbar(mappable, ax=list(axes), label="von Mises stress (kPa), per cell",
                        shrink=0.9)
    view = ("z = 0 face (outer surface of the half-height model), projected on x–y"
            if _is_3d(results) else "plane stress, x–y plane")
    figure.suptitle(f"Microvalve ({plots.case_name(results)}): deformed shapes at "
                    f"{len(picks)} temperatures, top view, displacements true scale "
                    f"(paper Fig. 3a–d)\n{view}; model half x ≤ L/2 mirrored to the full length\n"
                    "cells drawn through their corner vertices (Q2 curvature not shown)",
                    fontsize=9.5)
    plots.footer(figure, results)
    return plots._save(figure, out_dir / "deformed_shapes.png")


def _reference_outline(ax: Any, length: float, width: float) -> None:
    ax.plot(np.array([0, length, length, 0, 0]) * MM, np.array([0, 0, width, width, 0]) * MM,
            color="0.45", ls="--", lw=0.8, label="undeformed beam")


def _walls(ax: Any, width: float, gap: float, length: float) -> None:
    if not math.isfinite(gap):
        return
    depth = 0.12 * gap
    for y, direction in ((-gap, -1.0), (width + gap, 1.0)):
        ax.axhline(y * MM, color="k", lw=1.4, label="channel wall" if direction < 0 else None)
        ax.fill_between([-length * MM, 2 * length * MM], y * MM, (y + direction * depth) * MM,
                        facecolor="none", edgecolor="0.4", hatch="////", lw=0)


# ----------------------------------------------------------------------------- the mode
def buckling_mode(results: Results, out_dir: Path) -> Path | None:
    """The first buckling mode (modes/0) on the mesh, and its centre line."""
    from matplotlib.collections import PolyCollection
    from matplotlib.colors import Normalize

    mode = (results.modes.get(0) or {}).get("displacement")
    if mode is None or mode.shape[0] != len(results.points):
        return None
    mode = np.asarray(mode, dtype=float)
    geometry = _geometry(results)
    length, width = geometry["L"], geometry["b"]
    label = str((results.summary or {}).get("critical_mode")
                or results.mode_attrs.get(0, {}).get("critical_mode") or "sideways")
    # the mode's direction: along the height (z, drawn in the side view x-z) or sideways (y)
    component = 2 if label.startswith("along_height") and mode.shape[1] >= 3 else 1
    normal = 1 if component == 2 else 2
    axis_name = "xyz"[component]
    thickness = geometry.get("H", width) if component == 2 else width
    magnitude = np.linalg.norm(mode, axis=1)
    peak = float(magnitude.max())
    if not peak > 0:
        return None
    scale = thickness / peak  # the picture: max |mode| = one section thickness
    keep, half, mirrored = _polygons(results, mode, scale, normal)
    _, corners = _face_polygons(results, normal)
    cell_magnitude = magnitude[corners].mean(axis=1) / peak
    cell_magnitude = np.concatenate([cell_magnitude, cell_magnitude[: len(mirrored)]])

    figure = plots._figure(figsize=(9.0, 6.0), layout="constrained")
    top, bottom = figure.subplots(2, 1, gridspec_kw={"height_ratios": [0.75, 1]})
    collection = PolyCollection(np.concatenate([half, mirrored]), cmap="cividis",
                                norm=Normalize(0.0, 1.0), edgecolors="0.15", linewidths=0.3)
    collection.set_array(cell_magnitude)
    top.add_collection(collection)
    _reference_outline(top, length, thickness)
    top.axvline(length / 2 * MM, color="0.5", lw=0.8, ls="-.",
                label="mid-span x = L/2" + (" (mirror plane)" if len(mirrored) else ""))
    top.set_aspect("equal")
    top.set_xlim(-0.02 * length * MM, 1.02 * length * MM)
    ys = np.concatenate([half[..., 1].ravel(), [0.0, thickness * MM]])
    pad = 0.15 * thickness * MM
    top.set_ylim(ys.min() - pad, ys.max() + pad)
    top.set_xlabel("x (mm)")
    top.set_ylabel(f"{axis_name} (mm)")
    top.legend(fontsize=7, loc="lower center", ncols=2)
    figure.colorbar(collection, ax=top, label="|mode| / max |mode| (–)", shrink=0.9)
    attrs = results.mode_attrs.get(0, {})
    T_mode = _finite(attrs.get("T_critical"))
    where = (f" at T_critical = {T_mode:.2f} °C" if T_mode is not None else "")
    if not _is_3d(results):
        view = "plane stress"
    else:
        view = "y = 0 face, side view" if component == 2 else "z = 0 face, top view"
    top.set_title(f"First buckling mode{where} ({view}); drawn with max |mode| = "
                  f"{'H' if component == 2 else 'b'} = {thickness * MM:.2f} mm", fontsize=9)

    # centre line: mean u along the mode's direction over each cross-section, normalised to 1
    # at mid-span (or at its largest value for a mode antisymmetric about mid-span)
    x = np.asarray(results.points, dtype=float)[:, 0]
    key = np.round(x / (1e-9 * length)).astype(np.int64)
    unique, inverse = np.unique(key, return_inverse=True)
    xs = np.bincount(inverse, weights=x) / np.bincount(inverse)
    uy = np.bincount(inverse, weights=mode[:, component]) / np.bincount(inverse)
    mirror = _half_length(results)
    midspan = uy[np.argmax(xs)] if mirror else uy[np.argmax(np.abs(uy))]
    if midspan != 0:
        uy = uy / midspan
        full_x = np.concatenate([xs, _mirror(xs[::-1], length)]) if mirror else xs
        full_u = np.concatenate([uy, uy[::-1]]) if mirror else uy
        bottom.plot(full_x * MM, full_u, "o-", ms=3.5, color="tab:blue",
                    label=f"FE mode: mean u_{axis_name} of each section"
                    + (" (mirrored)" if mirror else ""))
    grid = np.linspace(0.0, length, 200)
    bottom.plot(grid * MM, 0.5 * (1.0 - np.cos(2 * np.pi * grid / length)), "--", color="0.3",
                label="clamped Euler mode (1 − cos 2πx/L)/2")
    bottom.set_xlabel("x (mm)")
    bottom.set_ylabel(f"u_{axis_name} / u_{axis_name}(L/2) (–)")
    bottom.set_title("Centre-line shape of the mode", fontsize=9)
    bottom.grid(alpha=0.3)
    bottom.legend(fontsize=8, loc="upper left")
    figure.suptitle(f"Microvalve ({plots.case_name(results)}): first buckling mode "
                    f"({label.replace('_', ' ')}){where}", fontsize=11)
    plots.footer(figure, results)
    return plots._save(figure, out_dir / "buckling_mode.png")
