"""Sweep plots: summary quantities against the first swept parameter (``lce sweep --plot``).

Drawn from ``OUT/sweep.json`` only, like the scene plots are drawn from ``OUT``: the same call
re-draws them after an interrupted sweep or on another machine (``lce sweep ... --resume
--plot NAME`` re-draws without re-running any point). One PNG per quantity,
``OUT/sweep_<name>.png``; one line per combination of the other parameters' values. A numeric
first parameter is plotted at its resolved value in its display unit (film thickness in nm);
anything else (a convention, a director) is a categorical axis in the order given. Failed points
are gaps.
"""

from __future__ import annotations

import itertools
import json
import math
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from lce_cli.post import plots
from lce_cli.post.plots import _UNIT_LABELS, _figure, footer


def _number(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value) if math.isfinite(value) else None


def _to_display(values: list[float], unit: str | None, display: str | None) -> list[float]:
    if not unit or not display or unit == display:
        return values
    from lce_cli.config.units import convert

    factor = convert(1.0, unit, display)  # SI -> display is linear here
    return [value * factor for value in values]


def _unit_label(unit: Any) -> str | None:
    if unit is None:
        return None
    return _UNIT_LABELS.get(str(unit), str(unit))


def _axis_label(name: str, unit: Any) -> str:
    shown = _unit_label(unit)
    return f"{name} ({shown})" if shown else name


def scene_sweep_figures(out: str | Path) -> list[Path]:
    """The scene's own figures over all ok points (e.g. the wrinkling Fig. 5c: amplitude vs
    temperature for every film thickness on one axis), if its plot module offers
    ``sweep_figures(point_dirs, out) -> list[Path]``."""
    import importlib

    out = Path(out)
    sweep = json.loads((out / "sweep.json").read_text(encoding="utf-8"))
    scene = str(sweep.get("scene", ""))
    if not scene.isidentifier():
        return []
    try:
        module = importlib.import_module(f"lce_cli.post.{scene}")
    except ImportError:
        return []
    draw = getattr(module, "sweep_figures", None)
    if draw is None:
        return []
    folders = [out / point["folder"] for point in sweep["points"]
               if point["status"] == "ok" and point.get("folder")]
    return list(draw(folders, out)) if folders else []


def plot_sweep(out: str | Path, names: Sequence[str]) -> list[Path]:
    """Draw ``OUT/sweep_<name>.png`` for each summary quantity name; return the files.

    Raises ``ValueError`` (nothing drawn) if a name is not a quantity of any completed point.
    """
    out = Path(out)
    sweep = json.loads((out / "sweep.json").read_text(encoding="utf-8"))
    available = list(sweep.get("quantities") or [])
    unknown = [name for name in names if name not in available]
    if unknown:
        raise ValueError(
            f"{', '.join(unknown)}: not a quantity of any completed point; "
            f"available: {', '.join(available) or 'none (no point succeeded)'}"
        )
    params = sweep["params"]
    first, others = params[0], params[1:]
    records = [point for point in sweep["points"] if point["status"] == "ok"]

    numeric = bool(records) and all(
        _number(point["resolved"].get(first["name"])) is not None for point in records
    )
    positions = {value: index for index, value in enumerate(first["values"])}
    units = sweep.get("units") or {}
    x_unit = first.get("display_unit") or first.get("unit")
    x_label = _axis_label(first["name"], x_unit if numeric else None)

    files = []
    for name in names:
        figure = _figure(figsize=(6.4, 4.4), layout="constrained")
        ax = figure.subplots()
        groups = list(itertools.product(*(param["values"] for param in others))) or [()]
        for group in groups:
            chosen = dict(zip((param["name"] for param in others), group, strict=True))
            members = [point for point in records
                       if all(point["values"][key] == value for key, value in chosen.items())]
            if not members:
                continue
            members.sort(key=lambda point: positions[point["values"][first["name"]]])
            if numeric:
                x = [float(point["resolved"][first["name"]]) for point in members]
                x = _to_display(x, first.get("unit"), first.get("display_unit"))
            else:
                x = [positions[point["values"][first["name"]]] for point in members]
            y = [_number(point["quantities"].get(name)) for point in members]
            y = [math.nan if value is None else value for value in y]
            label = ", ".join(f"{key}={value}" for key, value in chosen.items()) or None
            ax.plot(x, y, marker="o", ms=4, lw=1.2, label=label)
        if not numeric:
            ax.set_xticks(range(len(first["values"])), first["values"])
        ax.set_xlabel(x_label)
        ax.set_ylabel(_axis_label(name.replace("_", " "), units.get(name)))
        ax.set_title(f"{name.replace('_', ' ')} vs {first['name']} (scene '{sweep['scene']}')",
                     fontsize=10)
        ax.grid(alpha=0.3)
        if others:
            ax.legend(fontsize=8, loc="best")
        case = sweep.get("case")
        footer(figure, text=f"sweep: {out}" + (f" · case: {case}" if case else "")
               + "".join(f" --set {item}" for item in sweep.get("overrides") or []))
        safe = re.sub(r"[^A-Za-z0-9._+-]+", "-", name)
        files.append(plots._save(figure, out / f"sweep_{safe}.png"))
    return files

