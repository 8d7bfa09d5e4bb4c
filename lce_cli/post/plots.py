"""The scene plots, drawn from a run's output directory (``lce plot OUT``).

Why plots are drawn from ``OUT`` and not from the solver's memory: the same function re-draws
them after the run, after an interrupted run, or on another machine, and it can only show what
was actually written.

A scene adds its figures with one function::

    @plotter("microvalve")
    def _microvalve(results: Results, out_dir: Path) -> list[Path]:
        ...

:func:`draw` dispatches on the scene name stored in ``results.h5``; if no plotter is registered
here it imports ``lce_cli.post.<scene>`` (the scene's own plot module, matplotlib staying in
post/) and otherwise falls back to :func:`path_quantities`, every ``path/<name>`` against
temperature.

Matplotlib is used through ``Figure`` objects rendered by the Agg canvas, never ``pyplot``: no
GUI backend is touched, no global figure registry fills up in a long sweep, and a notebook's
backend is left alone.
"""

from __future__ import annotations

import importlib
import importlib.util
import math
import warnings
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from lce_cli.results.reader import Results, read_results

PlotFunction = Callable[[Results, Path], list[Path]]
PLOTTERS: dict[str, PlotFunction] = {}

DPI = 150
# How unit strings of summary.json are shown on axes.
_UNIT_LABELS = {"degC": "°C", "deg_C": "°C", "celsius": "°C", "1": "–", "": "–",
                "dimensionless": "–"}
_DEFAULT_UNITS = {"temperature": "°C", "load_parameter": "–"}


def plotter(scene: str) -> Callable[[PlotFunction], PlotFunction]:
    """Register ``function(results, out_dir) -> [png paths]`` as the plots of ``scene``."""

    def register(function: PlotFunction) -> PlotFunction:
        PLOTTERS[scene] = function
        return function

    return register


def draw(out_dir: str | Path, *, scene: str | None = None) -> list[Path]:
    """Draw the plots of the run in ``out_dir``; return the PNG files written.

    ``scene`` overrides the scene name recorded in ``results.h5``.
    """
    out_dir = Path(out_dir)
    results = read_results(out_dir)
    name = scene or results.scene
    return _plotter_for(name)(results, out_dir)


# ``LCE_PLOT_PROCESSES=1``: every figure in this process (:func:`draw_each`); the sweep sets it
# for its workers, which share the cores already
PROCESSES_ENV = "LCE_PLOT_PROCESSES"
# how long the figures' second process may take before this one draws its share itself
CHILD_TIMEOUT_SECONDS = 600.0


def draw_each(functions: Sequence[Callable[[Results, Path], Path | None]], results: Results,
              out_dir: str | Path) -> list[Path]:
    """Draw every ``function(results, out_dir) -> png | None``; return the files, in order.

    Why two processes: Matplotlib draws on one core, and a scene's figures are independent
    (the 3D valve's four took 1.9 s one after the other, their longest 0.7 s).  Where
    ``os.fork`` exists and two processors are ours, a forked child draws every second
    figure from the results already in memory (it never touches HDF5: the run's file may
    still be open) and ends with ``os._exit`` (no atexit handler, no inherited buffer
    flushed twice); it reports the files through a pipe.  Matplotlib is imported before the
    fork, so the child does not import it again.  Should it fail or not report
    within ``CHILD_TIMEOUT_SECONDS``, this process draws its share too: a figure is never
    lost to the split."""
    import json
    import os
    import sys

    out_dir = Path(out_dir)
    functions = list(functions)

    def drawn(share):
        return [function(results, out_dir) for function in share]

    if len(functions) < 2 or not _two_processes():
        return [p for p in drawn(functions) if p is not None]
    mine, theirs = functions[0::2], functions[1::2]
    _figure()  # Matplotlib imported before the fork: the child inherits it (0.4-0.8 s less)
    sys.stdout.flush()
    sys.stderr.flush()
    read_end, write_end = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: its share, the file names, and out without any cleanup
        status = 1
        try:
            os.close(read_end)
            names = [None if p is None else str(p) for p in drawn(theirs)]
            os.write(write_end, json.dumps(names).encode())
            status = 0
        except BaseException:  # noqa: BLE001 - the parent draws the share instead
            import traceback

            traceback.print_exc()
        finally:
            os._exit(status)
    os.close(write_end)
    try:
        own = drawn(mine)
    finally:
        child = _child_names(pid, read_end, len(theirs))
    if child is None:
        child = drawn(theirs)
    ordered = [None] * len(functions)
    ordered[0::2], ordered[1::2] = own, child
    return [Path(p) for p in ordered if p is not None]


def _two_processes() -> bool:
    import os

    from lce_cli.forms.parallel import usable_cores

    if os.environ.get(PROCESSES_ENV, "").strip() == "1" or not hasattr(os, "fork"):
        return False
    return usable_cores() >= 2


def _child_names(pid: int, read_end: int, count: int) -> list[str | None] | None:
    """The files the child reports, or None (it failed, or it overran and was killed).  The
    pipe is read as the child writes (to its end of file, when the child exits), so a report
    longer than the pipe's buffer cannot stall the child before its exit."""
    import json
    import os
    import select
    import signal
    import time

    deadline = time.monotonic() + CHILD_TIMEOUT_SECONDS
    chunks = []
    try:
        while True:
            remaining = deadline - time.monotonic()
            ready = select.select([read_end], [], [], max(remaining, 0.0))[0] \
                if remaining > 0 else []
            if not ready:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
                warnings.warn("the figures' second process overran; drawn here instead",
                              stacklevel=3)
                return None
            chunk = os.read(read_end, 65536)
            if not chunk:
                break
            chunks.append(chunk)
    finally:
        os.close(read_end)
    _, status = os.waitpid(pid, 0)  # the write end is closed: the child is exiting
    if not (os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0):
        return None
    try:
        names = json.loads(b"".join(chunks).decode())
    except ValueError:
        return None
    return names if isinstance(names, list) and len(names) == count else None


def _plotter_for(scene: str) -> PlotFunction:
    if scene not in PLOTTERS and scene.isidentifier():
        module = f"lce_cli.post.{scene}"
        try:
            if importlib.util.find_spec(module) is not None:
                importlib.import_module(module)  # the scene's plot module registers itself
        except Exception as error:  # noqa: BLE001 - a broken scene must not block plotting
            warnings.warn(f"could not import {module} for its plots ({error}); "
                          "drawing the generic path plot", stacklevel=3)
    return PLOTTERS.get(scene, path_quantities)


# -- helpers ------------------------------------------------------------------------------
def _figure(**kwargs: Any) -> Any:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(**kwargs)
    FigureCanvasAgg(figure)
    return figure


def _save(figure: Any, target: Path) -> Path:
    """Save at ``DPI`` (every figure goes through here): a figure of a partial run (marked by
    :func:`footer`) first gets its red :func:`partial_mark` line under the title."""
    mark = getattr(figure, PARTIAL_ATTRIBUTE, None)
    if mark:
        _stamp(figure, mark)
    figure.savefig(target, dpi=DPI)
    figure.clear()  # release the artists now; the Figure is not in any global registry
    return target


FOOTER_GID = "lce-footer"
PARTIAL_GID = "lce-partial-run"
PARTIAL_ATTRIBUTE = "_lce_partial_mark"
COMPLETE_STATUSES = ("ok", "warning")  # a run that reached its end (summary.json status)
MARK_HEIGHT = 0.3  # inches added to a partial run's figure for its mark


def partial_mark(results: Results | None) -> str | None:
    """The line a figure of a partial run carries (summary.json status failed, interrupted
    or running, e.g. after kill -9), or None for a finished run (or no summary to judge by):
    ``partial run: status interrupted, reached T = 61.25 °C of 80 °C``."""
    summary = (results.summary if results is not None else None) or {}
    status = summary.get("status") if isinstance(summary, Mapping) else None
    if status is None or status in COMPLETE_STATUSES:
        return None
    reached = (summary.get("reached") or {}).get("temperature")
    if not isinstance(reached, (int, float)) or not math.isfinite(reached):
        temperature = np.asarray(results.path.get("temperature", []), dtype=float)
        temperature = temperature[np.isfinite(temperature)]
        reached = float(temperature[-1]) if temperature.size else None
    final = ((results.case or {}).get("temperature") or {}).get("final")
    where = "no converged step" if reached is None else f"reached T = {reached:.4g} °C"
    if reached is not None and isinstance(final, (int, float)):
        where += f" of {final:.4g} °C"
    return f"partial run: status {status}, {where} (results so far)"


def _stamp(figure: Any, mark: str) -> None:
    """Add ``mark`` in red on a band of ``MARK_HEIGHT`` inserted under the figure's title
    (at the top when it has no suptitle): the layout is done first, then frozen, and every
    artist below the band keeps its size (the figure grows by the band)."""
    figure.canvas.draw()  # run the layout engine (constrained) once, then keep its result
    if figure.get_layout_engine() is not None:
        figure.set_layout_engine("none")
    height = float(figure.get_figheight())
    grown = height + MARK_HEIGHT
    title = figure._suptitle if figure.get_suptitle() else None
    renderer = figure.canvas.get_renderer()
    cut = 1.0  # figure fraction above which artists keep their distance from the top
    if title is not None:
        cut = title.get_window_extent(renderer).y0 / figure.bbox.height

    def moved(y: float) -> float:
        return (1.0 - (1.0 - y) * height / grown if y >= cut
                else y * height / grown)

    for ax in figure.get_axes():
        box = ax.get_position()
        ax.set_position([box.x0, moved(box.y0), box.width,
                         moved(box.y1) - moved(box.y0)], which="both")
    for text in [*figure.texts, *([title] if title is not None else [])]:
        x, y = text.get_position()
        text.set_position((x, moved(y)))
    figure.set_figheight(grown)
    band_top = 1.0 - (1.0 - cut) * height / grown
    figure.text(0.5, band_top - 0.5 * MARK_HEIGHT / grown, mark, ha="center", va="center",
                color="tab:red", fontsize=9, fontweight="bold", gid=PARTIAL_GID)


def case_label(results: Results | None = None, summary: Mapping[str, Any] | None = None) -> str:
    """What made the run: ``cases/microvalve.yaml --set mesh.refinement=1`` (or the scene's
    name when the case was given in Python)."""
    summary = summary if summary is not None else ((results.summary if results else None) or {})
    source = summary.get("case_file")
    if source:
        label = str(source)
    else:
        scene = summary.get("scene") or (results.scene if results is not None else "")
        label = f"a '{scene}' case given in Python" if scene else "a case given in Python"
    overrides = summary.get("overrides") or []
    if isinstance(overrides, Mapping):
        overrides = [f"{key}={value}" for key, value in overrides.items()]
    return label + "".join(f" --set {item}" for item in overrides)


def case_name(results: Results | None = None, summary: Mapping[str, Any] | None = None) -> str:
    """The case file's name for a title (``microvalve.yaml``), or the scene's name."""
    summary = summary if summary is not None else ((results.summary if results else None) or {})
    source = summary.get("case_file")
    if source:
        return Path(str(source)).name
    return str(summary.get("scene") or (results.scene if results is not None else "run"))


def footer(figure: Any, results: Results | None = None, *, text: str | None = None) -> Any:
    """The case (file and --set overrides) that made the figure and the lce version, at the
    bottom left: a PNG found later says where it came from.  A figure of a partial run
    (:func:`partial_mark`) is marked for :func:`_save` to draw its red line."""
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    from lce_cli import __version__

    text = text if text is not None else f"case: {case_label(results)}"
    engine = figure.get_layout_engine()
    if isinstance(engine, ConstrainedLayoutEngine):  # keep the axes clear of the footer
        engine.set(rect=(0.0, footer_fraction(figure), 1.0, 1.0 - footer_fraction(figure)))
    version = (results.summary or {}).get("version") if results is not None else None
    mark = partial_mark(results)
    if mark:  # drawn by _save, once the layout is done
        setattr(figure, PARTIAL_ATTRIBUTE, mark)
    # one line at the bottom left: figure legends sit at the bottom right or centre
    return figure.text(0.005, 0.003, f"{text} · lce {version or __version__}", ha="left",
                       va="bottom", fontsize=6.5, color="0.4", gid=FOOTER_GID, wrap=True)


def footer_fraction(figure: Any) -> float:
    """The height of the footer line as a fraction of the figure's height."""
    return min(0.2, 0.2 / float(figure.get_figheight()))


def temperature_span(results: Results) -> str:
    """``52.4–80.5 °C``: the temperatures the path covers."""
    temperature = np.asarray(results.path.get("temperature", []), dtype=float)
    temperature = temperature[np.isfinite(temperature)]
    if not temperature.size:
        return "no converged step"
    low, high = float(temperature.min()), float(temperature.max())
    return f"{low:.4g} °C" if high == low else f"{low:.4g}–{high:.4g} °C"


def _unit(name: str, results: Results) -> str | None:
    units = (results.summary or {}).get("units") or {}
    unit = units.get(name, _DEFAULT_UNITS.get(name))
    if unit is None:
        return None
    return _UNIT_LABELS.get(str(unit), str(unit))


def _label(name: str, results: Results) -> str:
    unit = _unit(name, results)
    pretty = name.replace("_", " ")
    return f"{pretty} ({unit})" if unit else pretty


# -- eq. 1, the independent route ---------------------------------------------------------
def _order_stretch(temperature: np.ndarray, alpha: float, beta: float, T_NI: float) -> np.ndarray:
    """Eq. 1: r(T) = 1 + beta (1 - T/T_NI)^alpha below T_NI, 1 above (T in °C).

    Deliberately a second, independent implementation (not ``lce_cli.material.thermo``): the
    plot compares the finite-element stretches with the formula as printed in the paper, so a
    mistake in the numerical core's version cannot hide in both curves.
    """
    reduced = np.clip(1.0 - np.asarray(temperature, dtype=float) / T_NI, 0.0, None)
    return 1.0 + beta * reduced**alpha


def free_stretches(
    temperature: np.ndarray,
    *,
    alpha: float,
    beta: float,
    T_NI: float,
    director: Sequence[float],
    T_ref: float,
    convention: str = "multiplicative",
) -> np.ndarray:
    """(len(T), 3) stretches λx, λy, λz of a free, stress-free body: the diagonal of G(T).

    multiplicative: G = ρ n⊗n + ρ^(-1/2) (I − n⊗n), ρ = r(T)/r(T_ref);
    additive:       G = I + (r − r_ref) n⊗n + (r^(-1/2) − r_ref^(-1/2)) (I − n⊗n).
    """
    n = np.zeros(3)
    given = np.asarray(director, dtype=float).ravel()
    n[: given.size] = given
    if not np.linalg.norm(n) > 0:
        raise ValueError(f"director {director!r} has zero length")
    n = n / np.linalg.norm(n)
    along = n * n  # diagonal of n⊗n
    across = 1.0 - along  # diagonal of I − n⊗n
    r = _order_stretch(temperature, alpha, beta, T_NI)[:, None]
    r_ref = float(_order_stretch(np.array([T_ref]), alpha, beta, T_NI)[0])
    if convention == "multiplicative":
        rho = r / r_ref
        return rho * along + rho**-0.5 * across
    if convention == "additive":
        return 1.0 + (r - r_ref) * along + (r**-0.5 - r_ref**-0.5) * across
    raise ValueError(f"convention must be 'multiplicative' or 'additive', got {convention!r}")


def _director(value: Any) -> list[float]:
    axes = {"x": [1.0, 0.0, 0.0], "y": [0.0, 1.0, 0.0], "z": [0.0, 0.0, 1.0]}
    if isinstance(value, str):
        key = value.strip().lower().lstrip("+")
        if key in axes:
            return axes[key]
        raise ValueError(f"director {value!r}: expected a vector or one of x, y, z")
    if isinstance(value, Mapping):
        value = [value.get(axis, 0.0) for axis in "xyz"]
    return [float(component) for component in value]


def _analytic_parameters(results: Results) -> tuple[dict[str, Any] | None, str]:
    """Eq. 1 inputs from the resolved case, or None and the reason they are missing."""
    case = results.case
    lce = case.get("lce") or {}
    temperature = case.get("temperature") or {}
    try:
        convention = lce.get("convention") or (results.summary or {}).get("convention")
        parameters = {
            "alpha": float(lce["alpha"]),
            "beta": float(lce["beta"]),
            "T_NI": float(lce["T_NI"]),
            "director": _director(lce["director"]),
            "T_ref": float(temperature["reference"]),
            "convention": str(convention or "multiplicative"),
        }
    except (KeyError, TypeError, ValueError) as error:
        return None, f"eq. 1 curve not drawn: case lacks or has a bad {error}"
    return parameters, ""


# -- scene plots --------------------------------------------------------------------------
@plotter("cuboid")
def cuboid(results: Results, out_dir: Path) -> list[Path]:
    """λx, λy, λz of the free cube vs temperature: FEM markers on the eq. 1 lines (Fig. 1b)."""
    path = results.path
    fem_T = path.get("temperature", np.zeros(0))
    parameters, problem = _analytic_parameters(results)

    figure = _figure(figsize=(7.0, 6.5), layout="constrained")
    main, deviation = figure.subplots(
        2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 1]}
    )
    colors = {"x": "tab:blue", "y": "tab:orange", "z": "tab:green"}
    # λx and λy coincide for a director along z: distinct dashes / markers keep both visible.
    dashes = {"x": "-", "y": "--", "z": "-"}
    markers = {"x": "o", "y": "x", "z": "s"}

    analytic = None
    if parameters is not None:
        T_final = (results.case.get("temperature") or {}).get("final")
        span = [parameters["T_ref"]] + ([float(T_final)] if T_final is not None else [])
        span += [float(t) for t in fem_T if np.isfinite(t)]
        low, high = min(span), max(span)
        if high == low:
            high = low + 1.0
        grid = np.linspace(low, high, 400)
        if low < parameters["T_NI"] < high:  # the kink at T_NI exactly
            grid = np.sort(np.append(grid, parameters["T_NI"]))
        analytic = free_stretches(grid, **parameters)
        for i, axis in enumerate("xyz"):
            main.plot(grid, analytic[:, i], color=colors[axis], lw=1.5, ls=dashes[axis],
                      label=f"λ{axis}, eq. 1 ({parameters['convention']})")
        if low < parameters["T_NI"] < high:
            for ax in (main, deviation):
                ax.axvline(parameters["T_NI"], color="0.5", ls=":", lw=1)
            main.annotate(f"T_NI = {parameters['T_NI']:g} °C", (parameters["T_NI"], 1.0),
                          xytext=(-4, 4), textcoords="offset points", ha="right",
                          fontsize=8, color="0.3")

    plotted_fem = False
    for i, axis in enumerate("xyz"):
        values = path.get(f"stretch_{axis}")
        if values is None or fem_T.size == 0:
            continue
        plotted_fem = True
        main.plot(fem_T, values, ls="none", marker=markers[axis], mfc="none", ms=7,
                  color=colors[axis],
                  label=f"λ{axis}, finite elements")
        if parameters is not None:
            expected = free_stretches(fem_T, **parameters)[:, i]
            deviation.plot(fem_T, values - expected, ls=dashes[axis], marker=markers[axis],
                           ms=4, mfc="none", color=colors[axis], label=f"λ{axis}")

    main.set_title("LCE thermoelastic curve (paper Fig. 1b)")
    figure.suptitle(f"Free cuboid ({case_name(results)}): stretches vs temperature, "
                    f"{temperature_span(results)}", fontsize=10)
    footer(figure, results)
    if parameters is not None:
        n = ", ".join(f"{c:g}" for c in parameters["director"])
        main.text(0.01, 0.01,
                  f"α = {parameters['alpha']:g}, β = {parameters['beta']:g}, "
                  f"T_NI = {parameters['T_NI']:g} °C, n = ({n}), "
                  f"T_ref = {parameters['T_ref']:g} °C",
                  transform=main.transAxes, fontsize=8, color="0.3", va="bottom")
    else:
        main.text(0.5, 0.5, problem, transform=main.transAxes, ha="center", fontsize=9)
    main.set_ylabel("stretch λ relative to the mesh at T_ref (–)")
    if plotted_fem or analytic is not None:
        main.legend(fontsize=8, loc="best")
    main.grid(alpha=0.3)
    deviation.set_xlabel("temperature T (°C)")
    deviation.set_ylabel("λ_FEM − λ_eq.1 (–)")
    deviation.grid(alpha=0.3)
    if plotted_fem and parameters is not None:
        deviation.legend(fontsize=7, ncols=3, loc="best")
        from matplotlib.ticker import FuncFormatter

        deviation.yaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:.2g}"))
    else:
        deviation.text(0.5, 0.5, "no finite-element stretches to compare",
                       transform=deviation.transAxes, ha="center", va="center", fontsize=8)
    return [_save(figure, out_dir / "stretch_vs_temperature.png")]


def path_quantities(results: Results, out_dir: Path) -> list[Path]:
    """Generic plot: every ``path/<name>`` against temperature (or step), one subplot each."""
    path = {name: values for name, values in results.path.items() if values.size}
    if not path:
        return []
    temperature = path.get("temperature")
    if temperature is not None and np.any(np.isfinite(temperature)):
        x_name, x = "temperature", temperature
        names = [name for name in path if name != "temperature"] or ["temperature"]
        if names == ["temperature"]:
            x_name, x = "step", results.step_index.astype(float)
    else:
        x_name, x = "step", results.step_index.astype(float)
        names = list(path)

    columns = min(3, len(names))
    rows = math.ceil(len(names) / columns)
    figure = _figure(figsize=(4.2 * columns, 3.2 * rows + 0.6), layout="constrained")
    axes = figure.subplots(rows, columns, squeeze=False).ravel()
    x_label = "step" if x_name == "step" else _label(x_name, results)
    for ax, name in zip(axes, names, strict=False):
        ax.plot(x, path[name], marker="o", ms=3, lw=1, label=f"{name} (run)")
        reference = (results.summary or {}).get("reference", {}).get(name)
        if isinstance(reference, (int, float)) and np.isfinite(reference):
            ax.axhline(reference, color="tab:red", ls="--", lw=1,
                       label="reference (analytic / paper)")
        ax.set_title(name.replace("_", " "), fontsize=10)
        ax.set_xlabel(x_label)
        ax.set_ylabel(_label(name, results))
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    for ax in axes[len(names):]:
        ax.set_visible(False)
    figure.suptitle(f"{case_name(results)} (scene '{results.scene}'): quantities along the "
                    f"equilibrium path, {temperature_span(results)}")
    footer(figure, results)
    return [_save(figure, out_dir / "path_quantities.png")]
