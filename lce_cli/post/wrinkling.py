"""Wrinkling plots (paper Fig. 5a-c), drawn from a run's output directory.

Registered with ``@plotter("wrinkling")``; each figure is drawn only when its data is in OUT:

* ``critical_strain_vs_ratio.png`` (Fig. 5a): FE critical strain against H/h (this run and
  ``substrate.ratio_study``) with the finite-depth routes (no-slip, shear-free, bonded plate)
  and the half-space line; eq. 2 as printed (E for Ebar) for comparison;
* ``wrinkle_profiles.png`` (Fig. 5b): the film surface at several temperatures;
* ``amplitude_vs_temperature.png`` (Fig. 5c): FE amplitude (markers) against eq. 3 (lines)
  evaluated at the film strain the model produces, with the FE critical strain;
  :func:`amplitude_figure` draws several runs (a thickness sweep) on one axis;
* ``wavenumber_search.png``: eps_c of the one-wavelength cells evaluated by the search,
  against the analytic eps(lambda) of the bonded-plate route;
* ``buckling_mode.png``: the critical mode on the cell.

The analytic curves come from :mod:`lce_cli.theory.wrinkling_theory`, evaluated from the case
stored in results.h5.  The profiles use the perfect cell's vertices (the mesh in OUT); the
analysis ran on the mesh with the A0 = 2.5e-3 h imperfection, which is below the line width.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from lce_cli.post import plots
from lce_cli.post.plots import _figure, case_name, footer, plotter, temperature_span
from lce_cli.results.reader import Results, read_results
from lce_cli.theory import wrinkling_theory as theory

UM = 1e6  # m -> um
NM = 1e9
MAX_PROFILES = 6


def _save(figure, target: Path, results: Results | None = None, text: str | None = None
          ) -> Path:
    """Footer (the case), tight layout clear of it, then :func:`plots._save`."""
    footer(figure, results, text=text)
    figure.tight_layout(rect=(0.0, plots.footer_fraction(figure), 1.0, 1.0))
    return plots._save(figure, target)


def _what(results: Results) -> str:
    m = _materials(results)
    return (f"Wrinkling ({case_name(results)}, h = {m['h'] * NM:.0f} nm, "
            f"H/h = {m['ratio']:g})")


@plotter("wrinkling")
def wrinkling(results: Results, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    drawn = []
    for draw_one in (critical_strain_vs_ratio, wrinkle_profiles, amplitude_vs_temperature,
                     wavenumber_search, buckling_mode):
        target = draw_one(results, out_dir)
        if target is not None:
            drawn.append(target)
    return drawn


def _materials(results: Results) -> dict[str, float]:
    case = results.case
    return {"h": float(case["film"]["thickness"]), "E_f": float(case["film"]["E"]),
            "nu_f": float(case["film"]["nu"]), "E_s": float(case["lce"]["E"]),
            "ratio": float(case["substrate"]["ratio"])}


def _quantity(results: Results, name: str) -> float | None:
    value = ((results.summary or {}).get("quantities") or {}).get(name)
    return float(value) if isinstance(value, (int, float)) and math.isfinite(value) else None


# ----------------------------------------------------------------------------- Fig. 5a
def critical_strain_vs_ratio(results: Results, out_dir: Path) -> Path | None:
    table = results.tables.get("ratio_study")
    m = _materials(results)
    eps_inf = theory.critical_strain_half_space(m["E_f"], m["nu_f"], m["E_s"])
    figure = _figure(figsize=(6.4, 4.4))
    ax = figure.add_subplot()
    ratios = np.linspace(10.0, 120.0, 111)
    styles = {"no_slip": ("no-slip plate route", "tab:blue", "-"),
              "shear_free": ("shear-free plate route", "tab:orange", "--"),
              "bonded": ("bonded plate route (face offset h/2)", "tab:green", "-.")}
    for route, (label, colour, style) in styles.items():
        eps = [theory.finite_depth_critical_strain(m["h"], r * m["h"], m["E_f"], m["nu_f"],
                                                   m["E_s"], route)[0] for r in ratios]
        ax.plot(ratios, eps, style, color=colour, label=label)
    ax.axhline(eps_inf, color="tab:red", ls="--", lw=1.0,
               label=f"half space, eq. 2 with Ē: {eps_inf:.4g}")
    ax.axhline(theory.paper_eq2_critical_strain(m["E_f"], m["E_s"]), color="grey", ls=":",
               lw=1.0, label="eq. 2 as printed (E for Ē)")
    if table is not None and len(table):
        table = np.atleast_2d(table)
        ax.plot(table[:, 0], table[:, 1], "ko", label="FE (wavelength search)")
    ax.set_xlabel("substrate / film thickness H/h (–)")
    ax.set_ylabel("critical film strain ε_c (–)")
    ax.set_title(f"{_what(results)}:\ncritical strain vs H/h (E_f = {m['E_f'] / 1e9:.3g} GPa;"
                 " independent of temperature)", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(figure, out_dir / "critical_strain_vs_ratio.png", results)


# ----------------------------------------------------------------------------- Fig. 5b
def _top_vertices(results: Results) -> np.ndarray:
    points = np.asarray(results.points)
    top = np.flatnonzero(points[:, 1] > points[:, 1].max() - 1e-12 * abs(points[:, 1].max()))
    return top[np.argsort(points[top, 0])]


def wrinkle_profiles(results: Results, out_dir: Path) -> Path | None:
    if not results.steps:
        return None
    top = _top_vertices(results)
    points = np.asarray(results.points)
    temperature = np.asarray(results.path.get("temperature", []))
    if temperature.size == 0:
        return None
    picks = np.unique(np.linspace(0, len(results.steps) - 1, MAX_PROFILES).round().astype(int))
    figure = _figure(figsize=(6.4, 4.2))
    ax = figure.add_subplot()
    drawn = 0
    for index in picks:
        step = results.steps[index]
        fields = results.step_fields(step)
        if "displacement" not in fields:
            continue
        u = np.asarray(fields["displacement"])[top]
        x = points[top, 0] + u[:, 0]
        y = points[top, 1] + u[:, 1]
        ax.plot(x * UM, (y - y.mean()) * UM, label=f"{temperature[index]:.2f} °C")
        drawn += 1
    if not drawn:
        return None
    ax.set_xlabel("x, current (µm)")
    ax.set_ylabel("film surface height − mean (µm)")
    ax.set_title(f"{_what(results)}:\nwrinkle profiles on heating, "
                 f"{temperature_span(results)} (one periodic cell)", fontsize=10)
    ax.legend(fontsize=8, title="temperature")
    ax.grid(alpha=0.3)
    return _save(figure, out_dir / "wrinkle_profiles.png", results)


# ----------------------------------------------------------------------------- Fig. 5c
def run_labels(runs: Sequence[Results]) -> list[str]:
    """A legend label per run naming what differs between them (h, H/h, E_f, E_s), so a
    sweep over substrate.ratio is not labelled by the film thickness it shares."""
    materials = [_materials(results) for results in runs]
    shown = {"h": ("h", lambda v: f"{v * NM:.0f} nm"), "ratio": ("H/h", lambda v: f"{v:g}"),
             "E_f": ("E_f", lambda v: f"{v / 1e9:.3g} GPa"),
             "E_s": ("E_s", lambda v: f"{v / 1e6:.3g} MPa")}
    differ = [key for key in shown if len({round(m[key], 12) for m in materials}) > 1]
    keys = differ or ["h"]
    return [", ".join(f"{shown[key][0]} = {shown[key][1](m[key])}" for key in keys)
            for m in materials]


def amplitude_figure(runs: Sequence[Results], target: Path,
                     labels: Sequence[str] | None = None, footer_text: str | None = None
                     ) -> Path | None:
    """FE amplitude (markers) vs temperature with eq. 3 (lines) for one or several runs
    (e.g. a sweep over film.thickness): eq. 3 uses each run's film strain and FE eps_c.
    ``labels``: one per run (default :func:`run_labels`: what differs between the runs)."""
    labels = list(labels) if labels is not None else run_labels(runs)
    figure = _figure(figsize=(6.4, 4.4))
    ax = figure.add_subplot()
    colours = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]
    drawn = 0
    for i, results in enumerate(runs):
        path = results.path
        if "amplitude" not in path or "film_strain" not in path:
            continue
        m = _materials(results)
        T = np.asarray(path["temperature"])
        amplitude = np.asarray(path["amplitude"])
        strain = np.asarray(path["film_strain"])
        eps_c = _quantity(results, "strain_critical_cell") or _quantity(results,
                                                                          "strain_critical")
        colour = colours[i % len(colours)]
        label = labels[i]
        ax.plot(T, amplitude * UM, "o", color=colour, ms=4, label=f"FE, {label}")
        if eps_c is not None and T.size > 1:
            order = np.argsort(T)
            dense = np.linspace(T.min(), T.max(), 400)
            eps = np.interp(dense, T[order], strain[order])
            ax.plot(dense, theory.amplitude_eq3(m["h"], eps, eps_c) * UM, "-", color=colour,
                    lw=1.2, label=f"eq. 3, {label}")
        drawn += 1
    if not drawn:
        return None
    ax.set_xlabel("temperature (°C)")
    ax.set_ylabel("wrinkle amplitude A (µm)")
    if len(runs) == 1:
        what = f"{_what(runs[0])}:\n"
    else:
        what = f"Wrinkling, {len(runs)} runs ({case_name(runs[0])}):\n"
    ax.set_title(f"{what}wrinkle amplitude vs temperature, FE and eq. 3, A = h √(ε/ε_c − 1)",
                 fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(figure, Path(target), runs[0], footer_text)


def amplitude_vs_temperature(results: Results, out_dir: Path) -> Path | None:
    return amplitude_figure([results], out_dir / "amplitude_vs_temperature.png")


def sweep_amplitudes(out_dirs: Sequence[str | Path], target: str | Path,
                     labels: Sequence[str] | None = None, footer_text: str | None = None
                     ) -> Path | None:
    """Fig. 5c for a sweep: the amplitude curves of several run directories on one axis."""
    return amplitude_figure([read_results(d) for d in out_dirs], Path(target), labels,
                            footer_text)


def _sweep_labels(point_dirs: Sequence[str | Path], out: Path) -> list[str] | None:
    """``substrate.ratio = 40`` per point, from OUT/sweep.json (None if it is not there)."""
    import json

    try:
        sweep = json.loads((out / "sweep.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    by_folder = {str(point.get("folder")): point.get("values") or {}
                 for point in sweep.get("points", [])}
    labels = []
    for folder in point_dirs:
        values = by_folder.get(Path(folder).name)
        if not values:
            return None
        labels.append(", ".join(f"{key} = {value}" for key, value in values.items()))
    return labels


def sweep_figures(point_dirs: Sequence[str | Path], out: str | Path) -> list[Path]:
    """What `lce sweep` draws for the wrinkling scene: Fig. 5c over all its points, one curve
    per point labelled by its swept values."""
    out = Path(out)
    made = sweep_amplitudes(point_dirs, out / "sweep_amplitude_vs_temperature.png",
                            _sweep_labels(point_dirs, out), f"sweep: {out}")
    return [made] if made is not None else []


# ----------------------------------------------------------------------------- extras
def wavenumber_search(results: Results, out_dir: Path) -> Path | None:
    table = results.tables.get("wavenumber_search")
    if table is None or not len(table):
        return None
    table = np.atleast_2d(table)
    m = _materials(results)
    figure = _figure(figsize=(6.4, 4.2))
    ax = figure.add_subplot()
    widths = np.linspace(0.6, 1.5, 200) * table[:, 0].mean()
    eps = [theory.critical_strain_at_wavenumber(2 * math.pi / w, m["h"], m["ratio"] * m["h"],
                                                m["E_f"], m["nu_f"], m["E_s"] / 3.0, "bonded")
           for w in widths]
    ax.plot(widths * UM, eps, "-", color="tab:green", label="bonded plate route ε(λ)")
    ax.plot(table[:, 0] * UM, table[:, 1], "ko", label="FE one-wavelength cells")
    best = _quantity(results, "wavelength")
    if best is not None:
        ax.axvline(best * UM, color="k", ls=":", lw=1.0, label=f"FE minimum {best * UM:.2f} µm")
    ax.set_xlabel("cell width = wavelength λ (µm)")
    ax.set_ylabel("critical film strain ε_c (–)")
    ax.set_title(f"{_what(results)}:\nwavelength selection, ε_c of a one-wavelength periodic "
                 "cell", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(figure, out_dir / "wavenumber_search.png", results)


def buckling_mode(results: Results, out_dir: Path) -> Path | None:
    mode = (results.modes or {}).get(0) or (results.modes or {}).get("0")
    if not mode or "displacement" not in mode:
        return None
    points = np.asarray(results.points)
    u = np.asarray(mode["displacement"])
    m = _materials(results)
    scale = 0.15 * (points[:, 0].max() - points[:, 0].min()) / max(np.abs(u).max(), 1e-300)
    figure = _figure(figsize=(6.4, 4.2))
    ax = figure.add_subplot()
    depth = (points[:, 1].max() - points[:, 1]) / m["h"]
    shown = depth < 60
    sc = ax.scatter((points[shown, 0] + scale * u[shown, 0]) * UM,
                    (points[shown, 1] + scale * u[shown, 1] - points[:, 1].max()) * UM,
                    c=u[shown, 1], s=6, cmap="coolwarm")
    figure.colorbar(sc, ax=ax, label="mode u_y, crest = 1 (–)")
    ax.set_xlabel("x (µm)")
    ax.set_ylabel("y − film surface (µm)")
    attrs = (results.mode_attrs or {}).get(0) or {}
    onset = attrs.get("T_onset")
    at = (f" at T_onset = {float(onset):.2f} °C"
          if isinstance(onset, (int, float)) and math.isfinite(onset) else "")
    ax.set_title(f"{_what(results)}:\ncritical wrinkling mode{at} (vertices, exaggerated; "
                 "top 60 h)", fontsize=10)
    ax.grid(alpha=0.3)
    return _save(figure, out_dir / "buckling_mode.png", results)
