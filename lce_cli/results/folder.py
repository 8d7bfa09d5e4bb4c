"""The output folder of one run: who may write it, and what in it belongs to the run.

Why: two runs writing the same ``results.h5`` at once destroy it (HDF5 has no concurrent
writers), and a folder reused for another run kept the earlier run's plots beside the new
results, so a reader could not tell which figure belonged to which case. Therefore:

* **One writer.** A run holds ``OUT/.lce.lock`` (created exclusively, holding the owner's pid
  and host) for as long as it writes. A second run is refused (:class:`OutputFolderError`, the
  CLI's exit 2) while the owner lives; a lock left by a dead process (kill -9, a crash) is
  stale and is taken over.
* **A run owns its folder.** A fresh run first removes what an earlier run wrote there: the
  files listed in the earlier run's manifest ``OUT/.lce-files`` plus the names a run always
  writes (summary.json, results.h5, results.xdmf, *.png, *.vtu). Nothing else is touched, so a
  user's own notes in the folder survive. ``--resume`` keeps everything (it continues the run).
* **Bad places are one-line errors.** ``-o`` naming a file, a path under a file, or a folder
  that cannot be written (read-only, immutable, no permission) is :class:`OutputFolderError`
  naming the path, never an ``OSError`` traceback from deep in h5py.
"""

from __future__ import annotations

import errno
import json
import os
import socket
import time
from pathlib import Path
from types import TracebackType

LOCK_FILE = ".lce.lock"
MANIFEST_FILE = ".lce-files"
# What a run always writes (the manifest adds whatever else it wrote, e.g. a scene's PNGs).
RUN_FILES = ("summary.json", "results.h5", "results.xdmf")
RUN_PATTERNS = ("*.png", "*.vtu")


class OutputFolderError(Exception):
    """The output folder cannot be used: a file is in the way, it is not writable, or another
    run is writing it. ``str()`` is one user-facing line naming the path."""

    def __init__(self, message: str, path: str | Path) -> None:
        super().__init__(f"{path}: {message}")
        self.path = Path(path)


def _reason(error: OSError) -> str:
    if error.errno in (errno.EROFS,):
        return "is on a read-only file system"
    if error.errno in (errno.EACCES, errno.EPERM):
        return "is not writable (permission denied or immutable)"
    if error.errno == errno.ENOSPC:
        return "has no space left on its device"
    return f"cannot be written ({error.strerror or error})"


def prepare(out_dir: str | Path) -> Path:
    """Create ``out_dir`` if needed; raise :class:`OutputFolderError` if it cannot be a folder."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise OutputFolderError("is a file, not a folder; choose another -o", out)
    for parent in out.parents:
        if parent.exists() and not parent.is_dir():
            raise OutputFolderError(f"cannot be created: {parent} is a file", out)
        if parent.exists():
            break
    try:
        out.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise OutputFolderError("cannot be created: a file is in the way", out) from None
    except NotADirectoryError:
        raise OutputFolderError("cannot be created: a part of the path is a file", out) from None
    except OSError as error:
        raise OutputFolderError(_reason(error), out) from None
    return out


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by someone else
        return True
    return True


class FolderLock:
    """``OUT/.lce.lock`` held by this process (context manager; see the module docstring)."""

    def __init__(self, out_dir: str | Path) -> None:
        self.out = Path(out_dir)
        self.path = self.out / LOCK_FILE
        self.held = False

    def owner(self) -> dict | None:
        """The lock's content (pid, host, started), or None if there is no readable lock."""
        try:
            data = json.loads(self.path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        return data if isinstance(data, dict) else None

    def _stale(self, owner: dict | None) -> bool:
        if owner is None:  # unreadable: a writer died between create and write, or garbage
            try:
                age = time.time() - self.path.stat().st_mtime
            except OSError:
                return True
            return age > 10.0
        if owner.get("host") not in (None, socket.gethostname()):
            return False  # another machine's process: cannot tell, do not steal
        pid = owner.get("pid")
        return not (isinstance(pid, int) and _alive(pid))

    def acquire(self) -> FolderLock:
        """Take the lock; take over a stale one; refuse a live owner."""
        record = json.dumps({"pid": os.getpid(), "host": socket.gethostname(),
                             "started": time.strftime("%Y-%m-%d %H:%M:%S")})
        for _attempt in range(3):
            try:
                handle = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                owner = self.owner()
                if not self._stale(owner):
                    who = (f"pid {owner.get('pid')} on {owner.get('host')}, started "
                           f"{owner.get('started')}" if owner else "a run starting now")
                    raise OutputFolderError(
                        f"another lce run is writing this folder ({who}); wait for it to "
                        f"finish or choose another -o (if no such run exists, delete "
                        f"{self.path})", self.out) from None
                try:
                    self.path.unlink()
                except FileNotFoundError:
                    pass
                except OSError as error:
                    raise OutputFolderError(_reason(error), self.out) from None
                continue
            except OSError as error:
                raise OutputFolderError(_reason(error), self.out) from None
            with os.fdopen(handle, "w", encoding="utf-8") as file:
                file.write(record)
            self.held = True
            return self
        raise OutputFolderError("another lce run keeps taking this folder's lock", self.out)

    def release(self) -> None:
        """Remove the lock if this process holds it (idempotent)."""
        if not self.held:
            return
        owner = self.owner()
        if owner is None or owner.get("pid") == os.getpid():
            try:
                self.path.unlink()
            except OSError:
                pass
        self.held = False

    def __enter__(self) -> FolderLock:
        return self.acquire()

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 traceback: TracebackType | None) -> None:
        self.release()


def earlier_run_files(out_dir: str | Path) -> list[Path]:
    """The files an earlier run left in ``out_dir`` (its manifest and the usual names)."""
    out = Path(out_dir)
    found: set[Path] = set()
    try:
        listed = json.loads((out / MANIFEST_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        listed = []
    for name in listed if isinstance(listed, list) else []:
        candidate = out / str(name)
        if candidate.parent == out and candidate.is_file():  # never outside the folder
            found.add(candidate)
    found.update(out / name for name in RUN_FILES if (out / name).is_file())
    for pattern in RUN_PATTERNS:
        found.update(path for path in out.glob(pattern) if path.is_file())
    return sorted(found)


def clear_earlier_run(out_dir: str | Path) -> list[Path]:
    """Remove what an earlier run wrote in ``out_dir``; return the removed paths."""
    out = Path(out_dir)
    removed = []
    for path in earlier_run_files(out):
        try:
            path.unlink()
        except FileNotFoundError:
            continue
        except OSError as error:
            raise OutputFolderError(f"cannot remove the earlier run's {path.name}: "
                                    f"{_reason(error)}", out) from None
        removed.append(path)
    try:
        (out / MANIFEST_FILE).unlink()
    except OSError:
        pass
    return removed


def write_manifest(out_dir: str | Path, before: set[str]) -> None:
    """Record the files this run wrote (present now, absent in ``before``), for the next run."""
    out = Path(out_dir)
    names = sorted(path.name for path in out.iterdir()
                   if path.is_file() and path.name not in before
                   and path.name not in (LOCK_FILE, MANIFEST_FILE))
    temporary = out / f".{MANIFEST_FILE}.{os.getpid()}.tmp"
    try:
        temporary.write_text(json.dumps(names) + "\n", encoding="utf-8")
        os.replace(temporary, out / MANIFEST_FILE)
    except OSError:
        pass  # the manifest is a convenience for the next run; the usual names still go


def folder_files(out_dir: str | Path) -> set[str]:
    """Names of the files directly in ``out_dir``."""
    return {path.name for path in Path(out_dir).iterdir() if path.is_file()}
