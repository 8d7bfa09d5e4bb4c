"""summary.json: strict JSON (NaN/inf -> null), numpy types converted, read back."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from lce_cli.results import read_summary, write_summary


def test_summary_nan_and_numpy_types(tmp_path):
    path = write_summary(
        tmp_path / "new",
        scene="microvalve",
        convention="additive",
        quantities={
            "critical_temperature": np.float64(66.1),
            "first_contact_temperature": float("nan"),
            "max_penetration": np.inf,
            "steps": np.int64(12),
        },
        units={"critical_temperature": "degC", "max_penetration": "m"},
        reference={"critical_temperature": 66.1},
        mesh={"cells": np.int32(40), "dofs": 1234, "size": np.array([3.9e-3, 3e-4])},
        timing={"total": 1.5, "assembly": np.float32(0.5), "solve": 0.25},
        version="0.1.0",
        extra={"converged": np.bool_(True), "out": Path("/x")},
    )
    assert path == tmp_path / "new" / "summary.json"
    text = path.read_text()
    assert "NaN" not in text and "Infinity" not in text
    json.loads(text)  # strict JSON
    summary = read_summary(tmp_path / "new")
    assert summary["scene"] == "microvalve"
    assert summary["convention"] == "additive"
    assert summary["quantities"]["critical_temperature"] == 66.1
    assert summary["quantities"]["first_contact_temperature"] is None
    assert summary["quantities"]["max_penetration"] is None
    assert summary["quantities"]["steps"] == 12
    assert summary["mesh"] == {"cells": 40, "dofs": 1234, "size": [3.9e-3, 3e-4]}
    assert summary["timing"]["assembly"] == 0.5
    assert summary["converged"] is True and summary["out"] == "/x"
    assert not list((tmp_path / "new").glob(".*.tmp"))


def test_summary_defaults_and_guards(tmp_path):
    from lce_cli import __version__

    common = dict(scene="cuboid", convention="multiplicative", quantities={}, units={},
                  reference={}, mesh={}, timing={})
    write_summary(tmp_path, **common)
    assert read_summary(tmp_path)["version"] == __version__
    with pytest.raises(ValueError, match="core summary key"):
        write_summary(tmp_path, **common, extra={"scene": "other"})
    with pytest.raises(TypeError, match="cannot store"):
        write_summary(tmp_path, **common, extra={"bad": object()})
    assert read_summary(tmp_path)["scene"] == "cuboid"  # the failed writes left it intact
