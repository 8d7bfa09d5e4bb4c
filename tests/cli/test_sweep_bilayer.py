"""``lce sweep`` of the bilayer case draws the shape diagram (Fig. 6 grids per length), the
shape map over length x aspect ratio and curvature vs size; and the half-value transition size
is interpolated as documented."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from lce_cli.cli.main import lce
from lce_cli.post import bilayer as post

CASE = str(Path(__file__).resolve().parents[2] / "cases" / "bilayer.yaml")
COARSE = ["--set", "mesh.element_size=0.25mm", "--set", "temperature.steps=3",
          "--set", "output.xdmf=false", "--set", "output.plots=false"]


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("bilayer_sweep")
    result = CliRunner().invoke(
        lce, ["sweep", CASE, "--param", "geometry.length", "--values", "0.75mm,1.25mm",
              "--param", "geometry.aspect_ratio", "--values", "1,2", "--workers", "2",
              "-o", str(out), "--quiet", *COARSE], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return out


def test_sweep_draws_the_bilayer_figures(sweep):
    names = {p.name for p in sweep.glob("*.png")}
    assert {"shape_diagram_L0p75mm.png", "shape_diagram_L1p25mm.png", "phase_diagram.png",
            "curvature_vs_size.png"} <= names
    records = post.read_sweep(sweep)
    assert len(records) == 4
    assert sorted({(r["length"], r["aspect_ratio"]) for r in records}) == [
        (0.75e-3, 1.0), (0.75e-3, 2.0), (1.25e-3, 1.0), (1.25e-3, 2.0)]
    sweep_json = json.loads((sweep / "sweep.json").read_text())
    # on these coarse 0.25 mm elements the film's regularisation costs more than 1 % of the
    # curvature: a point may say so (warning), and for no other reason
    assert all(p["status"] in ("ok", "warning") for p in sweep_json["points"])
    for record in records:
        summary = record["summary"]
        if summary["status"] == "warning":
            assert all(r.startswith("film_bending_regularisation")
                       for r in summary["reasons"]), summary["reasons"]


def test_transition_size_interpolates_in_log_length(sweep):
    records = post.read_sweep(sweep)
    squares = sorted((r for r in records if r["aspect_ratio"] == 1.0), key=lambda r: r["length"])
    k = [post._at_temperature(r, 80.0) for r in squares]
    f0, f1 = (r["path"]["perpendicular_fraction"][i] for r, i in zip(squares, k, strict=True))
    assert f0 > f1  # the transverse curvature falls with size
    fraction = 0.5 * (f0 + f1)
    expected = math.exp(math.log(0.75e-3) + (fraction - f0) / (f1 - f0)
                        * (math.log(1.25e-3) - math.log(0.75e-3)))
    assert post.transition_size(records, 80.0, fraction=fraction) == pytest.approx(expected,
                                                                                 rel=1e-12)
    assert np.isnan(post.transition_size(records, 80.0, fraction=2.0))  # not bracketed
