"""Figures of ``lce fit`` and ``lce target`` (matplotlib only here, as every plot).

Why they look like the run plots: the same Agg ``Figure`` (no pyplot), a title that says what
is shown and for which data or case, units on every axis, and the footer line of
:func:`lce_cli.post.plots.footer` naming what made the figure, so a PNG found later explains
itself.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from lce_cli.post import plots


def _unit(unit: str | None) -> str:
    return plots._UNIT_LABELS.get(str(unit or ""), str(unit or ""))


def _command_label(record: dict[str, Any]) -> str:
    """``case: cases/wrinkling.yaml --set a=b`` or ``data: strips.csv`` for the footer."""
    if record.get("command") == "fit curve":
        return f"data: {record['data']['source']} · lce fit curve"
    overrides = "".join(f" --set {item}" for item in record.get("overrides") or [])
    return f"case: {record.get('case')}{overrides} · lce {record.get('command')}"


def curve_figure(result: Any, out: Path, across: bool = False, *, band: Any) -> Path:
    """The data with the fitted eq. 1 and its 95 % confidence band (paper Fig. 1b);
    ``band(result, temperature, across) -> (curve, low, high)`` is the fit's own (passed in:
    plotting stays at the edge and imports no fitting code)."""
    record = result.record
    temperature = np.asarray(record["data"]["temperature"])
    measured = np.asarray(record["data"]["measured"])
    p = {name: result.value(name) for name in ("alpha", "beta", "T_NI")}
    low, high = float(temperature.min()), float(temperature.max())
    grid = np.unique(np.concatenate([np.linspace(low, high, 600),
                                     np.linspace(max(low, p["T_NI"] - 3), min(high, p["T_NI"]),
                                                 200)]))
    curve, band_low, band_high = band(result, grid, across)
    figure = plots._figure(figsize=(6.4, 4.6), layout="constrained")
    axes = figure.add_subplot()
    axes.fill_between(grid, band_low, band_high, color="C0", alpha=0.25, lw=0,
                      label="95 % confidence band")
    text = ", ".join(f"{name} = {p[name]:.4g} ± {p[name] - result.interval(name)[0]:.2g}"
                     for name in p)
    axes.plot(grid, curve, color="C0", label=f"eq. 1 fit: {text} °C")
    axes.plot(temperature, measured, "o", ms=3.5, color="k", label="data")
    axes.axvline(p["T_NI"], color="0.5", lw=0.8, ls=":")
    # the delta-method band is unbounded at the kink at T_NI (dr/dT is infinite there):
    # keep the axes on the data
    span = float(np.ptp(np.concatenate([measured, curve]))) or 1.0
    axes.set_ylim(min(measured.min(), curve.min()) - 0.08 * span,
                  max(measured.max(), curve.max()) + 0.08 * span)
    axes.set_xlabel("temperature (°C)")
    axes.set_ylabel(f"stretch {'across' if across else 'along'} the director (–)")
    rms = record["residual"]["rms"]
    axes.set_title(f"Eq. 1 fitted to {record['data']['points']} points of "
                   f"{Path(record['data']['source']).name}, "
                   f"{low:.4g}–{high:.4g} °C (rms residual {rms:.2g})", fontsize=10)
    axes.legend(fontsize=7.5, loc="lower right" if across else "lower left")
    axes.grid(alpha=0.3)
    plots.footer(figure, None, text=_command_label(record))
    return plots._save(figure, out / "fit_curve.png")


def film_figure(result: Any, out: Path) -> Path:
    """The FE wavelength of every evaluated film modulus, the measured wavelength with its
    95 % band and the fitted modulus with its interval, and the closed forms for comparison."""
    record = result.record
    rows = record["evaluations"]
    E = np.array([row["film.E"] for row in rows])
    lam = np.array([row["wavelength"] for row in rows])
    measured = record["measurement"]
    target = measured["wavelength_reference"]
    u95 = 1.959963984540054 * measured["uncertainty"] * target / measured["wavelength"]
    value, (low, high) = result.value("film.E"), result.interval("film.E")
    figure = plots._figure(figsize=(6.4, 4.6), layout="constrained")
    axes = figure.add_subplot()
    order = np.argsort(E)
    axes.plot(E[order] / 1e9, lam[order] * 1e6, "o-", color="C0", ms=4,
              label="FE wrinkling cell (reference configuration)")
    if u95 > 0:
        axes.axhspan((target - u95) * 1e6, (target + u95) * 1e6, color="C1", alpha=0.2, lw=0,
                     label="measured ± 1.96 u")
        axes.axvspan(low / 1e9, high / 1e9, color="C2", alpha=0.2, lw=0,
                     label="film.E 95 % interval")
    axes.axhline(target * 1e6, color="C1", lw=1, label="measured wavelength (reference)")
    axes.axvline(value / 1e9, color="C2", lw=1, label=f"film.E = {value / 1e9:.4g} GPa")
    for route, entry in record["closed_form"].items():
        axes.plot(entry["film.E"] / 1e9, target * 1e6, "x", ms=7,
                  label=f"closed form, {route.replace('_', ' ')}")
    axes.set_xlabel("film modulus film.E (GPa)")
    axes.set_ylabel("wrinkle wavelength (µm)")
    axes.set_title(f"film.E from a wrinkle wavelength of {measured['wavelength'] * 1e6:.4g} µm "
                   f"({measured['configuration']}), {Path(str(record['case'])).name}",
                   fontsize=10)
    axes.legend(fontsize=7)
    axes.grid(alpha=0.3)
    plots.footer(figure, None, text=_command_label(record))
    return plots._save(figure, out / "fit_film.png")


def target_figure(record: dict[str, Any], out: Path) -> Path:
    """The goal quantity at every evaluation against the varied key, the goal line and the
    root with its bracket."""
    key, name = record["vary"], record["goal"]["name"]
    rows = [row for row in record["evaluations"] if row.get("quantity") is not None]
    x = np.array([row["value"] for row in rows])
    y = np.array([row["quantity"] for row in rows])
    order = np.argsort(x)
    key_unit, q_unit = _unit(record.get("key_unit")), _unit(record["goal"].get("unit"))
    figure = plots._figure(figsize=(6.4, 4.6), layout="constrained")
    axes = figure.add_subplot()
    axes.plot(x[order], y[order], "o-", color="C0", ms=4, label=f"{name}, one run each")
    axes.axhline(record["goal"]["value"], color="C1", lw=1,
                 label=f"goal {name} = {record['goal']['value']:.6g} {q_unit}")
    root = record["parameters"].get(key)
    if root is not None and root.get("value") is not None:
        low, high = root["interval"]
        axes.axvspan(low, high, color="C2", alpha=0.25, lw=0, label="final bracket")
        axes.plot(root["value"], record["goal"]["value"], "*", ms=13, color="C3",
                  label=f"root {key} = {root['value']:.6g} {key_unit}")
    axes.set_xlabel(f"{key} ({key_unit})")
    axes.set_ylabel(f"{name.replace('_', ' ')} ({q_unit})")
    axes.set_title(f"{name} against {key} over {record['range'][0]:.4g}–"
                   f"{record['range'][1]:.4g} {key_unit}, {Path(str(record['case'])).name}",
                   fontsize=10)
    axes.legend(fontsize=7.5)
    axes.grid(alpha=0.3)
    plots.footer(figure, None, text=_command_label(record))
    return plots._save(figure, out / "target.png")
