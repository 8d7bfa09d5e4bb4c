"""post.plots: scene dispatch, the cuboid Fig. 1b plot and the generic fallback."""

from __future__ import annotations

import numpy as np
import pytest

from lce_cli.post.plots import PLOTTERS, draw, free_stretches, plotter
from lce_cli.results import ResultsWriter, write_summary

LCE = {"alpha": 0.26, "beta": 0.5, "T_NI": 80.5, "director": [0.0, 0.0, 1.0]}
POINTS = np.array([[x, y, z] for z in (0.0, 1.0) for y in (0.0, 1.0) for x in (0.0, 1.0)])
CELLS = np.array([[0, 1, 3, 2, 4, 5, 7, 6]])


def write_cuboid(out, convention, temperatures, noise=0.0):
    case = {"scene": "cuboid", "lce": {**LCE, "convention": convention},
            "temperature": {"reference": 25.0, "final": 90.0}}
    stretches = free_stretches(np.asarray(temperatures), T_ref=25.0, convention=convention,
                               **{k: v for k, v in LCE.items()})
    with ResultsWriter(out, case, POINTS, CELLS, "hexahedron") as writer:
        for step, (temperature, stretch) in enumerate(zip(temperatures, stretches, strict=True)):
            values = {"temperature": temperature, "load_parameter": step / 10}
            values.update({f"stretch_{a}": s + noise for a, s in zip("xyz", stretch,
                                                                     strict=True)})
            writer.write_step(step, values)


def is_png(path):
    return path.is_file() and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("convention", ["multiplicative", "additive"])
def test_cuboid_plot(tmp_path, captured, convention):
    write_cuboid(tmp_path, convention, np.linspace(25.0, 90.0, 8), noise=1e-6)
    files = draw(tmp_path)
    assert files == [tmp_path / "stretch_vs_temperature.png"]
    assert is_png(files[0])
    (figure,) = captured
    assert "LCE thermoelastic curve (paper Fig. 1b)" in figure["titles"]
    assert "temperature T (°C)" in figure["xlabels"]
    assert any("(–)" in label for label in figure["ylabels"])
    assert f"λz, eq. 1 ({convention})" in figure["legend"]
    assert "λx, finite elements" in figure["legend"]


def test_cuboid_plot_without_material_in_case(tmp_path, captured):
    """An incomplete case still gives a figure, which says why the eq. 1 curve is missing."""
    with ResultsWriter(tmp_path, {"scene": "cuboid"}, POINTS, CELLS, "hexahedron") as writer:
        writer.write_step(0, {"temperature": 25.0, "stretch_x": 1.0})
    assert is_png(draw(tmp_path)[0])
    assert "λx, finite elements" in captured[0]["legend"]


def test_free_stretches_eq1():
    T = np.array([25.0, 50.0, 80.5, 95.0])
    r = 1 + 0.5 * np.clip(1 - T / 80.5, 0, None) ** 0.26
    lam = free_stretches(T, T_ref=25.0, convention="multiplicative", **LCE)
    np.testing.assert_allclose(lam[:, 2], r / r[0])
    np.testing.assert_allclose(lam[:, 0], (r / r[0]) ** -0.5)
    np.testing.assert_allclose(lam.prod(axis=1), 1.0)  # det G = 1 for an axis director
    np.testing.assert_allclose(lam[2], lam[3])  # isotropic above T_NI
    additive = free_stretches(T, T_ref=25.0, convention="additive", **LCE)
    np.testing.assert_allclose(additive[:, 2], 1 + r - r[0])
    np.testing.assert_allclose(additive[:, 1], 1 + r**-0.5 - r[0] ** -0.5)
    tilted = free_stretches(T, T_ref=25.0, **{**LCE, "director": [1.0, 0.0, 1.0]})
    np.testing.assert_allclose(tilted[:, 0], tilted[:, 2])
    with pytest.raises(ValueError, match="convention"):
        free_stretches(T, T_ref=25.0, convention="other", **LCE)


@pytest.mark.parametrize("convention", ["multiplicative", "additive"])
def test_free_stretches_agree_with_material_module(convention):
    """The plot's independent eq. 1 route and the numerical core's agree."""
    thermo = pytest.importorskip("lce_cli.material.thermo")
    director = [0.3, 0.4, np.sqrt(0.75)]
    T = np.linspace(20.0, 85.0, 7)
    ours = free_stretches(T, T_ref=30.0, convention=convention,
                          **{**LCE, "director": director})
    r_ref = thermo.order_stretch(30.0, 0.26, 0.5, 80.5)
    for temperature, row in zip(T, ours, strict=True):
        r = thermo.order_stretch(temperature, 0.26, 0.5, 80.5)
        G = thermo.eigen_stretch(r, r_ref, director, convention)
        np.testing.assert_allclose(row, np.diag(G), rtol=1e-12)


def test_generic_fallback_with_units(tmp_path, captured):
    with ResultsWriter(tmp_path, {"scene": "no_such_scene"}, POINTS, CELLS,
                       "hexahedron") as writer:
        for step in range(4):
            writer.write_step(step, {"temperature": 50.0 + step, "deflection": 1e-4 * step,
                                     "load_parameter": step / 3})
    write_summary(tmp_path, scene="no_such_scene", convention="additive", quantities={},
                  units={"deflection": "m", "temperature": "degC"},
                  reference={"deflection": 2e-4}, mesh={}, timing={})
    files = draw(tmp_path)
    assert files == [tmp_path / "path_quantities.png"] and is_png(files[0])
    (figure,) = captured
    assert figure["ylabels"][:2] == ["deflection (m)", "load parameter (–)"]
    assert figure["xlabels"][0] == "temperature (°C)"
    assert "reference (analytic / paper)" in figure["legend"]
    assert "no_such_scene" in figure["titles"][-1]


def test_generic_without_temperature_uses_steps(tmp_path, captured):
    with ResultsWriter(tmp_path, {"scene": "x"}, POINTS, CELLS, "hexahedron") as writer:
        writer.write_step(0, {"energy": 1.0})
        writer.write_step(2, {"energy": 2.0})
    assert is_png(draw(tmp_path)[0])
    assert captured[0]["xlabels"][0] == "step"


def test_plotter_registry(tmp_path):
    with ResultsWriter(tmp_path, {"scene": "toy"}, POINTS, CELLS, "hexahedron") as writer:
        writer.write_step(0, {"temperature": 1.0})

    @plotter("toy")
    def toy(results, out_dir):
        target = out_dir / "toy.txt"
        target.write_text(results.scene)
        return [target]

    try:
        assert draw(tmp_path) == [tmp_path / "toy.txt"]
        assert draw(tmp_path, scene="unregistered")[0].name == "path_quantities.png"
    finally:
        PLOTTERS.pop("toy")
