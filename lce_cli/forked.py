"""Work continued in a forked child process, its result sent back through a pipe.

Why: this machine class has two cores, and a run holds pieces of work that the rest of it
needs only later (every second figure; the wall-free path past first contact, which the path
with the walls needs only for its summary).  A child made by ``os.fork`` inherits the
memory as it is (the models, the states, Matplotlib imported), so nothing is rebuilt or
pickled on the way in; only its result comes back (pickled, through a pipe read to its end,
so a result longer than the pipe's buffer cannot stall the child).

What a child must not do: touch the run's HDF5 file (open in the parent), flush buffers it
inherited, run the parent's atexit handlers or its error handling.  So :func:`fork` gives it
default SIGINT/SIGTERM handling (Ctrl-C ends it at once; the parent's guard handles the
run's own stop) and it ends through :func:`finish` or :func:`fail`, both ``os._exit``.
Where ``os.fork`` does not exist, or fewer than two processors are this process's, or the
caller's environment variable says ``1`` (a sweep's workers share the cores already),
:func:`allowed` is False and the caller does the work itself.
"""

from __future__ import annotations

import os
import pickle
import select
import signal
import sys
import time
import traceback
import warnings
from typing import Any, NoReturn

_write_end: int | None = None  # in a child: the pipe to its parent

# ``LCE_PATH_PROCESSES=1``: a scene follows all its paths in this process (the microvalve's
# wall-free path beside the path with the walls); the sweep sets it for its workers
PATH_PROCESSES_ENV = "LCE_PATH_PROCESSES"


def allowed(environment: str | None = None) -> bool:
    """True where a second process may take a share: ``os.fork`` exists, two processors or
    more are usable, and ``environment`` (a variable name) is not set to ``1``."""
    from lce_cli.forms.parallel import usable_cores

    if environment and os.environ.get(environment, "").strip() == "1":
        return False
    return hasattr(os, "fork") and usable_cores() >= 2


class Child:
    """The parent's handle on a forked child: :meth:`result` waits for what it sends."""

    def __init__(self, pid: int, read_end: int, what: str) -> None:
        self.pid, self._read_end, self.what = pid, read_end, what
        self._done = False

    def result(self, timeout: float, fallback: str = "done here instead") -> Any | None:
        """The child's result, or None: it failed (its traceback is on stderr), or it did
        not end within ``timeout`` seconds (then it is killed, with a warning naming
        ``what`` and ``fallback``)."""
        if self._done:
            return None
        self._done = True
        deadline = time.monotonic() + timeout
        chunks = []
        try:
            while True:
                remaining = deadline - time.monotonic()
                ready = select.select([self._read_end], [], [], max(remaining, 0.0))[0] \
                    if remaining > 0 else []
                if not ready:
                    self._kill()
                    warnings.warn(f"{self.what} overran; {fallback}", stacklevel=2)
                    return None
                chunk = os.read(self._read_end, 1 << 16)
                if not chunk:
                    break
                chunks.append(chunk)
        finally:
            os.close(self._read_end)
        _, status = os.waitpid(self.pid, 0)  # the write end is closed: the child is exiting
        if not (os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0):
            return None
        try:
            return pickle.loads(b"".join(chunks))
        except Exception:  # noqa: BLE001 - a torn or empty report: the caller redoes it
            return None

    def cancel(self) -> None:
        """End the child without waiting for its result (the parent stops early)."""
        if not self._done:
            self._done = True
            self._kill()
            os.close(self._read_end)

    def _kill(self) -> None:
        try:
            os.kill(self.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        os.waitpid(self.pid, 0)


def fork(what: str) -> Child | None:
    """``os.fork`` with a pipe back: a :class:`Child` in the parent, None in the child, which
    goes on with its share and ends with :func:`finish` (or :func:`fail`)."""
    global _write_end
    sys.stdout.flush()
    sys.stderr.flush()
    read_end, write_end = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(read_end)
        _write_end = write_end
        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, signal.SIG_DFL)
        _end_with_parent()
        return None
    os.close(write_end)
    return Child(pid, read_end, what)


def _end_with_parent() -> None:
    """On Linux, SIGKILL this child when its parent dies (a parent killed with -9 leaves no
    child computing on); elsewhere the child ends when it finds the pipe closed."""
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL))  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def in_child() -> bool:
    """True in a process made by :func:`fork` (before its :func:`finish`)."""
    return _write_end is not None


def finish(result: Any) -> NoReturn:
    """In the child: send ``result`` (pickled) to the parent and end, status 0."""
    status = 1
    try:
        data = memoryview(pickle.dumps(result))
        while data:
            data = data[os.write(_write_end, data):]
        status = 0
    except BaseException:  # noqa: BLE001 - the parent does the work instead
        traceback.print_exc()
    finally:
        os._exit(status)


def fail() -> NoReturn:
    """In the child: print the exception being handled and end, status 1 (the parent then
    does the child's share itself)."""
    try:
        traceback.print_exc()
    finally:
        os._exit(1)


def start(work, what: str) -> Child:
    """``work()`` in a forked child: the parent gets the :class:`Child` at once (ask
    :func:`allowed` first), the child sends ``work()``'s result and ends."""
    child = fork(what)
    if child is not None:
        return child
    try:
        result = work()
    except BaseException:  # noqa: BLE001 - the parent does the work instead
        fail()
    finish(result)
