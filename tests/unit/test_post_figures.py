"""Every figure a scene draws tells what it shows: a title, labelled axes (with units), a
colour bar wherever colour stands for a value, and the case in a footer.

Checked on matplotlib's objects just before each PNG is saved, on coarse runs of every case in
cases/ (about 20 s in all)."""

from __future__ import annotations

import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from lce_cli.post import plots

REPO = Path(__file__).resolve().parents[2]
COARSE = {
    "cuboid": [],
    "microvalve": ["mesh.refinement=1"],
    "wrinkling": ["mesh.refinement=1"],
    "bilayer": ["geometry.length=1mm", "geometry.width=1mm", "mesh.element_size=0.25mm",
                "temperature.steps=4"],
}
EXPECTED = {
    "cuboid": {"stretch_vs_temperature.png"},
    "microvalve": {"deflection_vs_temperature.png", "contact_pressure.png",
                   "deformed_shapes.png", "buckling_mode.png"},
    "wrinkling": {"critical_strain_vs_ratio.png", "wrinkle_profiles.png",
                  "amplitude_vs_temperature.png", "wavenumber_search.png", "buckling_mode.png"},
    "bilayer": {"curvature_vs_temperature.png", "deformed_plate.png",
                "stability_vs_temperature.png"},
}
UNIT = re.compile(r"\(.+\)|/mm|1/m")  # "(mm)", "(–)", "(kPa), nominal", ...


def is_colorbar(ax) -> bool:
    return getattr(ax, "_colorbar", None) is not None


def colour_encodes_values(ax) -> bool:
    """A collection whose colours map numbers: a data array, or many distinct face colours
    (a surface coloured through facecolors)."""
    for collection in ax.collections:
        if collection.get_array() is not None:
            return True
        faces = np.asarray(collection.get_facecolors())
        if faces.ndim == 2 and len(np.unique(np.round(faces, 3), axis=0)) > 8:
            return True
    return False


def problems_of(figure) -> list[str]:
    """What a reader of this figure would miss (empty: nothing)."""
    found = []
    axes = [ax for ax in figure.get_axes() if ax.get_visible() and not is_colorbar(ax)]
    suptitle = figure.get_suptitle()
    if not suptitle and not all(ax.get_title() for ax in axes):
        found.append("no title")
    for ax in axes:
        name = ax.get_title() or "untitled axes"
        if not ax.axison:  # a picture (the Fig. 6 grid): the title carries the numbers
            continue
        # axes that share an axis (stacked panels) carry its label once
        labels = [ax.get_xlabel() or next((other.get_xlabel() for other in
                                          ax.get_shared_x_axes().get_siblings(ax)
                                          if other.get_xlabel()), ""),
                  ax.get_ylabel() or next((other.get_ylabel() for other in
                                          ax.get_shared_y_axes().get_siblings(ax)
                                          if other.get_ylabel()), "")]
        if hasattr(ax, "get_zlabel"):
            labels.append(ax.get_zlabel())
        for label in labels:
            if not label:
                found.append(f"{name}: an axis without a label")
            elif not UNIT.search(label):
                found.append(f"{name}: axis label {label!r} gives no unit")
    if any(colour_encodes_values(ax) for ax in axes):
        bars = [ax for ax in figure.get_axes() if is_colorbar(ax)]
        if not bars:
            found.append("colour stands for a value but there is no colour bar")
        for bar in bars:
            if not bar._colorbar.ax.get_ylabel() and not bar._colorbar.ax.get_xlabel():
                found.append("a colour bar without a label")
    footers = [text.get_text() for text in figure.texts if text.get_gid() == plots.FOOTER_GID]
    if not footers or not footers[0].startswith(("case: ", "sweep: ")):
        found.append("no footer naming the case")
    return found


@pytest.fixture
def checked(monkeypatch):
    """{png name: problems} of every figure saved while the fixture is active."""
    report: dict[str, list[str]] = {}
    save = plots._save

    def check(figure, target):
        report[Path(target).name] = problems_of(figure)
        return save(figure, target)

    monkeypatch.setenv(plots.PROCESSES_ENV, "1")  # figures inspected in this process
    monkeypatch.setattr(plots, "_save", check)
    return report


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    from lce_cli import run_case

    out = {}
    for name, overrides in COARSE.items():
        folder = tmp_path_factory.mktemp(name)
        run_case(str(REPO / "cases" / f"{name}.yaml"), out=folder,
                 overrides=overrides + ["output.plots=false", "output.xdmf=false"])
        out[name] = folder
    return out


@pytest.mark.parametrize("scene", sorted(COARSE))
def test_every_scene_figure_says_what_it_shows(scene, runs, checked):
    files = plots.draw(runs[scene])
    assert {path.name for path in files} == EXPECTED[scene]
    assert set(checked) == EXPECTED[scene]
    assert {name: problems for name, problems in checked.items() if problems} == {}


def test_the_checker_finds_what_is_missing():
    """A bare figure fails every rule; the same figure with them passes."""
    from matplotlib.cm import ScalarMappable

    figure = plots._figure()
    ax = figure.subplots()
    ax.scatter([0, 1, 2], [0, 1, 2], c=[0.0, 0.5, 1.0])
    found = problems_of(figure)
    assert "no title" in found
    assert any("without a label" in problem for problem in found)
    assert "colour stands for a value but there is no colour bar" in found
    assert "no footer naming the case" in found
    ax.set_title("what, at 70 °C")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    figure.colorbar(ScalarMappable(), ax=ax, label="w (mm)")
    plots.footer(figure, text="case: cases/bilayer.yaml")
    assert problems_of(figure) == []


def test_microvalve_contact_plot_peak_agrees_with_summary(runs, monkeypatch):
    """The drawn maximum is summary.json's max_contact_pressure, and the title says so."""
    from lce_cli.post import microvalve
    from lce_cli.results import read_results

    results = read_results(runs["microvalve"])
    seen = {}
    save = plots._save

    def keep(figure, target):
        if Path(target).name == "contact_pressure.png":
            seen["peak"] = max(float(np.nanmax(line.get_ydata()))
                               for ax in figure.get_axes() for line in ax.get_lines()
                               if line.get_marker() == "o")
            seen["title"] = figure.get_suptitle()
        return save(figure, target)

    monkeypatch.setattr(plots, "_save", keep)
    microvalve.contact_pressure(results, runs["microvalve"])
    reported = results.summary["quantities"]["max_contact_pressure"]
    assert seen["peak"] * 1e3 == pytest.approx(reported, rel=1e-9)
    assert "= summary.json max_contact_pressure" in seen["title"]


def test_bilayer_plate_is_drawn_at_the_report_temperatures(runs, monkeypatch):
    from lce_cli.results import read_results

    results = read_results(runs["bilayer"])
    titles = []
    save = plots._save

    def keep(figure, target):
        if Path(target).name == "deformed_plate.png":
            titles.extend(ax.get_title() for ax in figure.get_axes() if ax.get_title())
        return save(figure, target)

    monkeypatch.setattr(plots, "_save", keep)
    monkeypatch.setenv(plots.PROCESSES_ENV, "1")  # every figure here, where ``keep`` sees it
    plots.draw(runs["bilayer"])
    wanted = results.case["study"]["report_temperatures"]
    assert [float(re.match(r"T = ([\d.]+) °C", title).group(1)) for title in titles] == \
        [pytest.approx(T, abs=0.05) for T in wanted]
    assert all(re.search(r"(saddle|cylinder|flat)", title) for title in titles)


def test_wrinkling_sweep_labels_name_what_differs():
    from lce_cli.post.wrinkling import run_labels

    def run(thickness, ratio):
        case = {"film": {"thickness": thickness, "E": 3.25e9, "nu": 0.32},
                "lce": {"E": 2.4e5}, "substrate": {"ratio": ratio}}
        return SimpleNamespace(case=case)

    assert run_labels([run(4e-7, 20), run(4e-7, 40)]) == ["H/h = 20", "H/h = 40"]
    assert run_labels([run(1e-7, 100), run(4e-7, 100)]) == ["h = 100 nm", "h = 400 nm"]
    assert run_labels([run(4e-7, 100)]) == ["h = 400 nm"]
