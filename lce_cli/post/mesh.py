"""Plots of scene ``mesh`` (the user's device), drawn from a run's output directory.

Imported by :func:`lce_cli.post.plots.draw` for a run of the ``mesh`` scene; registers
:func:`mesh` with ``@plotter("mesh")``.  A device the user drew has no paper figure to
reproduce, so the plots are the path itself:

* ``path_response.png``: the largest deflection along the buckling mode's component (or the
  largest displacement component when nothing buckled) and the contact force against the
  ramp temperature, with T_critical, first contact and a secondary bifurcation marked;
* ``path_quantities.png``: every path quantity against temperature (the generic plot).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from lce_cli.post import plots
from lce_cli.post.plots import plotter
from lce_cli.results.reader import Results

MM = 1e3  # m -> mm
MARKS = (("T_critical", "T_critical", "tab:red", "--"),
         ("T_first_contact", "first contact", "tab:green", ":"),
         ("T_secondary", "secondary bifurcation", "tab:purple", "-."))


@plotter("mesh")
def mesh(results: Results, out_dir: Path) -> list[Path]:
    written = []
    figure = path_response(results)
    if figure is not None:
        written.append(plots._save(figure, out_dir / "path_response.png"))
    written += plots.path_quantities(results, out_dir)
    return written


def path_response(results: Results):
    """Deflection and contact force against temperature (None without a recorded path)."""
    path = results.path
    temperature = path.get("temperature")
    deflection = path.get("max_deflection")
    if temperature is None or deflection is None or temperature.size == 0:
        return None
    summary = results.summary or {}
    quantities = summary.get("quantities", {})
    component = summary.get("mode_component")
    figure = plots._figure(figsize=(7.0, 4.6), layout="constrained")
    ax = figure.subplots()
    label = (f"largest |u_{component}| (the mode's component)" if component
             else "largest displacement component")
    ax.plot(temperature, MM * deflection, marker="o", ms=3, lw=1.2, color="tab:blue",
            label=label)
    ax.set_xlabel("temperature (°C)")
    ax.set_ylabel("deflection (mm)")
    ax.grid(alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    force = path.get("contact_force")
    if force is not None and np.nanmax(np.abs(force), initial=0.0) > 0:
        unit = plots._unit("contact_force", results) or "N"
        twin = ax.twinx()
        twin.plot(temperature, force, marker="s", ms=3, lw=1.0, color="tab:orange",
                  label="contact force (walls)")
        twin.set_ylabel(f"contact force ({unit})")
        more_handles, more_labels = twin.get_legend_handles_labels()
        handles, labels = handles + more_handles, labels + more_labels
    for key, text, colour, style in MARKS:
        value = quantities.get(key)
        if isinstance(value, (int, float)) and math.isfinite(value):
            line = ax.axvline(value, color=colour, ls=style, lw=1.0,
                              label=f"{text} {value:.2f} °C")
            handles.append(line)
            labels.append(line.get_label())
    ax.legend(handles, labels, fontsize=8, loc="upper left")
    mode = summary.get("critical_mode") or "none"
    figure.suptitle(f"{plots.case_name(results)} (scene 'mesh'): deflection and contact force"
                    f" along the path\n{plots.temperature_span(results)}, critical mode: {mode}")
    plots.footer(figure, results)
    return figure
