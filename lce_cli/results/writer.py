"""Step-by-step HDF5 writer for one run: ``OUT/results.h5``.

Why this layout: a run can be long and can be interrupted (Ctrl-C, a killed job, a diverged
solver). Every converged step is therefore written and flushed at once, so whatever has been
computed stays readable, and :func:`lce_cli.results.reader.read_results` works on the
truncated file. The layout is the contract other tools rely on (``docs/internals.md``)::

    /                     attrs: case (resolved case as JSON), scene, lce_version, format
    /mesh/points          (n, dim) float
    /mesh/cells           (m, k) int, attr cell_type (meshio name: "hexahedron", "quad", ...)
    /path/<name>          (n_steps,) float, one value per converged step, NaN where a name was
                          not reported at a step; all path datasets have the same length
    /step_index           (n_steps,) int, the step number of each path entry
    /steps/<k>/<field>    nodal (attr kind="point") or cell (attr kind="cell") fields of step k;
                          the group's attrs hold that step's path values
    /modes/<i>/<field>    buckling / stability modes; the group's attrs hold e.g. the eigenvalue
    /tables/<name>        extra arrays (contact pressure along the wall, ...)

Every dataset carries a ``units`` attribute: SI, temperatures in ``degC``, ``1`` for
dimensionless numbers (a table gives one unit per column, space separated, in the order of its
``columns`` attribute). Path units come from :data:`PATH_UNITS` and the patterns of
:func:`path_unit` when the dataset is created, and from the scene's summary ``units`` map
(:meth:`ResultsWriter.set_units`) at the end of the run.

Cells must be in VTK/XDMF node order (what meshio uses), so that ``results.xdmf`` can point
at ``/mesh/cells`` directly.

h5py is imported inside the writer: importing :mod:`lce_cli.results` stays cheap.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np

from lce_cli.results._jsonable import dumps

RESULTS_FILE = "results.h5"
FORMAT_VERSION = 1

UNKNOWN_UNIT = "unknown"
# mesh fields of steps/<k>/ and modes/<i>/ (mode shapes are normalised: see the mode's attrs)
FIELD_UNITS = {"displacement": "m", "pressure": "Pa", "stress": "Pa", "von_mises": "Pa"}
# path/<name> of the scenes that are not (or not only) summary quantities
PATH_UNITS = {
    "temperature": "degC", "load_parameter": "1",
    # cuboid
    "stretch_x": "1", "stretch_y": "1", "stretch_z": "1", "max_stress": "Pa",
    "stretch_error": "1",
    # microvalve
    "midspan_deflection": "m", "midspan_deflection_free": "m",
    "midspan_deflection_elastica": "m", "clearance": "m", "contact_force": "N",
    "buckling_amplitude": "m",
    "contact_length": "m", "max_contact_pressure": "Pa", "max_penetration": "m",
    "max_penetration_at_penalty_points": "m", "max_von_mises": "Pa", "min_axial_stress": "Pa",
    # wrinkling
    "amplitude": "m", "amplitude_eq3": "m", "film_strain": "1",
    # bilayer
    "height": "m", "energy": "J", "surface_roughness": "1", "eigen_strain_parallel": "1",
    "eigen_strain_perpendicular": "1", "film_strain_min": "1", "film_strain_max": "1",
    "shape_code": "1", "perpendicular_fraction": "1", "perpendicular_fraction_overall": "1",
    "eigenvalue_ratio": "1", "lowest_eigenvalue": "Pa/m^2", "unstable_directions": "1",
}
# table columns (the ``columns`` attribute of tables/<name>)
COLUMN_UNITS = {
    "X": "m", "Y": "m", "Z": "m", "[Z]": "m", "pressure": "Pa", "width": "m", "ratio": "1",
    "wavelength": "m", "load_parameter": "1", "temperature": "degC",
    "midspan_deflection": "m",
}
# one-column tables named by path
TABLE_UNITS = {"free_path/temperature": "degC", "free_path/midspan_deflection": "m"}
_SUFFIXES = ("_SS", "_AS", "_SA", "_AA")


def path_unit(name: str, dimension: int = 3) -> str:
    """The unit of ``path/<name>`` (or of a table column) when the scene does not give one.

    Symmetry-class suffixes (``_SS``, ``_AS``, ...) and report-temperature suffixes (``_70``)
    are stripped; curvatures are 1/m, strains and ratios 1, ``T_*`` degC, eigenvalues of
    K v = mu M v Pa/m^2 (N/m over m^3). ``contact_force`` is N in 3D, N/m in 2D.
    """
    base = name
    for suffix in _SUFFIXES:
        if base.endswith(suffix):
            base = base[: -len(suffix)]
    head, _, tail = base.rpartition("_")
    if head and tail.isdigit():
        base = head
    if base == "contact_force" and dimension == 2:
        return "N/m"
    if base in PATH_UNITS:
        return PATH_UNITS[base]
    if base in COLUMN_UNITS:
        return COLUMN_UNITS[base]
    if base.startswith("curvature_"):
        return "1/m"
    if base.startswith("T_"):
        return "degC"
    if base == "mu" or base.startswith(("mu_", "lowest_eigenvalue")):
        return "Pa/m^2" if "ratio" not in base else "1"
    if "strain" in base or "ratio" in base or "fraction" in base or "stretch" in base:
        return "1"
    return UNKNOWN_UNIT


def _scene_name(case: Mapping[str, Any]) -> str:
    """The scene name from a resolved case dict (``scene: name`` or ``scene: {name: ...}``)."""
    scene = case.get("scene")
    if isinstance(scene, str):
        return scene
    if isinstance(scene, Mapping) and isinstance(scene.get("name"), str):
        return scene["name"]
    return "unknown"


def _attr_value(value: Any) -> Any:
    """An HDF5-storable attribute value (nested / non-numeric values become JSON text)."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, float, np.integer, np.floating, str)):
        return value
    array = np.asarray(value)
    if array.dtype.kind in "biuf" and array.ndim <= 1:
        return array
    return dumps(value)


class ResultsWriter:
    """Writes ``results.h5`` for one run, one converged step at a time.

    Use as a context manager so the file is closed even when the run raises::

        with ResultsWriter(out, case, points, cells, "hexahedron") as writer:
            writer.write_step(0, {"temperature": 25.0}, {"displacement": u})

    Opening truncates an existing ``results.h5`` in ``out_dir``: a results file always
    describes exactly one run.
    """

    def __init__(
        self,
        out_dir: str | Path,
        case: Mapping[str, Any],
        points: np.ndarray,
        cells: np.ndarray,
        cell_type: str,
        *,
        scene: str | None = None,
        resume: bool = False,
    ) -> None:
        """``resume=True`` reopens an existing ``results.h5`` of the same case in append mode
        (keeping the steps up to its last checkpoint; see :meth:`checkpoint`) instead of
        truncating it; without a file to resume it starts a new one."""
        import h5py

        from lce_cli import __version__

        self.out_dir = Path(out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.path = self.out_dir / RESULTS_FILE
        points = np.asarray(points, dtype=float)
        cells = np.asarray(cells)
        if points.ndim != 2 or points.shape[1] not in (1, 2, 3):
            raise ValueError(f"points must have shape (n, 1|2|3), got {points.shape}")
        if cells.ndim != 2 or cells.dtype.kind not in "iu":
            raise ValueError(f"cells must be an integer array (m, k), got {cells.dtype} "
                             f"{cells.shape}")
        if cells.size and (cells.min() < 0 or cells.max() >= len(points)):
            raise ValueError("cells refer to points that do not exist")
        self.n_points = len(points)
        self.n_cells = len(cells)
        self.resumed = False
        if resume and self.path.is_file():
            self._reopen(case)
            return
        self._file = h5py.File(self.path, "w")
        self._file.attrs["case"] = dumps(dict(case))
        self._file.attrs["scene"] = scene if scene is not None else _scene_name(case)
        self._file.attrs["lce_version"] = __version__
        self._file.attrs["format"] = FORMAT_VERSION
        mesh = self._file.create_group("mesh")
        mesh.create_dataset("points", data=points).attrs["units"] = "m"
        mesh.create_dataset("cells", data=cells.astype(np.int64)).attrs["units"] = "1"
        mesh["cells"].attrs["cell_type"] = cell_type
        self.dimension = points.shape[1]
        self._path = self._file.create_group("path")
        self._steps = self._file.create_group("steps")
        self._modes = self._file.create_group("modes")
        self._step_index = self._file.create_dataset(
            "step_index", shape=(0,), maxshape=(None,), dtype=np.int64, chunks=(256,)
        )
        self._step_index.attrs["units"] = "1"
        self._n_steps = 0
        self._units: dict[str, str] = {}
        self._file.flush()

    # -- context manager -------------------------------------------------------------------
    def __enter__(self) -> ResultsWriter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()

    @property
    def closed(self) -> bool:
        """True once :meth:`close` has run."""
        return not bool(self._file)

    @property
    def n_steps(self) -> int:
        """Number of steps written so far."""
        return self._n_steps

    # -- steps -----------------------------------------------------------------------------
    def write_step(
        self,
        step: int,
        path_values: Mapping[str, float],
        point_fields: Mapping[str, np.ndarray] | None = None,
        cell_fields: Mapping[str, np.ndarray] | None = None,
    ) -> None:
        """Record one converged step and flush, so an interrupted run keeps it.

        ``path_values`` are the scalars of the equilibrium path (temperature, load parameter,
        the scene's quantities). A name first reported at a later step gets NaN for the
        earlier steps; a name missing at this step gets NaN, so every ``path/<name>`` has one
        entry per step and entry ``i`` belongs to ``step_index[i]``.
        """
        step = int(step)
        if str(step) in self._steps:
            raise ValueError(f"step {step} was already written")
        point_fields = dict(point_fields or {})
        cell_fields = dict(cell_fields or {})
        both = set(point_fields) & set(cell_fields)
        if both:
            raise ValueError(f"fields {sorted(both)} given both as point and cell fields")
        values = {str(name): float(value) for name, value in path_values.items()}
        for name in values:
            self._check_name(name)

        # Fields first, path entries and step_index last: a reader takes step_index as the
        # list of complete steps.
        group = self._steps.create_group(str(step))
        group.attrs["step"] = step
        for name, value in values.items():
            group.attrs[name] = value
        for kind, fields, rows in (
            ("point", point_fields, self.n_points),
            ("cell", cell_fields, self.n_cells),
        ):
            for name, data in fields.items():
                self._check_name(name)
                data = np.asarray(data)
                if data.ndim == 0 or data.shape[0] != rows:
                    raise ValueError(
                        f"{kind} field {name!r} of step {step} has shape {data.shape}; "
                        f"expected {rows} rows (one per {kind})"
                    )
                dataset = group.create_dataset(name, data=data)
                dataset.attrs["kind"] = kind
                dataset.attrs["units"] = FIELD_UNITS.get(name, UNKNOWN_UNIT)

        index = self._n_steps
        for name in values:
            if name not in self._path:
                self._path.create_dataset(
                    name, shape=(index,), maxshape=(None,), dtype=float, chunks=(256,),
                    fillvalue=np.nan,
                ).attrs["units"] = self._units.get(name) or path_unit(name, self.dimension)
        for name, dataset in self._path.items():
            dataset.resize((index + 1,))
            dataset[index] = values.get(name, np.nan)
        self._step_index.resize((index + 1,))
        self._step_index[index] = step
        self._n_steps = index + 1
        self._file.flush()

    def largest_recorded(self, name: str) -> float | None:
        """The largest finite value of ``path/<name>`` written so far (None if none)."""
        if name not in self._path or self._path[name].shape[0] == 0:
            return None
        values = np.asarray(self._path[name][: self._n_steps], dtype=float)
        values = values[np.isfinite(values)]
        return float(values.max()) if values.size else None

    def replace_mesh(self, points: np.ndarray, cells: np.ndarray, cell_type: str) -> None:
        """Replace ``mesh/`` before any step or mode is written: a scene whose output model is
        chosen by its own analysis (the microvalve's post-buckling model depends on which
        symmetry class buckles first) sets it once it knows."""
        if self.resumed and self._file["mesh/points"].shape == np.shape(points):
            return  # resuming: the stored mesh is this case's (the same case, the same mesh)
        if self._n_steps or len(self._modes):
            raise RuntimeError("replace_mesh: steps or modes were written on the old mesh")
        points, cells = np.asarray(points, dtype=float), np.asarray(cells)
        mesh = self._file["mesh"]
        del mesh["points"], mesh["cells"]
        mesh.create_dataset("points", data=points).attrs["units"] = "m"
        mesh.create_dataset("cells", data=cells.astype(np.int64)).attrs["units"] = "1"
        mesh["cells"].attrs["cell_type"] = cell_type
        self.n_points, self.n_cells, self.dimension = len(points), len(cells), points.shape[1]
        self._file.flush()

    # -- modes and tables ------------------------------------------------------------------
    def write_mode(
        self,
        index: int,
        fields: Mapping[str, np.ndarray],
        attrs: Mapping[str, Any] | None = None,
    ) -> None:
        """Store mode ``index`` (e.g. a buckling mode) as ``modes/<index>/<field>``.

        ``attrs`` carry what the mode means (eigenvalue, critical temperature, the step it
        was computed at). A field with one row per point is tagged ``kind="point"``, one with a
        row per cell ``kind="cell"``; anything else is stored as is with ``kind="other"``.
        """
        name = str(int(index))
        if name in self._modes:
            del self._modes[name]
        group = self._modes.create_group(name)
        for key, value in (attrs or {}).items():
            group.attrs[str(key)] = _attr_value(value)
        for field, data in fields.items():
            self._check_name(field)
            data = np.asarray(data)
            dataset = group.create_dataset(field, data=data)
            dataset.attrs["kind"] = self._kind_of(data)
            # a mode is a shape: normalised as its group's ``normalisation`` attribute says
            dataset.attrs["units"] = "1"
        self._file.flush()

    def write_array(
        self,
        name: str,
        values: np.ndarray,
        attrs: Mapping[str, Any] | None = None,
    ) -> None:
        """Store an extra table under ``tables/<name>`` (``name`` may contain ``/``).

        For data that is not a path scalar or a mesh field, e.g. the contact pressure along
        the wall at the last step. A leading ``tables/`` is accepted. Rewriting a name
        replaces it.
        """
        key = name.strip("/")
        if key.startswith("tables/"):
            key = key[len("tables/"):]
        parts = key.split("/")
        if not key or any(part in ("", ".", "..") for part in parts):
            raise ValueError(f"invalid table name {name!r}")
        full = "tables/" + key
        if full in self._file:
            del self._file[full]
        dataset = self._file.create_dataset(full, data=np.asarray(values))
        for attr, value in (attrs or {}).items():
            dataset.attrs[str(attr)] = _attr_value(value)
        if "units" not in dataset.attrs:
            dataset.attrs["units"] = self._table_units(key, dataset.attrs.get("columns"),
                                                       dataset.shape)
        self._file.flush()

    def set_units(self, units: Mapping[str, str]) -> None:
        """Give ``path/<name>`` the units of a summary ``units`` map (the scene's own word
        wins over the patterns of :func:`path_unit`); later path datasets get them too."""
        self._units.update({str(name): str(unit) for name, unit in units.items()})
        for name, dataset in self._path.items():
            if name in self._units:
                dataset.attrs["units"] = self._units[name]
        self._file.flush()

    def _table_units(self, key: str, columns: Any, shape: tuple[int, ...]) -> str:
        if key in TABLE_UNITS:
            return TABLE_UNITS[key]
        if isinstance(columns, bytes):
            columns = columns.decode()
        if not isinstance(columns, str) or not columns.split():
            return UNKNOWN_UNIT
        names = columns.split()
        if len(shape) == 2 and len(names) == shape[1] + 1:  # an optional "[Z]" not present
            names = [name for name in names if not name.startswith("[")]
        return " ".join(self._units.get(name) or path_unit(name.strip("[]"), self.dimension)
                        for name in names)

    # -- checkpoints (resume) ----------------------------------------------------------------
    def checkpoint(
        self,
        stage: str,
        step: int,
        load_parameter: float,
        state: np.ndarray,
        step_size: float,
        data: Mapping[str, Any] | None = None,
    ) -> None:
        """Store the restart point of ``stage``: ``checkpoint/<stage>/<k>`` with the state vector,
        load parameter, step size, step index, ``data`` (JSON) and how many path steps were
        written when it was taken. Written completely before the stage's older checkpoints are
        removed, so a run killed mid-write keeps its previous restart point."""
        self._check_name(stage)
        stages = self._file.require_group("checkpoint")
        group_of_stage = stages.require_group(stage)
        sequence = int(self._file.attrs.get("checkpoint_sequence", 0)) + 1
        group = group_of_stage.create_group(str(sequence))
        group.create_dataset("state", data=np.asarray(state, dtype=float))
        group.attrs["step"] = int(step)
        group.attrs["load_parameter"] = float(load_parameter)
        group.attrs["step_size"] = float(step_size)
        group.attrs["written_steps"] = self._n_steps
        group.attrs["data"] = dumps(dict(data or {}))
        group.attrs["sequence"] = sequence
        group.attrs["complete"] = True  # last: a reader skips a checkpoint without it
        self._file.attrs["checkpoint_sequence"] = sequence
        for name in list(group_of_stage):
            if name != str(sequence):
                del group_of_stage[name]
        self._file.flush()

    def checkpoints(self) -> dict[str, dict[str, Any]]:
        """The last complete checkpoint of every stage: ``{stage: {step, load_parameter, state,
        step_size, data, written_steps, sequence}}``."""
        import json

        found: dict[str, dict[str, Any]] = {}
        for stage, group_of_stage in self._file.get("checkpoint", {}).items():
            complete = [group for group in group_of_stage.values()
                        if group.attrs.get("complete", False) and "state" in group]
            if not complete:
                continue
            group = max(complete, key=lambda g: int(g.attrs["sequence"]))
            found[stage] = {
                "step": int(group.attrs["step"]),
                "load_parameter": float(group.attrs["load_parameter"]),
                "step_size": float(group.attrs["step_size"]),
                "state": group["state"][()],
                "data": json.loads(group.attrs["data"]),
                "written_steps": int(group.attrs["written_steps"]),
                "sequence": int(group.attrs["sequence"]),
            }
        return found

    def truncate(self, n_steps: int) -> None:
        """Drop every path step after the first ``n_steps`` (and their step fields)."""
        n_steps = max(0, min(int(n_steps), self._n_steps))
        for dataset in self._path.values():
            dataset.resize((n_steps,))
        dropped = self._step_index[n_steps:]
        self._step_index.resize((n_steps,))
        for step in dropped:
            if str(int(step)) in self._steps:
                del self._steps[str(int(step))]
        self._n_steps = n_steps
        self._file.flush()

    def _reopen(self, case: Mapping[str, Any]) -> None:
        """Append mode on an existing file of the same case and mesh, cut after its last
        checkpoint (steps written after it cannot be continued from)."""
        import h5py

        try:
            self._file = h5py.File(self.path, "a")
        except OSError as error:
            raise ValueError(f"cannot reopen {self.path} to resume ({error})") from None
        try:
            stored = self._file.attrs.get("case")
            if stored != dumps(dict(case)):
                raise ValueError(f"{self.path} holds a different case (or lce version); "
                                 "run without --resume to start over")
            if "mesh" not in self._file or "step_index" not in self._file:
                raise ValueError(f"{self.path} is incomplete; run without --resume")
            # the mesh follows from the case (a scene may have replaced it: replace_mesh)
            mesh = self._file["mesh"]
            self.n_points, self.n_cells = len(mesh["points"]), len(mesh["cells"])
            self.dimension = mesh["points"].shape[1]
            self._units = {}
            self._path = self._file.require_group("path")
            self._steps = self._file.require_group("steps")
            self._modes = self._file.require_group("modes")
            self._step_index = self._file["step_index"]
            lengths = [len(self._step_index)] + [len(d) for d in self._path.values()]
            self._n_steps = min(lengths)
            last = max(self.checkpoints().values(), key=lambda c: c["sequence"], default=None)
            self.truncate(last["written_steps"] if last is not None else 0)
        except BaseException:
            self._file.close()
            raise
        self.resumed = True

    def flush(self) -> None:
        """Push everything written so far to disk."""
        self._file.flush()

    def close(self) -> None:
        """Flush and close the file (idempotent)."""
        if self._file:
            self._file.flush()
            self._file.close()

    # -- helpers ---------------------------------------------------------------------------
    def _kind_of(self, data: np.ndarray) -> str:
        if data.ndim >= 1 and data.shape[0] == self.n_points:
            return "point"
        if data.ndim >= 1 and data.shape[0] == self.n_cells:
            return "cell"
        return "other"

    @staticmethod
    def _check_name(name: str) -> None:
        if not name or "/" in name or name in (".", ".."):
            raise ValueError(f"invalid field or path name {name!r} (no '/', not empty)")
