"""Issue 14: a figure of a partial run (summary.json status failed, interrupted or running)
carries a red line on the PNG itself, under the title, clear of every axes; a finished run's
figures do not.  Checked on a constrained-layout figure with a suptitle (cuboid) and on
tight-layout figures with axes titles only (wrinkling)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from lce_cli.post import plots

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    from lce_cli import run_case

    out = {}
    for name, overrides in {"cuboid": [], "wrinkling": ["mesh.refinement=1"]}.items():
        folder = tmp_path_factory.mktemp(name)
        run_case(str(REPO / "cases" / f"{name}.yaml"), out=folder,
                 overrides=[*overrides, "output.plots=false", "output.xdmf=false"])
        out[name] = folder
    return out


def _set_status(out: Path, status: str, reached: float | None) -> None:
    summary = json.loads((out / "summary.json").read_text())
    summary["status"] = status
    summary.pop("reached", None)
    if reached is not None:
        summary["reached"] = {"temperature": reached, "load_parameter": 0.5}
    (out / "summary.json").write_text(json.dumps(summary))


def _draw_and_inspect(out: Path, monkeypatch) -> dict[str, dict]:
    """Draw the plots of ``out``; per PNG: the mark's text (or None), whether it overlaps an
    axes or sits above the suptitle, and the PNG's pixel height."""
    from matplotlib.image import imread

    seen: dict[str, dict] = {}
    save = plots._save

    def inspect(figure, target):
        stamp = plots._stamp
        found = {}

        def stamped(fig, mark):
            stamp(fig, mark)
            fig.canvas.draw()
            renderer = fig.canvas.get_renderer()
            (text,) = [t for t in fig.texts if t.get_gid() == plots.PARTIAL_GID]
            box = text.get_window_extent(renderer)
            found["overlaps"] = [ax.get_title() or "axes" for ax in fig.get_axes()
                                 if ax.get_visible()
                                 and ax.get_tightbbox(renderer).overlaps(box)]
            title = fig._suptitle if fig.get_suptitle() else None
            found["below_title"] = (title is None
                                    or title.get_window_extent(renderer).y0 >= box.y1)
            found["color"] = text.get_color()

        monkeypatch.setattr(plots, "_stamp", stamped)
        try:
            path = save(figure, target)
        finally:
            monkeypatch.setattr(plots, "_stamp", stamp)
        found["mark"] = getattr(figure, plots.PARTIAL_ATTRIBUTE, None)
        found["height"] = imread(path).shape[0]
        seen[Path(target).name] = found
        return path

    monkeypatch.setenv(plots.PROCESSES_ENV, "1")  # figures inspected in this process
    monkeypatch.setattr(plots, "_save", inspect)
    plots.draw(out)
    monkeypatch.setattr(plots, "_save", save)
    return seen


@pytest.mark.parametrize("scene", ["cuboid", "wrinkling"])
def test_a_partial_run_is_marked_on_every_figure(scene, runs, monkeypatch):
    out = runs[scene]
    finished = _draw_and_inspect(out, monkeypatch)
    assert finished and all(found["mark"] is None for found in finished.values())
    _set_status(out, "interrupted", 35.5)
    try:
        partial = _draw_and_inspect(out, monkeypatch)
    finally:
        _set_status(out, "ok", None)
    assert set(partial) == set(finished)
    for name, found in partial.items():
        assert found["mark"].startswith("partial run: status interrupted, reached T = 35.5 °C")
        assert found["overlaps"] == [] and found["below_title"], name
        assert found["color"] == "tab:red"
        # the figure grew by the band: the mark is on the PNG, nothing was squeezed
        assert found["height"] == finished[name]["height"] + round(plots.MARK_HEIGHT
                                                                   * plots.DPI), name


def test_the_mark_says_what_the_summary_says(runs):
    from lce_cli.results import read_results

    results = read_results(runs["cuboid"])
    assert plots.partial_mark(results) is None  # status ok
    results.summary = {**results.summary, "status": "failed",
                       "reached": {"temperature": 61.25}}
    assert plots.partial_mark(results) == ("partial run: status failed, reached T = 61.25 °C "
                                           "of 80.5 °C (results so far)")
    # killed (kill -9): summary.json still says running and has no 'reached': the path's end
    results.summary = {key: value for key, value in results.summary.items()
                       if key != "reached"} | {"status": "running"}
    last = float(results.path["temperature"][-1])
    assert plots.partial_mark(results).startswith(
        f"partial run: status running, reached T = {last:.4g} °C")
    results.summary = {**results.summary, "status": "warning"}
    assert plots.partial_mark(results) is None
