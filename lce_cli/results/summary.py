"""``summary.json``: the named scalars of a run, next to the paper's / analytic values.

Why a separate small JSON file: it is what sweeps, regression tests and people read first
(``jq .quantities OUT/summary.json``); it must load in any JSON reader, so NaN and infinities
(a quantity that was not reached, e.g. no contact) are written as ``null`` and numpy scalars
as plain numbers. It is written atomically (temporary file + rename) so a reader never sees a
half-written summary.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from lce_cli.results._jsonable import dumps

SUMMARY_FILE = "summary.json"
_CORE_KEYS = ("scene", "convention", "quantities", "units", "reference", "mesh", "timing",
              "version")


def write_summary(
    out_dir: str | Path,
    *,
    scene: str,
    convention: str | None,
    quantities: Mapping[str, float],
    units: Mapping[str, str],
    reference: Mapping[str, float],
    mesh: Mapping[str, Any],
    timing: Mapping[str, float],
    version: str | None = None,
    extra: Mapping[str, Any] | None = None,
) -> Path:
    """Write ``out_dir/summary.json`` and return its path.

    ``quantities`` are SI floats (°C for temperatures) named as in ``path/<name>``; ``units``
    gives the unit of each name; ``reference`` the analytic / paper value for the same names
    where one exists; ``mesh`` e.g. ``{"cells": ..., "dofs": ...}``; ``timing`` the seconds
    spent (``total``, ``assembly``, ``solve``). ``version`` defaults to the installed lce
    version. ``extra`` keys are added at the top level (they may not replace the core keys).
    """
    if version is None:
        from lce_cli import __version__ as version
    summary: dict[str, Any] = {
        "scene": scene,
        "convention": convention,
        "quantities": dict(quantities),
        "units": dict(units),
        "reference": dict(reference),
        "mesh": dict(mesh),
        "timing": dict(timing),
        "version": version,
    }
    for key, value in (extra or {}).items():
        if key in _CORE_KEYS:
            raise ValueError(f"extra key {key!r} would replace a core summary key")
        summary[str(key)] = value
    text = dumps(summary, indent=2, sort_keys=False) + "\n"

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / SUMMARY_FILE
    temporary = out_dir / f".{SUMMARY_FILE}.{os.getpid()}.tmp"
    temporary.write_text(text, encoding="utf-8")
    os.replace(temporary, target)
    return target


def read_summary(out_dir: str | Path) -> dict[str, Any]:
    """Load ``out_dir/summary.json`` (``null`` values come back as ``None``)."""
    path = Path(out_dir) / SUMMARY_FILE
    with path.open(encoding="utf-8") as handle:
        return json.load(handle)
