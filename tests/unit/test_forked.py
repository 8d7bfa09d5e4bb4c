"""lce_cli.forked: a share of the work in a forked child, its result back through a pipe.

Expected: the child's pickled result (larger than a pipe's buffer too), None where the child
fails or overruns (killed, with a warning), and the child's own view (``in_child``)."""

from __future__ import annotations

import os
import time

import numpy as np
import pytest

from lce_cli import forked

FORKABLE = pytest.mark.skipif(not hasattr(os, "fork"), reason="no os.fork")
PARENT = os.getpid()


@FORKABLE
def test_the_child_result_comes_back_whole():
    big = np.arange(300_000, dtype=float)  # 2.4 MB: many times a pipe's buffer
    child = forked.start(lambda: {"pid": os.getpid(), "child": forked.in_child(), "data": big},
                         "a test child")
    result = child.result(60)
    assert result["pid"] != PARENT and result["child"] is True
    np.testing.assert_array_equal(result["data"], big)
    assert not forked.in_child()


@FORKABLE
def test_a_failing_child_gives_none():
    def broken():
        raise RuntimeError("a share that breaks in the child")

    assert forked.start(broken, "a failing child").result(60) is None


@FORKABLE
def test_an_overrunning_child_is_killed_with_a_warning():
    started = time.monotonic()
    child = forked.start(lambda: time.sleep(60), "a slow child")
    with pytest.warns(UserWarning, match="a slow child overran; done here instead"):
        assert child.result(0.5) is None
    assert time.monotonic() - started < 30


@FORKABLE
def test_a_cancelled_child_is_ended():
    child = forked.start(lambda: time.sleep(60), "a cancelled child")
    child.cancel()
    with pytest.raises(ChildProcessError):
        os.waitpid(child.pid, 0)  # reaped already
    assert child.result(1) is None


def test_not_allowed_when_the_environment_says_one(monkeypatch):
    monkeypatch.setenv("LCE_TEST_PROCESSES", "1")
    assert not forked.allowed("LCE_TEST_PROCESSES")
