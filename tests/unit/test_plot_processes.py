"""plots.draw_each: the figures shared with a forked child, none lost to the split.

Stand-in figure functions write a small file naming the process that drew it, so the test
sees who drew what; expected: the files in the functions' order, every second one by the
child where two processes are allowed, and every one by this process when the child fails,
overruns or is not allowed (LCE_PLOT_PROCESSES=1)."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from lce_cli.post import plots

PARENT = os.getpid()


def _figure(name: str, child_behaviour=None):
    def draw(results, out_dir: Path):
        if os.getpid() != PARENT and child_behaviour is not None:
            child_behaviour()
        target = Path(out_dir) / f"{name}.png"
        target.write_text(str(os.getpid()))
        return target

    return draw


def _drawers(tmp_path):
    return {p.name: int(p.read_text()) for p in tmp_path.glob("*.png")}


FORKABLE = pytest.mark.skipif(not plots._two_processes(), reason="one processor or no fork")


@FORKABLE
def test_every_second_figure_is_drawn_by_the_child(tmp_path):
    names = ["a", "b", "c", "d", "e"]
    files = plots.draw_each([_figure(n) for n in names], None, tmp_path)
    assert [f.name for f in files] == [f"{n}.png" for n in names]
    drawers = _drawers(tmp_path)
    assert {drawers[f"{n}.png"] for n in "ace"} == {PARENT}
    assert PARENT not in {drawers[f"{n}.png"] for n in "bd"}


def test_one_process_when_told(tmp_path, monkeypatch):
    monkeypatch.setenv(plots.PROCESSES_ENV, "1")
    files = plots.draw_each([_figure(n) for n in "abc"], None, tmp_path)
    assert [f.name for f in files] == ["a.png", "b.png", "c.png"]
    assert set(_drawers(tmp_path).values()) == {PARENT}


@FORKABLE
def test_a_failing_child_share_is_drawn_here(tmp_path):
    def fail():
        raise RuntimeError("a figure that breaks in the child")

    files = plots.draw_each([_figure("a"), _figure("b", fail)], None, tmp_path)
    assert [f.name for f in files] == ["a.png", "b.png"]
    assert set(_drawers(tmp_path).values()) == {PARENT}


@FORKABLE
def test_an_overrunning_child_is_killed_and_its_share_drawn_here(tmp_path, monkeypatch):
    monkeypatch.setattr(plots, "CHILD_TIMEOUT_SECONDS", 0.5)
    started = time.monotonic()
    with pytest.warns(UserWarning, match="overran"):
        files = plots.draw_each([_figure("a"), _figure("b", lambda: time.sleep(60))], None,
                                tmp_path)
    assert time.monotonic() - started < 30
    assert [f.name for f in files] == ["a.png", "b.png"]
    assert set(_drawers(tmp_path).values()) == {PARENT}


def test_a_figure_without_data_is_left_out(tmp_path):
    files = plots.draw_each([_figure("a"), lambda results, out: None, _figure("c")], None,
                            tmp_path)
    assert [f.name for f in files] == ["a.png", "c.png"]


@FORKABLE
def test_a_report_longer_than_the_pipe_buffer_arrives(tmp_path, monkeypatch):
    """The child's file names are read as it writes them: a report past the pipe's 64 kB
    buffer neither stalls the child nor runs into the timeout (then its share would be
    drawn here as well)."""
    monkeypatch.setattr(plots, "CHILD_TIMEOUT_SECONDS", 20.0)
    deep = tmp_path.joinpath(*["d" * 200] * 400)  # an 80 kB path name, never created

    def long_name(results, out_dir):
        (Path(out_dir) / "b.png").write_text(str(os.getpid()))
        return deep if os.getpid() != PARENT else None

    started = time.monotonic()
    files = plots.draw_each([_figure("a"), long_name], None, tmp_path)
    assert time.monotonic() - started < 15
    assert files == [tmp_path / "a.png", deep]
    assert _drawers(tmp_path)["b.png"] != PARENT  # drawn by the child, not redone here
