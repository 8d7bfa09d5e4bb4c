"""Parameter sweeps: one case, a grid of values, one run per point in its own process.

    run_sweep(case, [("film.thickness", ["100nm", "200nm"]), ("substrate.ratio", ["20", "40"])])

Several ``(key, values)`` pairs make a grid (their Cartesian product, the last key varying
fastest). Every point is ``run_case`` of the case with ``overrides + [key=value, ...]`` and writes
its own folder ``OUT/point_<i>_<key>=<value>[_<key>=<value>...]``; ``OUT/sweep.csv`` and
``OUT/sweep.json`` collect every completed point and are rewritten (atomically) after each one,
so an interrupted sweep leaves both valid and ``resume=True`` picks up where it stopped.

What is an error of the sweep and what is a failed point:

* a key that is not in the case schema of the scene (a typo), a malformed sweep definition, or a
  case that is invalid for a reason other than a swept value: ``SweepError`` / ``CaseError``
  *before anything runs* (the CLI's exit status 2);
* a value that does not validate for one point (``CaseError``), a solver failure
  (``SolverError``), any other exception, or a point whose process dies (segfault, out of
  memory, killed): that point is recorded as ``failed`` with its error and the others go on.

Isolation: with ``executor="process"`` every point runs in a *fresh* Python process (a
``subprocess`` of ``sys.executable``; ``workers`` of them at a time, driven by a thread pool),
so a crash or memory blow-up of one point cannot take down the others. Not a
``ProcessPoolExecutor``: when one of its workers dies the pool is marked broken and *every*
pending point fails with ``BrokenProcessPool``; and unlike ``multiprocessing`` "spawn", nothing
of the caller's ``__main__`` is re-imported. With ``executor="dask"`` the same module-level
:func:`run_point` is submitted to a ``distributed`` scheduler; each point then runs in a dask
worker process (the nanny restarts a worker that dies, and the point is reported failed once the
scheduler gives up on it). Case file and OUT are passed as absolute paths, so dask workers must
see the same file system. Point processes run in their own session: Ctrl-C reaches the sweep,
which terminates them; if the sweep itself is killed (SIGKILL), running points finish alone.

Test-only hook: ``LCE_SWEEP_TEST_CRASH=<point index>`` in the environment makes the process
running that point exit abruptly (``os._exit``) before it starts, to test crash isolation. It is
read only by :func:`run_point` and is not part of the user interface.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import math
import os
import re
import signal
import subprocess
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lce_cli.config import CASE_CLASSES, Case, CaseError, load_case, parse_overrides
from lce_cli.config.defaults import SCENE_ONLY_SECTIONS
from lce_cli.config.loader import suggest
from lce_cli.config.units import quantity_kind

CSV_FILE = "sweep.csv"
JSON_FILE = "sweep.json"
EXECUTORS = ("process", "dask")
FIXED_COLUMNS = ("status", "error", "wall_time")
TEST_CRASH_ENV = "LCE_SWEEP_TEST_CRASH"  # test-only, see the module docstring
_CRASH_EXIT_CODE = 70


class SweepError(Exception):
    """A sweep that cannot start: unknown key, malformed values, bad executor options.

    Raised before any point runs. ``key`` is the swept key concerned, if any.
    """

    def __init__(self, message: str, *, key: str | None = None) -> None:
        super().__init__(message)
        self.key = key


@dataclass
class SweepPoint:
    """One point of the grid: its raw values (as given) and where it writes."""

    index: int
    values: dict[str, str]
    folder: str
    overrides: list[str]
    resolved: dict[str, Any] = field(default_factory=dict)
    invalid: str | None = None  # the CaseError message if the point's case does not validate


@dataclass
class SweepResult:
    """What a sweep produced; ``points`` are the sweep.json records, in grid order."""

    out: Path
    params: list[tuple[str, list[str]]]
    points: list[dict[str, Any]]
    csv: Path
    json: Path
    total: int
    plots: list[Path] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    interrupted: bool = False

    @property
    def ok(self) -> list[dict[str, Any]]:
        return [point for point in self.points if point["status"] == "ok"]

    @property
    def failed(self) -> list[dict[str, Any]]:
        return [point for point in self.points if point["status"] == "failed"]

    @property
    def exit_status(self) -> int:
        """0 if every point of the grid ran and is ok, 1 otherwise (the CLI's exit status)."""
        return 0 if len(self.ok) == self.total and not self.interrupted else 1


# -- the sweep definition -----------------------------------------------------------------
def split_values(text: str) -> list[str]:
    """``"100nm,200nm"`` -> ``["100nm", "200nm"]``; commas inside [...], {...} or quotes
    stay, so ``"[1,0,0],[0,0,1]"`` gives two directors."""
    values, current, depth, quote = [], [], 0, ""
    for char in text:
        if quote:
            quote = "" if char == quote else quote
        elif char in "'\"":
            quote = char
        elif char in "[{":
            depth += 1
        elif char in "]}":
            depth = max(depth - 1, 0)
        elif char == "," and depth == 0:
            values.append("".join(current).strip())
            current = []
            continue
        current.append(char)
    values.append("".join(current).strip())
    return values


def _as_text(value: Any) -> str:
    return value if isinstance(value, str) else json.dumps(value)


def _section_model(annotation: Any) -> type | None:
    import typing

    from pydantic import BaseModel

    candidates = typing.get_args(annotation) or (annotation,)
    models = [c for c in candidates if isinstance(c, type) and issubclass(c, BaseModel)]
    return models[0] if models else None


def param_field(scene: str, key: str) -> Any:
    """The pydantic ``FieldInfo`` of the dotted ``key`` in the scene's schema.

    Raises ``SweepError`` naming the key (with a suggestion) if the key does not exist, names a
    section rather than a value, or belongs to a section the scene does not use.
    """
    parts = key.split(".")
    if not key or any(not part for part in parts):
        raise SweepError(f"--param {key!r}: not a key path like temperature.final", key=key)
    if parts[0] == "scene":
        raise SweepError("--param scene: the scene cannot be swept; run one sweep per scene",
                         key=key)
    if parts[0] in SCENE_ONLY_SECTIONS and scene not in SCENE_ONLY_SECTIONS[parts[0]]:
        raise SweepError(
            f"--param {key}: {parts[0]} is not used by scene '{scene}' "
            f"(only by {', '.join(SCENE_ONLY_SECTIONS[parts[0]])})",
            key=key,
        )
    model = CASE_CLASSES[scene]
    for depth, part in enumerate(parts):
        fields = model.model_fields
        if part not in fields:
            where = f"in {'.'.join(parts[:depth])}" if depth else "at the top level"
            hint = suggest(part, fields)
            raise SweepError(
                f"--param {key}: unknown key for scene '{scene}';{hint} allowed {where}: "
                f"{', '.join(fields)}",
                key=key,
            )
        info = fields[part]
        section = _section_model(info.annotation)
        if depth == len(parts) - 1:
            if section is not None:
                raise SweepError(
                    f"--param {key}: is a section, not a value; sweep one of its keys: "
                    f"{', '.join(f'{key}.{name}' for name in section.model_fields)}",
                    key=key,
                )
            return info
        if section is None:
            raise SweepError(
                f"--param {key}: {'.'.join(parts[: depth + 1])} is a value, not a section",
                key=key,
            )
        model = section
    raise AssertionError("unreachable")


def param_units(scene: str, key: str) -> tuple[str | None, str | None]:
    """(SI unit, display unit) of a swept quantity (``("m", "nm")``), Nones for plain values."""
    kind = quantity_kind(list(param_field(scene, key).metadata))
    return (kind.si_unit, kind.display_unit) if kind is not None else (None, None)


def _safe(text: str, limit: int = 40) -> str:
    """A value as a folder-name part (safe on Linux, macOS and Windows): brackets and quotes
    dropped, commas kept, so signs survive ("-5kPa", "[-1,0,0]" -> "-1,0,0")."""
    text = re.sub(r"[\s\[\]{}()'\"]+", "", text)
    sign = "-" if re.match(r"-[0-9.]", text) else ""
    text = re.sub(r"[^A-Za-z0-9._+=,-]+", "-", text).strip("-")
    return (sign + text or "value")[:limit]


def point_folder(index: int, values: Mapping[str, str], width: int = 3) -> str:
    """``point_000_film.thickness=100nm`` (filesystem-safe on Linux, macOS and Windows)."""
    parts = [f"point_{index:0{width}d}"]
    parts += [f"{key}={_safe(value)}" for key, value in values.items()]
    return "_".join(parts)


def _resolved_value(case: Case, key: str) -> Any:
    node: Any = case.model_dump(mode="json")
    for part in key.split("."):
        node = node[part]
    return node


def _case_source(case: Any) -> tuple[str | dict[str, Any], str]:
    """What the workers load (absolute path or plain dict) and the name used in messages."""
    if isinstance(case, Case):
        return case.resolved(), str(case.source) if case.source else f"case {case.scene}"
    if isinstance(case, Mapping):
        return dict(case), "case"
    return str(Path(case).resolve()), str(case)


def _raw_scene(case: Any, overrides: list[str]) -> str | None:
    """The scene name as written (for a case that is invalid only because of a swept value)."""
    import yaml

    from_overrides = parse_overrides(overrides).get("scene")
    if from_overrides is not None:
        return str(from_overrides)
    if isinstance(case, Case):
        return case.scene
    if isinstance(case, Mapping):
        return case.get("scene")
    try:
        data = yaml.safe_load(Path(case).read_text(encoding="utf-8"))
    except Exception:  # noqa: BLE001 - load_case has already reported what is wrong
        return None
    return data.get("scene") if isinstance(data, Mapping) else None


def _covers(error_key: str | None, keys: Iterable[str]) -> bool:
    if not error_key:
        return False
    return any(error_key == key or error_key.startswith(key + ".")
               or key.startswith(error_key + ".") for key in keys)


def define_points(case: Any, params: Sequence[tuple[str, Sequence[Any]]],
                  overrides: Sequence[str] | None = None) -> tuple[str, list[SweepPoint]]:
    """Check the sweep and validate every point's case; return the scene and the points.

    Raises ``SweepError`` / ``CaseError`` for what must be fixed before anything runs. A point
    whose case does not validate because of its values gets ``invalid`` = the message.
    """
    overrides = [str(item) for item in (overrides or [])]
    if not params:
        raise SweepError("nothing to sweep: give at least one --param KEY --values V1,V2,...")
    keys = [str(key) for key, _ in params]
    duplicated = sorted({key for key in keys if keys.count(key) > 1})
    if duplicated:
        raise SweepError(f"--param {duplicated[0]} is given more than once", key=duplicated[0])
    value_lists: list[list[str]] = []
    for key, values in params:
        if isinstance(values, str):
            values = split_values(values)
        texts = [_as_text(value) for value in values]
        if not texts or any(text == "" for text in texts):
            raise SweepError(f"--param {key}: give a non-empty comma-separated list of values "
                             f"(got {','.join(texts)!r})", key=key)
        repeated = sorted({text for text in texts if texts.count(text) > 1})
        if repeated:
            raise SweepError(f"--param {key}: value {repeated[0]!r} is given more than once",
                             key=key)
        value_lists.append(texts)
    for key in keys:
        if "=" in key or key.startswith("-"):
            raise SweepError(f"--param {key!r}: not a key path like temperature.final", key=key)

    # Validate the case as the user named it, so messages show their path, not ours.
    given = case if isinstance(case, (str, Path)) else _case_source(case)[0]
    try:  # the base case: errors not caused by a swept key are the user's to fix first
        scene = load_case(given, overrides).scene
    except CaseError as error:
        if not _covers(error.key, keys):
            raise
        scene = _raw_scene(given, overrides)
        if scene not in CASE_CLASSES:
            raise error from None
    for key in keys:
        param_field(scene, key)

    grid = list(itertools.product(*value_lists))
    width = max(3, len(str(len(grid) - 1)))
    points = []
    for index, combination in enumerate(grid):
        values = dict(zip(keys, combination, strict=True))
        point_overrides = overrides + [f"{key}={value}" for key, value in values.items()]
        point = SweepPoint(index, values, point_folder(index, values, width), point_overrides)
        try:
            validated = load_case(given, point_overrides)
        except CaseError as error:
            point.invalid = str(error)
        else:
            point.resolved = {key: _resolved_value(validated, key) for key in keys}
        points.append(point)
    return scene, points


# -- one point (runs in the worker process) -----------------------------------------------
def run_point(case: str | dict[str, Any], overrides: list[str], out: str,
              index: int) -> dict[str, Any]:
    """Run one point; never raises for a failure of the point, returns its record.

    ``{"status": "ok" | "failed", "error": str | None, "wall_time": s, "quantities": {...},
    "units": {...}}``. Module-level (picklable) so that spawn processes and dask workers run the
    same function.
    """
    started = time.perf_counter()
    out_dir = Path(out)
    stale = out_dir / "summary.json"
    if stale.exists():  # a crash must not leave an earlier run's "ok" behind for --resume
        stale.unlink()
    if os.environ.get(TEST_CRASH_ENV, "") == str(index):  # test-only crash hook
        os._exit(_CRASH_EXIT_CODE)
    record: dict[str, Any] = {"status": "failed", "error": None, "quantities": {}, "units": {}}
    try:
        from lce_cli.pipeline import RunInterrupted, run_case
        from lce_cli.results.folder import OutputFolderError
        from lce_cli.solver.errors import SolverError

        try:
            summary = run_case(case, out=out_dir, overrides=overrides, quiet=True)
        except (CaseError, SolverError, OutputFolderError) as error:
            record["error"] = str(error) or type(error).__name__
        except RunInterrupted as error:  # the sweep was stopped: summary.json says so
            record.update(status="interrupted", error=str(error))
        else:
            record.update(status=str(summary.get("status", "ok")),
                          error=summary.get("error"),
                          quantities=dict(summary.get("quantities") or {}),
                          units=dict(summary.get("units") or {}))
    except Exception as error:  # noqa: BLE001 - any failure of one point is that point's
        record["error"] = f"{type(error).__name__}: {error}"
        out_dir.mkdir(parents=True, exist_ok=True)
        (out_dir / "traceback.txt").write_text(traceback.format_exc(), encoding="utf-8")
    record["wall_time"] = time.perf_counter() - started
    return record


def _worker_main() -> None:
    """Entry of a point's process: arguments as JSON on stdin, the record as JSON on stdout.

    Anything the run prints (Python or C level) goes to stderr, so stdout carries only the
    record.
    """
    channel = os.fdopen(os.dup(1), "w", encoding="utf-8")
    os.dup2(2, 1)
    sys.stdout = sys.stderr
    _stop_with_parent()
    arguments = json.loads(sys.stdin.read())
    record = run_point(arguments["case"], arguments["overrides"], arguments["out"],
                       arguments["index"])
    from lce_cli.results._jsonable import dumps

    channel.write(dumps(record))
    channel.close()


_WORKER_COMMAND = "from lce_cli.sweep import _worker_main; _worker_main()"
PARENT_POLL_SECONDS = 0.5
PARENT_GRACE_SECONDS = 30.0


def _stop_with_parent() -> None:
    """Stop this point's process when the sweep that started it dies.

    Points run in their own session (Ctrl-C reaches only the sweep, which stops them), so a
    sweep killed by SIGKILL would leave them running, orphaned. A daemon thread watches the
    parent: once it is gone, SIGTERM to ourselves finishes the current step and writes
    ``status: interrupted`` (the pipeline's handler); after a grace period the process exits.
    """
    parent = os.getppid()

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_POLL_SECONDS)
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(PARENT_GRACE_SECONDS)
        os._exit(143)

    threading.Thread(target=watch, name="lce-sweep-parent-watch", daemon=True).start()


def _describe_exit(code: int | None) -> str:
    if code is None:
        return "the point's process did not finish"
    if code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = f"signal {-code}"
        hint = " (out of memory?)" if -code == getattr(signal, "SIGKILL", 9) else ""
        return f"the point's process was killed by {name}{hint}"
    return f"the point's process died with exit status {code} before reporting a result"


class _FreshProcesses:
    """Run each point in a fresh ``python`` process, ``workers`` at a time.

    A subprocess rather than ``multiprocessing``: nothing of the caller's ``__main__`` is
    re-imported (a script or notebook without an ``if __name__ == "__main__"`` guard works), and
    a process that dies is just a return code. Children get their own session, so Ctrl-C
    reaches only this process, which terminates them (see ``stop``).
    """

    def __init__(self, workers: int) -> None:
        self.pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="lce-sweep")
        self.lock = threading.Lock()
        self.live: set[subprocess.Popen] = set()
        self.stopping = False
        package_root = str(Path(__file__).resolve().parent.parent)
        path = os.environ.get("PYTHONPATH")
        self.environment = {**os.environ,
                            "PYTHONPATH": package_root + (os.pathsep + path if path else "")}
        # one share of the cores per worker: MKL (PARDISO) and OpenBLAS would otherwise each
        # start a thread per core in every worker and the workers would fight over them
        from lce_cli.forms.parallel import THREADS_ENV, usable_cores

        share = str(max(1, usable_cores() // workers))
        for variable in ("MKL_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                         THREADS_ENV):
            self.environment.setdefault(variable, share)
        if workers > 1:  # nor a second process for the figures (post.plots.draw_each)
            from lce_cli.post.plots import PROCESSES_ENV

            self.environment.setdefault(PROCESSES_ENV, "1")

    def _run(self, arguments: tuple) -> dict[str, Any]:
        from lce_cli.results._jsonable import dumps

        started = time.perf_counter()
        case, overrides, out, index = arguments
        payload = dumps({"case": case, "overrides": overrides, "out": out, "index": index})
        with self.lock:
            if self.stopping:
                return {"interrupted": True}
            process = subprocess.Popen(
                [sys.executable, "-c", _WORKER_COMMAND], stdin=subprocess.PIPE,
                stdout=subprocess.PIPE, env=self.environment, start_new_session=True,
            )
            self.live.add(process)
        try:
            output, _ = process.communicate(payload.encode("utf-8"))
        finally:
            with self.lock:
                self.live.discard(process)
        if self.stopping:
            return {"interrupted": True}
        try:
            record = json.loads(output.decode("utf-8")) if process.returncode == 0 else None
        except ValueError:
            record = None
        if not isinstance(record, dict):
            record = {"status": "failed", "error": _describe_exit(process.returncode),
                      "quantities": {}, "units": {}, "wall_time": time.perf_counter() - started}
        return record

    def submit(self, arguments: tuple) -> Any:
        return self.pool.submit(self._run, arguments)

    def completed(self, futures: Iterable[Any]) -> Iterable[Any]:
        return as_completed(futures)

    @staticmethod
    def outcome(future: Any) -> dict[str, Any]:
        return future.result()

    def stop(self) -> None:
        with self.lock:
            self.stopping = True
            for process in list(self.live):
                process.terminate()
        self.pool.shutdown(wait=True, cancel_futures=True)

    def close(self) -> None:
        self.pool.shutdown(wait=True)


class _Dask:
    """The same points on a ``distributed`` scheduler (the optional ``dask`` extra)."""

    def __init__(self, scheduler: Any) -> None:
        try:
            import distributed
        except ImportError:
            raise SweepError("--executor dask needs the optional dask extra: "
                             "pip install 'lce_cli[dask]'") from None
        if scheduler is None:
            raise SweepError("--executor dask needs --scheduler ADDRESS "
                             "(e.g. tcp://10.0.0.1:8786)")
        address = getattr(scheduler, "scheduler_address", scheduler)
        self.distributed = distributed
        try:
            self.client = distributed.Client(address, timeout=30)
        except OSError as error:
            raise SweepError(f"--scheduler {address}: cannot connect ({error})") from None
        self.token = f"lce-sweep-{os.getpid()}-{time.time_ns()}"

    def submit(self, arguments: tuple) -> Any:
        return self.client.submit(run_point, *arguments, key=f"{self.token}-{arguments[3]}",
                                  pure=False)

    def completed(self, futures: Iterable[Any]) -> Iterable[Any]:
        return self.distributed.as_completed(list(futures))

    @staticmethod
    def outcome(future: Any) -> dict[str, Any]:
        try:
            return future.result()
        except Exception as error:  # noqa: BLE001 - KilledWorker, CancelledError, ...
            return {"status": "failed", "quantities": {}, "units": {}, "wall_time": None,
                    "error": f"the dask worker running this point failed: "
                             f"{type(error).__name__}: {error}"}

    def stop(self) -> None:
        self.close()

    def close(self) -> None:
        self.client.close()


def _terminate_as_interrupt() -> Callable[[], None]:
    """SIGTERM to the sweep acts as Ctrl-C (stop the points, keep the tables); returns the
    function that restores the previous handler. Only in the main thread (signal's rule)."""
    if threading.current_thread() is not threading.main_thread():
        return lambda: None

    def interrupt(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    try:
        previous = signal.signal(signal.SIGTERM, interrupt)
    except (ValueError, OSError):
        return lambda: None
    return lambda: signal.signal(signal.SIGTERM, previous)


# -- sweep.csv / sweep.json ---------------------------------------------------------------
def _atomic_write(target: Path, text: str) -> None:
    temporary = target.with_name(f".{target.name}.{os.getpid()}.tmp")
    temporary.write_text(text, encoding="utf-8")
    os.replace(temporary, target)


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "" if not math.isfinite(value) else repr(value)
    if isinstance(value, (list, dict)):
        return json.dumps(value)
    return str(value)


def _union(records: Iterable[Mapping[str, Any]], key: str) -> dict[str, Any]:
    merged: dict[str, Any] = {}
    for record in records:
        for name, value in (record.get(key) or {}).items():
            merged.setdefault(name, value)
    return merged


def write_tables(out: Path, definition: Mapping[str, Any], records: list[dict[str, Any]]) -> None:
    """Rewrite OUT/sweep.csv and OUT/sweep.json from the completed point records."""
    from lce_cli.results._jsonable import dumps

    records = sorted(records, key=lambda record: record["index"])
    keys = [param["name"] for param in definition["params"]]
    quantities = list(_union(records, "quantities"))
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow([*keys, *FIXED_COLUMNS, *quantities])
    for record in records:
        writer.writerow([*(record["values"][key] for key in keys),
                         record["status"], _cell(record["error"]), _cell(record["wall_time"]),
                         *(_cell(record["quantities"].get(name)) for name in quantities)])
    _atomic_write(out / CSV_FILE, buffer.getvalue())
    document = {
        **definition,
        "completed": len(records),
        "ok": sum(record["status"] == "ok" for record in records),
        "failed": sum(record["status"] == "failed" for record in records),
        "quantities": quantities,
        "units": _union(records, "units"),
        "points": records,
    }
    _atomic_write(out / JSON_FILE, dumps(document, indent=2, sort_keys=False) + "\n")


def _resumable(folder: Path) -> dict[str, Any] | None:
    try:
        summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(summary, dict) or summary.get("status") != "ok":
        return None
    return summary


def _same_definition(previous: Mapping[str, Any], definition: Mapping[str, Any]) -> bool:
    fields_ = ("case", "params", "overrides")
    return all(previous.get(name) == definition.get(name) for name in fields_)


class _Progress:
    """``lce sweep: 3/10 done, 1 failed, ETA 0:00:12 | point_002_... ok (1.4 s)`` on stderr."""

    def __init__(self, total: int, quiet: bool) -> None:
        self.total, self.done, self.failed = total, 0, 0
        self.started, self.ran = time.perf_counter(), 0
        self.quiet = quiet

    def __call__(self, record: Mapping[str, Any], ran: bool = True) -> None:
        self.done += 1
        self.ran += ran
        self.failed += record["status"] != "ok"
        if self.quiet:
            return
        remaining = self.total - self.done
        eta = ""
        if remaining and self.ran:
            seconds = (time.perf_counter() - self.started) / self.ran * remaining
            eta = f", ETA {time.strftime('%H:%M:%S', time.gmtime(seconds))}"
        wall = record.get("wall_time")
        took = f" ({wall:.1f} s)" if isinstance(wall, (int, float)) else ""
        status = "resumed" if record.get("resumed") else record["status"]
        message = f"lce sweep: {self.done}/{self.total} done, {self.failed} failed{eta}"
        message += f" | {record['folder']} {status}{took}"
        if record["status"] != "ok" and record.get("error"):
            message += f": {str(record['error']).splitlines()[0][:200]}"
        print(message, file=sys.stderr, flush=True)


def _plot_names(plot: str | Sequence[str] | None) -> list[str]:
    if plot is None:
        return []
    items = [plot] if isinstance(plot, str) else list(plot)
    return [name.strip() for item in items for name in str(item).split(",") if name.strip()]


# -- the sweep ----------------------------------------------------------------------------
def run_sweep(
    case: Any,
    params: Sequence[tuple[str, Sequence[Any]]],
    out: str | Path | None = None,
    overrides: Sequence[str] | None = None,
    workers: int = 1,
    executor: str = "process",
    scheduler: Any = None,
    resume: bool = False,
    quiet: bool = True,
    plot: str | Sequence[str] | None = None,
    *,
    on_point: Callable[[dict[str, Any]], None] | None = None,
) -> SweepResult:
    """Run ``case`` at every point of the grid ``params`` (``[(key, [value, ...]), ...]``).

    ``case``: YAML path, dict or ``Case``; values as the user writes them (``"100nm"``);
    ``overrides``: ``key=value`` strings applied to every point; ``out`` defaults to
    ``out/<case stem>_sweep``. ``executor``: ``"process"`` (``workers`` fresh processes at a
    time) or ``"dask"`` (``scheduler``: address, or a cluster with ``scheduler_address``).
    ``resume``: keep points whose folder already has an ok summary.json. ``plot``: summary
    quantity names drawn against the first parameter after the sweep. ``quiet=False`` reports
    progress on stderr; ``on_point(record)`` is called after each point.

    Raises ``SweepError`` or ``CaseError`` before running anything if the sweep cannot start;
    failed points are in the result (``result.failed``, ``result.exit_status``). On
    ``KeyboardInterrupt`` (or an exception from ``on_point``) the running points are stopped,
    the tables hold every completed point and the exception is re-raised.
    """
    if executor not in EXECUTORS:
        raise SweepError(f"executor {executor!r}: choose one of {', '.join(EXECUTORS)}")
    if executor == "process" and scheduler is not None:
        raise SweepError("--scheduler is only used with --executor dask")
    if not isinstance(workers, int) or isinstance(workers, bool) or workers < 1:
        raise SweepError(f"workers must be an integer >= 1, got {workers!r}")
    overrides = [str(item) for item in (overrides or [])]
    params = [(str(key), split_values(values) if isinstance(values, str)
               else [_as_text(value) for value in values]) for key, values in params]
    plot_names = _plot_names(plot)
    scene, points = define_points(case, params, overrides)

    source, label = _case_source(case)
    if out is None:
        stem = Path(label).stem if not isinstance(source, dict) else scene
        out = Path("out") / f"{stem}_sweep"
    out = Path(out).resolve()
    definition = {
        "case": label,
        "scene": scene,
        "params": [dict(zip(("name", "values", "unit", "display_unit"),
                            (key, values, *param_units(scene, key)), strict=True))
                   for key, values in params],
        "overrides": overrides,
        "executor": executor,
        "workers": workers,
        "total": len(points),
    }
    previous_file = out / JSON_FILE
    previous_records: dict[str, dict[str, Any]] = {}
    if resume and previous_file.is_file():
        try:
            previous = json.loads(previous_file.read_text(encoding="utf-8"))
        except ValueError:
            previous = {}
        if not isinstance(previous, dict):
            previous = {}
        previous_records = {str(record.get("folder")): record
                            for record in previous.get("points") or []
                            if isinstance(record, dict) and record.get("status") == "ok"}
        if not _same_definition(previous, definition):
            raise SweepError(f"--resume: {previous_file} holds a different sweep (case, params "
                             "or --set differ); use another --out or drop --resume")

    runner = _Dask(scheduler) if executor == "dask" else None  # connect before any work
    out.mkdir(parents=True, exist_ok=True)

    def base_record(point: SweepPoint) -> dict[str, Any]:
        return {"index": point.index, "folder": point.folder, "values": point.values,
                "resolved": point.resolved}

    records: list[dict[str, Any]] = []
    to_run: list[SweepPoint] = []
    for point in points:
        if point.invalid is not None:
            records.append({**base_record(point), "status": "failed", "error": point.invalid,
                            "wall_time": None, "quantities": {}, "units": {}})
            continue
        summary = _resumable(out / point.folder) if resume else None
        if summary is not None:
            # the point's own wall time as the earlier sweep measured it (process start
            # included); the run's total from its summary if that sweep's table is gone
            wall_time = previous_records.get(point.folder, {}).get("wall_time")
            if not isinstance(wall_time, (int, float)):
                wall_time = (summary.get("timing") or {}).get("total")
            records.append({**base_record(point), "status": "ok", "error": None,
                            "wall_time": wall_time,
                            "quantities": dict(summary.get("quantities") or {}),
                            "units": dict(summary.get("units") or {}), "resumed": True})
            continue
        to_run.append(point)
    write_tables(out, definition, records)
    progress = _Progress(len(points), quiet)
    for record in records:
        progress(record, ran=False)
        if on_point is not None:
            on_point(record)

    result = SweepResult(out=out, params=params, points=records, csv=out / CSV_FILE,
                         json=out / JSON_FILE, total=len(points))
    if to_run:
        runner = runner or _FreshProcesses(workers)
        futures = {}
        restore = _terminate_as_interrupt()
        try:
            for point in to_run:
                arguments = (source, point.overrides, str(out / point.folder), point.index)
                futures[runner.submit(arguments)] = point
            for future in runner.completed(futures):
                outcome = runner.outcome(future)
                if outcome.pop("interrupted", False):
                    continue
                point = futures[future]
                record = {**base_record(point), "status": outcome["status"],
                          "error": outcome.get("error"), "wall_time": outcome.get("wall_time"),
                          "quantities": outcome.get("quantities") or {},
                          "units": outcome.get("units") or {}}
                records.append(record)
                records.sort(key=lambda item: item["index"])
                write_tables(out, definition, records)
                progress(record)
                if on_point is not None:
                    on_point(record)
        except BaseException:  # Ctrl-C, SIGTERM (or a failing on_point): stop the points
            result.interrupted = True
            runner.stop()
            write_tables(out, definition, records)
            raise
        finally:
            restore()
        runner.close()
    elif runner is not None:
        runner.close()

    if plot_names:
        from lce_cli.post.sweep import plot_sweep

        try:
            result.plots = plot_sweep(out, plot_names)
        except ValueError as error:
            result.warnings.append(f"--plot: {error}")
    if result.ok:
        from lce_cli.post.sweep import scene_sweep_figures

        try:
            result.plots += scene_sweep_figures(out)
        except Exception as error:  # noqa: BLE001 - a figure must not fail a finished sweep
            result.warnings.append(f"scene sweep figure: {error}")
    return result
