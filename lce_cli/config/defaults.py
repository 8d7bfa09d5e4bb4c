"""Per-scene defaults, merged *under* the user's values before validation.

Only what differs from the field defaults in ``schema.py`` is listed, so that each scene's
departures from the microvalve-like baseline (the paper's Figs. 2–3) are visible at a glance.
The values are the paper's, in the units the paper writes them in.
"""

from __future__ import annotations

from typing import Any

SCENE_DEFAULTS: dict[str, dict[str, Any]] = {
    "cuboid": {
        "lce": {"director": [0, 0, 1]},
        "temperature": {"reference": 30.0, "final": 80.5},
        "model": "3d",
        "contact": {"enabled": False},
    },
    "microvalve": {
        "lce": {"E": "60 kPa", "director": [0, 0, 1]},
        "temperature": {"reference": 52.4, "final": 80.5},
        "model": "3d",
        "contact": {"enabled": True, "gap": "0.35 mm"},
        "clamp": "full",
        # graded toward the clamps: T_critical converges at order ~2.7 instead of ~0.6
        # refinement 2 is the first mesh whose T_critical is within 0.01 degC of the
        # extrapolated value in both models (docs/microvalve_study.md)
        "mesh": {"grading": 4.0, "refinement": 2},
    },
    "wrinkling": {
        "lce": {"E": "0.24 MPa", "director": [1, 0, 0]},
        "temperature": {"reference": 30.0, "final": 40.0},
        "model": "plane_strain",
        "film": {"thickness": "400 nm", "E": "3.25 GPa", "nu": 0.32},
        "substrate": {"ratio": 100},
        "contact": {"enabled": False},
    },
    "bilayer": {
        "lce": {"E": "0.24 MPa", "director": [1, 0, 0]},
        "temperature": {"reference": 30.0, "final": 80.0, "steps": 10},
        "model": "3d",
        "film": {"thickness": "986 nm", "E": "3.25 GPa", "nu": 0.32},
        "contact": {"enabled": False},
        # the stiff film (E_f h ~ 37x the plate's) makes the tangent's condition ~1e10: the
        # residual's round-off floor is ~1e-6 of the load force, so 1e-9 is never reached;
        # the plate-like mesh factorizes 2-7x faster with PARDISO (lce_cli.solver.linear)
        "analysis": {"rtol": 1e-5, "linear_solver": "pardiso"},
    },
    # the user's own mesh: every default is the schema's (the microvalve-like LCE and heating)
    "mesh": {},
}

# Sections that only make sense for some scenes; giving them elsewhere is an error, not ignored.
SCENE_ONLY_SECTIONS: dict[str, tuple[str, ...]] = {
    "film": ("wrinkling", "bilayer"),
    "substrate": ("wrinkling",),
    "clamp": ("microvalve",),
}
