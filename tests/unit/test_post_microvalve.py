"""post.microvalve: the four microvalve figures, from synthetic results and from a real run."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lce_cli.post.plots import draw
from lce_cli.results import ResultsWriter, write_summary

REPO = Path(__file__).resolve().parents[2]
L, B, H, GAP = 3.9e-3, 0.3e-3, 0.63e-3, 0.35e-3
ALL = ["deflection_vs_temperature.png", "contact_pressure.png", "deformed_shapes.png",
       "buckling_mode.png"]


def quad_mesh(nx=4, ny=2):
    """The half-length plane-stress mesh x in [0, L/2], y in [0, b] (VTK quads)."""
    xs, ys = np.linspace(0, L / 2, nx + 1), np.linspace(0, B, ny + 1)
    points = np.array([[x, y] for y in ys for x in xs])
    cells = np.array([[j * (nx + 1) + i, j * (nx + 1) + i + 1, (j + 1) * (nx + 1) + i + 1,
                       (j + 1) * (nx + 1) + i] for j in range(ny) for i in range(nx)])
    return points, cells


def write_run(out, *, contact=True, summary=True, n_steps=8, mode=True, stop=None):
    """A small synthetic microvalve run: buckles at step 3, touches the wall at step 5."""
    points, cells = quad_mesh()
    case = {"scene": "microvalve", "model": "plane_stress",
            "geometry": {"length": L, "width": B, "height": H},
            "contact": {"enabled": contact, "gap": GAP, "walls": "both"},
            "temperature": {"reference": 52.4, "final": 80.5}}
    temperatures = np.linspace(52.4, 80.5, n_steps)
    shape = 0.5 * (1 - np.cos(2 * np.pi * points[:, 0] / L))
    free = np.clip(temperatures - 62.0, 0, None) ** 0.5 * 1.2e-4
    with ResultsWriter(out, case, points, cells, "quad") as writer:
        for step, (T, d_free) in enumerate(zip(temperatures, free, strict=True)):
            if stop is not None and step >= stop:  # interrupted before this step
                break
            d = min(d_free, GAP - 5e-6) if contact else d_free
            u = np.column_stack([0.02 * d * np.sin(2 * np.pi * points[:, 0] / L), d * shape])
            values = {"temperature": T, "load_parameter": step / (n_steps - 1),
                      "midspan_deflection": d, "midspan_deflection_free": d_free,
                      "midspan_deflection_elastica": 0.97 * d_free,
                      "max_von_mises": 1e3 * step}
            if contact:
                values.update(clearance=GAP - d_free, max_contact_pressure=max(0, d_free - GAP)
                              * 1e8, contact_length=1e-4 if d_free > GAP else 0.0)
            von_mises = 1e3 * step * (1 + np.arange(len(cells)) / len(cells))
            writer.write_step(step, values, {"displacement": u},
                              {"von_mises": von_mises, "stress": np.zeros((len(cells), 6)),
                               "pressure": np.zeros(len(cells))})
            if contact and d_free > GAP:
                X = np.linspace(0.05, 0.95, 12) * L / 2
                pressure = np.where(X > L / 2 - 3e-4, 1e3 * step * (X / (L / 2)) ** 8, 0.0)
                writer.write_array(f"contact_pressure/step_{step}",
                                   np.column_stack([X, np.full_like(X, B), pressure]),
                                   {"temperature": T, "side": "plus", "contact_length": 1e-4,
                                    "columns": "X Y [Z] pressure"})
        if contact:
            writer.write_array("free_path/temperature", temperatures)
            writer.write_array("free_path/midspan_deflection", free)
        if mode:
            writer.write_mode(0, {"displacement": np.column_stack([0 * shape, shape])},
                              {"T_critical": 62.0})
    if summary:
        write_summary(out, scene="microvalve", convention="multiplicative",
                      quantities={"T_critical": 62.0, "T_critical_linear": 61.9,
                                  "T_critical_euler": float("nan"), "T_first_contact": 71.0},
                      units={"T_critical": "degC"}, reference={}, mesh={"cells": len(cells)},
                      timing={"total": 0.0})


def is_png(path: Path) -> bool:
    return path.is_file() and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def non_trivial(path: Path) -> bool:
    """A real picture: a PNG of some size whose pixels are not all one colour."""
    from matplotlib.image import imread

    image = imread(path)
    return is_png(path) and path.stat().st_size > 20_000 and float(image[..., :3].std()) > 0.02


def test_synthetic_2d_run_draws_all_four(tmp_path, captured):
    write_run(tmp_path)
    files = draw(tmp_path)
    assert [f.name for f in files] == ALL
    for name in ALL:
        assert non_trivial(tmp_path / name), name
    for figure in captured:
        assert any(figure["titles"]), figure["file"]
        assert figure["legend"], figure["file"]
        labels = " ".join(figure["xlabels"] + figure["ylabels"])
        assert any(unit in labels for unit in ("(mm)", "(°C)", "(kPa)")), figure["file"]
    by_file = {figure["file"]: figure for figure in captured}
    deflection = by_file["deflection_vs_temperature.png"]
    assert "temperature T (°C)" in deflection["xlabels"]
    legend = " ".join(deflection["legend"])
    for text in ("with contact", "without contact", "elastica", "gap", "T_critical (path",
                 "T_critical_linear", "T_first_contact"):
        assert text in legend
    assert "T_critical_euler" not in legend  # NaN in the summary: no marker
    assert any("kPa" in label for label in by_file["contact_pressure.png"]["ylabels"])
    assert any("X / D" in label for label in by_file["contact_pressure.png"]["xlabels"])
    assert "channel wall" in by_file["deformed_shapes.png"]["legend"]


def test_run_without_contact_has_no_contact_plot(tmp_path):
    write_run(tmp_path, contact=False)
    names = [f.name for f in draw(tmp_path)]
    assert names == ["deflection_vs_temperature.png", "deformed_shapes.png",
                     "buckling_mode.png"]
    assert not (tmp_path / "contact_pressure.png").exists()


def test_interrupted_run_draws_what_is_there(tmp_path):
    """Stopped after 4 of 8 steps, before contact, no summary.json, no mode: the path and
    the shapes are still drawn."""
    write_run(tmp_path, summary=False, mode=False, stop=4)
    names = [f.name for f in draw(tmp_path)]
    assert names == ["deflection_vs_temperature.png", "deformed_shapes.png"]
    for name in names:
        assert non_trivial(tmp_path / name)


def test_plane_stress_microvalve_run(tmp_path):
    """The real case (plane stress, ~5 s): run_case draws the four figures into OUT."""
    from lce_cli import run_case

    out = tmp_path / "mv"
    run_case(str(REPO / "cases" / "microvalve.yaml"), out=out, overrides=["model=plane_stress"])
    for name in ALL:
        assert non_trivial(out / name), name
    assert [f.name for f in draw(out)] == ALL  # and re-drawn from OUT alone
