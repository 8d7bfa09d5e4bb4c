"""Read a run's output directory back: ``results.h5`` (+ ``summary.json`` when present).

Why: post-processing (``lce plot OUT``), tests and users' notebooks read results through one
function instead of knowing the HDF5 layout (see :mod:`lce_cli.results.writer`). The reader
tolerates an interrupted run: it keeps the steps that were completely written (those listed in
``step_index``) and cuts every path array to that length.

Mesh, path, modes and tables are loaded at once (they are small); the per-step fields are read
on demand by :meth:`Results.step_fields`, so a long run is not loaded into memory.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from lce_cli.results.summary import SUMMARY_FILE, read_summary
from lce_cli.results.writer import RESULTS_FILE

# Datasets write_xdmf adds for ParaView (2-component vectors padded to 3); not user fields.
PADDED_ATTR = "padded_from"


@dataclass
class Results:
    """Everything a run wrote, as NumPy arrays and plain dicts."""

    out_dir: Path
    case: dict[str, Any]
    scene: str
    points: np.ndarray
    cells: np.ndarray
    cell_type: str
    path: dict[str, np.ndarray]
    steps: list[int]
    step_index: np.ndarray
    modes: dict[int, dict[str, np.ndarray]] = field(default_factory=dict)
    mode_attrs: dict[int, dict[str, Any]] = field(default_factory=dict)
    summary: dict[str, Any] | None = None
    tables: dict[str, np.ndarray] = field(default_factory=dict)
    table_attrs: dict[str, dict[str, Any]] = field(default_factory=dict)

    @property
    def h5_path(self) -> Path:
        """The results.h5 this was read from."""
        return self.out_dir / RESULTS_FILE

    def step_fields(self, step: int) -> dict[str, np.ndarray]:
        """The point and cell fields of step ``step`` (read from disk on each call)."""
        return {name: data for name, (data, _kind) in self._read_step(step).items()}

    def step_field_kinds(self, step: int) -> dict[str, str]:
        """``{field: "point" | "cell"}`` for step ``step``."""
        return {name: kind for name, (_data, kind) in self._read_step(step).items()}

    def step_values(self, step: int) -> dict[str, float]:
        """The path values of step ``step`` (one entry of every ``path`` array)."""
        where = np.flatnonzero(self.step_index == int(step))
        if where.size == 0:
            raise KeyError(f"step {step} is not in {self.h5_path} (steps: {self.steps})")
        return {name: float(values[where[0]]) for name, values in self.path.items()}

    def _read_step(self, step: int) -> dict[str, tuple[np.ndarray, str]]:
        import h5py

        if int(step) not in self.steps:
            raise KeyError(f"step {step} is not in {self.h5_path} (steps: {self.steps})")
        with h5py.File(self.h5_path, "r", locking=False) as h5:
            group = h5["steps"][str(int(step))]
            return {
                name: (dataset[()], str(dataset.attrs.get("kind", "point")))
                for name, dataset in group.items()
                if PADDED_ATTR not in dataset.attrs
            }


def _attrs(obj: Any) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in obj.attrs.items():
        if isinstance(value, bytes):
            value = value.decode()
        if isinstance(value, np.generic):
            value = value.item()
        out[key] = value
    return out


def read_results(out_dir: str | Path) -> Results:
    """Load ``out_dir/results.h5`` (and ``summary.json`` if it exists) into :class:`Results`."""
    import h5py

    out_dir = Path(out_dir)
    h5_path = out_dir / RESULTS_FILE
    if not h5_path.is_file():
        raise FileNotFoundError(f"no {RESULTS_FILE} in {out_dir}")
    # locking=False: a run in progress holds the file open for writing; its flushed steps are
    # still readable (the writer flushes after every step), so a reader must not wait for it
    with h5py.File(h5_path, "r", locking=False) as h5:
        attrs = _attrs(h5)
        case = json.loads(attrs.get("case", "{}"))
        scene = str(attrs.get("scene", "unknown"))
        points = h5["mesh/points"][()]
        cells = h5["mesh/cells"][()]
        cell_type = h5["mesh/cells"].attrs["cell_type"]
        if isinstance(cell_type, bytes):
            cell_type = cell_type.decode()

        step_index = h5["step_index"][()] if "step_index" in h5 else np.zeros(0, np.int64)
        path_group = h5.get("path", {})
        lengths = [len(step_index)] + [len(path_group[name]) for name in path_group]
        n_complete = min(lengths)
        step_index = step_index[:n_complete]
        path = {name: path_group[name][:n_complete] for name in path_group}
        present = set(h5["steps"].keys()) if "steps" in h5 else set()
        steps = [int(k) for k in step_index if str(int(k)) in present]

        modes: dict[int, dict[str, np.ndarray]] = {}
        mode_attrs: dict[int, dict[str, Any]] = {}
        for name, group in h5.get("modes", {}).items():
            modes[int(name)] = {
                field_name: dataset[()]
                for field_name, dataset in group.items()
                if PADDED_ATTR not in dataset.attrs
            }
            mode_attrs[int(name)] = _attrs(group)
        modes = dict(sorted(modes.items()))

        tables: dict[str, np.ndarray] = {}
        table_attrs: dict[str, dict[str, Any]] = {}
        if "tables" in h5:
            def visit(name: str, obj: Any) -> None:
                if isinstance(obj, h5py.Dataset):
                    tables[name] = obj[()]
                    table_attrs[name] = _attrs(obj)

            h5["tables"].visititems(visit)

    summary = read_summary(out_dir) if (out_dir / SUMMARY_FILE).is_file() else None
    return Results(
        out_dir=out_dir,
        case=case,
        scene=scene,
        points=points,
        cells=cells,
        cell_type=str(cell_type),
        path=path,
        steps=steps,
        step_index=step_index,
        modes=modes,
        mode_attrs=mode_attrs,
        summary=summary,
        tables=tables,
        table_attrs=table_attrs,
    )
