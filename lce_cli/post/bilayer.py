"""Bilayer plots (paper Fig. 6): deformed plates, curvatures vs temperature, and from a sweep
the shape diagram (rows 30/70/80 degC, columns plate size / aspect ratio) and curvature vs size.

Agg ``Figure`` objects only (never pyplot).  The quarter model is mirrored to the full plate.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from lce_cli.post import plots
from lce_cli.post.plots import _figure, case_name, footer, plotter, temperature_span
from lce_cli.results.reader import Results, read_results

W_LABEL = "out-of-plane displacement w from the centre (mm)"


def _save(figure, target):
    return plots._save(figure, target)


def shape_name(code) -> str:
    """``saddle``, ``cylinder along the director``, ... for a ``shape_code``."""
    from lce_cli.theory.bilayer_theory import SHAPE_AXES, SHAPES

    try:
        code = int(code)
    except (TypeError, ValueError):
        return "shape unknown"
    if code not in SHAPES:
        return "shape unknown"
    axis = SHAPE_AXES.get(code)
    return SHAPES[code] + {None: "", "director": " along the director",
                           "across": " across the director"}.get(axis, f" ({axis})")


def _plate_size(results: Results) -> str:
    geometry = results.case.get("geometry") or {}
    summary = results.summary or {}
    length = summary.get("length", geometry.get("length"))
    width = summary.get("width", geometry.get("width"))
    try:
        return f"{float(length) * 1e3:g} × {float(width) * 1e3:g} mm plate"
    except (TypeError, ValueError):
        return "plate"


def full_plate_surface(points: np.ndarray, displacement: np.ndarray, top: float):
    """Grids (X, Y, Z deformed, w) of the top surface mirrored to the full plate."""
    on_top = np.abs(points[:, 2] - top) < 1e-9 * max(1.0, abs(top)) + 1e-12
    P, U = points[on_top], displacement[on_top]
    xs, ys = np.unique(np.round(P[:, 0], 12)), np.unique(np.round(P[:, 1], 12))
    ix = np.searchsorted(xs, np.round(P[:, 0], 12))
    iy = np.searchsorted(ys, np.round(P[:, 1], 12))
    grid = np.zeros((xs.size, ys.size, 3))
    grid[ix, iy] = P + U
    # mirror: x -> -x (index reversed, skipping the symmetry line), then y
    mx = grid[:0:-1].copy()
    mx[..., 0] *= -1
    grid = np.concatenate([mx, grid], axis=0)
    my = grid[:, :0:-1].copy()
    my[..., 1] *= -1
    grid = np.concatenate([my, grid], axis=1)
    w = grid[..., 2] - grid[grid.shape[0] // 2, grid.shape[1] // 2, 2]
    return grid[..., 0], grid[..., 1], grid[..., 2], w


def _plate_axes(figure, position, X, Y, Z, W, title, norm=None):
    """A 3D axes with the plate surface coloured by w (in mm) through ``norm`` (shared by the
    figure's colour bar; default: this plate's range)."""
    from matplotlib import cm
    from matplotlib.colors import Normalize

    ax = figure.add_subplot(*position, projection="3d")
    if norm is None:
        low, high = float(W.min()) * 1e3, float(W.max()) * 1e3
        norm = Normalize(low, high if high > low else low + 1e-9)
    colours = cm.viridis(norm(W * 1e3))
    ax.plot_surface(X * 1e3, Y * 1e3, Z * 1e3, facecolors=colours, linewidth=0,
                    antialiased=True, shade=False)
    ax.set_title(title, fontsize=8)
    ax.set_xlabel("x (mm)", fontsize=7)
    ax.set_ylabel("y (mm)", fontsize=7)
    ax.set_zlabel("z (mm)", fontsize=7)
    extent = max(np.ptp(X), np.ptp(Y)) * 1e3 / 2
    cx, cy, cz = (np.mean(X) * 1e3, np.mean(Y) * 1e3, np.mean(Z) * 1e3)
    ax.set_xlim(cx - extent, cx + extent)
    ax.set_ylim(cy - extent, cy + extent)
    ax.set_zlim(cz - extent, cz + extent)
    ax.tick_params(labelsize=6)
    return ax


def _report_steps(results: Results) -> list[tuple[int, int, float]]:
    """(position in the path, step, temperature) of the steps nearest the report temperatures
    (``study.report_temperatures``, else the middle and the last step)."""
    T = np.asarray(results.path["temperature"], dtype=float)
    steps = [int(k) for k in results.step_index]
    with_fields = set(int(k) for k in results.steps)
    wanted = (results.case.get("study") or {}).get("report_temperatures") or []
    chosen: list[int] = []
    for target in wanted:
        candidates = [i for i, k in enumerate(steps) if k in with_fields]
        if candidates:
            best = min(candidates, key=lambda i: abs(T[i] - float(target)))
            if best not in chosen:
                chosen.append(best)
    if not chosen:
        candidates = [i for i, k in enumerate(steps) if k in with_fields]
        chosen = sorted({candidates[len(candidates) // 2], candidates[-1]}) if candidates else []
    return [(i, steps[i], float(T[i])) for i in sorted(chosen)]


@plotter("bilayer")
def bilayer(results: Results, out_dir: Path) -> list[Path]:
    """The curvatures, the deformed plate and the stability evidence, drawn two at a time
    (:func:`lce_cli.post.plots.draw_each`: the deformed plate's 3D surfaces beside the two
    line figures)."""
    return plots.draw_each((curvature_vs_temperature, deformed_plate, stability_figure),
                           results, out_dir)


def curvature_vs_temperature(results: Results, out_dir: Path) -> Path:
    path = results.path
    T = np.asarray(path["temperature"])
    size = _plate_size(results)
    figure = _figure(figsize=(6.8, 4.8), layout="constrained")
    ax = figure.add_subplot(1, 1, 1)
    for name, style, label in (("curvature_parallel", "C0-", "κ∥ centre"),
                               ("curvature_parallel_mean", "C0--", "κ∥ mean"),
                               ("curvature_perpendicular", "C1-", "κ⊥ centre"),
                               ("curvature_perpendicular_mean", "C1--", "κ⊥ mean"),
                               ("curvature_parallel_finite_strain", "k:",
                                "natural (finite strain)"),
                               ("curvature_perpendicular_finite_strain", "k:", None),
                               ("curvature_parallel_laminate", "0.6", "A–B–D (small strain)"),
                               ("curvature_perpendicular_laminate", "0.6", None)):
        if name in path:
            ax.plot(T, np.asarray(path[name]) * 1e-3, style, label=label)
    ax.set_xlabel("temperature (°C)")
    ax.set_ylabel("curvature (1/mm), + convex toward the film")
    shapes = ""
    if "shape_code" in path:
        shapes = "; " + ", ".join(f"{shape_name(path['shape_code'][i])} at {t:.0f} °C"
                                  for i, _k, t in _report_steps(results))
    ax.set_title(f"Bilayer ({case_name(results)}, {size}): curvatures vs temperature, "
                 f"{temperature_span(results)}\n{shapes.lstrip('; ')}", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    footer(figure, results)
    return _save(figure, Path(out_dir) / "curvature_vs_temperature.png")


def deformed_plate(results: Results, out_dir: Path) -> Path | None:
    """The plate at the reported steps, true scale (None without stored steps)."""
    picks = _report_steps(results) if results.steps else []
    if not picks:
        return None
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    path = results.path
    size = _plate_size(results)
    top = float(results.case["geometry"]["thickness"])
    surfaces = [full_plate_surface(results.points,
                                   np.asarray(results.step_fields(k)["displacement"]), top)
                for _i, k, _t in picks]
    low = min(float(W.min()) for *_xyz, W in surfaces) * 1e3
    high = max(float(W.max()) for *_xyz, W in surfaces) * 1e3
    norm = Normalize(low, high if high > low else low + 1e-9)
    figure = _figure(figsize=(4.3 * len(picks) + 1.0, 4.4), layout="constrained")
    axes = []
    for n, ((i, k, t), (X, Y, Z, W)) in enumerate(zip(picks, surfaces, strict=True)):
        title = f"T = {t:.1f} °C (step {k})"
        if "shape_code" in path:
            title += f": {shape_name(path['shape_code'][i])}"
        if "curvature_parallel_mean" in path and "curvature_perpendicular_mean" in path:
            title += (f"\nmean κ∥ {path['curvature_parallel_mean'][i] * 1e-3:.3g}, "
                      f"κ⊥ {path['curvature_perpendicular_mean'][i] * 1e-3:.3g} 1/mm")
        axes.append(_plate_axes(figure, (1, len(picks), n + 1), X, Y, Z, W, title, norm))
    figure.colorbar(ScalarMappable(norm=norm, cmap="viridis"), ax=axes, shrink=0.7,
                    label=W_LABEL)
    figure.suptitle(f"Bilayer ({case_name(results)}, {size}): deformed plate, true scale, "
                    "film on top, director along x", fontsize=10)
    footer(figure, results)
    return _save(figure, Path(out_dir) / "deformed_plate.png")


def stability_figure(results: Results, out_dir: Path) -> Path | None:
    return stability_vs_temperature(results.path, Path(out_dir), results)


CLASS_LABELS = {"SS": "SS (path: saddle/cylinder)", "AS": "AS", "SA": "SA",
                "AA": "AA (twist)"}


def stability_vs_temperature(path, out_dir: Path, results: Results | None = None
                             ) -> Path | None:
    """The evidence for smooth vs bifurcation: each symmetry class's lowest eigenvalue over its
    30 degC value (Lanczos) and its number of unstable directions (inertia) along the path.

    The counts are integers and drawn as such: classes with the same count overlap, told
    apart by line width and style (widest first), and the y ticks are whole numbers."""
    from matplotlib.ticker import MaxNLocator

    classes = [c for c in CLASS_LABELS if f"eigenvalue_ratio_{c}" in path]
    if not classes:
        return None
    T = np.asarray(path["temperature"])
    figure = _figure(figsize=(6.6, 5.8), layout="constrained")
    top, bottom = figure.add_subplot(2, 1, 1), figure.add_subplot(2, 1, 2, sharex=None)
    styles = ["-", "--", "-.", ":"]
    highest = 0
    for i, name in enumerate(classes):
        ratio = np.asarray(path[f"eigenvalue_ratio_{name}"], dtype=float)
        keep = np.isfinite(ratio)
        top.plot(T[keep], ratio[keep], f"C{i}-o", ms=3, label=CLASS_LABELS[name])
        key = f"unstable_directions_{name}"
        if key in path:
            counts = np.asarray(path[key], dtype=float)
            finite = np.isfinite(counts)
            highest = max(highest, int(np.nanmax(counts)) if finite.any() else 0)
            bottom.step(T[finite], np.rint(counts[finite]), f"C{i}", ls=styles[i % 4],
                        lw=1.2 + 1.4 * (len(classes) - 1 - i), where="post",
                        label=CLASS_LABELS[name])
    top.axhline(0.0, color="k", lw=0.6)
    top.set_xlabel("temperature (°C)")
    top.set_ylabel("lowest μ / μ at 30 °C (Lanczos) (–)", fontsize=8)
    top.set_title("lowest eigenvalue of each symmetry class (a crossing of 0 = bifurcation)",
                  fontsize=9)
    top.legend(fontsize=7)
    top.grid(alpha=0.3)
    bottom.set_xlabel("temperature (°C)")
    bottom.set_ylabel("unstable directions\n(inertia count)", fontsize=8)
    bottom.set_title("number of negative eigenvalues per class (whole numbers)", fontsize=9)
    bottom.yaxis.set_major_locator(MaxNLocator(integer=True))
    bottom.set_ylim(-0.5, max(1.5, highest + 0.5))
    bottom.legend(fontsize=7)
    bottom.grid(alpha=0.3)
    what = f"Bilayer ({case_name(results)})" if results is not None else "Bilayer"
    span = f", {temperature_span(results)}" if results is not None else ""
    figure.suptitle(f"{what}: stability along the heating path{span}", fontsize=10)
    if results is not None:
        footer(figure, results)
    return _save(figure, out_dir / "stability_vs_temperature.png")


# ----------------------------------------------------------------------------- sweeps
def read_sweep(sweep_dir: str | Path) -> list[dict]:
    """One record per finished point (status ok or warning) of a bilayer sweep: length,
    width, aspect ratio, and the path (temperature, curvatures, shape codes) from its
    results.h5."""
    records = []
    for folder in sorted(Path(sweep_dir).glob("point_*")):
        summary_file = folder / "summary.json"
        if not summary_file.exists():
            continue
        summary = json.loads(summary_file.read_text())
        if summary.get("status") not in ("ok", "warning") or summary.get("scene") != "bilayer":
            continue
        results = read_results(folder)
        records.append({"folder": folder, "length": summary["length"],
                        "width": summary["width"], "aspect_ratio": summary["aspect_ratio"],
                        "summary": summary,
                        "path": {k: np.asarray(v) for k, v in results.path.items()},
                        "points": results.points, "results": results})
    return records


def _at_temperature(record: dict, T: float) -> int:
    temperature = record["path"]["temperature"]
    return int(np.argmin(np.abs(temperature - T)))


def transition_size(records: list[dict], temperature: float, aspect_ratio: float = 1.0,
                    fraction: float = 0.5, measure: str = "perpendicular_fraction") -> float:
    """Length at which the transverse curvature falls to ``fraction`` of its natural
    (finite-strain) value, interpolated in log(length); nan if not bracketed.  ``measure``:
    ``perpendicular_fraction`` (interior mean, the shape rule's) or
    ``perpendicular_fraction_overall`` (whole-plate turning average)."""
    rows = sorted((r["length"], r["path"][measure][_at_temperature(r, temperature)])
                  for r in records if abs(r["aspect_ratio"] - aspect_ratio) < 1e-6
                  and measure in r["path"])
    for (L0, f0), (L1, f1) in zip(rows, rows[1:], strict=False):
        if (f0 - fraction) * (f1 - fraction) <= 0 and f0 != f1:
            t = (fraction - f0) / (f1 - f0)
            return float(np.exp(np.log(L0) + t * (np.log(L1) - np.log(L0))))
    return float("nan")


def _fig6_grid(records: list[dict], target: Path, temperatures, heading: str) -> Path:
    """Rows = temperatures, columns = records: each the deformed full plate coloured by w with
    its shape and mean curvatures (the layout of Fig. 6)."""
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    from lce_cli.theory.bilayer_theory import SHAPES

    n = len(records)
    figure = _figure(figsize=(2.3 * n + 1.4, 2.2 * len(temperatures) + 0.9))
    surfaces = {}
    for row, T in enumerate(temperatures):
        for col, record in enumerate(records):
            k = _at_temperature(record, T)
            results = record["results"]
            top = float(results.case["geometry"]["thickness"])
            u = np.asarray(results.step_fields(results.steps[k])["displacement"])
            surfaces[row, col] = (k, full_plate_surface(record["points"], u, top))
    low = min(float(W.min()) for _k, (*_xyz, W) in surfaces.values()) * 1e3
    high = max(float(W.max()) for _k, (*_xyz, W) in surfaces.values()) * 1e3
    norm = Normalize(low, high if high > low else low + 1e-9)
    axes = []
    for row, _T in enumerate(temperatures):
        for col, record in enumerate(records):
            k, (X, Y, Z, W) = surfaces[row, col]
            p = record["path"]
            code = int(p["shape_code"][k])
            title = (f"L/W = {record['aspect_ratio']:g}: {record['length'] * 1e3:g}×"
                     f"{record['width'] * 1e3:g} mm, {p['temperature'][k]:.0f} °C\n"
                     f"{SHAPES[code]}  κ∥ {p['curvature_parallel_mean'][k] * 1e-3:.2f}, "
                     f"κ⊥ {p['curvature_perpendicular_mean'][k] * 1e-3:.2f} /mm")
            ax = _plate_axes(figure, (len(temperatures), n, row * n + col + 1), X, Y, Z, W,
                             title, norm)
            ax.set_axis_off()  # a picture of the shape; the sizes are in the titles
            axes.append(ax)
    figure.subplots_adjust(left=0.01, right=0.86, bottom=0.06, top=0.88)
    bar = figure.add_axes((0.89, 0.2, 0.018, 0.6))
    figure.colorbar(ScalarMappable(norm=norm, cmap="viridis"), cax=bar, label=W_LABEL)
    figure.suptitle(heading + "\ncolour: out-of-plane displacement w (one scale for all); "
                    "film on top; director along x", fontsize=9)
    footer(figure, text=_sweep_footer(records))
    return _save(figure, target)


def _sweep_footer(records: list[dict]) -> str:
    """The footer of a sweep figure: the sweep's folder and the case its points ran."""
    if not records:
        return "sweep: no completed point"
    folder = Path(records[0]["folder"]).parent
    return f"sweep: {folder} · case: {plots.case_label(summary=records[0]['summary'])}"


def shape_diagram(sweep_dir: str | Path, out: str | Path | None = None,
                  temperatures=(30.0, 70.0, 80.0), length: float | None = None) -> Path:
    """Fig. 6: rows = temperatures, columns = aspect ratios, for one plate length (``length``
    in m; default: every point if there are at most six, else the length nearest the 80 degC
    square transition).  :func:`shape_diagrams` draws one per length."""
    records = sorted(read_sweep(sweep_dir), key=lambda r: (r["aspect_ratio"], r["length"]))
    if not records:
        raise ValueError(f"no completed bilayer points in {sweep_dir}")
    if length is None and len(records) > 6:
        lengths = sorted({round(r["length"], 12) for r in records})
        size = transition_size(records, temperatures[-1])
        length = min(lengths, key=lambda L: abs(np.log(L / size))) if np.isfinite(size) \
            else lengths[len(lengths) // 2]
    if length is not None:
        records = [r for r in records if abs(r["length"] - length) <= 1e-9 * length]
    heading = "Shape diagram" + (f", L = {length * 1e3:g} mm" if length is not None else "")
    target = Path(out) if out else Path(sweep_dir) / "shape_diagram.png"
    return _fig6_grid(records, target, temperatures, heading)


def shape_diagrams(sweep_dir: str | Path, temperatures=(30.0, 70.0, 80.0)) -> list[Path]:
    """One Fig. 6 grid per plate length: shape_diagram_L<length>mm.png."""
    records = read_sweep(sweep_dir)
    made = []
    for length in sorted({round(r["length"], 12) for r in records}):
        tag = f"{length * 1e3:g}".replace(".", "p")
        made.append(shape_diagram(sweep_dir, Path(sweep_dir) / f"shape_diagram_L{tag}mm.png",
                                  temperatures, length))
    return made


def phase_map(sweep_dir: str | Path, out: str | Path | None = None,
              temperatures=(70.0, 80.0)) -> Path:
    """The shape over (length, aspect ratio), one panel per temperature: marker = shape,
    colour = mean transverse curvature over its natural (finite-strain) value; the saddle/
    cylinder rule is that fraction falling below 1/2."""
    from matplotlib.ticker import NullFormatter, ScalarFormatter

    from lce_cli.theory.bilayer_theory import HALF

    records = read_sweep(sweep_dir)
    if not records:
        raise ValueError(f"no completed bilayer points in {sweep_dir}")
    markers = {0: ".", 1: "X", 2: "o", 3: "s"}
    figure = _figure(figsize=(5.2 * len(temperatures), 4.2))
    for i, T in enumerate(temperatures):
        ax = figure.add_subplot(1, len(temperatures), i + 1)
        for code, marker in markers.items():
            rows = [(r["length"], r["aspect_ratio"],
                     r["path"]["perpendicular_fraction"][_at_temperature(r, T)],
                     r["path"]["curvature_parallel_mean"][_at_temperature(r, T)]
                     / r["path"]["curvature_parallel_finite_strain"][_at_temperature(r, T)])
                    for r in records
                    if int(r["path"]["shape_code"][_at_temperature(r, T)]) == code]
            if not rows:
                continue
            L, ratio, fraction, major = (np.array(c) for c in zip(*rows, strict=True))
            points = ax.scatter(L * 1e3, ratio, c=fraction, vmin=0.0, vmax=1.0,
                                cmap="coolwarm_r", marker=marker, s=70, edgecolors="k")
            for x, y, f, g in zip(L, ratio, fraction, major, strict=True):
                ax.annotate(f"{g:.2f}/{f:.2f}", (x * 1e3, y), textcoords="offset points",
                            xytext=(0, 7), ha="center", fontsize=6)
        ax.set_xscale("log")
        ax.set_yscale("log")
        for axis in (ax.xaxis, ax.yaxis):
            axis.set_major_formatter(ScalarFormatter())
            axis.set_minor_formatter(NullFormatter())
        ax.set_xticks(sorted({round(r["length"] * 1e3, 6) for r in records}))
        ax.set_yticks(sorted({round(r["aspect_ratio"], 6) for r in records}))
        ax.margins(0.12)
        ax.set_xlabel("plate length along the director L (mm)")
        ax.set_ylabel("aspect ratio L/W")
        ax.set_title(f"{T:g} °C: ✕ saddle, ○ cylinder along n, □ cylinder across n\n"
                     f"numbers: mean κ∥/natural, mean κ⊥/natural; saddle if both ≥ {HALF:g}",
                     fontsize=8)
        ax.grid(alpha=0.3)
        if i == len(temperatures) - 1:
            figure.colorbar(points, ax=ax, label="κ⊥ mean / natural (–)")
    figure.suptitle("Bilayer shape map over plate length and aspect ratio", fontsize=10)
    figure.subplots_adjust(bottom=0.16, top=0.80)
    footer(figure, text=_sweep_footer(records))
    target = Path(out) if out else Path(sweep_dir) / "phase_diagram.png"
    return _save(figure, target)


def sweep_figures(point_dirs, out: str | Path) -> list[Path]:
    """What `lce sweep` draws for the bilayer scene: the Fig. 6 grids (one per length), the
    shape map over length and aspect ratio, and curvature vs size."""
    out = Path(out)
    if not read_sweep(out):
        return []
    made = [*shape_diagrams(out), phase_map(out), curvature_vs_size(out)]
    return made


def curvature_vs_size(sweep_dir: str | Path, out: str | Path | None = None,
                      temperatures=(70.0, 80.0)) -> Path:
    """Mean curvatures vs plate length (one line per aspect ratio and temperature), with the
    natural (finite-strain) values and the half-value transition sizes of the squares."""
    from matplotlib.ticker import NullFormatter, ScalarFormatter

    records = read_sweep(sweep_dir)
    figure = _figure(figsize=(10.0, 4.8))
    ax = figure.add_subplot(1, 1, 1)
    ratios = sorted({round(r["aspect_ratio"], 6) for r in records})
    for i, T in enumerate(temperatures):
        for j, ratio in enumerate(ratios):
            rows = sorted((r["length"],
                           r["path"]["curvature_parallel_mean"][_at_temperature(r, T)],
                           r["path"]["curvature_perpendicular_mean"][_at_temperature(r, T)])
                          for r in records if abs(r["aspect_ratio"] - ratio) < 1e-6)
            L, kp, kq = (np.array(c) for c in zip(*rows, strict=True))
            style = ["-", "--", ":", "-."][j % 4]
            ax.plot(L * 1e3, kp * 1e-3, f"C{2 * i}{style}", marker="o", ms=3,
                    label=f"κ∥ {T:g} °C, L/W = {ratio:g}")
            ax.plot(L * 1e3, kq * 1e-3, f"C{2 * i + 1}{style}", marker="s", ms=3,
                    label=f"κ⊥ {T:g} °C, L/W = {ratio:g}")
        first = records[0]
        k = _at_temperature(first, T)
        for name, colour in (("parallel", 2 * i), ("perpendicular", 2 * i + 1)):
            natural = first["path"][f"curvature_{name}_finite_strain"][k] * 1e-3
            ax.axhline(natural, color=f"C{colour}", lw=0.8, ls=(0, (1, 3)))
        size = transition_size(records, T)
        if np.isfinite(size):
            ax.axvline(size * 1e3, color=f"C{2 * i + 1}", lw=0.8, alpha=0.6,
                       label=f"κ⊥ at half natural, square, {T:g} °C: {size * 1e3:.2f} mm")
    ax.plot([], [], color="grey", lw=0.8, ls=(0, (1, 3)), label="natural (finite-strain) value")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xscale("log")
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xticks(sorted({round(r["length"] * 1e3, 6) for r in records}))
    ax.set_xlabel("plate length along the director L (mm)")
    ax.set_ylabel("mean curvature over the interior (1/mm)")
    ax.set_title("Bilayer: mean curvatures vs plate size at "
                 + " and ".join(f"{T:g} °C" for T in temperatures)
                 + " (convex toward the film > 0)", fontsize=9)
    ax.legend(fontsize=6, loc="center left", bbox_to_anchor=(1.01, 0.5))
    ax.grid(alpha=0.3)
    figure.subplots_adjust(left=0.08, right=0.70, bottom=0.14)
    footer(figure, text=_sweep_footer(records))
    target = Path(out) if out else Path(sweep_dir) / "curvature_vs_size.png"
    return _save(figure, target)


__all__ = ["bilayer", "curvature_vs_size", "full_plate_surface", "phase_map", "read_sweep",
           "shape_diagram", "shape_diagrams", "sweep_figures", "transition_size"]
